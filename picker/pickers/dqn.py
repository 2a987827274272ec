"""The DQN pieces the picker is built from, as the paper's original code (``../shared/paper/NOTES.md``): the
Q-network, the replay memory, the optimiser, one TD update and the soft target update.

Two modules use them: the fused update (picker/pickers/fused.py), the same maths by hand, and the training
loop (picker/pickers/learner.py), which runs either that or :func:`td_update` + :func:`soft_update` as they
are here. So the loop sits above both, and neither imports it.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn


class QNetwork(nn.Module):
    """Q(s, .): an MLP from the observation to one value per sub-policy (ReLU hidden layers)."""

    def __init__(self, obs_dim: int, n_actions: int, hidden: tuple[int, ...] = (128, 128)) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = obs_dim
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        layers.append(nn.Linear(width, n_actions))
        self.net = nn.Sequential(*layers)
        self._linears = [layer for layer in layers if isinstance(layer, nn.Linear)]

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        # the same maths as self.net(obs), without a module call per layer (~15% of a batch-1 forward)
        x = obs
        for layer in self._linears[:-1]:
            x = F.relu(F.linear(x, layer.weight, layer.bias))
        last = self._linears[-1]
        return F.linear(x, last.weight, last.bias)


class ReplayMemory:
    """Ring buffer of decisions ``(obs, action, reward, next_obs, discount)``, one float32 tensor row each.

    ``discount`` is the factor in front of max_a Q'(next_obs, a) in the TD target: 0 for a
    terminal transition, else gamma (paper) or gamma^steps (smdp). A row is
    ``[obs | next_obs | action | reward | discount]``: writes go through a numpy view of the
    same memory, and sampling (uniform, with replacement, as SB3's ReplayBuffer) is one index
    operation whose column slices are the batch.
    """

    def __init__(self, capacity: int, obs_dim: int) -> None:
        self.capacity, self.obs_dim = capacity, obs_dim
        self.rows = torch.zeros((capacity, 2 * obs_dim + 3), dtype=torch.float32)
        self._rows_np = self.rows.numpy()
        self.pos = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs: np.ndarray, action: int, reward: float, next_obs: np.ndarray, discount: float) -> None:
        row, d = self._rows_np[self.pos], self.obs_dim
        row[:d] = obs
        row[d:2 * d] = next_obs
        row[2 * d:] = (action, reward, discount)
        self.pos = (self.pos + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator) -> tuple[torch.Tensor, ...]:
        """``(obs (B, d), action (B, 1) int64, reward (B,), next_obs (B, d), discount (B,))``."""
        batch = self.rows[torch.from_numpy(rng.integers(0, self.size, size=batch_size))]
        d = self.obs_dim
        return (batch[:, :d], batch[:, 2 * d:2 * d + 1].long(), batch[:, 2 * d + 1], batch[:, d:2 * d], batch[:, 2 * d + 2])


def make_optimizer(qnet: QNetwork, learning_rate: float) -> torch.optim.Optimizer:
    """AdamW with amsgrad (the original code's); the fused CPU kernel when torch has one (same maths, ~0.2 ms faster)."""
    try:
        return torch.optim.AdamW(qnet.parameters(), lr=learning_rate, amsgrad=True, fused=True)
    except (RuntimeError, TypeError):  # torch < 2.4 has no fused CPU AdamW
        return torch.optim.AdamW(qnet.parameters(), lr=learning_rate, amsgrad=True, foreach=True)


def td_update(qnet: QNetwork, target: QNetwork, optimizer: torch.optim.Optimizer,
              batch: tuple[torch.Tensor, ...], grad_clip_value: float) -> torch.Tensor:
    """One DQN step on ``batch``: Huber loss between Q(s, a) and r + discount * max_a' Q_target(s', a').

    Returns the loss (a 0-dim tensor; call ``.item()`` only when logging).
    """
    obs, action, reward, next_obs, discount = batch
    with torch.no_grad():
        td_target = reward + discount * target(next_obs).max(dim=1).values
    q_taken = qnet(obs).gather(1, action).squeeze(1)
    loss = F.smooth_l1_loss(q_taken, td_target)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    torch.nn.utils.clip_grad_value_(qnet.parameters(), grad_clip_value)
    optimizer.step()
    return loss.detach()


def soft_update(target_params: list[torch.Tensor], params: list[torch.Tensor], tau: float) -> None:
    """theta_target <- tau * theta + (1 - tau) * theta_target, in place, for every parameter."""
    with torch.no_grad():
        torch._foreach_lerp_(target_params, params, tau)
