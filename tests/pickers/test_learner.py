"""The DQN picker: epsilon schedule, one hand-computed update, real learning, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from picker.pickers.dqn import QNetwork, soft_update, td_update
from picker.pickers.env import PickerEnv, PickerError
from picker.pickers.learner import PickerArgs, epsilon, train
from picker_helpers import LineEnv, constant_policy


def test_epsilon_schedule():
    args = PickerArgs()
    assert epsilon(0, args) == pytest.approx(0.9)
    assert epsilon(1000, args) == pytest.approx(0.05 + 0.85 * math.exp(-1))  # 0.3627
    assert epsilon(10**6, args) == pytest.approx(0.05)


def _linear_qnet(weights: list[float]) -> QNetwork:
    net = QNetwork(obs_dim=1, n_actions=2, hidden=())
    with torch.no_grad():
        net.net[0].weight.copy_(torch.tensor([[weights[0]], [weights[1]]]))
        net.net[0].bias.zero_()
    return net


def _batch():
    # Q(s) = [1*s, 2*s]; target Q'(s) = [0.5*s, 1*s]
    obs = torch.tensor([[1.0], [2.0]])
    action = torch.tensor([[0], [1]])
    reward = torch.tensor([1.0, 0.0])
    next_obs = torch.tensor([[2.0], [1.0]])
    discount = torch.tensor([0.99, 0.0])  # second transition is terminal
    return obs, action, reward, next_obs, discount


def test_update_matches_hand_computed_target():
    qnet, target = _linear_qnet([1.0, 2.0]), _linear_qnet([0.5, 1.0])
    optimizer = torch.optim.SGD(qnet.parameters(), lr=0.1)
    loss = td_update(qnet, target, optimizer, _batch(), grad_clip_value=100.0)
    # targets: 1 + 0.99 * max(1, 2) = 2.98 and 0; errors -1.98 and 4 -> Huber 1.48 and 3.5
    assert float(loss) == pytest.approx((1.48 + 3.5) / 2)
    # dL/dQ = sign(error) / 2 = (-0.5, +0.5); dW = (-0.5 * 1, +0.5 * 2); SGD step 0.1
    assert qnet.net[0].weight.flatten().tolist() == pytest.approx([1.05, 1.9])
    assert qnet.net[0].bias.tolist() == pytest.approx([0.05, -0.05])


def test_update_clips_gradient_values():
    qnet, target = _linear_qnet([1.0, 2.0]), _linear_qnet([0.5, 1.0])
    optimizer = torch.optim.SGD(qnet.parameters(), lr=0.1)
    td_update(qnet, target, optimizer, _batch(), grad_clip_value=0.6)
    assert qnet.net[0].weight.flatten().tolist() == pytest.approx([1.05, 2.0 - 0.06])


def test_qnetwork_forward_is_its_sequential():
    net = QNetwork(obs_dim=3, n_actions=2)
    x = torch.randn(5, 3)
    torch.testing.assert_close(net(x), net.net(x))
    assert list(net.state_dict()) == ["net.0.weight", "net.0.bias", "net.2.weight", "net.2.bias", "net.4.weight", "net.4.bias"]


def test_soft_update():
    qnet, target = _linear_qnet([1.0, 2.0]), _linear_qnet([0.0, 0.0])
    soft_update(list(target.parameters()), list(qnet.parameters()), 0.005)
    assert target.net[0].weight.flatten().tolist() == pytest.approx([0.005, 0.01])


def _picker(values: list[float], term: int = 1, context: bool = False) -> tuple[PickerEnv, PickerEnv]:
    def one() -> PickerEnv:
        base = LineEnv(length=20, context=context)
        return PickerEnv(base, [constant_policy(f"m{i}", v, base) for i, v in enumerate(values)], term)

    return one(), one()


def _greedy_share(result, env: PickerEnv, n_obs: int = 500) -> tuple[np.ndarray, np.ndarray]:
    obs = torch.as_tensor(np.random.default_rng(7).uniform(-1, 1, (n_obs, 2)), dtype=torch.float32)
    with torch.no_grad():
        q = result.qnet(obs)
    return obs.numpy(), q.numpy()


@pytest.mark.slow
def test_picker_learns_to_pick_the_best_member():
    env, eval_env = _picker([-1.0, 1.0, 0.0])
    args = PickerArgs(timesteps=4000, eval_every=2000, eval_episodes=2, seed=0)
    result = train(env, eval_env, args)
    _, q = _greedy_share(result, env)
    assert (q.argmax(1) == 1).mean() > 0.9
    final_eval = [r for r in result.selections if r["phase"] == "eval" and r["step"] == result.env_steps]
    picked = {r["member"]: r["env_steps"] for r in final_eval}
    assert picked["m1"] / sum(picked.values()) > 0.9


@pytest.mark.slow
def test_picker_follows_the_observation_when_members_differ_by_context():
    # reward = action * sign(obs[0]): m0 (-1) is best when obs[0] < 0, m1 (+1) when obs[0] > 0
    env, eval_env = _picker([-1.0, 1.0], context=True)
    result = train(env, eval_env, PickerArgs(timesteps=5000, eval_every=5000, eval_episodes=1, seed=0))
    obs, q = _greedy_share(result, env)
    assert (q.argmax(1) == (obs[:, 0] > 0)).mean() > 0.9


@pytest.mark.slow
def test_picker_is_indifferent_between_identical_members():
    env, eval_env = _picker([0.5, 0.5])
    result = train(env, eval_env, PickerArgs(timesteps=3000, eval_every=3000, eval_episodes=1, seed=0))
    _, q = _greedy_share(result, env)
    # the best/worst gap of the first test is ~2 (rewards +1 vs -1); identical members have ~0
    assert np.abs(q[:, 0] - q[:, 1]).mean() < 0.2


@pytest.mark.parametrize("update,observe", [("paper", "current"), ("smdp", "reset")])
def test_same_seed_same_curve(update, observe):
    runs = []
    for _ in range(2):
        env, eval_env = _picker([-1.0, 1.0], term=3)
        args = PickerArgs(term=3, update=update, observe=observe, timesteps=600, eval_every=300, eval_episodes=2,
                          batch_size=16, seed=3)
        runs.append(train(env, eval_env, args))
    a, b = runs
    assert a.curve_steps == b.curve_steps == [300, 600]
    np.testing.assert_array_equal(np.array(a.curve_returns), np.array(b.curve_returns))
    assert a.selections == b.selections
    for pa, pb in zip(a.qnet.parameters(), b.qnet.parameters()):
        torch.testing.assert_close(pa, pb, rtol=0, atol=0)


def test_budget_counts_env_steps_and_decisions():
    env, eval_env = _picker([-1.0, 1.0], term=6)
    result = train(env, eval_env, PickerArgs(term=6, timesteps=100, eval_every=1000, eval_episodes=1, batch_size=8))
    assert result.env_steps == 100  # 20-step episodes in terms of 6, 6, 6, 2 -> 5 episodes
    assert result.decisions == 5 * 4
    train_rows = [r for r in result.selections if r["phase"] == "train"]
    assert sum(r["env_steps"] for r in train_rows) == 100
    assert sum(r["decisions"] for r in train_rows) == 20


@pytest.mark.parametrize("field,value,match", [("term", 0, "picking term 0"), ("update", "sarsa", "update 'sarsa'"),
                                               ("observe", "past", "observe 'past'"), ("timesteps", 0, "timesteps"),
                                               ("td_update", "jit", "td_update 'jit' unknown; accepted: auto, fused, reference")])
def test_bad_args(field, value, match):
    with pytest.raises(PickerError, match=match):
        PickerArgs(**{field: value}).check()


def test_train_rejects_term_mismatch():
    env, eval_env = _picker([-1.0, 1.0], term=3)
    with pytest.raises(PickerError, match="differ from args.term"):
        train(env, eval_env, PickerArgs(term=1))


def test_observe_reset_feeds_the_episodes_first_observation():
    from picker.pickers.learner import evaluate

    env, _ = _picker([-1.0, 1.0], term=5)
    seen: list[np.ndarray] = []

    def choose(obs: np.ndarray) -> int:
        seen.append(obs.copy())
        return 0

    evaluate(env, choose, episodes=2, seed=11, observe="reset")
    assert len(seen) == 8  # 20-step episodes, 4 decisions each
    first = env.reset(seed=11)[0]
    for obs in seen[:4]:
        np.testing.assert_array_equal(obs, first)
    for obs in seen[5:]:
        np.testing.assert_array_equal(obs, seen[4])  # the second episode's first observation
    assert not np.array_equal(seen[4], first)
    seen.clear()
    evaluate(env, choose, episodes=1, seed=11, observe="current")
    assert not np.array_equal(seen[1], seen[0])


def test_evaluation_records_each_episodes_selections():
    """final.json's episode_selections: per episode and member env steps, summing to the episode and the totals."""
    from picker.pickers.learner import evaluate
    from picker.pickers.train import final_record

    env, _ = _picker([-1.0, 1.0], term=3)
    picks = iter([0, 1, 1, 0, 0, 0, 0] + [1] * 7)  # episode 0: 7 decisions (20 steps, k=3), then all member 1

    ev = evaluate(env, lambda obs: next(picks), episodes=2, seed=3)
    assert ev.episode_env_steps.shape == (2, 2)
    np.testing.assert_array_equal(ev.episode_env_steps.sum(axis=1), ev.lengths)
    np.testing.assert_array_equal(ev.episode_env_steps.sum(axis=0), ev.env_steps)
    np.testing.assert_array_equal(ev.episode_env_steps, [[14, 6], [0, 20]])  # steps 3+3 and the last 2 of 20
    record = final_record(ev, env.names, 3)
    assert record["episode_selections"] == [{"m0": 14, "m1": 6}, {"m0": 0, "m1": 20}]


