"""tools/scale_estimate.py --calibrate: the model scaled by a finished run's own CPU lines, per rule (per algorithm
for sub-policies), from hand-written logs of the smoke DAG's jobs."""

from __future__ import annotations

from pathlib import Path

import pytest

from picker.jobcpu import CPU_LINE_PREFIX
from tools import scale_estimate
from tools.inspect_dag import run_inspection

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "config" / "smoke.yaml"


def write_log(run: Path, job: dict, cpu_s: float) -> None:
    """The job's log in ``run``, ending with its own CPU line (picker/jobcpu.py's format)."""
    log = run / job["log"][0]
    log.parent.mkdir(parents=True, exist_ok=True)
    log.write_text(f"some output\n{CPU_LINE_PREFIX} command=test user_s={cpu_s} system_s=0.0 wall_s={cpu_s} "
                   f"startup_user_s=0.5 startup_system_s=0.0\n")


@pytest.fixture(scope="module")
def smoke_jobs() -> list[dict]:
    return run_inspection(ROOT / "Snakefile", SMOKE)["jobs"]


def test_ratios_are_measured_over_model_per_rule_and_algorithm(tmp_path, smoke_jobs):
    sac = [j for j in smoke_jobs if j["rule"] == "subpolicies" and j["wildcards"]["algo"] == "sac"][:2]
    picker = [j for j in smoke_jobs if j["rule"] == "pickers"][0]
    for job in sac:
        write_log(tmp_path, job, 3 * job["expected_s"])
    write_log(tmp_path, picker, 10.0)
    (tmp_path / "logs" / "stray.log").write_text("no cpu line here\n")
    ratios = scale_estimate.calibrate(tmp_path, SMOKE)
    assert set(ratios) == {("subpolicies", "sac"), ("pickers",)}
    n, measured, model = ratios[("subpolicies", "sac")]
    assert n == 2 and measured == pytest.approx(3 * model)
    assert ratios[("pickers",)] == (1, pytest.approx(10.0), pytest.approx(picker["expected_s"]))


def test_a_folder_without_logs_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        scale_estimate.main(["--configfile", str(SMOKE), "--calibrate", str(tmp_path)])
    assert "no logs/ folder" in capsys.readouterr().err
