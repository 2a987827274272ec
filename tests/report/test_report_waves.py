"""The audit's wave table names claims briefly: no env in front when the run has one."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from picker.report.data import StatsBundle
from picker.report.claim_tables import waves_table
from report_fixtures import ENV, make_claims


def test_wave_claims_drop_the_only_env() -> None:
    waves = pd.DataFrame([dict(wave=1, n_seeds=5, seeds="0 1 2 3 4", new_seeds="0 1 2 3 4", runs=40,
                               planned_cpu_seconds=2520.0, planned_cpu_total=2520.0, decided="",
                               open=f"C1 {ENV}/differ/paper; C3 {ENV}/differ/paper",
                               pursued=f"C1 {ENV}/differ/paper", next_configurations=6, next_cpu_seconds=160.0,
                               stop="")])
    stats = StatsBundle(Path("."), {"waves": waves, "claims": make_claims()})
    row = waves_table(stats, {}).rows[0]
    assert [c.text for c in row[5:]] == ["–", "C1 differ/paper", "next: 6 configurations"]
    two_envs = make_claims()
    two_envs.loc[0, "env"] = "HopperBulletEnv-v0"
    stats.tables["claims"] = two_envs
    assert waves_table(stats, {}).rows[0][6].text == f"C1 {ENV}/differ/paper"
