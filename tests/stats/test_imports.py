"""imports.csv: one row per imported (external) sub-policy, its values exactly those of its summary.json."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from picker.stats import cli

from stats_fixtures import EXTERNALS, make_results

COLUMNS = ("env,name,algo,source,source_sha256,sb3_version,measured_mean,measured_std,episodes,expected_return,"
           "tolerance,within_tolerance").split(",")


def _run(root: Path, files: list[Path]) -> int:
    return cli.main(["--config", str(root / "results/config.json"), "--results", str(root / "results"),
                     "--out", str(root / "stats"), *map(str, files)])


def test_imports_table_equals_the_summaries(tmp_path: Path) -> None:
    files = make_results(tmp_path, seeds=(0,), terms=(1,), externals=EXTERNALS)
    assert _run(tmp_path, files) == 0
    table = pd.read_csv(tmp_path / "stats" / "imports.csv", dtype={"sb3_version": str, "source_sha256": str},
                        float_precision="round_trip")  # the exact numbers in the file
    assert table.columns.tolist() == COLUMNS
    assert table.name.tolist() == sorted(EXTERNALS)  # sorted by (env, name)
    for _, row in table.iterrows():
        summary = json.loads((tmp_path / "results" / row.env / "external" / row["name"] / "summary.json").read_text())
        assert (row.algo, row.source, row.source_sha256, row.sb3_version) == (
            summary["algo"], summary["source"], summary["source_sha256"], summary["sb3_version"])
        assert (row.measured_mean, row.measured_std) == (summary["final"]["mean"], summary["final"]["std"])
        assert row.episodes == summary["eval_episodes"] == 5
        for key in ("expected_return", "tolerance"):
            assert (math.isnan(row[key]) if summary[key] is None else row[key] == summary[key]), key
    by_name = table.set_index("name")
    # hand-checked: zoo-sac mean -150 vs -160 +- 20 (within); old-ppo -500 vs -200 +- 100 (300 off: outside)
    assert by_name.loc["zoo-sac", "measured_mean"] == -150.0
    assert by_name.loc["old-ppo", "measured_mean"] == -500.0
    assert str(by_name.loc["zoo-sac", "within_tolerance"]) == "True"
    assert str(by_name.loc["old-ppo", "within_tolerance"]) == "False"
    assert pd.isna(by_name.loc["plain-td3", "within_tolerance"])
    stats = json.loads((tmp_path / "stats" / "stats.json").read_text())
    rows = {r["name"]: r for r in stats["tables"]["imports"]}
    assert rows["old-ppo"]["within_tolerance"] is False and rows["zoo-sac"]["within_tolerance"] is True
    assert rows["plain-td3"]["within_tolerance"] is None and rows["plain-td3"]["expected_return"] is None
    assert rows["old-ppo"]["measured_std"] == pytest.approx(pd.Series([-510, -490, -500, -505, -495]).std(ddof=0))
    # the imports are sub-policy runs too
    runs = pd.read_csv(tmp_path / "stats" / "runs.csv")
    assert sorted(runs[runs.kind == "external"].label) == sorted(EXTERNALS)


def test_no_external_subpolicies_gives_header_only(results_tree: tuple[Path, list[Path]]) -> None:
    root, files = results_tree
    assert _run(root, files) == 0
    assert (root / "stats" / "imports.csv").read_text().strip() == ",".join(COLUMNS)
    assert json.loads((root / "stats" / "stats.json").read_text())["tables"]["imports"] == []


def test_discovery_finds_the_imports(tmp_path: Path) -> None:
    make_results(tmp_path, seeds=(0,), terms=(1,), externals=EXTERNALS)
    assert _run(tmp_path, []) == 0
    assert pd.read_csv(tmp_path / "stats" / "imports.csv").name.tolist() == sorted(EXTERNALS)


@pytest.mark.parametrize("edit, message", [
    ({"within_tolerance": True}, "within_tolerance True contradicts |final.mean -500.0 - expected_return -200.0|"),
    ({"eval_episodes": 0}, "eval_episodes 0: expected a positive integer"),
    ({"final": {"step": 0, "mean": None, "std": 1.0}}, "'final' is"),
    ({"tolerance": None}, "expected_return -200.0 / tolerance None"),
    ({"expected_return": None}, "within_tolerance is False but expected_return is null"),
])
def test_bad_summary_is_refused_naming_file_and_field(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                      edit: dict, message: str) -> None:
    files = make_results(tmp_path, seeds=(0,), terms=(1,), externals=EXTERNALS)
    path = tmp_path / "results" / "Pendulum-v1" / "external" / "old-ppo" / "summary.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **edit}))
    assert _run(tmp_path, files) == 1
    err = capsys.readouterr().err
    assert str(path) in err and message in err
    assert not (tmp_path / "stats" / "imports.csv").exists()


def test_missing_fields_are_named(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    files = make_results(tmp_path, seeds=(0,), terms=(1,), externals=EXTERNALS)
    path = tmp_path / "results" / "Pendulum-v1" / "external" / "zoo-sac" / "summary.json"
    summary = json.loads(path.read_text())
    del summary["source_sha256"], summary["within_tolerance"]
    path.write_text(json.dumps(summary))
    assert _run(tmp_path, files) == 1
    assert "external summary lacks ['source_sha256', 'within_tolerance']" in capsys.readouterr().err


def test_a_real_import_summary_becomes_its_row(tmp_path: Path) -> None:
    """The import stage's own summary.json (a hand-written SB3 1.x zip, 2 Pendulum episodes) -> imports.csv."""
    import gymnasium as gym

    from picker.imports.convert import import_subpolicy
    from picker.stats.collect import collect
    from picker.stats.tables import imports_table
    from tools.fixtures import write_shared_1x_zip

    env = gym.make("Pendulum-v1")
    zip_path = tmp_path / "old.zip"
    write_shared_1x_zip(zip_path, env.observation_space, env.action_space)
    env.close()
    out = tmp_path / "results" / "Pendulum-v1" / "external" / "old"
    # an untrained policy on Pendulum scores far below +100: expected 100 +- 1 must be flagged
    summary = import_subpolicy({"name": "old", "algo": "ppo", "zip": str(zip_path), "expected_return": 100.0,
                                "tolerance": 1.0}, 0, "Pendulum-v1", out, episodes=2, eval_seed=1000000)
    assert summary["within_tolerance"] is False
    row = imports_table(collect([out / "summary.json"])).iloc[0].to_dict()
    assert row == {"env": "Pendulum-v1", "name": "old", "algo": "ppo", "source": summary["source"],
                   "source_sha256": summary["source_sha256"], "sb3_version": summary["sb3_version"],
                   "measured_mean": summary["final"]["mean"], "measured_std": summary["final"]["std"],
                   "episodes": 2, "expected_return": 100.0, "tolerance": 1.0, "within_tolerance": False}
