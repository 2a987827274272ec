"""The results layout: every output path template and every statistics table, defined once.

The Snakemake rules (workflow/rules/*.smk, through picker/workflow.py), the stages' commands, the stats,
the report and the tests all read these names; docs/results-layout.md describes each file. A run's
identity (env, algo, scenario, variant, term, member, seed) is recorded inside its own files (the ``run``
record, :func:`run_record`); paths are parsed back (:func:`parse`) only for files written before runs
recorded it, and then by the templates below, not by a second copy of them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

RESULTS = "results"

# ---- output folders, one per job (the fields are the rules' wildcards) ----
#: a trained sub-policy: summary.json, evaluations.npz/.csv, checkpoints/
SUBPOLICY_DIR = "results/{env}/subpolicies/{algo}-{arch}/seed{seed}"
#: an imported external sub-policy: summary.json, policy.zip, evaluations.npz/.csv
EXTERNAL_DIR = "results/{env}/external/{name}"
#: the verified download receipt of a url:/hub: external sub-policy
EXTERNAL_SOURCE_JSON = "results/external-sources/{name}.json"
#: a scenario's members with their checkpoints
SCENARIO_JSON = "results/{env}/scenarios/{scenario}.json"
#: one picker run: final.json, summary.json, evaluations.npz/.csv, selections.csv, qnet.pt, trace.npz
PICKER_DIR = "results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}"
#: the baselines' final.json folders
MEMBER_DIR = "results/{env}/baselines/{scenario}/member-{member}/seed{seed}"
RANDOM_PICKER_DIR = "results/{env}/baselines/{scenario}/random/k{term}/seed{seed}"
RANDOM_ACTIONS_DIR = "results/{env}/baselines/random-actions/seed{seed}"
#: the oracle of a switching scenario: final.json and trace.npz (its traced final episodes, as a picker's)
ORACLE_DIR = "results/{env}/baselines/{scenario}/oracle/seed{seed}"
#: the resolved config, its sha256 and package versions (written first; every later stage reads it)
CONFIG_JSON = "results/config.json"
STATS_DIR = "results/stats"
#: the sequential audit's checkpoint after wave {wave}: the claims still open and the next wave's files
AUDIT_WAVE_JSON = "results/audit/wave{wave}.json"
STATS_JSON = "results/stats/stats.json"
REPORT_DIR = "results/report"
#: the first traced final episode of a run replayed on video (python -m picker watch; workflow/rules/videos.smk):
#: episode0.mp4, episode0.poster.png (its middle frame), episode0.stills.png (evenly spaced frames side by side)
PICKER_VIDEO = "results/videos/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}/episode0.mp4"
ORACLE_VIDEO = "results/videos/{env}/baselines/{scenario}/oracle/seed{seed}/episode0.mp4"
VIDEO_EXTRAS = (".poster.png", ".stills.png")
#: a run that diverged leaves this record in its folder instead of its outputs (picker/io.py)
FAILED_JSON = "failed.json"

#: run kind -> (folder template, the file that identifies the run in it)
RUN_FILES: dict[str, tuple[str, str]] = {
    "subpolicy": (SUBPOLICY_DIR, "summary.json"),
    "external": (EXTERNAL_DIR, "summary.json"),
    "picker": (PICKER_DIR, "final.json"),
    "member": (MEMBER_DIR, "final.json"),
    "random_picker": (RANDOM_PICKER_DIR, "final.json"),
    "random_actions": (RANDOM_ACTIONS_DIR, "final.json"),
    "oracle": (ORACLE_DIR, "final.json"),
}
KINDS = tuple(RUN_FILES)
#: integer fields of a run's identity
INT_FIELDS = ("seed", "term")


def log_path(rule: str, pattern: str) -> str:
    """``logs/<rule>/<wildcards>.log``, beside ``benchmarks/<rule>/<wildcards>.tsv``."""
    return f"logs/{rule}/{pattern}.log"


def bench_path(rule: str, pattern: str) -> str:
    return f"benchmarks/{rule}/{pattern}.tsv"


def benchmark_log(benchmark: str | Path) -> str:
    """The log of the job a benchmark file is of: ``[...]/benchmarks/<x>.tsv`` -> ``[...]/logs/<x>.log`` (every
    rule names its log and its benchmark alike: :func:`log_path`, :func:`bench_path`, ``logs/stats.log`` beside
    ``benchmarks/stats.tsv``)."""
    parts = Path(benchmark).parts
    if "benchmarks" not in parts:
        raise ValueError(f"{benchmark}: not under a benchmarks/ folder; expected benchmarks/<rule>/<wildcards>.tsv")
    i = len(parts) - 1 - parts[::-1].index("benchmarks")
    return str(Path(*parts[:i], "logs", *parts[i + 1:]).with_suffix(".log"))


def run_file(kind: str, **fields: Any) -> str:
    """The identifying file of one run, e.g. ``run_file("picker", env=..., scenario=..., variant=..., term=6, seed=0)``."""
    folder, name = RUN_FILES[kind]
    return f"{folder.format(**fields)}/{name}"


def identity_fields(kind: str) -> tuple[str, ...]:
    """The fields that identify a run of ``kind``: its folder template's (``picker``: env, scenario, variant,
    term, seed)."""
    return tuple(re.findall(r"\{(\w+)\}", RUN_FILES[kind][0]))


def run_record(kind: str, **fields: Any) -> dict[str, Any]:
    """The ``run`` record a stage writes into its identifying file: the run's kind and identity, so that
    readers need not parse the path. Raises ValueError unless ``fields`` are exactly the kind's identity."""
    if set(fields) != set(identity_fields(kind)):
        raise ValueError(f"a {kind} run is identified by {identity_fields(kind)}, not {tuple(fields)}")
    return {"kind": kind, **{k: (int(v) if k in INT_FIELDS else str(v)) for k, v in fields.items()}}


