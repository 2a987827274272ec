# Sourced by tests/cluster/ci.sh and tests/faults/run.sh: copy the project tree as a run sees it
# (tracked and untracked, not ignored, files; no run outputs) into a scratch working copy.
#   copy_tree ROOT DEST     # DEST is emptied first; ROOT/.venv is linked, not copied
tree_files() {  # NUL-separated files of the tree under $1, without any run output
    local root="$1"
    if git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
        git -C "$root" ls-files -z --cached --others --exclude-standard
    else
        (cd "$root" && find . -type f -not -path './.git/*' -print0 | sed -z 's|^\./||')
    fi | while IFS= read -r -d '' f; do
        case "$f" in results/*|logs/*|benchmarks/*|.snakemake/*|.venv/*|*/__pycache__/*) continue ;; esac
        [ -f "$root/$f" ] && printf '%s\0' "$f"
    done
}
copy_tree() {
    local root="$1" dest="$2"
    rm -rf "$dest"
    mkdir -p "$dest"
    tree_files "$root" | (cd "$root" && tar --null -T - -cf -) | tar -C "$dest" -xf -
    # the same interpreter environment: a project .venv is reused by path, not copied
    if [ -d "$root/.venv" ]; then ln -s "$root/.venv" "$dest/.venv"; fi
}
