"""A report built from external_results alone (the paper's published CSVs): it describes its source."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from picker.report.data import load_stats
from picker.report.provenance import collect
from picker.report.render import render
from picker.stats import cli as stats_cli

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def reanalysed(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """config/paper-results.yaml's statistics and report, on data/paper-results/ (one run per configuration)."""
    tmp = tmp_path_factory.mktemp("reanalysis")
    config = yaml.safe_load((ROOT / "config" / "paper-results.yaml").read_text())
    config["stats"]["bootstrap_reps"] = 100  # the claims do not bootstrap; keep the aggregates quick
    (tmp / "config.json").write_text(json.dumps({"config": config, "sha256": "0" * 64, "versions": {}}))
    assert stats_cli.main(["--config", str(tmp / "config.json"), "--out", str(tmp / "stats"), "--base", str(ROOT),
                           "--results", str(tmp / "none")]) == 0
    stats = load_stats(tmp / "stats")
    prov = collect(tmp / "config.json", [], stats.files, repo=ROOT)
    paths = render(stats, prov, tmp / "report", pdf=False)
    return {"claims": pd.read_csv(tmp / "stats" / "claims.csv"), "html": paths["html"].read_text(),
            "tex": paths["tex"].read_text(), "stats": stats}


def test_one_run_source_gets_within_run_verdicts(reanalysed: dict) -> None:
    claims = reanalysed["claims"]
    head = claims[claims.headline]
    assert set(head.level) == {"within run"}  # one run per configuration
    assert sorted(head.claim_id.unique()) == ["C1", "C2", "C3", "C4", "C5"]
    # every return claim has an interval over the last point's 5 episodes; no NaN where a number exists
    returns = claims[(claims.level == "within run") & claims.claim_id.isin(["C1", "C4", "C5"])]
    assert returns[["measurement", "ci_low", "ci_high"]].notna().all().all()
    # differ, k = 6 at 2031.1 +- 6.5 against the members' average 1193.7: far outside C1's +-20%
    c1 = claims[(claims.claim_id == "C1") & (claims.scenario == "differ") & (claims.level == "within run")
                & (claims.role == "claim")].iloc[0]
    # far above 1.2, but 5 episodes are too few for a valid t interval: inconclusive until 10 episodes
    assert c1.ci_low > 1.2 and c1.verdict == "inconclusive"
    assert c1.needed.startswith("inconclusive: 5 episodes is too few for a valid interval")
    # selection claims from training counts: a measurement, and no invented interval
    c3 = claims[(claims.claim_id == "C3") & claims.headline].iloc[0]
    assert c3.quantity == "training share" and c3.measurement == pytest.approx(480000 / 499257)
    assert pd.isna(c3.ci_low) and "not independent samples" in c3.needed
    # inconclusive return claims say what would decide them
    undecided = returns[returns.verdict == "inconclusive"]
    assert not undecided.empty and undecided.needed.str.contains("episodes").all()


def test_reanalysis_report_describes_its_source(reanalysed: dict) -> None:
    html, tex = reanalysed["html"], reanalysed["tex"]
    assert "Small budget" not in html and "Small budget" not in tex
    facts = dict(re.findall(r'<span class="fact">([^<]+?) <b>([^<]*)</b></span>', html))
    assert facts["re-analysis of"] == "picker-paper"
    assert facts["runs"] == "8 (1 per configuration)"
    assert facts["picking terms"] == "1, 3, 6, 9, 12, 15"
    assert facts["source steps"] == "200,000 at the last curve point"
    assert "seeds" not in " ".join(facts)  # the config's training seeds say nothing about this source
    assert "one run: says nothing about seed-to-seed variation" in html


def test_failed_runs_are_listed_not_dropped(tmp_path: Path) -> None:
    """A run's failed.json reaches failed.csv and a boxed warning in the report."""
    from report_fixtures import write_fixture

    fx = write_fixture(tmp_path)
    pd.DataFrame([{"env": "Pendulum-v1", "kind": "picker", "run": "picker Pendulum-v1 differ k=6 paper/current seed=1",
                   "quantity": "the TD loss", "step": 1234, "value": "nan",
                   "message": "picker Pendulum-v1 differ k=6 paper/current seed=1: diverged: the TD loss is nan at "
                              "training env step 1234", "path": "results/x/failed.json"}]).to_csv(
        fx["stats_dir"] / "failed.csv", index=False)
    stats = load_stats(fx["stats_dir"])
    prov = collect(fx["config_json"], fx["benchmarks"], stats.files, repo=tmp_path)
    html = render(stats, prov, tmp_path / "out", pdf=False)["html"].read_text()
    assert 'data-warning="failed"' in html and "<strong>Diverged.</strong>" in html
    assert "the TD loss is nan at training env step 1234" in html and 'data-table="failed_runs"' in html
    (fx["stats_dir"] / "failed.csv").unlink()  # no failures: no section
    stats = load_stats(fx["stats_dir"])
    assert 'data-warning="failed"' not in render(stats, prov, tmp_path / "out2", pdf=False)["html"].read_text()
