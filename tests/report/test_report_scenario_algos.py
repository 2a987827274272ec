"""A scenario drawn from some of the trained algos only (config ``scenarios.<name>.algos``, issue 45): the report
says so where it shows the paper's scenarios beside ours, from the scenario record; otherwise its bytes are as
they were."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from picker.report.data import StatsBundle, load_stats
from picker.report.latex import latex_escape
from picker.report.paper_tables import departure_sentences
from picker.report.provenance import collect
from picker.report.render import render
from report_fixtures import ENV, write_fixture

SENTENCE = ("similar: drawn from ppo, trpo (subpolicies.algos also has sac): a departure from the paper, whose "
            "similar members were PPO, TRPO and SAC.")


def _render(root: Path, algos: list[str] | None) -> dict[str, str]:
    """The fixture's report, its similar record written with ``algos`` (as the scenarios stage writes it for a
    config with ``scenarios.similar.algos``; None: without them, as for a config without the key)."""
    fx = write_fixture(root)
    record_path = next(p for p in fx["scenario_records"] if p.stem == "similar")
    record = json.loads(record_path.read_text())
    if algos is not None:
        record["members"] = [m for m in record["members"] if m["algo"] in algos]
        record.update(algos=algos, subpolicy_algos=["ppo", "trpo", "sac"])
        record_path.write_text(json.dumps(record))
    stats = load_stats(fx["stats_dir"])
    prov = collect(fx["config_json"], fx["benchmarks"], stats.files, repo=root)
    paths = render(stats, prov, root / "out", pdf=False)
    return {"html": paths["html"].read_text(), "tex": paths["tex"].read_text()}


def test_the_report_names_the_departure_where_it_shows_the_paper(tmp_path: Path, no_figures: None) -> None:
    out = _render(tmp_path, ["ppo", "trpo"])
    mirrors = out["html"].split('<section id="mirrors">', 1)[1].split("</section>", 1)[0]
    assert SENTENCE in mirrors.split('<p class="intro">', 1)[1].split("</p>", 1)[0]  # the section's intro
    table5 = mirrors.split('data-table="fig5_selection_similar"', 1)[1]
    assert SENTENCE in table5.split('<p class="caption">', 1)[1].split("</p>", 1)[0]  # and the Fig. 5 table's caption
    assert out["html"].count(SENTENCE) == 2 and "differ: drawn from" not in out["html"]
    assert out["tex"].count(latex_escape(SENTENCE)) == 2  # the PDF's section intro and table caption alike


def test_without_a_subset_the_report_is_as_it_was(tmp_path: Path, no_figures: None) -> None:
    plain = _render(tmp_path / "run", None)
    shutil.rmtree(tmp_path / "run")  # the same paths again, so that only the record differs
    every = _render(tmp_path / "run", ["ppo", "trpo", "sac"])  # the key naming every trained algo: no departure
    assert "drawn from ppo" not in plain["html"] and "departure from the paper" not in plain["tex"]
    for key in plain:
        # the records' bytes differ (so does the provenance's hash of them); every word of the report is the same
        assert _without_hashes(every[key]) == _without_hashes(plain[key])


def _without_hashes(text: str) -> str:
    return re.sub(r"\b[0-9a-f]{12,64}\b", "#", text)


def test_member_sets_are_named_once_by_their_family() -> None:
    record = {"rule": "similar", "members": [], "algos": ["ppo", "trpo"], "subpolicy_algos": ["ppo", "trpo", "sac"]}
    stats = StatsBundle(Path("."), {}, scenarios={(ENV, "similar-s0"): record, (ENV, "similar-s1"): record,
                                                  (ENV, "differ-s0"): {"rule": "differ", "members": []}},
                        member_sets={"similar-s0": "similar", "similar-s1": "similar", "differ-s0": "differ"})
    expected = SENTENCE.replace("similar: drawn", "similar (each of its member sets): drawn")
    assert departure_sentences(stats) == [expected]
    assert departure_sentences(stats, "similar-s1") == [expected] and departure_sentences(stats, "differ-s0") == []