def identity(path: str | Path, record: Any) -> tuple[str, dict[str, Any]] | None:
    """(kind, fields) of a result file: its own ``run`` record when it has a complete one, else its place in the
    layout (:func:`parse`: scenario and failed-run records, runs written before runs recorded it)."""
    run = record.get("run") if isinstance(record, dict) else None
    if isinstance(run, dict) and run.get("kind") in RUN_FILES:
        fields = {k: run[k] for k in identity_fields(run["kind"]) if k in run}
        if len(fields) == len(identity_fields(run["kind"])):
            return str(run["kind"]), fields
    return parse(path)


def template_regex(template: str, name: str) -> re.Pattern[str]:
    """A template (relative to ``results/``) as a regex with one named group per field; matches at a path's end."""
    relative = template.removeprefix(f"{RESULTS}/")
    out, pos = [], 0
    for match in re.finditer(r"\{(\w+)\}", relative):
        out.append(re.escape(relative[pos:match.start()]))
        field = match.group(1)
        out.append(rf"(?P<{field}>\d+)" if field in INT_FIELDS else rf"(?P<{field}>[^/]+?)")
        pos = match.end()
    out.append(re.escape(relative[pos:]))
    return re.compile(rf"(?:^|/){''.join(out)}/{re.escape(name)}$")


_PATTERNS: list[tuple[str, re.Pattern[str]]] = (
    # the most specific first: "random-actions" would also match the member/oracle templates' {scenario}
    [("random_actions", template_regex(RANDOM_ACTIONS_DIR, "final.json"))]
    + [(kind, template_regex(folder, name)) for kind, (folder, name) in RUN_FILES.items() if kind != "random_actions"]
    + [("scenario", re.compile(r"(?:^|/)(?P<env>[^/]+)/scenarios/(?P<scenario>[^/]+)\.json$")),
       ("failed", re.compile(rf"(?:^|/)(?P<env>[^/]+)/(?:subpolicies|pickers)/.+/{re.escape(FAILED_JSON)}$"))]
)


def parse(path: str | Path) -> tuple[str, dict[str, Any]] | None:
    """(kind, fields) of a results path by the templates above (``scenario`` and ``failed`` included), or None.
    For files written before runs recorded their identity; a run's own ``run`` record wins."""
    text = Path(path).as_posix()
    for kind, pattern in _PATTERNS:
        match = pattern.search(text)
        if match:
            fields = match.groupdict()
            return kind, {k: (int(v) if k in INT_FIELDS else v) for k, v in fields.items()}
    return None


