"""Env specs: every shipped spec loads, makes its env and names what it lacks."""

import pytest

from picker.envspec import ALGOS, OFF_POLICY, SpecError, known_envs, load_spec


def test_shipped_envs():
    assert {"AntBulletEnv-v0", "HalfCheetahBulletEnv-v0", "HopperBulletEnv-v0", "Walker2DBulletEnv-v0",
            "Pendulum-v1"} <= set(known_envs())


#: The specs that offer every algorithm; others (e.g. the lame ants) may offer a subset, consistently.
EVERY_ALGO = ["AntBulletEnv-v0", "HalfCheetahBulletEnv-v0", "HopperBulletEnv-v0", "Walker2DBulletEnv-v0", "Pendulum-v1"]


@pytest.mark.parametrize("name", known_envs())
def test_every_spec_has_presets_and_budgets(name):
    """Each algo a spec budgets has a `paper` preset, and a `zoo` one where the spec offers zoo (all but
    Walker2DBulletEnv-v0, whose zoo values are not transcribed), in every budget; the paper's three at least."""
    spec = load_spec(name)
    algos = set(spec.budget("smoke")["subpolicy"])
    assert {"ppo", "trpo", "sac"} <= algos <= set(ALGOS)
    if name in EVERY_ALGO:
        assert algos == set(ALGOS)
    assert "paper" in spec.presets and ("zoo" in spec.presets or name == "Walker2DBulletEnv-v0")
    for preset in spec.presets:
        for algo in algos:
            assert set(spec.preset(preset, algo)) == {"hyperparams", "policy_kwargs", "normalize", "n_envs", "wrappers"}
    for budget in ("smoke", "quick", "paper"):
        assert set(spec.budget(budget)["subpolicy"]) == algos


@pytest.mark.parametrize("name", EVERY_ALGO)
def test_paper_preset_is_sb3_defaults_and_budgets_match_families(name):
    """`paper` means SB3's defaults for every algo; A2C gets PPO's step counts, the off-policy algos SAC's."""
    spec = load_spec(name)
    for algo in ALGOS:
        assert spec.presets["paper"][algo] == {}
    for budget in ("smoke", "quick", "paper"):
        steps = spec.budget(budget)["subpolicy"]
        assert steps["a2c"] == steps["ppo"]
        assert all(steps[algo] == steps["sac"] for algo in OFF_POLICY)


@pytest.mark.parametrize("name", [n for n in EVERY_ALGO if n != "Walker2DBulletEnv-v0"])
def test_zoo_presets_of_the_new_algos(name):
    """What the zoo's agents need: A2C normalises observations with gSDE; DDPG/TD3 explore with normal noise;
    on the pybullet envs DDPG, TD3 and TQC see TimeFeatureWrapper's feature, as the zoo's agents did."""
    spec = load_spec(name)
    a2c = spec.preset("zoo", "a2c")
    assert a2c["normalize"] and a2c["hyperparams"]["use_sde"] and a2c["hyperparams"]["use_rms_prop"]
    for algo in ("ddpg", "td3"):
        hyperparams = spec.preset("zoo", algo)["hyperparams"]
        assert hyperparams["noise_type"] == "normal" and hyperparams["noise_std"] > 0
    for algo in ("ddpg", "td3", "tqc"):
        wrappers = [w["class"] for w in spec.preset("zoo", algo)["wrappers"]]
        assert wrappers == ([] if name == "Pendulum-v1" else ["sb3_contrib.common.wrappers.TimeFeatureWrapper"])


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
