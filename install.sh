#!/usr/bin/env bash
# Set up picker-bench on a fresh Debian/Ubuntu machine: system packages (when run as root),
# a virtualenv in .venv, and the package with the exact versions of constraints.txt.
#   bash install.sh          # what `snakemake --cores 2` needs (TeX Live for the PDF report)
#   bash install.sh --test   # also the test extra, Chromium (headless-browser check of the report) and qemu-user
#                            # (the reproducibility classes on emulated CPUs of other vendors)
set -euo pipefail
cd "$(dirname "$0")"
VENV=${VENV:-.venv}
PYTHON=${PYTHON:-python3}
test_extra=0
for arg in "$@"; do
  case "$arg" in
    --test) test_extra=1 ;;
    *) echo "install.sh: unknown option $arg (accepted: --test)" >&2; exit 2 ;;
  esac
done

# --- system packages: LaTeX for report.pdf, Chromium for the browser test, QEMU for emulated CPUs ---
apt_packages=(latexmk texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended lmodern poppler-utils)
[ "$test_extra" = 1 ] && apt_packages+=(chromium qemu-user)
missing=()
for pkg in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "install.sh: apt-get install ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "install.sh: please install these Debian packages (as root): ${missing[*]}" >&2
  fi
fi

# --- python: torch's CPU build first (a plain 'torch' requirement would pull a CUDA build) ---
[ -x "$VENV/bin/python" ] || "$PYTHON" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q -c constraints.txt "torch==2.13.0"
if [ "$test_extra" = 1 ]; then spec=".[test,cluster]"; else spec=".[cluster]"; fi
"$VENV/bin/python" -m pip install -q -c constraints.txt -e "$spec"
echo "install.sh: ready ($("$VENV/bin/python" -c 'import picker, torch; print("picker", picker.__version__, "torch", torch.__version__)'))"
