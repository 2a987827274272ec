# Helpers shared by every stage: the checked config, wildcard constraints, output paths,
# resources and the target lists. No rule lives here.

import json
import os
import re
import sys
from pathlib import Path

from picker.scenarios.build import member_names
from picker.config import budget_overrides, picker_seeds
from picker.io import FAILED_JSON
from picker.envspec import load_spec


# Rules call `python -m picker ...`; put this interpreter first on PATH so that `python` is the
# one that runs Snakemake (a venv need not be activated), here and in cluster jobs.
os.environ["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])
PY = "python -m picker"  # for messages; rules spell the command out
ENVS = config["envs"]
SPECS = {name: load_spec(name) for name in ENVS}
BUDGET = config["budget"]
BUDGET_OVERRIDES = budget_overrides(config)  # config `budgets:`, merged over every env spec's budget
SEEDS = [int(s) for s in config["seeds"]]  # sub-policy training seeds
# picker and baseline run seeds (picker.seeds, default: the sub-policy seeds)
PICKER_SEEDS = picker_seeds(config)
THREADS = int(config.get("threads", 1))
ALGOS = list(config["subpolicies"]["algos"])
# envs the sub-policies are trained on (subpolicies.envs, default: every env)
SUBPOLICY_ENVS = list(config["subpolicies"].get("envs") or ENVS)
ARCHS = list(config["subpolicies"]["archs"])
PRESET = config["subpolicies"].get("preset", "paper")
EVAL = config["evaluation"]
SCENARIOS = dict(config.get("scenarios") or {})
TERMS = [int(k) for k in config["picker"]["terms"]]
VARIANTS = dict(config["picker"].get("variants") or {"paper": {"update": "paper", "observe": "current"}})
EXTERNAL = list((config.get("external") or {}).get("subpolicies", []))
CONFIG_JSON = "results/config.json"


def _alternatives(values):
    return "|".join(re.escape(str(v)) for v in values) or "(?!)"


def scenario_members(scenario):
    """Member names of a scenario: listed in the config (slashes mapped to dashes), or one per trained algorithm."""
    spec = SCENARIOS[scenario]
    return member_names(spec.get("members") or ALGOS)


MEMBERS = sorted({m for s in SCENARIOS for m in scenario_members(s)})


def scenario_envs(scenario):
    """Envs a scenario's pickers and baselines run on (scenarios.<name>.envs, default: every env)."""
    return list(SCENARIOS[scenario].get("envs") or ENVS)


# envs where some scenario runs (pickers, baselines, random actions)
PICKER_ENVS = [e for e in ENVS if any(e in scenario_envs(s) for s in SCENARIOS)]


wildcard_constraints:
    env=_alternatives(ENVS),
    algo=_alternatives(ALGOS),
    arch=_alternatives(ARCHS),
    seed=_alternatives(sorted(set(SEEDS) | set(PICKER_SEEDS))),
    scenario=_alternatives(SCENARIOS),
    variant=_alternatives(VARIANTS),
    term=_alternatives(TERMS),
    member=_alternatives(MEMBERS),
    name=_alternatives([e["name"] for e in EXTERNAL]),


# ---- output layout (docs/results-layout.md describes every file) ----
SUBPOLICY_DIR = "results/{env}/subpolicies/{algo}-{arch}/seed{seed}"
SCENARIO_JSON = "results/{env}/scenarios/{scenario}.json"
EXTERNAL_DIR = "results/{env}/external/{name}"
PICKER_DIR = "results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}"
MEMBER_DIR = "results/{env}/baselines/{scenario}/member-{member}/seed{seed}"
RANDOM_PICKER_DIR = "results/{env}/baselines/{scenario}/random/k{term}/seed{seed}"
RANDOM_ACTIONS_DIR = "results/{env}/baselines/random-actions/seed{seed}"
ORACLE_DIR = "results/{env}/baselines/{scenario}/oracle/seed{seed}"
STATS_DIR = "results/stats"
REPORT_DIR = "results/report"


def log_path(rule_name, pattern):
    """logs/<rule>/<wildcards>.log, beside benchmarks/<rule>/<wildcards>.tsv."""
    return f"logs/{rule_name}/{pattern}.log"


def bench_path(rule_name, pattern):
    return f"benchmarks/{rule_name}/{pattern}.tsv"


# ---- resources: runtime (minutes) from the budget and throughput measured on one core ----
# The throughput numbers and the limit formula live in picker/resources.py (one source for all stages).
from picker.resources import EVAL_FPS, TRAIN_FPS, runtime_minutes


def train_budget(wildcards):
    """The env spec's ``budgets.<budget>.subpolicy.<algo>``: ``{timesteps, checkpoint_every}``."""
    return SPECS[wildcards.env].budget(BUDGET, BUDGET_OVERRIDES)["subpolicy"][wildcards.algo]


def train_timesteps(wildcards):
    return int(train_budget(wildcards)["timesteps"])


def train_checkpoint_every(wildcards):
    return int(train_budget(wildcards)["checkpoint_every"])


def picker_budget(wildcards):
    """The env spec's ``budgets.<budget>.picker``: ``{timesteps, eval_every}`` (env steps)."""
    return SPECS[wildcards.env].budget(BUDGET, BUDGET_OVERRIDES)["picker"]


def picker_timesteps(wildcards):
    return int(picker_budget(wildcards)["timesteps"])


def picker_eval_every(wildcards):
    return int(picker_budget(wildcards)["eval_every"])


def train_seconds(wildcards):
    """Expected seconds of one sub-policy job: its training steps at TRAIN_FPS plus every checkpoint's
    ``evaluation.episodes`` full-length episodes at EVAL_FPS."""
    budget = train_budget(wildcards)
    n_evals = budget["timesteps"] // budget["checkpoint_every"]
    eval_steps = n_evals * EVAL["episodes"] * SPECS[wildcards.env].max_episode_steps
    return budget["timesteps"] / TRAIN_FPS[wildcards.algo] + eval_steps / EVAL_FPS


def train_runtime(wildcards):
    """Time limit (minutes) of rule subpolicies."""
    return runtime_minutes(train_seconds(wildcards))


#: rule -> expected seconds of one of its jobs (wildcards -> float), the same figures its time limit
#: comes from; each stage registers its rules. tests/cluster/scale_estimate.py sums them into CPU-hours.
EXPECTED_SECONDS = {"subpolicies": train_seconds}


# ---- targets, stage by stage ----
# A run that diverged left results/.../failed.json (picker/io.py): the DAG leaves it out from then on
# (delete the file to retry it), and the stats stage reads the record so that the report lists it.
def subpolicy_dirs(env=None):
    envs = [e for e in ([env] if env else ENVS) if e in SUBPOLICY_ENVS]
    return [SUBPOLICY_DIR.format(env=e, algo=a, arch=r, seed=s) for e in envs for a in ALGOS for r in ARCHS
            for s in SEEDS]


def picker_dirs(env=None):
    envs = [env] if env else ENVS
    return [PICKER_DIR.format(env=e, scenario=s, variant=v, term=k, seed=d) for e in envs for s in SCENARIOS
            if e in scenario_envs(s) for v in VARIANTS for k in TERMS for d in PICKER_SEEDS]


def failed(folder):
    return os.path.isfile(os.path.join(folder, FAILED_JSON))


def failed_records():
    """The failed.json of every configured run that diverged."""
    return [os.path.join(d, FAILED_JSON) for d in subpolicy_dirs() + picker_dirs() if failed(d)]


def subpolicy_summaries(env=None):
    return [f"{d}/summary.json" for d in subpolicy_dirs(env) if not failed(d)]


def external_for(env):
    """External sub-policies usable on ``env``: those naming no env, or naming this one (its spec name, or
    its gymnasium id when the spec adds no wrappers: a lame ant's spec shares the ant's id, not its spaces)."""
    return [x for x in EXTERNAL
            if x.get("env") in (None, env) or (x.get("env") == SPECS[env].id and not SPECS[env].wrappers)]


def external_summaries(env=None):
    envs = [env] if env else ENVS
    return [f"{EXTERNAL_DIR}/summary.json".format(env=e, name=x["name"]) for e in envs for x in external_for(e)]


def scenario_files(env=None):
    envs = [env] if env else ENVS
    return [SCENARIO_JSON.format(env=e, scenario=s) for e in envs for s in SCENARIOS if e in scenario_envs(s)]


def picker_finals(env=None):
    return [f"{d}/final.json" for d in picker_dirs(env) if not failed(d)]


def baseline_finals(env=None):
    envs = [env] if env else ENVS
    out = []
    for e in envs:
        if e not in PICKER_ENVS:
            continue
        for s in SCENARIOS:
            if e not in scenario_envs(s):
                continue
            out += [f"{MEMBER_DIR}/final.json".format(env=e, scenario=s, member=m, seed=d)
                    for m in scenario_members(s) for d in PICKER_SEEDS]
            out += [f"{RANDOM_PICKER_DIR}/final.json".format(env=e, scenario=s, term=k, seed=d)
                    for k in TERMS for d in PICKER_SEEDS]
            if SCENARIOS[s].get("oracle"):
                out += [f"{ORACLE_DIR}/final.json".format(env=e, scenario=s, seed=d) for d in PICKER_SEEDS]
        out += [f"{RANDOM_ACTIONS_DIR}/final.json".format(env=e, seed=d) for d in PICKER_SEEDS]
    return out


def has_rule(name):
    """Whether a stage's rule is defined (stages land one by one; targets follow them)."""
    return any(r.name == name for r in workflow.rules)


def stats_inputs(wildcards=None):
    """Every evaluation output the stats stage reads, by kind."""
    inputs = {"config": CONFIG_JSON, "subpolicies": subpolicy_summaries(), "failed": failed_records()}
    if has_rule("imports_convert"):
        inputs["external"] = external_summaries()
    if has_rule("pickers"):
        inputs["scenarios"] = scenario_files()
        inputs["pickers"] = picker_finals()
        inputs["baselines"] = baseline_finals()
    return inputs


def all_targets():
    if (config.get("external_results") or {}).get("only"):
        # re-analysing published runs: statistics and report only, nothing trained or evaluated
        return [f"{STATS_DIR}/stats.json", f"{REPORT_DIR}/report.html", f"{REPORT_DIR}/report.pdf"]
    targets = [CONFIG_JSON] + subpolicy_summaries()
    for rule_name, files in [
        ("imports_convert", external_summaries),
        ("scenarios", scenario_files),
        ("pickers", picker_finals),
        ("baselines_member", baseline_finals),
    ]:
        if has_rule(rule_name):
            targets += files()
    if has_rule("stats"):
        targets.append(f"{STATS_DIR}/stats.json")
    if has_rule("report"):
        targets += [f"{REPORT_DIR}/report.html", f"{REPORT_DIR}/report.pdf"]
    return targets
