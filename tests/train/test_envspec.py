"""Env specs: every shipped spec loads, makes its env and names what it lacks."""

import pytest

from picker.envspec import SpecError, known_envs, load_spec


def test_shipped_envs():
    assert {"AntBulletEnv-v0", "HalfCheetahBulletEnv-v0", "HopperBulletEnv-v0", "Pendulum-v1"} <= set(known_envs())


@pytest.mark.parametrize("name", known_envs())
def test_every_spec_has_presets_and_budgets(name):
    spec = load_spec(name)
    for preset in ("paper", "zoo"):
        for algo in ("ppo", "trpo", "sac"):
            assert set(spec.preset(preset, algo)) == {"hyperparams", "policy_kwargs", "normalize", "n_envs", "wrappers"}
    for budget in ("smoke", "quick", "paper"):
        assert set(spec.budget(budget)["subpolicy"]) == {"ppo", "trpo", "sac"}


@pytest.mark.parametrize("name", ["Pendulum-v1", "AntBulletEnv-v0"])
def test_make_applies_time_limit(name):
    spec = load_spec(name)
    env = spec.make(seed=3)
    assert env.spec.max_episode_steps == spec.max_episode_steps
    env.close()


def test_unknown_names_list_what_is_known():
    with pytest.raises(SpecError, match="known environments: AntBulletEnv-v0"):
        load_spec("Nope-v0")
    spec = load_spec("Pendulum-v1")
    with pytest.raises(SpecError, match=r"preset 'tuned' unknown; known: \['paper', 'zoo'\]"):
        spec.preset("tuned", "ppo")
    with pytest.raises(SpecError, match=r"budget 'huge' unknown"):
        spec.budget("huge")
