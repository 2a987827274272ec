"""picker/layout.py: the one definition of the results paths and tables, and how a run is identified."""

from __future__ import annotations

import pytest

from picker import layout

#: one sample run of every kind, with values chosen to trip a careless pattern (dashes, a member name that
#: carries '@', a scenario named like a baseline folder)
SAMPLES = {
    "subpolicy": dict(env="AntFrontLame-v0", algo="ppo", arch="leaky", seed=12),
    "external": dict(env="Pendulum-v1", name="zoo-sac.v2"),
    "picker": dict(env="Pendulum-v1", scenario="random-actions", variant="smdp", term=6, seed=3),
    "member": dict(env="Pendulum-v1", scenario="mix", member="trpo-leaky-seed1@final", seed=0),
    "random_picker": dict(env="Pendulum-v1", scenario="oracle", term=1, seed=4),
    "random_actions": dict(env="Pendulum-v1", seed=5),
    "oracle": dict(env="AntSwitchingLame-v0", scenario="switching", seed=2),
}


@pytest.mark.parametrize("kind", layout.KINDS)
def test_every_run_file_parses_back_to_its_identity(kind: str) -> None:
    path = layout.run_file(kind, **SAMPLES[kind])
    assert layout.parse(path) == (kind, SAMPLES[kind])
    assert layout.parse("/elsewhere/" + path) == (kind, SAMPLES[kind])  # an absolute project root
    assert set(layout.identity_fields(kind)) == set(SAMPLES[kind])


def test_other_files_are_scenarios_failures_or_nothing() -> None:
    assert layout.parse("results/Pendulum-v1/scenarios/differ.json") == ("scenario", {"env": "Pendulum-v1",
                                                                                    "scenario": "differ"})
    failed = f"{layout.PICKER_DIR.format(env='Pendulum-v1', scenario='s', variant='paper', term=1, seed=0)}/failed.json"
    assert layout.parse(failed) == ("failed", {"env": "Pendulum-v1"})
    assert layout.parse(layout.CONFIG_JSON) is None
    assert layout.parse("results/Pendulum-v1/pickers/s/paper/k6/seed0/summary.json") is None  # final.json identifies


def test_a_runs_own_record_wins_over_its_path() -> None:
    record = {"run": layout.run_record("member", **SAMPLES["member"])}
    elsewhere = "copied/final.json"
    assert layout.identity(elsewhere, record) == ("member", SAMPLES["member"])
    incomplete = {"run": {"kind": "member", "env": "Pendulum-v1", "seed": 0}}  # lacks scenario and member
    path = layout.run_file("member", **SAMPLES["member"])
    assert layout.identity(path, incomplete) == ("member", SAMPLES["member"])  # the path, then
    assert layout.identity(elsewhere, incomplete) is None


def test_a_run_record_must_carry_exactly_its_identity() -> None:
    assert layout.run_record("random_actions", env="E-v0", seed="3") == {"kind": "random_actions", "env": "E-v0",
                                                                         "seed": 3}
    with pytest.raises(ValueError, match=r"a picker run is identified by \('env', 'scenario', 'variant', 'term', "
                                         r"'seed'\), not \('env', 'seed'\)"):
        layout.run_record("picker", env="E-v0", seed=0)


def test_tables_are_registered_once_with_their_columns() -> None:
    from picker.report.data import OPTIONAL_TABLES, REQUIRED_COLUMNS
    from picker.stats.run import TABLES
    from picker.stats.tables import COLUMNS

    assert TABLES == tuple(layout.TABLES) and TABLES[:2] == ("episodes", "evaluations")
    assert COLUMNS == {name: list(table.columns) for name, table in layout.TABLES.items()}
    assert all(REQUIRED_COLUMNS[name] == layout.TABLES[name].columns for name in REQUIRED_COLUMNS)
    assert "claims" not in OPTIONAL_TABLES and "imports" in OPTIONAL_TABLES
    assert layout.table_path("claims") == "results/stats/claims.csv"
    with pytest.raises(KeyError, match="no statistics table 'claim'"):
        layout.table_path("claim")



def test_across_task_tables_are_written_only_for_claims_on_several_envs() -> None:
    # the stats rule's outputs (workflow/rules/common.smk STATS_TABLES): a single-env config's are those of before
    from pathlib import Path

    import yaml

    from picker.config import Config, check_config
    from picker.stats.run import written_tables

    across = {name for name, table in layout.TABLES.items() if table.across_tasks}
    assert across == {"claims_across_tasks", "aggregates_across_tasks", "improvement_across_tasks",
                      "profiles_across_tasks", "claims_across_tasks_sets"}
    sets = {name for name, table in layout.TABLES.items() if table.across_sets}
    assert sets == {"claims_across_sets", "aggregates_across_sets", "improvement_across_sets", "profiles_across_sets",
                    "variance_split", "claims_across_tasks_sets"}  # only with scenarios.per_seed (the last: and tasks)
    assert set(layout.stats_tables(1)) == set(layout.TABLES) - across - sets
    assert set(layout.stats_tables(2)) == set(layout.TABLES) - sets and layout.stats_tables(2, True) == tuple(layout.TABLES)
    assert set(layout.stats_tables(1, True)) == set(layout.TABLES) - across
    root = Path(__file__).resolve().parents[2] / "config"
    tasks = {}
    for name in ("config.yaml", "paper-results.yaml", "beyond.yaml"):
        raw = yaml.safe_load((root / name).read_text())
        check_config(raw)
        config = Config.from_dict(raw)
        tasks[name] = config.task_envs
        assert written_tables(config) == layout.stats_tables(len(config.task_envs))
    assert tasks == {"config.yaml": ("AntBulletEnv-v0",), "paper-results.yaml": ("AntBulletEnv-v0",),
                     "beyond.yaml": ("AntSwitchingLame-v0", "AntIndicated-v0")}  # the scenarios' envs, not the skills'


def test_a_benchmarks_job_logs_beside_it():
    """The report reads each job's own CPU from the log beside its benchmark (workflow/rules/common.smk report_logs)."""
    from picker.layout import bench_path, benchmark_log, log_path

    pattern = "AntBulletEnv-v0/similar/paper/k6/seed0"
    assert benchmark_log(bench_path("pickers", pattern)) == log_path("pickers", pattern)
    assert benchmark_log("benchmarks/stats.tsv") == "logs/stats.log"  # the rules without wildcards
    assert benchmark_log("/runs/a/benchmarks/config.tsv") == "/runs/a/logs/config.log"
    with pytest.raises(ValueError, match="not under a benchmarks/ folder"):
        benchmark_log("results/stats.tsv")
