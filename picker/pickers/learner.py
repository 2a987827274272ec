"""The picker's learner: a DQN whose actions are sub-policies, as the paper's original code.

Read top to bottom (CleanRL style): arguments, the epsilon schedule, the greedy evaluation, and the
training loop. The Q-network, the replay memory and one TD update it is built from are in
picker/pickers/dqn.py, beneath both this loop and the fused form of the update (picker/pickers/fused.py).

Every hyperparameter default is the original code's (``../shared/paper/NOTES.md``): Q-network
MLP 128-128 ReLU; AdamW lr 1e-4 with amsgrad; replay memory 10,000; batch 128; gamma 0.99;
Huber loss; gradient *value* clipping at 100; soft target update tau 0.005 after every decision;
epsilon 0.9 -> 0.05 exponentially with decay 1000 counted in decisions.

Variants:

* ``update="paper"``: one transition per decision, reward = undiscounted sum of the k env
  rewards, bootstrap discount gamma (per decision, whatever k is), as the original code.
* ``update="smdp"``: the options-framework (semi-MDP) update: reward = sum of gamma^i r_i
  inside the term, bootstrap discount gamma^steps.
* ``observe="current"``: the Q-network sees the observation at each decision (correct).
* ``observe="reset"``: it sees only the episode's first observation (the original code's
  defect, reproduced so its effect can be measured): both the stored state and next state
  of every transition are the episode's first observation.

Both variants bootstrap through time-limit truncations and not through terminations
(gymnasium's ``terminated``/``truncated`` split; gym 0.21 code could not tell them apart).
Budgets are in environment steps: training stops at the first decision boundary at or after
``timesteps`` env steps, so a picker with term k makes about ``timesteps / k`` decisions.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch

from picker import blas
from picker.pickers.dqn import QNetwork, ReplayMemory
from picker.pickers.env import PickerEnv, PickerError
from picker.pickers.fused import make_update
from picker.io import Divergence
from picker.schema import schema_default

UPDATES = ("paper", "smdp")
OBSERVES = ("current", "reset")
#: how the TD update is computed (same maths): see picker/pickers/fused.py
TD_UPDATES = ("auto", "fused", "reference")


@dataclass
class PickerArgs:
    """Arguments of one picker run; defaults are the original code's."""

    term: int = 1
    """picking term k: environment steps each decision holds its sub-policy"""
    update: str = schema_default("picker.variants.*.update")
    """``paper`` (undiscounted sum, gamma per decision) or ``smdp`` (discounted sum, gamma^k)"""
    observe: str = schema_default("picker.variants.*.observe")
    """``current`` (Q-network sees the current observation) or ``reset`` (the episode's first, the original defect)"""
    timesteps: int = 20_000
    """training length in environment steps"""
    eval_every: int = 5_000
    """environment steps of training between greedy curve evaluations"""
    curve: bool = True
    """greedy curve evaluations during training; False: none (the training selection counts are still recorded)"""
    eval_episodes: int = schema_default("evaluation.episodes")
    """greedy episodes per curve point"""
    eval_seed: int = schema_default("evaluation.seed")
    """reset seed of each curve evaluation's first episode (every point sees the same episodes)"""
    seed: int = 0
    """run seed: Q-network init, exploration, replay sampling, training env resets"""
    learning_rate: float = 1e-4
    """AdamW learning rate (amsgrad)"""
    buffer_size: int = 10_000
    """replay memory capacity, in transitions (decisions)"""
    batch_size: int = 128
    """transitions per TD update; updates start once the memory holds this many"""
    gamma: float = 0.99
    """discount per decision (paper) or per environment step (smdp)"""
    tau: float = 0.005
    """soft target update rate, applied after every decision"""
    eps_start: float = 0.9
    """exploration probability at decision 0"""
    eps_end: float = 0.05
    """asymptotic exploration probability"""
    eps_decay: float = 1000.0
    """e-folding length of the exploration decay, in decisions"""
    grad_clip_value: float = 100.0
    """gradients are clipped elementwise to [-value, value] (clip_grad_value_)"""
    hidden: tuple[int, ...] = (128, 128)
    """Q-network hidden layer widths"""
    threads: int = 1
    """torch intra-op threads"""
    td_update: str = "auto"
    """``reference`` (autograd + torch.optim, picker/pickers/dqn.py), ``fused`` (the same kernels by hand, picker/pickers/fused.py) or ``auto`` (fused if its self-check against the reference passes on this torch)"""

    def check(self) -> "PickerArgs":
        """Raise :class:`PickerError` naming the first unusable value."""
        if not isinstance(self.term, int) or isinstance(self.term, bool) or self.term < 1:
            raise PickerError(f"picking term {self.term!r} is invalid; it must be an integer >= 1")
        if self.update not in UPDATES:
            raise PickerError(f"update {self.update!r} unknown; accepted: {', '.join(UPDATES)}")
        if self.observe not in OBSERVES:
            raise PickerError(f"observe {self.observe!r} unknown; accepted: {', '.join(OBSERVES)}")
        if self.td_update not in TD_UPDATES:
            raise PickerError(f"td_update {self.td_update!r} unknown; accepted: {', '.join(TD_UPDATES)}")
        for name in ("timesteps", "eval_every", "eval_episodes", "buffer_size", "batch_size", "threads"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise PickerError(f"{name} = {value!r}; it must be a positive integer")
        if self.batch_size > self.buffer_size:
            raise PickerError(f"batch_size {self.batch_size} exceeds buffer_size {self.buffer_size}")
        if not 0.0 <= self.gamma <= 1.0 or not 0.0 < self.tau <= 1.0:
            raise PickerError(f"gamma {self.gamma!r} must be in [0, 1] and tau {self.tau!r} in (0, 1]")
        return self


def epsilon(decisions: int, args: PickerArgs) -> float:
    """Exploration probability before decision number ``decisions`` (0-based): end + (start-end) exp(-d/decay)."""
    return args.eps_end + (args.eps_start - args.eps_end) * math.exp(-decisions / args.eps_decay)


FAST_CHOOSER = True  # whether greedy_chooser takes its numpy path in the avx2 class (bench/ measures both)

def greedy_chooser(qnet: QNetwork, fast: bool | None = None) -> Callable[[np.ndarray], int]:
    """argmax_a Q(obs, a) for one observation (ties go to the lowest index, as torch.argmax).

    The forward is ``qnet.forward``'s kernels (``F.linear`` is ``addmm`` for a 2-D input) into
    preallocated buffers, fed and read through numpy views: a third of the torch calls per decision.
    Parameters are read at every call, so the chooser follows the training (and a fused update's flat buffers).
    In the avx2 class (:mod:`picker.blas` installed) with ``fast`` (default :data:`FAST_CHOOSER`), a layer is the
    patched ``addmm``'s numpy calls on views of the parameters (renewed if their storage moves) and torch's ``relu_``.
    """
    linears = qnet._linears
    obs_row = torch.empty(1, linears[0].in_features)
    obs_view = obs_row.numpy()[0]
    outs = [torch.empty(1, layer.out_features) for layer in linears]
    q_view = outs[-1].numpy()[0]
    fast = FAST_CHOOSER if fast is None else fast
    layers = [(layer._parameters, out, out.numpy(), out is not outs[-1]) for layer, out in zip(linears, outs)]
    inputs = [obs_row.numpy()] + [out.numpy() for out in outs[:-1]]
    views: dict[tuple[int, ...], list[tuple[np.ndarray, np.ndarray]]] = {}  # data pointers -> (weight^T, bias)

    def numpy_views() -> list[tuple[np.ndarray, np.ndarray]]:
        params = [(p["weight"], p["bias"]) for p, _, _, _ in layers]
        key = tuple(t.data_ptr() for pair in params for t in pair)
        if key not in views:
            views.clear()
            views[key] = [(w.detach().numpy().T, b.detach().numpy()) for w, b in params]
        return views[key]

    def choose(obs: np.ndarray) -> int:
        obs_view[:] = obs
        if fast and blas.installed():
            for x, (weight_t, bias), (_, out, out_view, hidden) in zip(inputs, numpy_views(), layers):
                np.matmul(x, weight_t, out=out_view)
                out_view += bias
                if hidden:
                    out.relu_()
            return int(q_view.argmax())
        with torch.no_grad():
            x = obs_row
            for layer, out in zip(linears, outs):
                x = torch.addmm(layer.bias, x, layer.weight.t(), out=out)
                if out is not outs[-1]:
                    x.relu_()
        return int(q_view.argmax())

    choose.q_values = q_view  # the Q-values of the last call (read by a traced evaluation)
    return choose


@dataclass
class Evaluation:
    """Episodes of one evaluation. ``returns``/``lengths``: (episodes,); counts: (n_members,);
    ``episode_env_steps``: (episodes, n_members), each episode's env steps per member (rows sum to ``lengths``)."""

    returns: np.ndarray
    lengths: np.ndarray
    decisions: np.ndarray
    env_steps: np.ndarray
    episode_env_steps: np.ndarray | None = None
    #: (episodes,) share of each episode's env steps whose member was its condition's (members[i] for
    #: condition i); None unless the env reports conditions (a switching wrapper)
    condition_match: np.ndarray | None = None
    #: the per-step record of the first ``trace_episodes`` episodes (:func:`evaluate`), else None
    trace: dict[str, np.ndarray] | None = None


def evaluate(env: PickerEnv, choose: Callable[[np.ndarray], int], episodes: int, seed: int,
             observe: str = "current", trace_episodes: int = 0) -> Evaluation:
    """Run ``episodes`` episodes choosing with ``choose(obs)``; the first reset uses ``seed``, later ones none.

    ``observe="reset"`` feeds ``choose`` the episode's first observation at every decision. The first
    ``trace_episodes`` episodes are recorded step by step in ``Evaluation.trace`` (:data:`TRACE_ARRAYS`): the
    acting member and reward of every env step, the condition it ran under, where each decision began, and the
    chooser's Q-values at each decision (``choose.q_values`` if it has them, else NaN). Recording changes nothing
    the episodes compute.
    """
    returns = np.zeros(episodes, dtype=np.float64)
    lengths = np.zeros(episodes, dtype=np.int64)
    decisions = np.zeros(len(env.members), dtype=np.int64)
    per_episode = np.zeros((episodes, len(env.members)), dtype=np.int64)
    match = np.full(episodes, np.nan)
    q_source = getattr(choose, "q_values", None)
    resets_before = getattr(env, "resets", 0)
    steps_log: list[tuple[int, int, float, int, bool]] = []  # episode, member, reward, condition, decision start
    decisions_log: list[tuple[int, int, np.ndarray]] = []  # episode, env step it began at, Q-values
    env.reset_counts()
    for episode in range(episodes):
        traced = episode < trace_episodes
        obs, _ = env.reset(seed=seed if episode == 0 else None)
        first = obs
        done = False
        matched, conditioned = env.matched_steps, env.condition_steps
        while not done:
            action = choose(first if observe == "reset" else obs)
            decisions[action] += 1
            if traced:
                q = np.full(len(env.members), np.nan) if q_source is None else np.array(q_source, dtype=np.float64)
                decisions_log.append((episode, int(lengths[episode]), q))
                env.step_log = []
            obs, reward, terminated, truncated, info = env.step(action)
            if traced:
                steps_log += [(episode, action, r, c, i == 0) for i, (r, c) in enumerate(env.step_log)]
                env.step_log = None
            returns[episode] += reward
            lengths[episode] += info["steps"]
            per_episode[episode, action] += info["steps"]
            done = terminated or truncated
        if env.condition_steps > conditioned:
            match[episode] = (env.matched_steps - matched) / (env.condition_steps - conditioned)
    trace = None
    if trace_episodes > 0:
        n = len(env.members)
        trace = {
            "step_episode": np.array([s[0] for s in steps_log], dtype=np.int64),
            "step_member": np.array([s[1] for s in steps_log], dtype=np.int64),
            "step_reward": np.array([s[2] for s in steps_log], dtype=np.float64),
            "step_condition": np.array([s[3] for s in steps_log], dtype=np.int64),
            "step_decision": np.array([s[4] for s in steps_log], dtype=bool),
            "decision_episode": np.array([d[0] for d in decisions_log], dtype=np.int64),
            "decision_step": np.array([d[1] for d in decisions_log], dtype=np.int64),
            "decision_q": np.array([d[2] for d in decisions_log], dtype=np.float64).reshape(-1, n),
            # 1 if the env had been reset before this evaluation (a replay warms a fresh env up likewise), else 0
            "env_reset_before": np.int64(resets_before > 0),
        }
    return Evaluation(returns, lengths, decisions, env.reset_counts(), per_episode,
                      None if np.isnan(match).all() else match, trace)


#: the arrays of a traced evaluation (``trace.npz``; docs/results-layout.md), beside ``members``, ``seed``, ``term``
TRACE_ARRAYS = ("step_episode", "step_member", "step_reward", "step_condition", "step_decision",
                "decision_episode", "decision_step", "decision_q", "env_reset_before")


def replay_env_warm_up(env: Any, resets_before: int, seed: int) -> None:
    """Bring a fresh env to the state an evaluation started from: a throwaway reset if the recorded env had been
    reset before (a bullet env's first reset differs from its later ones; after one, every reset of a seed is
    the same whatever happened in between)."""
    if resets_before > 0:
        env.reset(seed=seed)


@dataclass
class TrainResult:
    """What one picker run produced.

    ``curve_*``: one entry per curve evaluation (``curve_returns`` (n_eval, episodes));
    ``selections``: rows ``{phase, step, member, decisions, env_steps}`` (see docs/results-layout.md).
    """

    qnet: QNetwork
    curve_steps: list[int] = field(default_factory=list)
    curve_decisions: list[int] = field(default_factory=list)
    curve_returns: list[np.ndarray] = field(default_factory=list)
    curve_lengths: list[np.ndarray] = field(default_factory=list)
    selections: list[dict[str, Any]] = field(default_factory=list)
    env_steps: int = 0
    decisions: int = 0
    train_seconds: float = 0.0
    eval_seconds: float = 0.0
    losses: list[float] = field(default_factory=list)
    td_update: str = ""
    """the TD update that ran: ``fused`` or ``reference`` (what ``auto`` resolved to)"""


def _selection_rows(phase: str, step: int, names: list[str], decisions: np.ndarray, env_steps: np.ndarray) -> list[dict[str, Any]]:
    return [{"phase": phase, "step": step, "member": name, "decisions": int(d), "env_steps": int(s)}
            for name, d, s in zip(names, decisions, env_steps)]


def train(env: PickerEnv, eval_env: PickerEnv, args: PickerArgs,
          log: Callable[[str], None] = lambda message: None,
          clock: Callable[[], float] = time.perf_counter) -> TrainResult:
    """Train a picker on ``env`` (a :class:`PickerEnv` with ``term == args.term``), evaluating on ``eval_env``.

    ``clock`` times training and evaluations separately (``time.process_time`` in bench/ on a shared machine).
    """
    args.check()
    if env.term != args.term or eval_env.term != args.term:
        raise PickerError(f"PickerEnv terms {env.term}/{eval_env.term} differ from args.term {args.term}")

    # ---- seeding ----
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)

    # ---- networks, optimiser, memory ----
    obs_dim = int(np.prod(env.observation_space.shape))
    n_actions = int(env.action_space.n)
    qnet = QNetwork(obs_dim, n_actions, args.hidden)
    target = QNetwork(obs_dim, n_actions, args.hidden)
    target.load_state_dict(qnet.state_dict())
    memory = ReplayMemory(args.buffer_size, obs_dim)
    # the TD update and soft update: dqn.py's td_update/soft_update (reference) or their fused form (fused.py)
    update = make_update(args.td_update, qnet, target, memory, args.batch_size, args.learning_rate,
                         args.grad_clip_value, args.tau)
    choose = greedy_chooser(qnet)
    result = TrainResult(qnet=qnet, td_update=update.kind)
    decision_counts = np.zeros(n_actions, dtype=np.int64)
    env.reset_counts()

    def run_evaluation() -> None:
        started = clock()
        ev = evaluate(eval_env, choose, args.eval_episodes, args.eval_seed, args.observe)
        if not np.all(np.isfinite(ev.returns)):
            raise Divergence("a greedy evaluation return", env_steps, ev.returns[~np.isfinite(ev.returns)][0])
        result.eval_seconds += clock() - started
        result.curve_steps.append(env_steps)
        result.curve_decisions.append(decisions)
        result.curve_returns.append(ev.returns)
        result.curve_lengths.append(ev.lengths)
        result.selections += _selection_rows("train", env_steps, env.names, decision_counts, env.counts)
        result.selections += _selection_rows("eval", env_steps, env.names, ev.decisions, ev.env_steps)
        log(f"step {env_steps:>8d}  decisions {decisions:>7d}  eps {epsilon(decisions, args):.3f}  "
            f"eval {ev.returns.mean():9.2f} +- {ev.returns.std():7.2f}  "
            f"selections {dict(zip(env.names, ev.env_steps.tolist()))}")

    # ---- training loop: one decision = one transition = one TD update + one soft update ----
    started = clock()
    obs, _ = env.reset(seed=args.seed)
    q_obs = obs  # what the Q-network sees: the current obs, or the episode's first (observe="reset")
    env_steps = decisions = 0
    next_eval = args.eval_every
    while env_steps < args.timesteps:
        if rng.random() < epsilon(decisions, args):
            action = int(rng.integers(n_actions))
        else:
            action = choose(q_obs)
        next_obs, reward, terminated, truncated, info = env.step(action)
        decisions += 1
        decision_counts[action] += 1
        env_steps += info["steps"]
        if not math.isfinite(reward):
            raise Divergence("the reward of a decision", env_steps, reward)

        if args.update == "paper":
            stored_reward, discount = reward, args.gamma
        else:
            stored_reward, discount = info["discounted_reward"], args.gamma ** info["steps"]
        next_q_obs = next_obs if args.observe == "current" else q_obs
        memory.add(q_obs, action, stored_reward, next_q_obs, 0.0 if terminated else discount)

        if len(memory) >= args.batch_size:
            update.update(rng)
            if not update.finite():
                raise Divergence("the TD loss", env_steps, update.loss())
            if decisions % 1000 == 0:
                result.losses.append(update.loss())
        update.soft_update()

        if terminated or truncated:
            obs, _ = env.reset()
            q_obs = obs
        else:
            obs, q_obs = next_obs, next_q_obs

        if args.curve and env_steps >= next_eval:
            while next_eval <= env_steps:
                next_eval += args.eval_every
            run_evaluation()
    if not args.curve:
        result.selections += _selection_rows("train", env_steps, env.names, decision_counts, env.counts)
    elif not result.curve_steps or result.curve_steps[-1] != env_steps:
        run_evaluation()  # the curve always ends at the last training step, with its train block
    result.env_steps, result.decisions = env_steps, decisions
    result.train_seconds = clock() - started - result.eval_seconds
    return result


def args_dict(args: PickerArgs) -> dict[str, Any]:
    """The arguments as plain JSON-able values (for summary.json)."""
    out = asdict(args)
    out["hidden"] = list(args.hidden)
    return out
