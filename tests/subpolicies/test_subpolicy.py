"""SubPolicy's fast path: plain tensor functions where the modules allow it, the modules otherwise."""

import torch
from torch import nn

from picker.subpolicy import _as_chain


def test_linear_and_activation_chains_replay_exactly():
    torch.manual_seed(0)
    net = nn.Sequential(nn.Flatten(), nn.Linear(5, 7), nn.LeakyReLU(0.2), nn.Linear(7, 3), nn.Hardtanh(-2.0, 2.0))
    steps = _as_chain([net])
    assert steps is not None and len(steps) == 4  # Flatten is skipped: observations arrive flat
    x = torch.randn(1, 5)
    y = x
    for step in steps:
        y = step(y)
    assert torch.equal(y, net(x))


def test_unknown_module_falls_back_to_the_modules():
    assert _as_chain([nn.Sequential(nn.Linear(5, 7), nn.Dropout(0.5))]) is None
    assert _as_chain([nn.LayerNorm(5)]) is None
