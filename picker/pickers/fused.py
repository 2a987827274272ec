"""The picker's TD update by hand: the same maths and the same kernels as :func:`picker.pickers.dqn.td_update`.

The reference update (``dqn.td_update`` + ``dqn.soft_update``) spends most of its ~1.2 ms in
overhead, not arithmetic: one TD update of the 128-128 Q-network on a batch of 128 is ~20 MFLOP,
~0.15 ms of matrix products on one core. The rest is autograd's graph, ``Optimizer.step``'s Python,
a per-parameter loop in every ``foreach`` call on CPU, and fresh memory for every intermediate.
:class:`FusedUpdate` removes those and keeps the arithmetic:

* **the backward pass written out**, calling the kernels autograd would call for the graph
  ``addmm -> relu -> ... -> gather -> smooth_l1_loss(mean)``, in the same layouts (``dW = dZ^T X``,
  ``dX = dZ W``, ``db = dZ.sum(0)``, ``threshold_backward`` for ReLU, ``clamp(x, -1, 1) / B`` for
  the Huber loss with beta 1, which is ``smooth_l1_loss_backward``'s formula);
* **one flat buffer** each for the parameters, the target parameters, the gradients and AdamW's
  three moment buffers (the Q-networks' parameters become views into them), so value clipping,
  AdamW (amsgrad, torch's fused CPU kernel) and the soft target update are one kernel call each;
* **preallocated workspaces** for the batch and every activation (``out=`` everywhere).

On torch 2.13 (this project's pin) the result is bitwise identical to the reference, update after
update; ``tests/pickers/test_fused.py`` checks that within a stated tolerance over 256 updates, and
:func:`self_check` runs the same comparison when a picker asks for ``td_update="auto"``.
"""

from __future__ import annotations

import functools

import numpy as np
import torch
import torch.nn.functional as F

from picker import blas
from picker.pickers.dqn import QNetwork, ReplayMemory, make_optimizer, soft_update, td_update


#: Tolerance of the fused/reference comparison (parameters and losses): exact on the pinned torch;
#: this allows a BLAS that orders its sums differently and catches any change of maths by orders of magnitude.
RTOL, ATOL = 1e-5, 1e-6

_aten = torch.ops.aten


def has_fused_adamw() -> bool:
    """Whether this torch has the fused CPU AdamW kernel (torch >= 2.4)."""
    return hasattr(torch, "_fused_adamw_")


def _flatten(params: list[torch.nn.Parameter]) -> torch.Tensor:
    """Copy ``params`` into one contiguous float32 buffer and make each parameter a view of its slice."""
    flat = torch.empty(sum(p.numel() for p in params), dtype=torch.float32)
    offset = 0
    for p in params:
        n = p.numel()
        flat[offset:offset + n].copy_(p.detach().reshape(-1))
        p.data = flat[offset:offset + n].view_as(p)
        offset += n
    return flat


def _views(flat: torch.Tensor, like: list[torch.Tensor]) -> list[torch.Tensor]:
    out, offset = [], 0
    for p in like:
        out.append(flat[offset:offset + p.numel()].view_as(p))
        offset += p.numel()
    return out


