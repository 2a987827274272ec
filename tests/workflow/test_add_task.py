"""Adding a task is a spec file plus its name in a config's ``envs`` (README, docs/adding-an-environment.md).

A toy task, gymnasium's MountainCarContinuous-v0, gets a spec written here (Pendulum's, with its id and episode
length) in a copy of ``envs/`` (``PICKER_ENVS_DIR``), and config/smoke.yaml gets the one line ``envs:
[Pendulum-v1, MountainCarContinuous-v0]``. Snakemake's own DAG of that config (tools/inspect_dag.py) must then
give the toy task every job the smoke config gives Pendulum, rule by rule, and the stats job the across-task
tables; nothing else is edited.
"""

from __future__ import annotations

import shutil
from collections import Counter
from pathlib import Path

import pytest
import yaml

from picker import layout
from picker.envspec import load_spec
from tools.inspect_dag import run_inspection

ROOT = Path(__file__).resolve().parents[2]
TOY = "MountainCarContinuous-v0"


def toy_spec(envs_dir: Path) -> Path:
    """The toy task's spec: Pendulum's presets and budgets, the toy's id and episode length."""
    text = (ROOT / "envs" / "Pendulum-v1.yaml").read_text()
    text = text.replace("id: Pendulum-v1", f"id: {TOY}").replace("max_episode_steps: 200", "max_episode_steps: 999")
    path = envs_dir / f"{TOY}.yaml"
    path.write_text(f"# {TOY}: a toy task for tests/workflow/test_add_task.py\n" + text)
    return path


@pytest.fixture(scope="module")
def dags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[dict]]:
    tmp = tmp_path_factory.mktemp("add_task")
    envs_dir = tmp / "envs"
    shutil.copytree(ROOT / "envs", envs_dir)
    toy_spec(envs_dir)
    smoke = (ROOT / "config" / "smoke.yaml").read_text()
    line = next(x for x in smoke.splitlines() if x.startswith("envs:"))
    assert yaml.safe_load(line) == {"envs": ["Pendulum-v1"]}
    two = smoke.replace(line, f"envs: [Pendulum-v1, {TOY}]", 1)
    assert sum(a != b for a, b in zip(smoke.splitlines(), two.splitlines())) == 1  # one config line
    (tmp / "two.yaml").write_text(two)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PICKER_ENVS_DIR", str(envs_dir))  # the DAG's subprocess reads the specs there
        return {"one": run_inspection(ROOT / "Snakefile", ROOT / "config" / "smoke.yaml")["jobs"],
                "two": run_inspection(ROOT / "Snakefile", tmp / "two.yaml")["jobs"], "envs_dir": envs_dir}


def _per_env(jobs: list[dict], env: str) -> Counter:
    return Counter(job["rule"] for job in jobs if job["wildcards"].get("env") == env)


def test_the_toy_spec_makes_its_env(dags) -> None:
    spec = load_spec(TOY, dags["envs_dir"])
    env = spec.make()
    try:
        obs, _ = env.reset(seed=0)
        assert obs.shape == env.observation_space.shape and env.action_space.shape == (1,)
    finally:
        env.close()


def test_the_toy_task_gets_every_job_pendulum_gets(dags) -> None:
    one, two = dags["one"], dags["two"]
    pendulum = _per_env(one, "Pendulum-v1")
    assert pendulum["subpolicies"] and pendulum["scenarios"] and pendulum["pickers"]  # the stages with an env
    assert _per_env(two, TOY) == pendulum
    assert _per_env(two, "Pendulum-v1") == pendulum  # the first task is untouched


def test_the_stats_job_writes_the_across_task_tables(dags) -> None:
    def stats_outputs(jobs: list[dict]) -> int:
        (job,) = [j for j in jobs if j["rule"] == "stats"]
        return job["outputs"]

    # across tasks alone: a table across tasks and member sets (nested) is written only with member sets too
    across = [name for name, table in layout.TABLES.items() if table.across_tasks and not table.across_sets]
    assert across and stats_outputs(dags["two"]) == stats_outputs(dags["one"]) + len(across)
