"""The fused TD update against the reference: same state, same batch stream, same numbers."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from picker.pickers import fused
from picker.pickers.dqn import QNetwork, ReplayMemory
from picker.pickers.env import PickerEnv
from picker.pickers.learner import PickerArgs, train
from picker_helpers import LineEnv, constant_policy


def test_fused_matches_reference_over_256_updates():
    # the project's shapes: AntBulletEnv-v0's 28-dim observation, 3 members, the paper's 128-128 net, batch 128
    gaps = fused.compare(updates=256)
    assert max(gaps.values()) <= 1.0, gaps


@pytest.mark.parametrize("settings", [
    dict(obs_dim=5, n_actions=7, hidden=(64, 32, 16), batch_size=100),  # 1/B inexact; three hidden layers
    dict(grad_clip_value=1e-3),  # most gradient entries clipped
    dict(learning_rate=3e-3, tau=0.05),
])
def test_fused_matches_reference_in_other_settings(settings):
    gaps = fused.compare(updates=200, **settings)
    assert max(gaps.values()) <= 1.0, gaps


@pytest.mark.parametrize("change", ["tau", "weight_decay", "clip"])
def test_the_comparison_catches_a_change_of_maths(monkeypatch, change):
    # a fused update that differs in one setting must fail the comparison, or the tests above prove nothing
    original = fused.FusedUpdate.__init__

    def altered(self, *args, **kwargs):
        original(self, *args, **kwargs)
        if change == "tau":
            self.tau *= 1.01
        elif change == "weight_decay":
            self._adamw["weight_decay"] = 0.0
        else:
            self.clip = 1e-3

    monkeypatch.setattr(fused.FusedUpdate, "__init__", altered)
    assert max(fused.compare(updates=64).values()) > 1.0


def test_auto_is_fused_on_the_installed_torch():
    assert fused.self_check()
    memory = ReplayMemory(8, 2)
    assert fused.make_update("auto", QNetwork(2, 2), QNetwork(2, 2), memory, 4, 1e-4, 100.0, 0.005).kind == "fused"


def test_self_check_leaves_the_global_rng_alone():
    torch.manual_seed(5)
    expected = torch.rand(3)
    torch.manual_seed(5)
    fused.compare(updates=2)
    torch.testing.assert_close(torch.rand(3), expected, rtol=0, atol=0)


def test_parameters_become_views_the_rest_of_the_code_sees():
    qnet, target = QNetwork(3, 2, (4,)), QNetwork(3, 2, (4,))
    target.load_state_dict(qnet.state_dict())
    before = {k: v.clone() for k, v in qnet.state_dict().items()}
    memory = ReplayMemory(16, 3)
    rng = np.random.default_rng(0)
    for _ in range(16):
        memory.add(rng.normal(size=3), int(rng.integers(2)), 1.0, rng.normal(size=3), 0.99)
    update = fused.FusedUpdate(qnet, target, memory, 8, 1e-2, 100.0, 0.5)
    for name, value in qnet.state_dict().items():  # moving into the flat buffer changes no value
        torch.testing.assert_close(value, before[name], rtol=0, atol=0)
    update.update(rng)
    assert update.finite() and update.loss() > 0
    update.soft_update()
    assert not torch.equal(qnet.state_dict()["net.0.weight"], before["net.0.weight"])
    assert not torch.equal(target.state_dict()["net.0.weight"], before["net.0.weight"])
    assert qnet.net[0].weight.data_ptr() == update.flat.data_ptr()


def _run(td_update: str, term: int = 2):
    env, eval_env = (PickerEnv(LineEnv(context=True), [constant_policy(f"m{i}", v, LineEnv()) for i, v in
                                                       enumerate([-1.0, 1.0, 0.2])], term) for _ in range(2))
    args = PickerArgs(term=term, timesteps=1500, eval_every=500, eval_episodes=2, batch_size=32, seed=4,
                      td_update=td_update)
    return train(env, eval_env, args)


def test_a_whole_picker_run_is_the_same_with_either_update():
    ref, fast = _run("reference"), _run("fused")
    assert (ref.td_update, fast.td_update) == ("reference", "fused")
    assert ref.decisions == fast.decisions and ref.selections == fast.selections
    np.testing.assert_array_equal(np.array(ref.curve_returns), np.array(fast.curve_returns))
    assert ref.losses == fast.losses
    for a, b in zip(ref.qnet.parameters(), fast.qnet.parameters()):
        torch.testing.assert_close(a, b, rtol=fused.RTOL, atol=fused.ATOL)
