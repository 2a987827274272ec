"""torch's matrix products through numpy's OpenBLAS: the ``avx2`` determinism class (picker/reproducibility.py).

MKL, torch's BLAS, picks its kernels by CPU *vendor* as well as level: on an AMD CPU it runs a path an Intel
CPU never runs, and of its reproducibility branches (``MKL_CBWR``) it honours only ``COMPATIBLE`` there (Intel's
documentation; ``MKL_VERBOSE`` reports ``CNR:AUTO`` for ``MKL_CBWR=AVX2`` on an AMD EPYC, and
``tools/bits_by_level.py`` shows every other branch giving the AUTO bits). ``COMPATIBLE`` is MKL's SSE2 code:
the cost of ``portable``. So the cheap class takes MKL out of the numbers instead. The calls the jobs make
(``MKL_VERBOSE`` over PPO, TRPO, SAC and picker training: SGEMM, SDOT, SGEQRF/SORGQR) go through numpy,
whose OpenBLAS held at one core type (``OPENBLAS_CORETYPE=Haswell``: the kernels OpenBLAS also runs on AMD Zen)
computes them with the same instructions on every CPU with AVX2 and FMA:

* ``torch.nn.functional.linear`` (every ``nn.Linear``), ``torch.addmm``, ``torch.mm`` and ``torch.matmul`` of
  1-D and 2-D CPU float tensors: :func:`mm`, an autograd function whose backward is :func:`mm` again, so
  TRPO's Hessian-vector products (a gradient of a gradient) differentiate through it;
* ``torch.nn.init.orthogonal_`` (SB3's initialiser): the QR of numpy's LAPACK.

Any other call still reaches MKL, which the class runs at ``MKL_CBWR=COMPATIBLE`` so that a call missed here
is still vendor-neutral; ``tests/test_blas.py`` runs each job kind under ``MKL_VERBOSE`` and requires that
none is made. :func:`install` is called by ``python -m picker`` (every job) when ``PICKER_BLAS=numpy``
(:func:`picker.reproducibility.activate`).
"""

from __future__ import annotations

import weakref

import numpy as np
import torch
import torch.nn.functional as F

from picker.patches import Patches

_FLOATS = (torch.float32, torch.float64)


def _plain(*tensors: torch.Tensor) -> bool:
    """Dense CPU tensors of one float dtype (float32/float64): what numpy computes the same way."""
    dtype = tensors[0].dtype
    return dtype in _FLOATS and all(t.dtype is dtype and t.is_cpu and t.layout is torch.strided for t in tensors)


#: numpy views of leaf tensors that require grad (the networks' parameters: ``detach().numpy()`` is half the cost
#: of a batch-1 layer), keyed by id, valid while the tensor lives and keeps its storage (optimisers update
#: parameters in place, and a view shares their memory, so it follows them)
_VIEWS: dict[int, tuple[weakref.ref, int, np.ndarray]] = {}


def _np(t: torch.Tensor) -> np.ndarray:
    if not t.requires_grad:
        return t.numpy()
    if not t.is_leaf:
        return t.detach().numpy()
    key = id(t)
    hit = _VIEWS.get(key)
    if hit is not None and hit[0]() is t and hit[1] == t.data_ptr() and hit[2].shape == t.shape:
        return hit[2]
    view = t.detach().numpy()
    _VIEWS[key] = (weakref.ref(t, lambda _, key=key: _VIEWS.pop(key, None)), t.data_ptr(), view)
    return view


def _needs_grad(*tensors: torch.Tensor | None) -> bool:
    return torch.is_grad_enabled() and any(t is not None and t.requires_grad for t in tensors)


