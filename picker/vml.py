"""torch's square roots correctly rounded, by numpy: MKL's vector maths out of both determinism classes (issue 36).

torch computes ``sqrt`` of a CPU float tensor with MKL's vector maths library, VML (``vmsSqrt``/``vmdSqrt``). Its
kernels start from ``rsqrtps``, an approximation whose last bits the x86 ISA leaves to each implementation, and
refine it by Newton steps: the result is within an ulp of the root, but which values are one ulp off depends on
the CPU's vendor (Intel's, AMD's and an emulator's ``rsqrtps`` differ), and MKL chooses the kernel by vendor too.
Every Adam step takes ``exp_avg_sq.sqrt()`` (SB3's PPO, SAC, TRPO's value function), TRPO's line search
``th.sqrt``: so a trained policy depended on the CPU's vendor in both classes. ``tools/cpu_paths.py`` lists every
MKL function and every approximate instruction a job runs, instruction by instruction under QEMU; ``sqrt`` is the
only vector-maths op the jobs reach with one (docs/reproducibility.md lists the inventory).

IEEE 754 requires the square root to be correctly rounded, and ``sqrtps``/``vsqrtps``/``sqrtsd`` compute it so
on every x86-64 CPU: numpy's ``np.sqrt`` runs those instructions at every dispatch level. So the root has one
right answer, and this module computes it:

* ``torch.sqrt``, ``Tensor.sqrt``, ``Tensor.sqrt_`` of dense CPU float32/float64 tensors: :func:`sqrt`, an
  autograd function whose backward is torch's own formula (``grad / (2 * result)``);
* ``torch._foreach_sqrt`` and ``torch._foreach_sqrt_`` (the foreach optimisers), tensor by tensor.

The maths is the same, the rounding is the exact one (VML's high-accuracy kernel is within 1 ulp, mostly equal):
results change in the last bit where VML was off. Other dtypes, other devices, ``out=`` and an in-place root of a
tensor autograd records go to torch's own kernel (``tools/cpu_paths.py --check`` fails on any that a job
reaches). :func:`install` is called by ``python -m picker`` in every job when ``PICKER_VECTOR_MATH=numpy`` (both
classes: :func:`picker.reproducibility.activate`).
"""

from __future__ import annotations

import numpy as np
import torch

from picker.patches import Patches

_FLOATS = (torch.float32, torch.float64)


def _plain(t: object) -> bool:
    return isinstance(t, torch.Tensor) and t.dtype in _FLOATS and t.is_cpu and t.layout is torch.strided


def _root(t: torch.Tensor) -> torch.Tensor:
    a = t.detach().numpy()
    with np.errstate(invalid="ignore"):  # a negative value's root is NaN, silently, as torch's
        return torch.from_numpy(np.sqrt(a, out=np.empty(a.shape, a.dtype)))


class _Sqrt(torch.autograd.Function):
    """``sqrt(x)`` by numpy; d/dx = grad / (2 sqrt(x)), as torch's derivatives.yaml (differentiable again)."""

    @staticmethod
    def forward(ctx, x: torch.Tensor) -> torch.Tensor:
        y = _root(x)
        ctx.save_for_backward(y)
        return y

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:
        (y,) = ctx.saved_tensors
        return grad / (2 * y)


def sqrt(input: torch.Tensor, *, out: torch.Tensor | None = None) -> torch.Tensor:
    """``torch.sqrt`` correctly rounded (numpy) for dense CPU float tensors; torch's own kernel otherwise."""
    if out is not None or not _plain(input):
        return _ORIGINAL["sqrt"](input, **({} if out is None else {"out": out}))
    if torch.is_grad_enabled() and input.requires_grad:
        return _Sqrt.apply(input)
    return _root(input)


def sqrt_(self: torch.Tensor) -> torch.Tensor:
    """``Tensor.sqrt_`` correctly rounded, in place, where autograd does not record it."""
    if not _plain(self) or (torch.is_grad_enabled() and self.requires_grad):
        return _ORIGINAL["Tensor.sqrt_"](self)
    a = self.detach().numpy()
    with np.errstate(invalid="ignore"):
        np.sqrt(a, out=a)
    return self


def _tensor_sqrt(self: torch.Tensor) -> torch.Tensor:
    return sqrt(self)


def foreach_sqrt(tensors):
    return [sqrt(t) for t in tensors]


def foreach_sqrt_(tensors) -> None:
    for t in tensors:
        sqrt_(t)


#: (module, attribute, replacement): what :func:`install` patches
_PATCHES = Patches((
    (torch, "sqrt", sqrt), (torch.Tensor, "sqrt", _tensor_sqrt), (torch.Tensor, "sqrt_", sqrt_),
    (torch, "_foreach_sqrt", foreach_sqrt), (torch, "_foreach_sqrt_", foreach_sqrt_),
))
_ORIGINAL = _PATCHES.original

#: route torch's square roots through numpy
#: (idempotent; True if this call installed them), undo it (tests), and ask whether it is in place
install, uninstall, installed = _PATCHES.install, _PATCHES.uninstall, _PATCHES.installed
