"""The "Imported sub-policies" section: shown only with imports, its numbers those of imports.csv, and a
warning (HTML and LaTeX) exactly for the imports whose re-evaluation is outside the tolerance."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from picker.report.data import ReportError, load_stats
from picker.report.latex import latex_escape
from picker.report.provenance import collect
from picker.report.render import render
from report_fixtures import IMPORTS, write_fixture
from test_report_render import TableParser

OUTSIDE = "old-ppo (ppo, AntBulletEnv-v0): measured 1800.4, expected 2600.0 ± 200.0 over 10 episodes."


def _render(root: Path, imports: tuple[dict, ...], pdf: bool = False) -> dict:
    fx = write_fixture(root, imports=imports)
    stats = load_stats(fx["stats_dir"])
    prov = collect(fx["config_json"], fx["benchmarks"], stats.files, repo=root)
    paths = render(stats, prov, root / "out", pdf=pdf)
    html = paths["html"].read_text()
    parser = TableParser()
    parser.feed(html)
    return {**fx, "paths": paths, "html": html, "tex": paths["tex"].read_text(), "parsed": parser, "out": root / "out"}


@pytest.fixture(scope="module")
def with_imports(tmp_path_factory: pytest.TempPathFactory, no_figures_in_module: None) -> dict:
    return _render(tmp_path_factory.mktemp("imports"), IMPORTS)


def _alerts(html: str) -> list[str]:
    return [re.sub(r"<[^>]+>", "", m) for m in re.findall(r'<div class="alert"[^>]*>(.*?)</div>', html, re.S)]


def test_rows_equal_the_imports_table(with_imports: dict) -> None:
    expected = with_imports["tables"]["imports"]
    rows = [r for r in with_imports["parsed"].tables["imports"] if r]
    assert [r[0][0] for r in rows] == list(expected["name"])
    for row, (_, want) in zip(rows, expected.iterrows()):
        name, algo, measured, episodes, exp, check = row
        assert algo[0] == want["algo"]
        assert (float(measured[1]["data-value"]), float(measured[1]["data-std"])) == (
            want["measured_mean"], want["measured_std"])
        assert measured[0] == f"{want['measured_mean']:.1f} ± {want['measured_std']:.1f}"
        assert float(episodes[1]["data-value"]) == want["episodes"]
        if pd.isna(want["expected_return"]):
            assert exp[0] == "–" and "data-value" not in exp[1]
        else:
            assert (float(exp[1]["data-value"]), float(exp[1]["data-tolerance"])) == (
                want["expected_return"], want["tolerance"])
    checks = {r[0][0]: (r[5][0], r[5][1]["class"]) for r in rows}
    assert checks["old-ppo"][0] == "OUTSIDE tolerance" and "verdict bad" in checks["old-ppo"][1]
    assert checks["zoo-sac"][0] == "within tolerance" and "verdict ok" in checks["zoo-sac"][1]
    assert checks["plain-td3"][0] == "not checked (no expected return)" and "verdict" not in checks["plain-td3"][1]
    sources = {r[0][0]: r for r in with_imports["parsed"].tables["imports_sources"] if r}
    for _, want in expected.iterrows():
        sb3, sha, source = (c[0] for c in sources[want["name"]][1:])
        assert (sb3, sha, source) == (want["sb3_version"], want["source_sha256"][:16], want["source"])


def test_warning_only_for_the_import_outside_tolerance(with_imports: dict) -> None:
    html = with_imports["html"]
    assert '<section id="imports">' in html and 'href="#imports"' in html
    alerts = _alerts(html)
    assert len(alerts) == 1 and OUTSIDE in alerts[0] and alerts[0].startswith("Outside tolerance.")
    assert "zoo-sac" not in alerts[0] and "plain-td3" not in alerts[0]
    warn_rows = re.findall(r'<tr class="warn">(.*?)</tr>', html, re.S)
    assert len(warn_rows) == 1 and ">old-ppo<" in warn_rows[0]
    # LaTeX: the boxed sentence in report.tex, the row in bold in the standalone tabular
    boxes = re.findall(r"\\fcolorbox\{red\}\{red!8\}\{\\parbox\{0\.92\\linewidth\}\{(.*)\}\}", with_imports["tex"])
    assert boxes == [r"\textbf{Outside tolerance.} " + latex_escape(OUTSIDE) + " The imported policy does "
                     "not perform as its source says; check the source, its observation normalisation and time feature "
                     "before trusting results built on it."]
    body = (with_imports["out"] / "tables" / "imports.tex").read_text().split(r"\midrule", 1)[1]
    lines = [x for x in body.splitlines() if "&" in x]
    bold = [x for x in lines if x.startswith(r"\textbf{")]
    assert len(lines) == 3 and len(bold) == 1
    assert r"\textbf{old-ppo}" in bold[0] and r"\textbf{OUTSIDE tolerance}" in bold[0]
    assert r"\textbf{1800.4 $\pm$ 95.5}" in bold[0] and r"\textbf{2600.0 $\pm$ 200.0}" in bold[0]
    assert "section{Imported sub-policies}" in with_imports["tex"]


def test_no_warning_when_every_import_is_within(tmp_path: Path, no_figures: None) -> None:
    out = _render(tmp_path, tuple(i for i in IMPORTS if i["name"] != "old-ppo"))
    assert '<section id="imports">' in out["html"] and len([r for r in out["parsed"].tables["imports"] if r]) == 2
    assert _alerts(out["html"]) == [] and 'class="warn"' not in out["html"]
    assert "Outside tolerance" not in out["tex"] and r"\fcolorbox{red}" not in out["tex"]
    assert r"\textbf{" not in (out["out"] / "tables" / "imports.tex").read_text().split(r"\midrule", 1)[1]


def test_no_section_without_imports(tmp_path: Path, no_figures: None) -> None:
    out = _render(tmp_path, ())  # imports.csv header only, as the stats stage writes it without imports
    assert (out["stats_dir"] / "imports.csv").read_text().startswith("env,name,algo,")
    assert 'id="imports"' not in out["html"] and "#imports" not in out["html"]
    assert "Imported sub-policies" not in out["html"] and "Imported sub-policies" not in out["tex"]
    assert not (out["out"] / "tables" / "imports.tex").exists()


def test_stats_without_imports_csv_load(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    (fx["stats_dir"] / "imports.csv").unlink()  # a stats directory from before the imports table
    assert load_stats(fx["stats_dir"])["imports"].empty


def test_unknown_within_tolerance_value_is_refused(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path, imports=IMPORTS)
    path = fx["stats_dir"] / "imports.csv"
    frame = pd.read_csv(path)
    frame["within_tolerance"] = frame["within_tolerance"].astype(object)
    frame.loc[0, "within_tolerance"] = "maybe"
    frame.to_csv(path, index=False)
    with pytest.raises(ReportError, match=r"imports\.csv: within_tolerance value 'maybe' unknown; accepted: True, "
                                          r"False or empty"):
        load_stats(fx["stats_dir"])


@pytest.mark.latex
def test_pdf_shows_the_warning(tmp_path: Path, no_figures: None) -> None:
    if shutil.which("latexmk") is None or shutil.which("pdftotext") is None:
        pytest.skip("latexmk/pdftotext not installed (apt-get install texlive-latex-recommended texlive-latex-extra "
                    "latexmk lmodern poppler-utils)")
    out = _render(tmp_path, IMPORTS, pdf=True)
    text = subprocess.run(["pdftotext", str(out["paths"]["pdf"]), "-"], capture_output=True, text=True,
                          check=True).stdout
    flat = " ".join(text.split())
    assert "Outside tolerance. old-ppo (ppo, AntBulletEnv-v0): measured 1800.4, expected 2600.0 ± 200.0" in flat
    assert "OUTSIDE tolerance" in flat and "within tolerance" in flat


def test_reads_imports_csv_as_the_stats_stage_writes_it(tmp_path: Path) -> None:
    """The file contract: summaries -> picker.stats' imports table -> CSV -> the report's verdicts, unchanged."""
    from picker.stats.collect import Collection, import_record
    from picker.stats.tables import imports_table

    fx = write_fixture(tmp_path)
    collection = Collection()
    for row in IMPORTS:
        summary = {"name": row["name"], "algo": row["algo"], "source": row["source"],
                   "source_sha256": row["source_sha256"], "sb3_version": row["sb3_version"],
                   "final": {"step": 0, "mean": row["measured_mean"], "std": row["measured_std"]},
                   "eval_episodes": row["episodes"], "expected_return": row["expected_return"],
                   "tolerance": row["tolerance"], "within_tolerance": row["within_tolerance"]}
        collection.imports.append(import_record("summary.json", row["env"], row["name"], summary))
    imports_table(collection).to_csv(fx["stats_dir"] / "imports.csv", index=False)  # as picker.stats.run.write does
    loaded = load_stats(fx["stats_dir"])["imports"]
    assert list(loaded["within_tolerance"]) == [r["within_tolerance"] for r in IMPORTS]
    assert list(loaded["measured_mean"]) == [r["measured_mean"] for r in IMPORTS]
    assert list(loaded["sb3_version"]) == [r["sb3_version"] for r in IMPORTS]