class FusedUpdate:
    """DQN updates of ``qnet`` from ``memory``, with ``target`` tracking it: the learner's update, fused.

    Args:
        qnet, target: the online and target Q-networks (``QNetwork``); their parameters are moved
            into flat buffers, in place, so every other user (the greedy chooser, ``state_dict``)
            sees the updated values.
        memory: the replay memory batches are drawn from.
        batch_size, learning_rate, grad_clip_value, tau: as :class:`~picker.pickers.learner.PickerArgs`.

    AdamW's other settings are torch's defaults, as :func:`~picker.pickers.dqn.make_optimizer`'s
    (betas 0.9/0.999, eps 1e-8, weight decay 0.01), read from a throwaway optimizer so they cannot drift.
    """

    kind = "fused"

    def __init__(self, qnet: QNetwork, target: QNetwork, memory: ReplayMemory, batch_size: int,
                 learning_rate: float, grad_clip_value: float, tau: float) -> None:
        if not has_fused_adamw():
            raise RuntimeError(f"torch {torch.__version__} has no fused CPU AdamW (torch >= 2.4 has); "
                               "use td_update='reference'")
        probe = torch.nn.Module()  # a parameter without an init, so the global torch RNG is left alone
        probe.weight = torch.nn.Parameter(torch.zeros(1))
        group = make_optimizer(probe, learning_rate).param_groups[0]
        self._adamw = dict(amsgrad=True, lr=group["lr"], beta1=group["betas"][0], beta2=group["betas"][1],
                           weight_decay=group["weight_decay"], eps=group["eps"], maximize=False,
                           grad_scale=None, found_inf=None)
        params, target_params = list(qnet.parameters()), list(target.parameters())
        self.flat, self.target_flat = _flatten(params), _flatten(target_params)
        self.grad_flat = torch.zeros_like(self.flat)
        self._moments = [torch.zeros_like(self.flat) for _ in range(3)]  # exp_avg, exp_avg_sq, max_exp_avg_sq
        self._step = torch.zeros((), dtype=torch.float32)
        self.weights, self.biases = params[0::2], params[1::2]
        self._weights_t = [w.t() for w in self.weights]
        self._target_weights_t = [w.t() for w in target_params[0::2]]
        self._target_biases = target_params[1::2]
        grads = _views(self.grad_flat, params)
        self._weight_grads, self._bias_grads = grads[0::2], grads[1::2]
        self.memory, self.batch_size, self.clip, self.tau = memory, batch_size, grad_clip_value, tau
        self._norm = 1.0 / batch_size
        widths = [w.shape[0] for w in self.weights]
        self._target_acts = [torch.empty(batch_size, w) for w in widths]
        self._acts = [torch.empty(batch_size, w) for w in widths]
        self._grads_out = [torch.empty(batch_size, w) for w in widths]
        d = memory.obs_dim
        self._batch = torch.empty(batch_size, memory.rows.shape[1])
        self._obs, self._next_obs = self._batch[:, :d], self._batch[:, d:2 * d]
        self._action_float = self._batch[:, 2 * d:2 * d + 1]
        self._reward, self._discount = self._batch[:, 2 * d + 1], self._batch[:, 2 * d + 2]
        self._action = torch.empty(batch_size, 1, dtype=torch.int64)
        self._error = torch.empty(batch_size)  # Q(s, a) - TD target of the last batch
        self._error_np = self._error.numpy()
        # the avx2 class (picker/blas.py): the products by numpy's BLAS, on numpy views of these same buffers made
        # once (the patched torch.addmm/mm would convert every operand at every call: ~10% of an update)
        self._numpy = blas.installed()
        self._np_target_pass = self._np_online_pass = None
        if self._numpy:
            def views(tensors: list[torch.Tensor]) -> list[np.ndarray]:
                return [t.detach().numpy() for t in tensors]

            # (input, outs, weights_t, biases) of each forward pass, and the backward pass's operands
            self._np_target_pass = (self._next_obs.numpy(), views(self._target_acts), views(self._target_weights_t),
                                    views(self._target_biases))
            self._np_online_pass = (self._obs.numpy(), views(self._acts), views(self._weights_t), views(self.biases))
            self._np_w, self._np_grads_out = views(self.weights), views(self._grads_out)
            self._np_weight_grads = views(self._weight_grads)

    def _sample(self, rng: np.random.Generator) -> None:
        # the same draw as ReplayMemory.sample, so both updates see the same batches from the same rng
        index = torch.from_numpy(rng.integers(0, self.memory.size, size=self.batch_size))
        torch.index_select(self.memory.rows, 0, index, out=self._batch)
        self._action.copy_(self._action_float)

    def _forward(self, x: torch.Tensor, outs: list[torch.Tensor], weights_t: list[torch.Tensor],
                 biases: list[torch.Tensor], numpy: tuple | None) -> torch.Tensor:
        """The Q-network's layers on ``x`` into ``outs`` (ReLU between): torch's addmm, or numpy's product on the
        prepared views ``numpy`` = (input, outs, weights_t, biases) in the avx2 class."""
        last = len(outs) - 1
        for i, out in enumerate(outs):
            if numpy is None:
                torch.addmm(biases[i], x, weights_t[i], out=out)
            else:
                np.matmul(numpy[0] if i == 0 else numpy[1][i - 1], numpy[2][i], out=numpy[1][i])
                numpy[1][i] += numpy[3][i]
            x = out.relu_() if i < last else out
        return x

    @torch.no_grad()
    def update(self, rng: np.random.Generator) -> None:
        """One TD update on a batch drawn with ``rng`` (its loss: :meth:`loss`)."""
        self._sample(rng)
        last = len(self.weights) - 1
        numpy = self._numpy
        x = self._forward(self._next_obs, self._target_acts, self._target_weights_t, self._target_biases,
                          self._np_target_pass)
        td_target = torch.amax(x, dim=1).mul_(self._discount).add_(self._reward)
        x = self._forward(self._obs, self._acts, self._weights_t, self.biases, self._np_online_pass)
        error = torch.gather(x, 1, self._action, out=self._error.unsqueeze(1)).squeeze_(1).sub_(td_target)
        # d(mean Huber)/d(error) with beta 1: smooth_l1_loss_backward's formula
        grad = self._grads_out[last].zero_().scatter_add_(1, self._action,
                                                         error.clamp(-1.0, 1.0).mul_(self._norm).unsqueeze_(1))
        for i in range(last, -1, -1):  # grad is self._grads_out[i] here
            layer_input = self._obs if i == 0 else self._acts[i - 1]
            if numpy:
                obs, acts = self._np_online_pass[:2]
                np.matmul(self._np_grads_out[i].T, obs if i == 0 else acts[i - 1], out=self._np_weight_grads[i])
            else:
                torch.mm(grad.t(), layer_input, out=self._weight_grads[i])
            torch.sum(grad, 0, out=self._bias_grads[i])
            if i > 0:
                below = self._grads_out[i - 1]
                if numpy:
                    np.matmul(self._np_grads_out[i], self._np_w[i], out=self._np_grads_out[i - 1])
                else:
                    torch.mm(grad, self.weights[i], out=below)
                grad = _aten.threshold_backward.grad_input(below, self._acts[i - 1], 0.0, grad_input=below)
        self.grad_flat.clamp_(-self.clip, self.clip)
        self._step.add_(1)
        torch._fused_adamw_([self.flat], [self.grad_flat], *[[m] for m in self._moments], [self._step], **self._adamw)

    def finite(self) -> bool:
        """Whether the last batch's loss is finite (every TD error is; numpy, ~100x cheaper than a torch op here)."""
        return bool(np.isfinite(self._error_np).all())

    @torch.no_grad()
    def loss(self) -> float:
        """The last batch's Huber loss, as the reference computes it (smooth_l1_loss of the errors against 0)."""
        return float(F.smooth_l1_loss(self._error, torch.zeros_like(self._error)))

    @torch.no_grad()
    def soft_update(self) -> None:
        """theta_target <- tau * theta + (1 - tau) * theta_target: one kernel over the flat buffers."""
        self.target_flat.lerp_(self.flat, self.tau)


