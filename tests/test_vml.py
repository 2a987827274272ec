"""picker/vml.py: torch's square roots correctly rounded by numpy (both determinism classes). The root of every
float32 value is checked against the float64 root rounded to float32 (a float64 root has more than 2 * 24 + 2
bits, so rounding it again gives the correctly rounded float32 root), the float64 one against Python's
``math.sqrt`` (C's correctly rounded sqrt); gradients as torch's own; Adam's steps take the routed root."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from picker import vml
from picker.reproducibility import activate


@pytest.fixture
def routed():
    assert vml.install()
    yield
    vml.uninstall()


def _float32_values() -> np.ndarray:
    rng = np.random.default_rng(0)
    bits = rng.integers(0, 0x7F800000, 20_000, dtype=np.uint32)  # every finite positive float32, uniform in bits
    special = np.array([0.0, -0.0, 1.0, 4.0, 2.0, np.inf, 1e-45, 3.4028235e38, 0.5], dtype=np.float32)
    return np.concatenate([bits.view(np.float32), special, rng.uniform(0, 10, 4109).astype(np.float32)])


def test_float32_roots_are_correctly_rounded(routed):
    x = _float32_values()
    exact = np.sqrt(x.astype(np.float64)).astype(np.float32)
    for root in (torch.sqrt(torch.from_numpy(x)), torch.from_numpy(x).sqrt(), torch.from_numpy(x.copy()).sqrt_()):
        assert root.dtype == torch.float32
        assert np.array_equal(root.numpy().view(np.uint32), exact.view(np.uint32))


def test_float64_roots_equal_cs_sqrt_and_negative_values_give_nan(routed):
    x = np.random.default_rng(1).uniform(0, 1e6, 2000)
    root = torch.from_numpy(x).sqrt().numpy()
    assert [float(r) for r in root] == [math.sqrt(v) for v in x]
    assert torch.isnan(torch.sqrt(torch.tensor([-1.0]))).all()


def test_shapes_strides_scalars_and_foreach(routed):
    x = torch.rand(6, 5, dtype=torch.float64)
    assert torch.equal(x.t().sqrt(), torch.from_numpy(np.sqrt(x.t().numpy())))  # a transposed view
    assert x.t().sqrt().shape == (5, 6)
    scalar = torch.tensor(2.0).sqrt()
    assert scalar.shape == () and float(scalar) == np.float32(math.sqrt(2.0))
    a, b = torch.rand(3), torch.rand(4, 2)
    assert all(torch.equal(r, t.sqrt()) for r, t in zip(torch._foreach_sqrt([a, b]), (a, b)))
    copies = [a.clone(), b.clone()]
    torch._foreach_sqrt_(copies)
    assert torch.equal(copies[0], a.sqrt()) and torch.equal(copies[1], b.sqrt())
    # other dtypes and out= go to torch's own kernel
    assert torch.sqrt(torch.tensor([4, 9])).tolist() == [2.0, 3.0]
    out = torch.empty(3)
    assert torch.sqrt(a, out=out) is out


def test_gradients_are_torchs_formula_and_differentiate_twice(routed):
    x = torch.rand(7, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(torch.sqrt, (x + 0.1,))
    assert torch.autograd.gradgradcheck(lambda t: t.sqrt(), (x + 0.1,))
    (grad,) = torch.autograd.grad(torch.sqrt(x).sum(), x)
    assert torch.allclose(grad, 0.5 / x.detach().sqrt())


def test_adam_steps_take_the_routed_root(routed, monkeypatch):
    """torch.optim.Adam as SB3 builds it on the CPU (single-tensor) calls ``Tensor.sqrt``: the routed one."""
    calls = []
    real = torch.Tensor.sqrt
    monkeypatch.setattr(torch.Tensor, "sqrt", lambda self: calls.append(self.shape) or real(self))
    w = torch.nn.Parameter(torch.randn(4, 3))
    optimizer = torch.optim.Adam([w], lr=1e-3)
    for _ in range(3):
        optimizer.zero_grad()
        (w ** 2).sum().backward()
        optimizer.step()
    assert calls == [(4, 3)] * 3


def test_install_is_idempotent_and_activate_names_a_bad_value():
    assert not vml.installed()
    assert vml.install() and not vml.install() and vml.installed()
    vml.uninstall()
    assert not vml.installed() and torch.sqrt is vml._ORIGINAL.get("sqrt", torch.sqrt)
    with pytest.raises(ValueError, match=r"PICKER_VECTOR_MATH='mkl' \(environment\): accepted 'numpy'"):
        activate({"PICKER_VECTOR_MATH": "mkl"})
    assert activate({"PICKER_VECTOR_MATH": "numpy"}) and vml.installed()
    vml.uninstall()