# ---- the stage a result file is of (python -m picker verify --digest counts files per stage) ----
#: results/{env}/<folder>/... -> its stage: the stages run once per env (the templates above)
ENV_STAGES: dict[str, str] = {"subpolicies": "sub-policies", "scenarios": "scenarios", "pickers": "pickers",
                              "baselines": "baselines", "external": "external"}
#: results/<folder>/... -> its stage: the stages across envs (AUDIT_WAVE_JSON, STATS_DIR)
SHARED_STAGES: dict[str, str] = {"audit": "audit", "stats": "stats"}
#: every stage in pipeline order; "other" for the rest (config.json, external-sources/, videos/, report/)
STAGES: tuple[str, ...] = (*ENV_STAGES.values(), *SHARED_STAGES.values(), "other")


def stage(path: str | Path) -> str:
    """The stage (one of :data:`STAGES`) a result file belongs to, by its path relative to the project root:
    ``results/{env}/pickers/...`` -> ``"pickers"``, ``results/stats/runs.csv`` -> ``"stats"``, anything not inside
    one stage's folder -> ``"other"``. Pure (reads no file), so that a digest's per-stage counts follow the
    paths alone (a golden file holds nothing else)."""
    parts = Path(path).as_posix().split("/")
    if len(parts) < 3 or parts[0] != RESULTS:
        return "other"
    if parts[1] in SHARED_STAGES:
        return SHARED_STAGES[parts[1]]
    if len(parts) >= 4 and parts[2] in ENV_STAGES:
        return ENV_STAGES[parts[2]]
    return "other"


# ---- the statistics tables: results/stats/<name>.csv, and again inside stats.json ----
KEYS = ("source", "env", "kind", "scenario", "variant", "term", "member", "algo", "arch", "seed")


@dataclass(frozen=True)
class Table:
    """One statistics table: its columns in order, and whether a run may leave it without rows (a config
    without that stage, e.g. no imports); the report refuses an empty table that may not be. ``across_tasks``:
    a statistic across tasks (envs), written only by a config whose claims run on >= 2 envs (:func:`stats_tables`),
    so a single-env run's outputs are those of before. ``across_sets``: a statistic across member sets, written
    only by a config with ``scenarios.per_seed`` (:func:`stats_tables`), likewise; both: only by a config with
    both."""

    columns: tuple[str, ...]
    may_be_empty: bool = False
    across_tasks: bool = False
    across_sets: bool = False