class ReferenceUpdate:
    """The same interface over the reference maths: ``ReplayMemory.sample`` + ``td_update`` + ``soft_update``."""

    kind = "reference"

    def __init__(self, qnet: QNetwork, target: QNetwork, memory: ReplayMemory, batch_size: int,
                 learning_rate: float, grad_clip_value: float, tau: float) -> None:
        self.qnet, self.target, self.memory = qnet, target, memory
        self.optimizer = make_optimizer(qnet, learning_rate)
        self.batch_size, self.clip, self.tau = batch_size, grad_clip_value, tau
        self._params, self._target_params = list(qnet.parameters()), list(target.parameters())

    def update(self, rng: np.random.Generator) -> None:
        self._loss = td_update(self.qnet, self.target, self.optimizer, self.memory.sample(self.batch_size, rng), self.clip)

    def finite(self) -> bool:
        return bool(torch.isfinite(self._loss))

    def loss(self) -> float:
        return float(self._loss)

    def soft_update(self) -> None:
        soft_update(self._target_params, self._params, self.tau)


def make_update(kind: str, qnet: QNetwork, target: QNetwork, memory: ReplayMemory, batch_size: int,
                learning_rate: float, grad_clip_value: float, tau: float) -> FusedUpdate | ReferenceUpdate:
    """The update ``kind`` names (``fused``, ``reference``, or ``auto``: fused if :func:`self_check` passes)."""
    if kind == "auto":
        kind = "fused" if self_check() else "reference"
    cls = {"fused": FusedUpdate, "reference": ReferenceUpdate}[kind]
    return cls(qnet, target, memory, batch_size, learning_rate, grad_clip_value, tau)