class _MM(torch.autograd.Function):
    """``a @ b`` of 2-D tensors by numpy; d/da = g @ b^T, d/db = a^T @ g, both by this function again."""

    @staticmethod
    def forward(ctx, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        ctx.save_for_backward(a, b)
        return torch.from_numpy(np.matmul(_np(a), _np(b)))

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        a, b = ctx.saved_tensors
        grad_a = mm(grad, b.t()) if ctx.needs_input_grad[0] else None
        grad_b = mm(a.t(), grad) if ctx.needs_input_grad[1] else None
        return grad_a, grad_b


def mm(a: torch.Tensor, b: torch.Tensor, out: torch.Tensor | None = None) -> torch.Tensor:
    """The product of two 2-D float tensors by numpy's BLAS (differentiable; ``out`` only without grad)."""
    if _needs_grad(a, b):
        if out is not None:
            raise RuntimeError("mm(): out= is not differentiable (torch.mm refuses it too)")
        return _MM.apply(a, b)
    if out is None:
        return torch.from_numpy(np.matmul(_np(a), _np(b)))
    np.matmul(_np(a), _np(b), out=_np(out))
    return out


def linear(input: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None = None) -> torch.Tensor:
    """``F.linear`` (``input @ weight^T + bias`` over the last dimension) with the product by :func:`mm`."""
    if not _plain(input, weight, *(() if bias is None else (bias,))) or weight.dim() != 2 or input.dim() == 0:
        return _ORIGINAL["linear"](input, weight, bias)
    if input.dim() == 2 and not _needs_grad(input, weight, bias):  # the hot path: a batch through a network
        y = np.matmul(_np(input), _np(weight).T)
        if bias is not None:
            y += _np(bias)
        return torch.from_numpy(y)
    flat = input.reshape(-1, input.shape[-1]) if input.dim() != 2 else input
    y = mm(flat, weight.t())
    if bias is not None:
        y = y + bias if _needs_grad(y, bias) else y.add_(bias)
    return y.reshape(*input.shape[:-1], weight.shape[0]) if input.dim() != 2 else y


def addmm(input: torch.Tensor, mat1: torch.Tensor, mat2: torch.Tensor, *, beta=1, alpha=1,
          out: torch.Tensor | None = None) -> torch.Tensor:
    """``torch.addmm`` (``beta * input + alpha * mat1 @ mat2``) with the product by :func:`mm` for beta = alpha = 1."""
    if beta != 1 or alpha != 1 or not _plain(input, mat1, mat2) or mat1.dim() != 2 or mat2.dim() != 2:
        return _ORIGINAL["addmm"](input, mat1, mat2, beta=beta, alpha=alpha, **({} if out is None else {"out": out}))
    if _needs_grad(input, mat1, mat2):
        return mm(mat1, mat2) + input
    if out is None:
        y = np.matmul(_np(mat1), _np(mat2))
        y += _np(input)
        return torch.from_numpy(y)
    y = _np(out)
    np.matmul(_np(mat1), _np(mat2), out=y)
    y += _np(input)
    return out


def _mm_entry(input: torch.Tensor, mat2: torch.Tensor, *, out: torch.Tensor | None = None) -> torch.Tensor:
    if not _plain(input, mat2) or input.dim() != 2 or mat2.dim() != 2:
        return _ORIGINAL["mm"](input, mat2, **({} if out is None else {"out": out}))
    return mm(input, mat2, out=out)


def matmul(input: torch.Tensor, other: torch.Tensor, *, out: torch.Tensor | None = None) -> torch.Tensor:
    """``torch.matmul`` with 1-D and 2-D float operands by :func:`mm` (a vector is a one-row or one-column matrix)."""
    if out is not None or not _plain(input, other) or input.dim() not in (1, 2) or other.dim() not in (1, 2):
        return _ORIGINAL["matmul"](input, other, **({} if out is None else {"out": out}))
    a = input.unsqueeze(0) if input.dim() == 1 else input
    b = other.unsqueeze(1) if other.dim() == 1 else other
    y = mm(a, b)
    if input.dim() == 1:
        y = y.squeeze(0)
    if other.dim() == 1:
        y = y.squeeze(-1)
    return y


def dot(input: torch.Tensor, other: torch.Tensor, *, out: torch.Tensor | None = None) -> torch.Tensor:
    """``torch.dot`` / ``Tensor.dot`` of two 1-D float tensors by :func:`mm` (TRPO's conjugate gradient)."""
    if out is not None or not _plain(input, other) or input.dim() != 1 or other.dim() != 1:
        return _ORIGINAL["dot"](input, other, **({} if out is None else {"out": out}))
    return mm(input.unsqueeze(0), other.unsqueeze(1)).reshape(())


def _tensor_matmul(self: torch.Tensor, other: torch.Tensor) -> torch.Tensor:
    if not isinstance(other, torch.Tensor):
        return _ORIGINAL["Tensor.__matmul__"](self, other)
    return matmul(self, other)


def orthogonal_(tensor: torch.Tensor, gain: float = 1.0, generator: torch.Generator | None = None) -> torch.Tensor:
    """``torch.nn.init.orthogonal_`` (the same normal draws, the same sign fix) with the QR by numpy's LAPACK."""
    if tensor.ndimension() < 2:
        raise ValueError("Only tensors with 2 or more dimensions are supported")
    if tensor.numel() == 0:
        return tensor
    rows = tensor.size(0)
    cols = tensor.numel() // rows
    flattened = tensor.new_empty((rows, cols)).normal_(0, 1, generator=generator)
    if rows < cols:
        flattened.t_()
    q, r = np.linalg.qr(_np(flattened))
    q = q * np.sign(np.diag(r))
    if rows < cols:
        q = q.T
    with torch.no_grad():
        tensor.view_as(flattened if rows >= cols else flattened.t()).copy_(torch.from_numpy(np.ascontiguousarray(q)))
        tensor.mul_(gain)
    return tensor


#: (module, attribute, replacement): what :func:`install` patches
_PATCHES = Patches((
    (F, "linear", linear), (torch, "addmm", addmm), (torch, "mm", _mm_entry), (torch, "matmul", matmul),
    (torch, "dot", dot), (torch.Tensor, "dot", dot), (torch.Tensor, "matmul", matmul),
    (torch.Tensor, "__matmul__", _tensor_matmul), (torch.nn.init, "orthogonal_", orthogonal_),
))
_ORIGINAL = _PATCHES.original

#: route torch's products and QR through numpy
#: (idempotent; True if this call installed them), undo it (tests), and ask whether it is in place
install, uninstall, installed = _PATCHES.install, _PATCHES.uninstall, _PATCHES.installed