#: name -> table, in the order the stats stage writes them (picker/stats/__init__.py documents each column)
TABLES: dict[str, Table] = {
    "episodes": Table(KEYS + ("phase", "step", "eval_index", "episode", "return", "length")),
    "evaluations": Table(KEYS + ("phase", "step", "eval_index", "mean", "std", "n_episodes")),
    "runs": Table(("env", "kind", "label", "scenario", "variant", "term", "algo", "arch", "member", "seed", "final_mean",
                   "final_std", "final_episodes", "last_curve_mean", "last_curve_std", "source")),
    "curves": Table(("env", "kind", "label", "scenario", "variant", "term", "algo", "arch", "step", "n_seeds", "mean",
                     "ci_low", "ci_high", "mean_ma", "ci_low_ma", "ci_high_ma")),
    "selection_summary": Table(("env", "scenario", "variant", "term", "phase", "member", "env_steps_mean", "share_mean",
                                "share_ci_low", "share_ci_high", "n_seeds")),
    "selections": Table(("env", "scenario", "variant", "term", "seed", "phase", "step", "member", "decisions",
                         "env_steps", "share"), may_be_empty=True),
    "figure6": Table(("env", "scenario", "variant", "term", "final_reward", "std", "threshold_min", "threshold_avg",
                      "threshold_max", "conf_min", "conf_avg", "conf_max", "mean", "t_ci_low", "t_ci_high",
                      "p_mean_gt_min", "p_mean_gt_avg", "p_mean_gt_max", "seed_boot_low", "seed_boot_high",
                      "n_episodes", "n_seeds")),
    "aggregates": Table(("env", "scenario", "label", "kind", "variant", "term", "metric", "estimate", "ci_low",
                         "ci_high", "n_runs", "normalization")),
    "improvement": Table(("env", "scenario", "label", "variant", "term", "baseline", "probability", "ci_low", "ci_high",
                          "n_a", "n_b"), may_be_empty=True),
    "profiles": Table(("env", "scenario", "label", "tau", "fraction", "ci_low", "ci_high"), may_be_empty=True),
    "efficiency": Table(("env", "scenario", "label", "variant", "term", "step", "iqm", "ci_low", "ci_high", "n_runs",
                         "normalization"), may_be_empty=True),
    "tests": Table(("env", "scenario", "label", "variant", "term", "baseline", "test", "statistic", "p_value", "p_holm",
                    "effect", "effect_size", "effect_ci_low", "effect_ci_high", "n_a", "n_b"), may_be_empty=True),
    "claims": Table(("claim_id", "claim", "scenario", "measurement", "ci_low", "ci_high", "verdict", "detail", "env",
                     "variant", "level", "quantity", "n", "unit", "headline", "n_needed", "needed", "role", "part",
                     "method", "assumes", "bound_kind", "bound_low", "bound_high", "configurations",
                     "wave", "question", "mean")),
    "claim_cost": Table(("claim_id", "env", "scenario", "variant", "configurations", "seed_cost_seconds"),
                        may_be_empty=True),
    "waves": Table(("wave", "n_seeds", "seeds", "new_seeds", "runs", "planned_cpu_seconds", "planned_cpu_total",
                    "decided", "open", "pursued", "next_configurations", "next_cpu_seconds", "stop"), may_be_empty=True),
    "claim_sequence": Table(("claim_id", "env", "scenario", "variant", "level", "quantity", "role", "part", "n_seeds",
                             "seeds", "n", "measurement", "ci_low", "ci_high", "verdict", "method", "bound_kind",
                             "bound_low", "bound_high", "needed"), may_be_empty=True),
    "paper": Table(("figure", "scenario", "term", "member", "quantity", "value", "recomputed"), may_be_empty=True),
    "imports": Table(("env", "name", "algo", "source", "source_sha256", "sb3_version", "measured_mean", "measured_std",
                      "episodes", "expected_return", "tolerance", "within_tolerance"), may_be_empty=True),
    "failed": Table(("env", "kind", "run", "quantity", "step", "value", "message", "path"), may_be_empty=True),
    "picker_cost": Table(("env", "term", "n_runs", "train_seconds", "curve_eval_seconds", "final_eval_seconds",
                          "curve_eval_share"), may_be_empty=True),
    "condition_match": Table(("env", "scenario", "kind", "label", "variant", "term", "mean", "ci_low", "ci_high",
                              "n_seeds", "n_episodes"), may_be_empty=True),
    "scenario_checks": Table(("env", "scenario", "rule", "target", "built", "distance", "threshold", "random_return",
                              "best_return", "floor", "floor_return", "reason", "reach"),
                             may_be_empty=True),
    "timeline": Table(("env", "scenario", "variant", "term", "seed", "episode", "start", "end", "member", "condition",
                       "decisions", "reward"), may_be_empty=True),
    "timeline_q": Table(("env", "scenario", "variant", "term", "seed", "episode", "step", "member", "q"),
                        may_be_empty=True),
    # ---- across tasks (envs): only for a config whose claims run on >= 2 envs (picker/stats/claims/across.py,
    # picker/stats/rliable_tasks.py) ----
    "claims_across_tasks": Table(("claim_id", "claim", "scenario", "variant", "question", "n_tasks", "supported",
                                  "not_supported", "inconclusive", "absent", "tasks", "headline", "every_task",
                                  "at_least_one_task", "supported_corrected", "alpha", "false_supports_bound",
                                  "method", "assumes", "detail"), may_be_empty=True, across_tasks=True),
    "aggregates_across_tasks": Table(("scenario", "label", "kind", "variant", "term", "metric", "estimate", "ci_low",
                                      "ci_high", "n_runs", "n_tasks", "tasks", "seeds", "normalization", "status"),
                                     may_be_empty=True, across_tasks=True),
    "improvement_across_tasks": Table(("scenario", "label", "variant", "term", "baseline", "probability", "ci_low",
                                       "ci_high", "n_a", "n_b", "n_tasks", "tasks", "status"),
                                      may_be_empty=True, across_tasks=True),
    "profiles_across_tasks": Table(("scenario", "label", "tau", "fraction", "ci_low", "ci_high", "n_runs", "n_tasks",
                                    "tasks", "status"), may_be_empty=True, across_tasks=True),
    # ---- across member sets: only for a config with scenarios.per_seed (picker/stats/claims/across.py,
    # picker/stats/rliable_tasks.py, picker/stats/variance.py) ----
    "claims_across_sets": Table(("claim_id", "claim", "env", "scenario", "variant", "question", "n_sets", "supported",
                                 "not_supported", "inconclusive", "absent", "sets", "headline", "every_set",
                                 "at_least_one_set", "supported_corrected", "alpha", "false_supports_bound", "method",
                                 "assumes", "detail"), may_be_empty=True, across_sets=True),
    # ---- across tasks and member sets, nested (a set within its task): only with both ----
    "claims_across_tasks_sets": Table(("claim_id", "claim", "scenario", "variant", "question", "n_tasks",
                                       "n_task_sets", "supported", "not_supported", "inconclusive", "absent",
                                       "absent_tasks", "task_sets", "per_task", "headline", "every_task_set",
                                       "at_least_one_task_set", "supported_corrected", "every_set_tasks", "alpha",
                                       "false_supports_bound", "every_set_tasks_bound", "method", "assumes",
                                       "detail"), may_be_empty=True, across_tasks=True, across_sets=True),
    "aggregates_across_sets": Table(("env", "scenario", "label", "kind", "variant", "term", "metric", "estimate",
                                     "ci_low", "ci_high", "n_runs", "n_sets", "sets", "seeds", "normalization",
                                     "status"), may_be_empty=True, across_sets=True),
    "improvement_across_sets": Table(("env", "scenario", "label", "variant", "term", "baseline", "probability",
                                      "ci_low", "ci_high", "n_a", "n_b", "n_sets", "sets", "status"),
                                     may_be_empty=True, across_sets=True),
    "profiles_across_sets": Table(("env", "scenario", "label", "tau", "fraction", "ci_low", "ci_high", "n_runs",
                                   "n_sets", "sets", "status"), may_be_empty=True, across_sets=True),
    "variance_split": Table(("env", "family", "variant", "term", "n_sets", "n_runs", "n0", "msb", "msw", "between_raw",
                             "between", "within", "icc", "truncated", "f_p_value", "note", "icc_low", "icc_high",
                             "seeds_per_set", "set_cost", "n_opt", "advice", "method", "assumes"),
                            may_be_empty=True, across_sets=True),
}


