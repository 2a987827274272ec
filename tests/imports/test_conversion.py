"""SB3 1.x shared net_arch -> LeakyTrunk: the converted policy equals a forward pass computed by hand."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

from picker.imports.convert import import_subpolicy
from picker.imports.sb3zip import read_zip, split_net_arch
from picker.subpolicy import SubPolicy
from tools.fixtures import SHARED_NET_ARCH, write_shared_1x_zip

ENV = "Pendulum-v1"


def leaky(x: np.ndarray, slope: float = 0.01) -> np.ndarray:
    return np.where(x > 0, x, slope * x)


def hand_forward(state: dict, obs: np.ndarray) -> np.ndarray:
    """The 1.x network's mean action in float64: shared 64-64, policy head 64-64, action_net."""
    def layer(prefix: str, x: np.ndarray) -> np.ndarray:
        return x @ state[f"{prefix}.weight"].double().numpy().T + state[f"{prefix}.bias"].double().numpy()

    h = leaky(layer("mlp_extractor.shared_net.2", leaky(layer("mlp_extractor.shared_net.0", obs.astype(np.float64)))))
    p = leaky(layer("mlp_extractor.policy_net.2", leaky(layer("mlp_extractor.policy_net.0", h))))
    return layer("action_net", p)


def test_split_net_arch():
    assert split_net_arch(SHARED_NET_ARCH) == ([64, 64], {"vf": [64, 64], "pi": [64, 64]})
    assert split_net_arch([{"pi": [32], "vf": [16]}]) == ([], {"pi": [32], "vf": [16]})
    assert split_net_arch({"pi": [8], "vf": [8]}) == ([], {"pi": [8], "vf": [8]})
    assert split_net_arch([64, 64]) == ([64, 64], None)


def test_synthetic_zip_has_the_1x_keys(tmp_path, spaces):
    path = tmp_path / "shared.zip"
    write_shared_1x_zip(path, *spaces)
    contents = read_zip(path)
    assert contents.sb3_version == "1.6.2"
    assert {"mlp_extractor.shared_net.0.weight", "mlp_extractor.shared_net.2.bias", "mlp_extractor.policy_net.2.weight",
            "mlp_extractor.value_net.0.weight", "action_net.weight", "value_net.bias", "log_std"} <= set(contents.state_dict)
    data = json.loads(zipfile.ZipFile(path).read("data"))
    assert data["policy_kwargs"]["net_arch"] == SHARED_NET_ARCH
    assert data["observation_space"][":type:"] == "<class 'gym.spaces.box.Box'>"


def test_converted_policy_acts_like_the_hand_computed_forward(tmp_path, spaces, observations):
    obs_space, action_space = spaces
    state = write_shared_1x_zip(tmp_path / "shared.zip", obs_space, action_space, seed=3)
    summary = import_subpolicy({"name": "shared", "algo": "ppo", "zip": str(tmp_path / "shared.zip")}, 0, ENV,
                               tmp_path / "out", episodes=1, eval_seed=1_000_000)
    assert summary["converted_shared_layers"] is True
    assert summary["policy_kwargs"]["features_extractor_class"] == "picker.subpolicies.networks.LeakyTrunk"
    policy = SubPolicy.from_checkpoint("shared", "ppo", tmp_path / "out" / "policy.zip", action_space)
    expected = np.clip(hand_forward(state, observations), action_space.low, action_space.high)
    actual = np.stack([policy.act(o) for o in observations])
    # the weights are not all saturating: some actions lie strictly inside the bounds
    assert np.any(np.abs(expected) < action_space.high)
    np.testing.assert_allclose(actual, expected, rtol=1e-5, atol=1e-5)


def test_shared_layers_with_another_activation_are_refused(tmp_path, spaces):
    from picker.imports.sources import ExternalError

    write_shared_1x_zip(tmp_path / "shared.zip", *spaces)
    entry = {"name": "tanh", "algo": "ppo", "zip": str(tmp_path / "shared.zip"),
             "policy_kwargs": {"net_arch": SHARED_NET_ARCH, "activation_fn": "Tanh"}}
    with pytest.raises(ExternalError, match="only the paper's LeakyReLU shared trunk"):
        import_subpolicy(entry, 0, ENV, tmp_path / "out", episodes=1, eval_seed=1_000_000)


def test_import_is_deterministic(tmp_path, spaces):
    write_shared_1x_zip(tmp_path / "shared.zip", *spaces)
    entry = {"name": "shared", "algo": "ppo", "zip": str(tmp_path / "shared.zip")}
    first = import_subpolicy(entry, 0, ENV, tmp_path / "a", episodes=2, eval_seed=1_000_000)
    second = import_subpolicy(entry, 0, ENV, tmp_path / "b", episodes=2, eval_seed=1_000_000)
    assert first["final"] == second["final"]
    a, b = (np.load(tmp_path / d / "evaluations.npz")["results"] for d in ("a", "b"))
    np.testing.assert_array_equal(a, b)
