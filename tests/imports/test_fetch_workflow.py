"""The fetch step in the DAG (issue 15): the DAG is built without network, the download happens in a job,
and a rerun whose source is unreachable succeeds from the verified cache."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from picker.io import read_json, sha256_file
from tools.fixtures import write_shared_1x_zip

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


def _snakemake(workdir: Path, configfile: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(workdir), "--configfile",
                           str(configfile), *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


def test_paper_checkpoints_dry_run_fetches_in_jobs_not_at_parse_time(tmp_path):
    """No network here: a dry run that tried to reach GitHub at DAG time would fail or hang."""
    (tmp_path / "report").symlink_to(ROOT / "report")
    out = _snakemake(tmp_path, ROOT / "config" / "paper-checkpoints.yaml", "-n", "-p")
    assert out.returncode == 0, out.stderr + out.stdout
    fetches = re.findall(r"python -m picker imports fetch --entry-json .* --out results/external-sources/([\w.-]+)\.json", out.stdout)
    assert sorted(fetches) == ["ppo-ac-38", "ppo-mlp-30", "sac-ac-20", "sac-ac-50", "sac-mlp-50", "trpo-ac-40", "trpo-mlp-16"]
    imports = re.findall(r"python -m picker imports convert .*--fetched results/external-sources/([\w.-]+)\.json", out.stdout)
    assert sorted(imports) == sorted(fetches)
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    assert counts.get("subpolicies") is None and counts["scenarios"] == "2"
    assert counts["pickers"] == str(2 * 6 * 2 * 5)  # scenarios x paper terms x variants x picker seeds


@pytest.mark.slow
def test_fetch_job_then_rerun_with_the_source_gone(tmp_path, spaces):
    source = tmp_path / "remote" / "ppo_Mlp+30.zip"
    source.parent.mkdir()
    write_shared_1x_zip(source, *spaces)
    config = yaml.safe_load((ROOT / "config" / "external.yaml").read_text())
    config["external"] = {"cache": str(tmp_path / "cache"), "subpolicies": [
        {"name": "ppo-url", "algo": "ppo", "url": source.as_uri(), "sha256": sha256_file(source)}]}
    config["scenarios"] = {}
    configfile = tmp_path / "url.yaml"
    configfile.write_text(yaml.safe_dump(config))
    target = "results/Pendulum-v1/external/ppo-url/summary.json"
    first = _snakemake(tmp_path, configfile, "--cores", "1", target)
    assert first.returncode == 0, first.stderr + first.stdout
    assert "downloaded model" in (tmp_path / "logs" / "imports_fetch" / "ppo-url.log").read_text()
    assert read_json(tmp_path / target)["source_sha256"] == sha256_file(source)

    source.unlink()  # the source is unreachable now (as with the network off); results are lost too
    for path in sorted((tmp_path / "results").rglob("*"), reverse=True):
        path.unlink() if path.is_file() else path.rmdir()
    second = _snakemake(tmp_path, configfile, "--cores", "1", target)
    assert second.returncode == 0, second.stderr + second.stdout
    assert "nothing downloaded" in (tmp_path / "logs" / "imports_fetch" / "ppo-url.log").read_text()
    assert read_json(tmp_path / target)["files"]["model"]["path"].startswith(str(tmp_path / "cache" / "url"))