def stats_tables(tasks: int, member_sets: bool = False) -> tuple[str, ...]:
    """The tables the stats stage writes for a config whose claims run on ``tasks`` envs, with ``member_sets``
    (``scenarios.per_seed``) or not (its outputs, in order): every table, less the across-task ones below 2 tasks
    and the across-set ones without member sets."""
    return tuple(name for name, table in TABLES.items()
                 if (tasks >= 2 or not table.across_tasks) and (member_sets or not table.across_sets))


def table_path(name: str, stats_dir: str | Path = STATS_DIR) -> str:
    """``<stats_dir>/<name>.csv`` of a registered table."""
    if name not in TABLES:
        raise KeyError(f"no statistics table {name!r}; tables: {', '.join(TABLES)}")
    return f"{Path(stats_dir).as_posix()}/{name}.csv"


# ---- a run's project root, from a path a reader gives (python -m picker verify) ----
def root_candidates(path: str | Path) -> list[Path]:
    """Where the project root of ``path`` may be: ``path`` itself, or above it when it is a results/ or
    results/report/ folder."""
    given = Path(path)
    candidates = [given]
    if given.name == RESULTS:
        candidates.append(given.parent)
    if given.name == Path(REPORT_DIR).name and given.parent.name == RESULTS:
        candidates.append(given.parent.parent)
    return candidates