def random_memory(capacity: int, obs_dim: int, n_actions: int, seed: int) -> ReplayMemory:
    """A full replay memory of random transitions: observations of scale 3, rewards of scale 10, a quarter
    terminal, so that a TD update meets both branches of the Huber loss and gradient clipping."""
    data = np.random.default_rng(seed)
    memory = ReplayMemory(capacity, obs_dim)
    for _ in range(capacity):
        memory.add(3 * data.standard_normal(obs_dim), int(data.integers(n_actions)), float(10 * data.standard_normal()),
                   3 * data.standard_normal(obs_dim), 0.0 if data.random() < 0.25 else 0.99)
    return memory


def compare(updates: int = 256, obs_dim: int = 28, n_actions: int = 3, hidden: tuple[int, ...] = (128, 128),
            batch_size: int = 128, seed: int = 0, **settings: float) -> dict[str, float]:
    """Run both updates from the same initial networks and the same batch stream; return their largest gaps.

    The memory holds ``4 * batch_size`` transitions of :func:`random_memory`.
    ``settings`` overrides learning_rate (1e-4), grad_clip_value (100), tau (0.005).
    Returns ``{"params", "target_params", "loss"}``: max |fused - reference| over all updates' losses
    and over the final parameters, each scaled as ``|a - b| / (ATOL + RTOL |b|)`` (<= 1 passes).
    """
    opts = dict(learning_rate=1e-4, grad_clip_value=100.0, tau=0.005) | settings
    memory = random_memory(4 * batch_size, obs_dim, n_actions, seed)
    runs = {}
    for kind in ("reference", "fused"):
        with torch.random.fork_rng():  # a self-check inside a picker run leaves its RNG as it was
            torch.manual_seed(seed)
            qnet, target = QNetwork(obs_dim, n_actions, hidden), QNetwork(obs_dim, n_actions, hidden)
            target.load_state_dict(qnet.state_dict())
            update = make_update(kind, qnet, target, memory, batch_size, **opts)
            rng = np.random.default_rng(seed + 1)
            losses = []
            for _ in range(updates):
                update.update(rng)
                losses.append(update.loss())
                update.soft_update()
            runs[kind] = (torch.tensor(losses), [p.detach().clone() for p in qnet.parameters()],
                          [p.detach().clone() for p in target.parameters()])

    def gap(a: list[torch.Tensor], b: list[torch.Tensor]) -> float:
        return max(float(((x - y).abs() / (ATOL + RTOL * y.abs())).max()) for x, y in zip(a, b))

    (ref_loss, ref_p, ref_t), (fused_loss, fused_p, fused_t) = runs["reference"], runs["fused"]
    return {"params": gap(fused_p, ref_p), "target_params": gap(fused_t, ref_t), "loss": gap([fused_loss], [ref_loss])}


@functools.cache
def self_check() -> bool:
    """Whether the fused update matches the reference on this torch (64 updates of :func:`compare`, ~0.2 s, once a process)."""
    if not has_fused_adamw():
        return False
    return max(compare(updates=64).values()) <= 1.0