def test_diverging_learning_rate_fails_the_picker_run():
    from picker.io import Divergence

    env, eval_env = _picker([-1.0, 1.0], term=1)
    args = PickerArgs(timesteps=2000, eval_every=1000, eval_episodes=1, seed=0, learning_rate=1e38, batch_size=16)
    with pytest.raises(Divergence, match=r"diverged: the TD loss is (nan|inf) at training env step \d+") as exc:
        train(env, eval_env, args)
    assert 16 <= exc.value.step < 2000


CHOOSER_SCRIPT = r"""
import sys
sys.path.insert(0, "tests/pickers")
from picker.reproducibility import activate
assert activate()
import numpy as np, torch
from picker import blas
from picker.pickers import learner
from picker.pickers.env import PickerEnv
from picker_helpers import LineEnv, constant_policy
assert blas.installed()
torch.set_num_threads(1)
original, calls = learner.greedy_chooser, [0]


def both(qnet, fast=None):  # each greedy choice by the numpy path and the torch path, compared
    new, old = original(qnet, fast=True), original(qnet, fast=False)

    def choose(obs):
        a, q = new(obs), new.q_values.copy()
        b = old(obs)
        assert a == b and np.array_equal(q.view(np.uint32), old.q_values.view(np.uint32)), (a, b, q, old.q_values)
        calls[0] += 1
        return a

    choose.q_values = new.q_values
    return choose


def run(td_update, fast=True):
    members = [constant_policy(f"m{i}", v, LineEnv(context=True)) for i, v in enumerate([-1.0, 1.0, 0.5])]
    for m in members:
        m.fast_path = fast
    env, eval_env = (PickerEnv(LineEnv(context=True), members, 1) for _ in range(2))
    args = learner.PickerArgs(timesteps=800, eval_every=400, eval_episodes=2, batch_size=16, seed=1, eps_decay=50.0,
                              td_update=td_update)
    return learner.train(env, eval_env, args)


learner.greedy_chooser = both
for td_update in ("fused", "reference"):
    run(td_update)
assert calls[0] > 1000, calls
learner.greedy_chooser = original
results = {}
for fast in (False, True):  # the whole run on the old paths and on the new: the same bits
    learner.FAST_CHOOSER = fast
    r = run("fused", fast)
    results[fast] = (np.array(r.curve_returns), np.array(r.losses), r.selections,
                     torch.cat([p.detach().reshape(-1) for p in r.qnet.parameters()]).numpy())
(ra, la, sa, pa), (rb, lb, sb, pb) = results[False], results[True]
assert np.array_equal(ra, rb) and np.array_equal(la, lb) and sa == sb
assert np.array_equal(pa.view(np.uint32), pb.view(np.uint32))
print("chooser ok", calls[0])
"""


@pytest.mark.slow
def test_the_choosers_numpy_path_gives_the_torch_paths_bits_along_training():
    """In the avx2 class greedy_chooser computes its layers by numpy on views of the parameters; along short k=1
    trainings (fused and reference update: the views must follow in-place updates and the fused update's flat
    buffers) every greedy choice and its Q-values equal the torch path's, and a whole run on the old paths
    (FAST_CHOOSER False, members' fast_path False) gives the new run's curve, losses, selections and parameters."""
    import subprocess
    import sys
    from pathlib import Path

    from picker.reproducibility import AVX2_ENV, unpinned_environment

    done = subprocess.run([sys.executable, "-c", CHOOSER_SCRIPT], env=unpinned_environment() | AVX2_ENV,
                          cwd=Path(__file__).resolve().parents[2], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "chooser ok" in done.stdout, done.stdout[-2000:] + done.stderr[-3000:]
