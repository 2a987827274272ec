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
def reanalysed(tmp_path_factory: pytest.TempPathFactory, no_figures_in_module: None) -> dict:
    """config/paper-results.yaml's statistics and report (its text: the figures are not drawn), on
    data/paper-results/ (one run per configuration)."""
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
    # return claims: the mean of the last point's 5 episodes is an estimate only (no interval); the typical
    # episode's row counts the episodes beyond the bound that the point's mean and std allow (Cantelli), and the
    # sign test decides on that count. C5 compares different runs, whose episodes cannot be paired from moments
    returns = claims[(claims.level == "within run") & claims.claim_id.isin(["C1", "C4"])]
    typical = returns.quantity.str.endswith("typical run")
    assert returns[~typical][["measurement", "mean"]].notna().all().all() and returns[~typical].ci_low.isna().all()
    assert returns[typical][["measurement", "ci_low", "ci_high"]].notna().all().all()
    c5 = claims[(claims.claim_id == "C5") & (claims.level == "within run") & (claims.role == "typical")]
    assert not c5.empty and c5.needed.str.contains("no per-episode values to pair").all()
    # differ, k = 6 at 2031.1 +- 6.5 against the members' average 1193.7: every one of its 5 episodes lies above
    # 1.2 (at most 5 x 6.5^2 / (6.5^2 + 598^2) < 1 can be at or below it), k = 1 likewise: 0 of 5 within at both
    # terms. Not supported needs alpha / 2 terms = 0.025 at one part, and 5 of 5 gives p = 1/32: one episode short
    c1 = claims[(claims.claim_id == "C1") & (claims.scenario == "differ") & (claims.level == "within run")
                & (claims.role == "typical")].iloc[0]
    assert c1.measurement == 0.0 and c1["mean"] > 1.2 and c1.verdict == "inconclusive" and c1.headline
    # k1's last point: 2006.1 +- 20.4 -> ratio 1.681 +- 0.0171
    assert "k1: the published point (mean 1.681, std 0.0171, n = 5) puts 0 of its 5 episodes beyond the bound" in c1.needed
    assert "too few to decide at alpha / 2" in c1.needed
    # selection claims from training counts: a measurement, and no invented interval
    c3 = claims[(claims.claim_id == "C3") & claims.headline].iloc[0]
    assert c3.quantity == "training share" and c3.measurement == pytest.approx(480000 / 499257)
    assert pd.isna(c3.ci_low) and "not independent samples" in c3.needed
    # inconclusive typical-run rows say what would decide them
    undecided = returns[typical & (returns.verdict == "inconclusive")]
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


@pytest.mark.slow
def test_failed_runs_are_listed_not_dropped(tmp_path: Path, no_figures: None) -> None:
    """A run's failed.json reaches failed.csv and a boxed warning in the report (text: the figures are not drawn)."""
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
