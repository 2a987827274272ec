"""Each ingest adapter on a file in its layout; malformed files name the file and the problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from picker.stats import ingest
from picker.stats.ingest import IngestError


def test_sb3_npz(tmp_path: Path) -> None:
    path = tmp_path / "evaluations.npz"
    np.savez(path, timesteps=np.array([10, 20]), results=np.array([[1.0, 3.0], [5.0, 5.0]]),
             ep_lengths=np.array([[7, 8], [9, 9]]))
    points = ingest.read_evaluations_npz(path)
    assert [(p.step, p.mean, p.std, p.n_episodes) for p in points] == [(10, 2.0, 1.0, 2), (20, 5.0, 0.0, 2)]
    assert points[0].lengths.tolist() == [7, 8]


def test_npz_errors(tmp_path: Path) -> None:
    path = tmp_path / "e.npz"
    np.savez(path, timesteps=np.array([1]))
    with pytest.raises(IngestError, match=r"e\.npz: missing array 'results'"):
        ingest.read_evaluations_npz(path)
    np.savez(path, timesteps=np.array([1, 2]), results=np.array([[1.0], [np.nan]]))
    with pytest.raises(IngestError, match="NaN"):
        ingest.read_evaluations_npz(path)
    np.savez(path, timesteps=np.array([1, 2, 3]), results=np.array([[1.0], [2.0]]))
    with pytest.raises(IngestError, match="shape"):
        ingest.read_evaluations_npz(path)
    (tmp_path / "bad.npz").write_text("not a zip")
    with pytest.raises(IngestError, match="bad.npz: not a readable"):
        ingest.read_evaluations_npz(tmp_path / "bad.npz")
    with pytest.raises(IngestError, match="missing file"):
        ingest.read_evaluations_npz(tmp_path / "none.npz")


def test_tidy_csv(tmp_path: Path) -> None:
    path = tmp_path / "evaluations.csv"
    path.write_text("step,eval_index,episode,return,length\n10,0,0,1,5\n10,0,1,3,5\n20,1,0,4,5\n20,1,1,4,5\n")
    points = ingest.read_evaluations_csv(path)
    assert [(p.step, p.mean, p.std) for p in points] == [(10, 2.0, 1.0), (20, 4.0, 0.0)]


@pytest.mark.parametrize("text, problem", [
    ("step,eval_index,episode,length\n1,0,0,5\n", "missing column"),
    ("step,eval_index,episode,return,length\n1,0,0,2\n", "ragged rows: line 2 has 4"),
    ("step,eval_index,episode,return,length\n1,0,0,nan,5\n", "column 'return'"),
    ("step,eval_index,episode,return,length\n1,0,0,2,5,9,9\n", "ragged"),
    ("", "empty"),
    ("step,eval_index,episode,return,length\n", "no data rows"),
])
def test_tidy_csv_malformed(tmp_path: Path, text: str, problem: str) -> None:
    path = tmp_path / "evaluations.csv"
    path.write_text(text)
    with pytest.raises(IngestError, match=problem) as info:
        ingest.read_evaluations_csv(path)
    assert str(path) in str(info.value)


def test_picker_curve_csv(tmp_path: Path) -> None:
    path = tmp_path / "curve.csv"
    path.write_text("index,mean,std\n2,900.5,80\n4,950,70.5\n")
    points = ingest.read_picker_curve_csv(path)
    assert [(p.step, p.mean, p.std, p.n_episodes, p.returns) for p in points] == [
        (2000, 900.5, 80.0, 5, None), (4000, 950.0, 70.5, 5, None)]
    path.write_text("index,mean\n2,900\n")
    with pytest.raises(IngestError, match=r"curve\.csv: missing column\(s\) \['std'\]"):
        ingest.read_picker_curve_csv(path)
    path.write_text("index,mean,std\n2,900,-1\n")
    with pytest.raises(IngestError, match="negative"):
        ingest.read_picker_curve_csv(path)


PAPER_RESULTS = Path(__file__).resolve().parents[2] / "data" / "paper-results"


@pytest.mark.parametrize("name, last_index, points", [("differ_k1", 200, 100), ("differ_k6", 200, 100)]
                         + [(f"similar_k{k}", 100, 50) for k in (1, 3, 6, 9, 12, 15)])
def test_published_curves_are_whole_and_end_at_the_papers_final_reward(name: str, last_index: int, points: int) -> None:
    """data/paper-results/ ships the paper's whole curves (every 2nd training episode from 2): the reader draws each
    in full, and a run's final reward is still its LAST point, the value the paper printed (Fig. 4's 2006 / 2031,
    Fig. 6's row of that term, to the printed 0.1)."""
    from picker.stats import paper

    curve = ingest.read_picker_curve_csv(PAPER_RESULTS / f"{name}.csv")
    assert len(curve) == points and [p.step for p in curve] == [1000 * i for i in range(2, last_index + 1, 2)]
    scenario, term = name.split("_k")
    printed = (paper.PAPER_FIGURE4_FINAL[int(term)] if scenario == "differ" else paper.PAPER_FIGURE6[int(term)][0])
    assert curve[-1].mean == pytest.approx(printed, abs=0.55 if scenario == "differ" else 0.05)


