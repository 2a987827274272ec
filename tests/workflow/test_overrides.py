"""``--config`` overrides as users type them: Snakemake's own parser, then picker's coercion and checks.

Snakemake parses nested ``--config`` values with YAML's BaseLoader, so every number inside a list or
mapping arrives as a string; ``coerce_config`` types them as the schema says before the checks run,
so the first error names the real bad key and value.
"""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.cli import parse_config
from snakemake.utils import update_config

from picker.config import Config, ConfigError, check_config, coerce_config

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


def overridden(*entries: str) -> dict:
    """The default config with ``--config`` entries applied exactly as Snakemake applies them, then coerced."""
    config = copy.deepcopy(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()))
    update_config(config, parse_config(list(entries)))
    return coerce_config(config)


def test_nested_numbers_arrive_as_strings_without_coercion() -> None:
    """Why coercion exists: Snakemake's parser leaves '[0,1,2]' as strings."""
    assert parse_config(["seeds=[0,1,2]"]) == {"seeds": ["0", "1", "2"]}


@pytest.mark.parametrize("entries, check", [
    (["seeds=[0,1,2]"], lambda c: c["seeds"] == [0, 1, 2]),
    (["envs=[HopperBulletEnv-v0]", "seeds=[0,1,2]"], lambda c: c["envs"] == ["HopperBulletEnv-v0"]),
    (["picker={seeds: [0, 1, 2, 3, 4]}"], lambda c: c["picker"]["seeds"] == [0, 1, 2, 3, 4]
     and c["picker"]["terms"] == [1, 3, 6, 9, 12, 15]),  # a nested mapping merges into the config's
    (["picker={terms: [1, 6]}"], lambda c: c["picker"]["terms"] == [1, 6]),
    (["evaluation={final_episodes: 20}"], lambda c: c["evaluation"]["final_episodes"] == 20
     and c["evaluation"]["episodes"] == 10),
    (["stats={confidence: 0.9, bootstrap_reps: 500}"], lambda c: c["stats"]["confidence"] == 0.9
     and c["stats"]["bootstrap_reps"] == 500),
    (["stats={claims: {greedy_share: 0.8, synergy_terms: [3, 6]}}"],
     lambda c: c["stats"]["claims"]["greedy_share"] == 0.8 and c["stats"]["claims"]["synergy_terms"] == [3, 6]
     and c["stats"]["claims"]["within"] == 0.2),  # the rest of the section: the schema's defaults
    (["scenarios={differ: {rule: differ, fractions: [0.4, 0.2]}}"],
     lambda c: c["scenarios"]["differ"]["fractions"] == [0.4, 0.2]),
    (["threads=2"], lambda c: c["threads"] == 2),
    (["report={title: '2024 run'}"], lambda c: c["report"]["title"] == "2024 run"),  # a string stays a string
], ids=["seeds", "readme-example", "picker-seeds", "terms", "final-episodes", "stats", "claims", "fractions",
        "threads", "title"])
def test_valid_overrides_are_typed(entries: list[str], check) -> None:
    config = overridden(*entries)
    check_config(config)
    assert check(config)


@pytest.mark.parametrize("entries, message", [
    (["picker={terms: [1], variants: {x: {update: magic, observe: current}}}"],
     r"picker\.variants\.x\.update: 'magic' is not one of \['paper', 'smdp'\]"),
    (["picker={terms: [0]}"], r"picker\.terms\.0: 0 is less than the minimum of 1"),
    (["seeds=[-1]"], r"seeds\.0: -1 is less than the minimum of 0"),
    (["picker={seeds: [1, 1]}"], r"picker\.seeds: \[1, 1\] has non-unique elements"),
    (["stats={confidence: 1.5}"], r"stats\.confidence: 1\.5 is greater than or equal to the maximum of 1"),
    (["evaluation={episodes: 0}"], r"evaluation\.episodes: 0 is less than the minimum of 1"),
    (["seeds=[0,x]"], r"seeds\.1: 'x' is not of type 'integer'"),  # not a number: said so, about that value
    (["stats={bootstrap_reps: 2.5}"], r"stats\.bootstrap_reps: '2\.5' is not of type 'integer'"),
    (["picker={terms: [1, 3, 3]}"], r"picker\.terms: \[1, 3, 3\] has non-unique elements"),
    (["scenarios={differ: {rule: differ, fractions: [0.5]}}"], r"fractions \[0\.5\] must have"),
    (["envs=[Nope-v0]"], r"'Nope-v0', which has no spec in envs/"),
    (["stats={claims: {synergy_terms: [3]}}"], r"stats\.claims\.synergy_terms: \[3\] is too short"),
], ids=["update", "term-0", "seed-negative", "picker-seeds-repeated", "confidence", "episodes-0", "seed-text",
        "reps-float", "terms-repeated", "fractions", "env", "synergy-terms"])
