"""picker/blas.py: torch's matrix products and QR through numpy (the ``avx2`` class). The same maths as torch's
(values, gradients, gradients of gradients: TRPO needs them), and in every job kind no call left to MKL, whose
kernels depend on the CPU's vendor (checked with ``MKL_VERBOSE``, which prints one line a call)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from picker import blas
from picker.reproducibility import AVX2_ENV, activate, unpinned_environment

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def routed():
    assert blas.install()
    yield
    blas.uninstall()


def test_products_equal_torchs_and_differentiate_twice(routed):
    torch.manual_seed(0)
    x = torch.randn(4, 5, dtype=torch.float64, requires_grad=True)
    w = torch.randn(3, 5, dtype=torch.float64, requires_grad=True)
    b = torch.randn(3, dtype=torch.float64, requires_grad=True)
    original = blas._ORIGINAL
    assert torch.allclose(F.linear(x, w, b), original["linear"](x, w, b), rtol=1e-12, atol=1e-12)
    assert torch.allclose(F.linear(x[None], w), original["linear"](x[None], w), rtol=1e-12, atol=1e-12)  # 3-D, no bias
    assert torch.autograd.gradcheck(F.linear, (x, w, b))
    # a gradient of a gradient, as TRPO's Hessian-vector products take it
    assert torch.autograd.gradgradcheck(lambda x, w, b: F.linear(x, w, b).tanh(), (x, w, b))
    v = torch.randn(5, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradgradcheck(lambda a, c: a.dot(c) * a.sum() + torch.matmul(a, c) ** 2, (v, v.detach().clone().requires_grad_()))
    assert torch.allclose(torch.addmm(b, x, w.t()), original["addmm"](b, x, w.t()), rtol=1e-12, atol=1e-12)
    assert torch.allclose(x @ w.t(), original["matmul"](x, w.t()), rtol=1e-12, atol=1e-12)
    assert (torch.matmul(x, v).shape, torch.matmul(v, v).shape, (v @ v).shape) == ((4,), (), ())


def test_out_arguments_and_what_numpy_does_not_take(routed):
    x, w, bias = torch.randn(6, 4), torch.randn(4, 3), torch.randn(3)
    out = torch.empty(6, 3)
    assert torch.addmm(bias, x, w, out=out) is out
    assert torch.equal(out, torch.from_numpy(np.matmul(x.numpy(), w.numpy()) + bias.numpy()))
    assert torch.mm(x, w, out=torch.empty(6, 3)).shape == (6, 3)
    with pytest.raises(RuntimeError, match="out= is not differentiable"):
        blas.mm(x.requires_grad_(), w, out=torch.empty(6, 3))
    # integers, batched products and scaled addmm go to torch's own kernels (the MKL test below sees none in a job)
    assert torch.equal(torch.mm(torch.ones(2, 2, dtype=torch.int64), torch.ones(2, 2, dtype=torch.int64)),
                       torch.full((2, 2), 2))
    assert torch.matmul(torch.randn(2, 3, 4), torch.randn(4, 5)).shape == (2, 3, 5)
    assert torch.allclose(torch.addmm(bias, x.detach(), w, beta=0.5), blas._ORIGINAL["addmm"](bias, x.detach(), w, beta=0.5))


@pytest.mark.parametrize("shape", [(64, 28), (28, 64), (8, 2, 3)])
def test_orthogonal_init_is_orthogonal_with_torchs_draws(routed, shape):
    torch.manual_seed(0)
    w = torch.nn.init.orthogonal_(torch.empty(shape), gain=2.0)
    flat = w.reshape(shape[0], -1)
    gram = flat @ flat.t() if flat.shape[0] < flat.shape[1] else flat.t() @ flat
    assert torch.allclose(gram, 4 * torch.eye(gram.shape[0]), atol=1e-4)
    blas.uninstall()
    torch.manual_seed(0)
    reference = torch.nn.init.orthogonal_(torch.empty(shape), gain=2.0)
    blas.install()
    assert torch.allclose(w, reference, atol=1e-4)  # the same normal draws and sign fix; QR by another LAPACK


def test_install_is_idempotent_and_the_switch_names_a_bad_value():
    assert not blas.installed()
    assert blas.install() and not blas.install() and blas.installed()
    blas.uninstall()
    assert F.linear is blas._ORIGINAL.get("linear", F.linear) and not blas.installed()
    assert activate({}) is False and not blas.installed()
    with pytest.raises(ValueError, match=r"PICKER_BLAS='mkl' \(environment\): accepted 'numpy'"):
        activate({"PICKER_BLAS": "mkl"})


JOBS = r"""
import sys, gymnasium as gym, numpy as np, torch
from picker.reproducibility import activate
activate()
from stable_baselines3 import PPO, SAC
from sb3_contrib import TRPO
from picker.pickers.env import PickerEnv
from picker.pickers.learner import PickerArgs, train
from picker.subpolicy import SubPolicy
torch.set_num_threads(1)
env = gym.make("Pendulum-v1")
models = {"ppo": PPO("MlpPolicy", env, seed=0, n_steps=64, batch_size=32, n_epochs=1),
          "trpo": TRPO("MlpPolicy", env, seed=0, n_steps=64, batch_size=64, cg_max_steps=3),
          "sac": SAC("MlpPolicy", env, seed=0, learning_starts=40, batch_size=32)}
for name, model in models.items():
    model.learn(64 if name != "sac" else 50)
members = [SubPolicy(name, model.policy, env.action_space) for name, model in models.items()]
for update in ("fused", "reference"):
    args = PickerArgs(term=3, timesteps=400, curve=False, eval_every=4000, eval_episodes=1, threads=1,
                      batch_size=32, td_update=update)
    train(PickerEnv(gym.make("Pendulum-v1"), members, 3), PickerEnv(gym.make("Pendulum-v1"), members, 3), args)
print("jobs done")
"""


def _mkl_calls(environ: dict[str, str]) -> tuple[dict[str, int], str]:
    env = unpinned_environment() | environ | {"MKL_VERBOSE": "1"}
    done = subprocess.run([sys.executable, "-c", JOBS], env=env, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "jobs done" in done.stdout, done.stderr[-3000:]
    calls: dict[str, int] = {}
    for line in done.stdout.splitlines():
        if line.startswith("MKL_VERBOSE ") and "(" in line and not line.startswith("MKL_VERBOSE oneMKL"):
            name = line.split()[1].split("(")[0]
            calls[name] = calls.get(name, 0) + 1
    return calls, done.stdout


@pytest.mark.slow
def test_no_job_kind_calls_mkl_in_the_avx2_class():
    """PPO, TRPO (conjugate gradient, Hessian-vector products), SAC, and a picker (members' actions, the Q-net's
    choices, the fused and the reference TD update) under the avx2 class's pins: MKL prints no call. Under the
    CPU's own choice the same script calls SGEMM and others: the check can see them."""
    native, _ = _mkl_calls({})
    assert native.get("SGEMM", 0) > 100 and native.get("SDOT", 0) > 0, native
    routed, _ = _mkl_calls(AVX2_ENV)
    assert routed == {}, f"MKL calls left in the avx2 class: {routed}"


def test_the_fused_td_update_on_numpy_views_agrees_with_the_reference(routed):
    """In the avx2 class the fused update calls numpy on views of its own buffers (picker/pickers/fused.py);
    over 64 updates it stays within the fused/reference tolerance, as on torch's kernels."""
    from picker.pickers import fused

    gaps = fused.compare(updates=64)
    assert max(gaps.values()) <= 1.0, gaps