def test_picker_selections_csv(tmp_path: Path) -> None:
    path = tmp_path / "sel.csv"
    path.write_text("ppo,trpo,sac\n223000,60000,210641\n")
    assert ingest.read_picker_selections_csv(path) == {"ppo": 223000, "trpo": 60000, "sac": 210641}
    for text, problem in [("ppo,trpo\n1,2,3\n", "ragged"), ("ppo,trpo\n1,x\n", "not a number"),
                          ("ppo\n", "one header row"), ("", "empty"), ("ppo,sac\n1,nan\n", "non-negative")]:
        path.write_text(text)
        with pytest.raises(IngestError, match=problem):
            ingest.read_picker_selections_csv(path)


def test_final_json_and_selections(tmp_path: Path) -> None:
    path = tmp_path / "final.json"
    path.write_text('{"returns": [1, 2], "lengths": [3, 3]}')
    returns, lengths, _ = ingest.read_final_json(path)
    assert returns.tolist() == [1.0, 2.0] and lengths.tolist() == [3, 3]
    for text, problem in [('{"returns": []}', "empty"), ('{"mean": 1}', "missing key 'returns'"),
                          ('{"returns": [1, NaN]}', "NaN"), ("{oops", "malformed JSON"),
                          ('{"returns": [1], "lengths": [1, 2]}', "'lengths' has 2")]:
        path.write_text(text)
        with pytest.raises(IngestError, match=problem):
            ingest.read_final_json(path)
    sel = tmp_path / "selections.csv"
    sel.write_text("phase,step,member,decisions,env_steps\ntrain,10,ppo,2,10\nwarmup,10,ppo,1,1\n")
    with pytest.raises(IngestError, match="phase"):
        ingest.read_selections_csv(sel)


def test_a_picker_run_without_curve_evaluations_reads_as_no_points(tmp_path: Path) -> None:
    # a seed past picker.curve_seeds writes evaluations.npz with no points and says so in summary.json
    from picker.io import write_evaluations, write_json
    from picker.stats.collect import picker_has_curve

    write_evaluations(tmp_path, [], np.zeros((0, 5)), np.zeros((0, 5), np.int64), decisions=[])
    write_json(tmp_path / "summary.json", {"curve": False})
    assert not picker_has_curve(tmp_path / "summary.json")
    assert ingest.read_curve(tmp_path, points_expected=False) == []
    # the same empty file where points are expected (an older run, a truncated write) is still refused
    with pytest.raises(IngestError, match="empty: no evaluation points"):
        ingest.read_curve(tmp_path)
    assert picker_has_curve(tmp_path / "absent.json")
