#!/usr/bin/env bash
# Member sets' smoke (issue 46): config/replicates-smoke.yaml on a scratch copy of the tree, reusing a finished
# config/smoke.yaml run's sub-policies (its mlp ones are exactly this config's sub-policy jobs), then checks that
# each member set's scenario was built or named not built, that claims_across_sets.csv and variance_split.csv have
# rows, and that the report has the member-set section and the board's lines across member sets.
#   bash tests/replicates/smoke.sh ROOT    # ROOT: a tree holding a complete config/smoke.yaml run
# Prints one summary line; exits non-zero with a message on any failure. SCRATCH (default /tmp/replicates-smoke)
# is emptied first.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
root="${1:?usage: bash tests/replicates/smoke.sh ROOT (a tree holding a complete config/smoke.yaml run)}"
scratch="${SCRATCH:-/tmp/replicates-smoke}"
config=config/replicates-smoke.yaml
fail() { echo "replicates smoke: FAILED: $*" >&2; exit 1; }
[ -d "$root" ] || fail "ROOT $root is not a directory"
start=$(date +%s)

source "$here/tests/cluster/tree.sh"
copy_tree "$here" "$scratch"
# the smoke run's sub-policies of every algo, mlp network and seed: results, logs and benchmarks, file times kept
# (tar), so that Snakemake sees them as done
paths=()
for algo in ppo trpo sac; do
    for seed in 0 1; do
        for top in results/Pendulum-v1/subpolicies logs/subpolicies/Pendulum-v1 benchmarks/subpolicies/Pendulum-v1; do
            for p in "$top/$algo-mlp/seed$seed" "$top/$algo-mlp/seed$seed".{log,tsv}; do
                [ -e "$root/$p" ] && paths+=("$p")
            done
        done
        [ -e "$root/results/Pendulum-v1/subpolicies/$algo-mlp/seed$seed/summary.json" ] \
            || fail "$root has no finished sub-policy $algo-mlp seed $seed (results/Pendulum-v1/subpolicies/$algo-mlp/seed$seed/summary.json): run config/smoke.yaml there first"
    done
done
(cd "$root" && tar -cf - "${paths[@]}") | tar -C "$scratch" -xpf -

cd "$scratch"
snakemake=.venv/bin/snakemake
# no sub-policy job may be left to run: the copied ones must be this config's
plan=$("$snakemake" -n --quiet rules --configfile "$config" 2>&1) || fail "dry run failed: $plan"
if echo "$plan" | grep -Eq '^subpolicies[[:space:]]+[0-9]+'; then
    fail "the dry run still plans subpolicies jobs (the copied runs are not this config's): $(echo "$plan" | grep -E '^subpolicies')"
fi
"$snakemake" --cores 2 --configfile "$config" --quiet > "$scratch/replicates-smoke.log" 2>&1 \
    || fail "the DAG failed in $scratch (its log: $scratch/replicates-smoke.log; last lines: $(tail -5 "$scratch/replicates-smoke.log" | tr '\n' ' '))"

summary=$(.venv/bin/python - "$config" <<'PY'
import sys
from pathlib import Path

import pandas as pd
import yaml

from picker.config import load_config

config = load_config(yaml.safe_load(Path(sys.argv[1]).read_text()), sys.argv[1])
stats = Path("results/stats")
errors = []
sets = [name for names in config.member_sets.values() for name in names]
if not sets:
    errors.append(f"{sys.argv[1]} makes no member sets (scenarios.per_seed)")
checks = pd.read_csv(stats / "scenario_checks.csv")
built = {}
for env in config.envs:
    for name in sets:
        row = checks[(checks["env"] == env) & (checks["scenario"] == name)]
        if row.empty:
            errors.append(f"scenario_checks.csv has no row for member set {name} on {env}")
        elif str(row.iloc[0]["built"]).lower() not in ("true", "false"):
            errors.append(f"scenario_checks.csv: member set {name} on {env} has built={row.iloc[0]['built']!r}")
        elif str(row.iloc[0]["built"]).lower() == "false" and pd.isna(row.iloc[0]["reason"]):
            errors.append(f"scenario_checks.csv: member set {name} on {env} is not built and names no reason")
        else:
            built[name] = str(row.iloc[0]["built"]).lower() == "true"
tables = {}
for name in ("claims_across_sets", "variance_split"):
    path = stats / f"{name}.csv"
    if not path.exists():
        errors.append(f"{path} is missing")
        continue
    tables[name] = pd.read_csv(path)
    if tables[name].empty:
        errors.append(f"{path} has no rows")
# rliable across member sets (descriptive): rows wherever a family has >= 2 sets built on an env, none elsewhere
families_built = [f for f, names in config.member_sets.items() if sum(built.get(n, False) for n in names) >= 2]
for name in ("aggregates_across_sets", "improvement_across_sets", "profiles_across_sets"):
    path = stats / f"{name}.csv"
    if not path.exists():
        errors.append(f"{path} is missing")
        continue
    tables[name] = frame = pd.read_csv(path)
    if families_built and frame.empty:
        errors.append(f"{path} has no rows, though {', '.join(families_built)} has >= 2 member sets built")
    if "status" in frame and not frame["status"].astype(str).str.startswith("descriptive").all():
        errors.append(f"{path}: a row's status is not descriptive")
html = Path("results/report/report.html")
tex = Path("results/report/report.tex")
if not html.exists() or not tex.exists():
    errors.append("results/report/report.html or report.tex is missing")
else:
    page, latex = html.read_text(), tex.read_text()
    for words in ('id="across_sets"', 'id="verdicts-across-sets"', 'data-table="board_sets"',
                  'data-table="member_sets"', 'data-table="claims_across_sets"', 'data-table="variance_split"'):
        if words not in page:
            errors.append(f"report.html lacks {words}")
    if families_built and not any(f'data-{kind}="{item}"' in page for kind in ("table", "figure")
                                  for item in ("aggregates_across_sets", "profiles_across_sets")):
        errors.append("report.html shows neither rliable table nor figure across member sets")
    if "Across member sets" not in latex or r"\label{sec:across_sets}" not in latex:
        errors.append("report.tex lacks the section Across member sets")
    across = tables.get("claims_across_sets")
    if across is not None:
        missing = [h for h in across["headline"] if str(h) not in __import__("html").unescape(page)]
        if missing:
            errors.append(f"report.html's board lacks the line(s) {missing}")
if errors:
    print("; ".join(errors))
    sys.exit(1)
across, split = tables["claims_across_sets"], tables["variance_split"]
rliable = {n: len(tables[n]) for n in ("aggregates_across_sets", "improvement_across_sets", "profiles_across_sets")}
print(f"{len(sets)} member sets ({sum(built.values())} built: "
      f"{', '.join(n for n in sets if built.get(n))}), {len(across)} claims across sets "
      f"(on every set: {', '.join(f'{v} {k}' for k, v in across['every_set'].value_counts().items())}), {len(split)} variance-split rows, rliable rows across sets {rliable}, report section "
      f"and {len(across)} board lines")
PY
) || fail "$summary"
echo "replicates smoke: OK in $(( $(date +%s) - start )) s: $summary"
