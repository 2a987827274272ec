"""A restricted unpickler for rl-baselines3-zoo's ``vecnormalize.pkl``.

A ``VecNormalize`` pickle names SB3 classes, numpy's array constructors and, when it was written
under the old ``gym`` package, ``gym.spaces`` classes that no longer import. The unpickler below
resolves numpy's constructors (inert: they build arrays, dtypes and random-generator states) and
turns every SB3 / gym / gymnasium class into an inert :class:`Record` of its pickled state. Any
other global (``os.system``, ``builtins.eval``, ...) is refused, so loading runs no foreign code.
"""

from __future__ import annotations

import copyreg
import io
import pickle
from pathlib import Path
from typing import Any

import numpy as np

from picker.subpolicy import ObsNormalization


class Record:
    """Inert stand-in for a pickled SB3/gym object: keeps its state, runs none of its code."""

    _origin: str = "?"

    def __new__(cls, *args: Any, **kwargs: Any) -> "Record":
        return object.__new__(cls)

    def __setstate__(self, state: Any) -> None:
        if isinstance(state, tuple) and len(state) == 2:  # (dict state, slots state)
            state = {**(state[0] or {}), **(state[1] or {})}
        if isinstance(state, dict):
            self.__dict__.update(state)
        else:
            self.__dict__["_state"] = state

    def __repr__(self) -> str:
        return f"Record<{self._origin}>({', '.join(sorted(self.__dict__))})"


def _record_class(module: str, name: str) -> type:
    return type(name, (Record,), {"_origin": f"{module}.{name}"})


#: numpy's own pickling helpers: they rebuild arrays, dtypes, scalars and RNG states only.
_NUMPY_GLOBALS = {
    ("numpy", "ndarray"), ("numpy", "dtype"),
    ("numpy.core.multiarray", "_reconstruct"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"),
    ("numpy.random._pickle", "__randomstate_ctor"), ("numpy.random._pickle", "__generator_ctor"),
    ("numpy.random._pickle", "__bit_generator_ctor"),
    ("numpy.random.bit_generator", "SeedSequence"), ("numpy.random._pcg64", "PCG64"),
    ("numpy.random._mt19937", "MT19937"), ("numpy.random._philox", "Philox"), ("numpy.random._sfc64", "SFC64"),
    ("numpy.random.mtrand", "RandomState"), ("numpy.random._generator", "Generator"),
}
#: Packages whose classes become inert records instead of being imported.
_RECORD_PACKAGES = ("stable_baselines3.", "gym.", "gymnasium.", "sb3_contrib.", "utils.", "rl_zoo3.")


class RestrictedUnpickler(pickle.Unpickler):
    """Unpickler that allows numpy's constructors and turns SB3/gym classes into :class:`Record`."""

    def __init__(self, file: io.BufferedIOBase, source: str) -> None:
        super().__init__(file)
        self.source = source

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in _NUMPY_GLOBALS:
            return super().find_class(module, name)
        if (module, name) in {("copyreg", "_reconstructor"), ("copyreg", "__newobj__")}:
            return getattr(copyreg, name)
        if (module, name) == ("builtins", "object"):
            return object
        if (module, name) == ("collections", "OrderedDict"):
            from collections import OrderedDict

            return OrderedDict
        if module.startswith(_RECORD_PACKAGES) and name[:1].isupper():
            return _record_class(module, name)
        raise pickle.UnpicklingError(
            f"{self.source}: refusing to unpickle global {module}.{name}; a VecNormalize pickle may only "
            f"name numpy's array constructors and classes of {', '.join(p.rstrip('.') for p in _RECORD_PACKAGES)}")


def load_vecnormalize(path: str | Path) -> Record:
    """The pickled ``VecNormalize`` of ``path`` as an inert :class:`Record` (``obs_rms``, ``clip_obs``, ...)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: missing file; expected a pickled VecNormalize (vecnormalize.pkl)")
    with open(path, "rb") as handle:
        try:
            obj = RestrictedUnpickler(handle, str(path)).load()
        except pickle.UnpicklingError as exc:
            if str(exc).startswith(str(path)):
                raise  # the restricted unpickler's own refusal, which names the file and the global
            raise ValueError(f"{path}: not a pickle, or a truncated one ({exc}); expected a pickled VecNormalize") from exc
        except (EOFError, ValueError, TypeError, IndexError, KeyError, AttributeError) as exc:
            raise ValueError(f"{path}: truncated or not a VecNormalize pickle ({type(exc).__name__}: {exc})") from exc
    if not isinstance(obj, Record) or not obj._origin.endswith("VecNormalize"):
        raise ValueError(f"{path}: expected a pickled VecNormalize, found {obj!r}")
    return obj


def normalization_from_vecnormalize(path: str | Path) -> ObsNormalization | None:
    """Observation statistics of a ``vecnormalize.pkl``; ``None`` if it does not normalise observations.

    The transform is VecNormalize's: ``clip((obs - obs_rms.mean) / sqrt(obs_rms.var + epsilon), -clip_obs, clip_obs)``.
    """
    vec = load_vecnormalize(path)
    state = vec.__dict__
    for key in ("obs_rms", "clip_obs", "epsilon"):
        if key not in state:
            raise ValueError(f"{path}: pickled VecNormalize has no {key!r}; it has {sorted(state)}")
    if not state.get("norm_obs", True):
        return None
    rms = state["obs_rms"]
    if isinstance(rms, dict):
        raise ValueError(f"{path}: dict observation statistics (keys {sorted(rms)}) are not supported; "
                         "sub-policies take flat Box observations")
    mean, var = np.asarray(rms.mean, np.float64), np.asarray(rms.var, np.float64)
    return ObsNormalization(mean, var, float(state["epsilon"]), float(state["clip_obs"]))
