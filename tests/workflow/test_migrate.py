"""tools/migrate_rule_names.py: an older tree's logs and benchmarks move to the new rule names, nothing is overwritten."""

from __future__ import annotations

from pathlib import Path

from tools.migrate_rule_names import RENAMED, migrate


def test_old_rule_folders_move_and_nothing_is_overwritten(tmp_path: Path) -> None:
    (tmp_path / "benchmarks" / "train_picker" / "E-v0").mkdir(parents=True)
    (tmp_path / "benchmarks" / "train_picker" / "E-v0" / "s.tsv").write_text("old")
    (tmp_path / "benchmarks" / "compute_stats.tsv").write_text("stats")
    (tmp_path / "logs" / "train_subpolicy" / "E-v0").mkdir(parents=True)
    (tmp_path / "logs" / "train_subpolicy" / "E-v0" / "a.log").write_text("a")
    (tmp_path / "logs" / "train_subpolicy" / "E-v0" / "b.log").write_text("old b")
    (tmp_path / "logs" / "subpolicies" / "E-v0").mkdir(parents=True)
    (tmp_path / "logs" / "subpolicies" / "E-v0" / "b.log").write_text("new b")  # written since: kept

    moves = migrate(tmp_path)
    assert (tmp_path / "benchmarks" / "pickers" / "E-v0" / "s.tsv").read_text() == "old"
    assert (tmp_path / "benchmarks" / "stats.tsv").read_text() == "stats"
    assert (tmp_path / "logs" / "subpolicies" / "E-v0" / "a.log").read_text() == "a"
    assert (tmp_path / "logs" / "subpolicies" / "E-v0" / "b.log").read_text() == "new b"
    assert (tmp_path / "logs" / "train_subpolicy" / "E-v0" / "b.log").read_text() == "old b"  # not lost
    assert len(moves) == 3 and migrate(tmp_path) == []


def test_every_old_rule_maps_to_a_rule_of_the_workflow() -> None:
    rules = set()
    for smk in (Path(__file__).resolve().parents[2] / "workflow" / "rules").glob("*.smk"):
        rules |= {line.split()[1].rstrip(":") for line in smk.read_text().splitlines() if line.startswith("rule ")}
    assert set(RENAMED.values()) <= rules  # every old name lands on a rule that exists
    # and every rule of the stages the rename covered has its old name (the videos stage came after it)
    assert rules - set(RENAMED.values()) == {"videos", "videos_picker", "videos_oracle"}