def test_invalid_overrides_name_the_real_problem(entries: list[str], message: str) -> None:
    config = overridden(*entries)
    with pytest.raises(ConfigError) as error:
        check_config(config)
    assert re.search(message, str(error.value)), str(error.value)
    assert "'1' is not of type" not in str(error.value) and "'0' is not of type" not in str(error.value)


def test_readme_override_example_dry_runs_with_three_seeds() -> None:
    """docs/configuration.md's override example, run by Snakemake itself (a dry run: nothing is trained)."""
    out = subprocess.run([str(SNAKEMAKE), "-n", "--nolock", "--quiet", "rules", "--config",
                          "envs=[HopperBulletEnv-v0]", "seeds=[0,1,2]", "picker={seeds: [0, 1, 2]}"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    assert counts["subpolicies"] == str(3 * 2 * 3)  # 3 algos x 2 networks x 3 seeds
    assert counts["pickers"] == str(2 * 6 * 3)  # 2 scenarios x 6 terms x 3 picker seeds


def test_budget_overrides_reach_the_jobs_and_the_banner() -> None:
    """`budgets:` replaces the env spec's step counts for one run: in every job's command and in the report."""
    # --forceall: every job's command, even where a smoke run in this tree has made its outputs already
    out = subprocess.run([str(SNAKEMAKE), "-n", "--forceall", "--nolock", "-p",
                          "--configfile", str(ROOT / "config" / "smoke.yaml"),
                          "--config", "budgets={picker: {timesteps: 3000}, subpolicy: {sac: {timesteps: 600}}}"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    commands = [line for line in out.stdout.splitlines() if "python -m picker" in line]
    picks = [c for c in commands if "picker pickers " in c]
    sacs = [c for c in commands if "picker subpolicies " in c and "--algo sac" in c]
    ppos = [c for c in commands if "picker subpolicies " in c and "--algo ppo" in c]
    assert picks and all("--timesteps 3000 " in c for c in picks)
    assert sacs and all("--timesteps 600 " in c for c in sacs)
    from picker.envspec import load_spec

    ppo_steps = load_spec("Pendulum-v1").budget("smoke")["subpolicy"]["ppo"]["timesteps"]
    assert ppos and all(f"--timesteps {ppo_steps} " in c for c in ppos)  # what the section does not name stays


def test_budget_override_in_the_banner_and_refused_when_bad() -> None:
    from picker.report.render import budget_statement

    config = overridden("budgets={picker: {timesteps: 60000}}")
    check_config(config)
    typed = Config.from_dict(config)
    text = budget_statement(typed, typed.resolved())  # the budgets the run records in results/config.json
    assert "pickers for 60,000 steps" in text and "overridden by the config's budgets section" in text
    # without a budgets section (the default config) the banner does not claim an override
    raw = overridden()
    check_config(raw)
    plain = Config.from_dict(raw)
    assert plain.budgets == {} and "overridden" not in budget_statement(plain, plain.resolved())
    with pytest.raises(ConfigError, match=r"budgets\.picker\.timesteps: 0 is less than the minimum of 1"):
        check_config(overridden("budgets={picker: {timesteps: 0}}"))
    with pytest.raises(ConfigError, match=r"budgets\.subpolicy: 'dqn' is not one of"):
        check_config(overridden("budgets={subpolicy: {dqn: {timesteps: 10}}}"))
