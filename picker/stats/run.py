"""``python -m picker stats``: read every evaluation output, write the tidy statistics tables.

    python -m picker stats --config results/config.json --results results --out results/stats [FILE ...]

FILEs are the outputs to read (the stats rule passes its inputs); without FILEs, every existing
result of the configured envs/seeds/algos/scenarios/variants/terms under ``--results`` is read.
``external_results`` in the config adds runs in foreign layouts (``only: true``: those alone).
A missing or malformed file stops the command before any statistic, naming the file and the problem.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import pandas as pd

from picker import layout
from picker.config import Config
from picker.io import atomic_path, read_json, write_json
from picker.stats import audit as audit_mod
from picker.stats import claims as claims_mod
from picker.stats import collect as collect_mod
from picker.stats import tables
from picker.stats import variance
from picker.stats.claims.across import across_sets_table, across_tasks_sets_table, across_tasks_table
from picker.stats.rliable_tasks import rliable_across_sets, rliable_across_tasks
from picker.stats.scenario_checks import not_built, scenario_checks_table
from picker.stats.ingest import IngestError

#: Output tables, in the order they are written (results/stats/<name>.csv): the registry in picker/layout.py.
TABLES = tuple(layout.TABLES)


def written_tables(config: Config) -> tuple[str, ...]:
    """The tables a run of ``config`` writes (the stats rule's outputs): the across-task ones only when its
    claims run on >= 2 envs (:attr:`Config.task_envs`, :func:`picker.layout.stats_tables`), the across-set ones
    only with member sets (``scenarios.per_seed``: :attr:`Config.member_sets`)."""
    return layout.stats_tables(len(config.task_envs), bool(config.member_sets))


def read_config(path: str | Path) -> tuple[Config, str | None]:
    """The typed config recorded in ``results/config.json`` (``{"config": ..., "sha256": ...}``) or a bare config
    JSON/YAML, and the sha256 recorded beside it (None for a bare config)."""
    path = Path(path)
    if not path.is_file():
        raise IngestError(path, "missing file (the resolved config, written by the config rule)")
    if path.suffix in (".yaml", ".yml"):
        import yaml

        data = yaml.safe_load(path.read_text())
    else:
        try:
            data = read_json(path)
        except ValueError as exc:
            raise IngestError(path, f"malformed JSON ({exc})") from exc
    config = data.get("config", data) if isinstance(data, dict) else None
    if not isinstance(config, dict) or "envs" not in config:
        raise IngestError(path, "expected a config with 'envs' (or {'config': {...}})")
    return Config.from_dict(config), data.get("sha256")


def reference_scores(envs: list[str]) -> dict[str, dict[str, float]]:
    """env -> the env spec's ``reference_scores`` (envs without a spec or scores are left out)."""
    from picker.envspec import SpecError, load_spec

    out = {}
    for env in envs:
        try:
            scores = load_spec(env).reference_scores
        except SpecError:
            continue
        if scores:
            out[env] = dict(scores)
    return out


def settings(config: Config, collection: collect_mod.Collection) -> tables.Settings:
    envs = sorted({r.env for r in collection.runs} | set(config.envs))
    s = tables.Settings.from_config(config.stats, reference_scores(envs))
    return replace(s, looks=config.audit.looks(config.picker_seeds)) if config.audit.sequential else s


def claim_roles(config: Config) -> tuple[dict[str, str], dict[str, dict[str, str]]]:
    """(scenario -> the paper's scenario it stands for: its role, else its rule; variant -> {update, observe})."""
    rules = {name: scenario.paper_role for name, scenario in config.scenarios.items()}
    variants = {name: {"update": v.update, "observe": v.observe} for name, v in config.variants.items()}
    return rules, variants


def run_audit(config: Config, collection: collect_mod.Collection, upto: int | None = None,
              s: tables.Settings | None = None, selections: pd.DataFrame | None = None) -> audit_mod.Result:
    """The claims audit (picker/stats/audit.py) on ``collection``, priced by the job-cost model of the DAG.
    ``s`` and ``selections``: the settings and selections table, if the caller has already computed them."""
    from picker.workflow import Stages  # the job-cost model of the rules; imports Snakemake

    stages = None if config.analysis_only else Stages(config, failed=lambda folder: False)
    rules, variants = claim_roles(config)
    return audit_mod.audit(collection, tables.selections_table(collection.runs) if selections is None else selections,
                           settings(config, collection) if s is None else s, rules, variants, config.audit,
                           config.picker_seeds, stages.job_seconds if stages else None,
                           stages.first_wave_seconds() if stages else math.nan, upto, config.task_envs,
                           sets=config.member_sets)


def member_set_costs(config: Config) -> dict[tuple[str, str], float]:
    """(env, scenario family) -> what one more member set costs beyond its picker seeds, in picker seeds (the job-cost
    model's :meth:`picker.workflow.Stages.member_set_cost`); {} without member sets or a job-cost model."""
    if not config.member_sets or config.analysis_only:
        return {}
    from picker.workflow import Stages  # the job-cost model of the rules; imports Snakemake

    stages = Stages(config, failed=lambda folder: False)
    return {(env, family): stages.member_set_cost(env, names[0]) for family, names in config.member_sets.items()
            for env in config.scenarios[names[0]].envs}


def variance_split_table(config: Config, collection: collect_mod.Collection, s: tables.Settings) -> pd.DataFrame:
    """variance_split.csv: the picker's final returns split into between-member-set and within-set variance
    (:mod:`picker.stats.variance`), per (env, family, variant, term); header only without member sets."""
    runs = variance.member_set_runs(collection.runs, config.member_sets)
    return variance.variance_split_table(runs, set_costs=member_set_costs(config), confidence=s.confidence)


def claim_cost(claims: pd.DataFrame) -> pd.DataFrame:
    """claim_cost.csv: per claim, the configurations it uses and the measured seconds one more seed of them costs
    (a timing, so kept out of claims.csv, whose bytes then depend on the results alone)."""
    keys = ["claim_id", "env", "scenario", "variant"]
    cost = claims[claims.headline][keys + ["configurations", "seed_cost_seconds"]].drop_duplicates(keys)
    return cost.reset_index(drop=True)[tables.COLUMNS["claim_cost"]]


def compute(config: Config, files: list[str | Path], base: str | Path = ".", workers: int = 1) -> dict[str, pd.DataFrame]:
    """Every table, from the listed files plus the config's external results (the rliable bootstrap on
    ``workers`` processes; the tables are the same for any number)."""
    if config.analysis_only:
        files = []
    collection = collect_mod.collect(files, config.external_results, base)
    s = settings(config, collection)
    selections = tables.selections_table(collection.runs)
    rules, variants = claim_roles(config)
    audited = run_audit(config, collection, s=s, selections=selections)
    if audited.next_files:
        raise ValueError(f"the sequential audit is not finished: after wave {int(audited.waves.wave.iloc[-1])} it plans "
                         f"wave {int(audited.waves.wave.iloc[-1]) + 1} (seeds {audited.next_seeds}), whose results are "
                         f"not among the inputs, e.g. {audited.next_files[0]}")
    out = {
        "episodes": tables.episodes_table(collection.runs),
        "evaluations": tables.evaluations_table(collection.runs),
        "runs": tables.runs_table(collection.runs),
        "curves": tables.curves_table(collection.runs, s),
        "selection_summary": tables.selection_summary_table(selections, s),
        "selections": selections,
        "figure6": tables.figure6_table(collection, s),
        **tables.rliable_tables(collection, s, workers),
        "tests": tables.tests_table(collection, s),
        "claims": audited.claims[tables.COLUMNS["claims"]],
        "claim_cost": claim_cost(audited.claims),
        "waves": audited.waves,
        "claim_sequence": claims_mod.claims_sequence(collection, selections, s, rules, variants),
        "paper": tables.paper_table(),
        "imports": tables.imports_table(collection),
        "failed": tables.failed_table(collection),
        "picker_cost": tables.picker_cost_table(collection.runs),
        "condition_match": tables.condition_match_table(collection.runs, s),
        "timeline": tables.timeline_table(collection.runs),
        "timeline_q": tables.timeline_q_table(collection.runs),
        # across tasks (envs): header only, and not written (written_tables), below 2 task envs
        "scenario_checks": scenario_checks_table(collection, *s.checks),
        # with member sets too, a member set's rows across tasks say they pair the tasks' sets by training seed
        "claims_across_tasks": across_tasks_table(audited.claims, s, config.task_envs,
                                                  not_built(collection, *s.checks), config.member_sets),
        **rliable_across_tasks(collection, s, config.task_envs),
        # across member sets (scenarios.per_seed): header only, and not written (written_tables), without them
        "claims_across_sets": across_sets_table(audited.claims, s, config.member_sets,
                                                not_built(collection, *s.checks)),
        # across tasks and member sets, nested: header only, and not written, without both
        "claims_across_tasks_sets": across_tasks_sets_table(audited.claims, s, config.task_envs, config.member_sets,
                                                            not_built(collection, *s.checks)),
        **rliable_across_sets(collection, s, config.member_sets),
        "variance_split": variance_split_table(config, collection, s),
    }
    out["_meta"] = pd.DataFrame([{  # carried to stats.json, not written as a table
        "seeds": sorted({r.seed for r in collection.runs if r.seed is not None}),
        "confidence": s.confidence, "bootstrap_reps": s.bootstrap_reps, "stats_seed": s.seed,
        "moving_average": s.moving_average, "reference": s.reference, "budget": config.budget,
        "claims_settings": {"within": s.within, "even_tolerance": s.even_tolerance, "greedy_share": s.greedy_share,
                            "synergy_terms": list(s.synergy_terms), "long_term": s.long_term, "oracle_share": s.oracle_share,
                            "affordable_seeds": s.affordable_seeds, "affordable_episodes": s.affordable_episodes,
                            "split_distance": s.split_distance, "floor": s.floor},
        "n_runs": len(collection.runs), "files": collection.files,
        "audit": {"sequential": config.audit.sequential, "wave": config.audit.wave, "max_seeds": config.audit.max_seeds,
                  "max_cpu_hours": config.audit.max_cpu_hours, "looks": list(config.audit.looks(config.picker_seeds)),
                  "stop": audited.stop},
    }])
    return out


def _records(frame: pd.DataFrame) -> list[dict[str, Any]]:
    def clean(v: Any) -> Any:
        if isinstance(v, float) and math.isnan(v):
            return None
        return v

    return [{k: clean(v) for k, v in row.items()} for row in frame.astype(object).to_dict("records")]


def write(out: dict[str, pd.DataFrame], out_dir: str | Path, config: Config, config_sha: str | None) -> None:
    """Write every table of the config (:func:`written_tables`) as CSV and everything again in stats.json (with
    metadata), atomically."""
    out_dir = Path(out_dir)
    names = written_tables(config)
    for name in names:
        with atomic_path(out_dir / f"{name}.csv") as tmp:
            out[name].to_csv(tmp, index=False)
    meta = out["_meta"].iloc[0].to_dict()
    write_json(out_dir / "stats.json", {
        "metadata": {**meta, "config_sha256": config_sha, "envs": list(config.envs)},
        "tables": {name: _records(out[name]) for name in names},
    })
