"""Small file helpers shared by every stage: atomic writes, JSON, hashes, versions."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import pickle
import re
import tempfile
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from picker.layout import FAILED_JSON


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only if the block succeeds.

    An interrupted job therefore never leaves a half-written output behind.
    ``suffix`` keeps an extension that writers insist on (``np.savez`` appends ``.npz``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix or path.suffix)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        if tmp_path.exists():  # mkstemp creates 0600; outputs get the usual 0666 minus umask
            tmp_path.chmod(0o666 & ~_UMASK)
        os.replace(tmp_path, path)
    finally:
        tmp_path.unlink(missing_ok=True)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=False, default=_json_default) + "\n")


class CorruptFile(ValueError):
    """An input file that exists but cannot be read as what it should be (truncated, damaged, wrong format)."""


def read_json(path: str | os.PathLike) -> Any:
    """Parse a JSON file; a truncated or damaged one raises :class:`CorruptFile` naming it."""
    try:
        return json.loads(Path(path).read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CorruptFile(f"{path}: not valid JSON, truncated or damaged ({exc}); delete it and rerun the "
                          f"step that writes it") from exc


def write_text(path: str | os.PathLike, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_evaluations(out: str | os.PathLike, timesteps: Any, results: Any, lengths: Any, **extra: Any) -> None:
    """``out/evaluations.npz`` in SB3's EvalCallback layout and the tidy ``out/evaluations.csv``.

    Args:
        timesteps: (n_eval,) environment steps of training at each evaluation.
        results: (n_eval, n_episodes) episode returns.
        lengths: (n_eval, n_episodes) episode lengths.
        extra: further (n_eval,) arrays stored in the npz only (e.g. a picker's ``decisions``).

    The CSV has columns ``step,eval_index,episode,return,length``, one row per episode
    (docs/results-layout.md); every stage writes its curves through here.
    """
    out = Path(out)
    timesteps = np.asarray(timesteps, np.int64)
    results = np.asarray(results, np.float64)
    lengths = np.asarray(lengths, np.int64)
    with atomic_path(out / "evaluations.npz") as tmp:
        with open(tmp, "wb") as handle:
            np.savez(handle, timesteps=timesteps, results=results, ep_lengths=lengths,
                     **{k: np.asarray(v, np.int64) for k, v in extra.items()})
    rows = ["step,eval_index,episode,return,length"]
    for index, step in enumerate(timesteps):
        for episode, (ret, length) in enumerate(zip(results[index], lengths[index])):
            rows.append(f"{int(step)},{index},{episode},{float(ret)!r},{int(length)}")
    write_text(out / "evaluations.csv", "\n".join(rows) + "\n")


#: the timestamp every entry of a written archive gets (the zip format's earliest; torch.save uses it too)
ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


def stable_zip(path: str | os.PathLike) -> None:
    """Rewrite the SB3 checkpoint zip at ``path`` so that equal content gives equal bytes, in place.

    An SB3 save of the same training differs from run to run, and from process to process, in what is not
    its content:
    - each entry's modification time (set to :data:`ZIP_EPOCH`);
    - ``data``'s ``start_time``: the wall clock, in ns, when ``learn`` started. It only feeds SB3's fps log
      and is set again by the next ``learn``, so it becomes 0;
    - the ``t`` of each episode in ``ep_info_buffer``: Monitor's wall-clock seconds since the env started.
      SB3 only logs it; it becomes 0.0;
    - the memory addresses in the readable repr SB3 writes beside each pickled class ("<function
      ActorCriticPolicy.__init__ at 0x7f03d3a7ca40>"). SB3 loads the ``:serialized:`` pickle, never these;
      they become "at 0x0";
    - ``system_info.txt``'s ``OS`` line: the machine's kernel release and build
      ("Linux-6.18.44-fc-v5701-x86_64-with-glibc2.36 # 1 SMP PREEMPT_DYNAMIC @0"), which made the same training
      give other bytes on every machine; it keeps the system's name ("Linux"). The versions below it stay
      (constraints.txt pins them; a version change is a change of content). SB3 only prints this file.

    Entries keep SB3's order and compression. SB3 loads the result as it loads its own."""
    path = Path(path)
    with zipfile.ZipFile(path) as source:
        entries = [(info, source.read(info)) for info in source.infolist()]
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w") as target:
        for info, content in entries:
            if info.filename == "data":
                content = json.dumps(_stable_data(json.loads(content)), indent=4).encode()
            elif info.filename == "system_info.txt":
                content = _OS_LINE.sub(lambda m: f"- OS: {m.group(1)}", content.decode()).encode()
            fixed = zipfile.ZipInfo(info.filename, date_time=ZIP_EPOCH)
            fixed.compress_type, fixed.external_attr = info.compress_type, info.external_attr
            target.writestr(fixed, content)


_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")
#: system_info.txt's OS line: the system's name, then its release, build and C library (machine details)
_OS_LINE = re.compile(r"^- OS: ([A-Za-z]+)[^\n]*$", re.M)


def _stable_data(data: dict[str, Any]) -> dict[str, Any]:
    """An SB3 ``data`` record without its wall-clock times and memory addresses (see :func:`stable_zip`)."""
    if "start_time" in data:
        data["start_time"] = 0
    buffer = data.get("ep_info_buffer")
    if isinstance(buffer, dict) and ":serialized:" in buffer:
        import base64

        import cloudpickle  # what SB3 serialises with

        episodes = pickle.loads(base64.b64decode(buffer[":serialized:"]))
        for episode in episodes:
            if isinstance(episode, dict) and "t" in episode:
                episode["t"] = 0.0
        buffer[":serialized:"] = base64.b64encode(cloudpickle.dumps(episodes)).decode()

    def scrub(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: v if k == ":serialized:" else scrub(v) for k, v in value.items()}
        if isinstance(value, list):
            return [scrub(v) for v in value]
        return _ADDRESS.sub(" at 0x0", value) if isinstance(value, str) else value

    return scrub(data)


def sha256_file(path: str | os.PathLike, chunk: int = 1 << 20) -> str:
    """Hex sha256 of a file's bytes (read in chunks: checkpoints can be large)."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while block := handle.read(chunk):
            digest.update(block)
    return digest.hexdigest()


def package_versions(names: tuple[str, ...] = (
    "picker-bench", "torch", "stable-baselines3", "sb3-contrib", "gymnasium", "pybullet",
    "pybullet_envs_gymnasium", "numpy", "scipy", "pandas", "rliable", "arch", "snakemake",
)) -> dict[str, str]:
    """Installed versions of the packages that decide the numbers (``"missing"`` if absent)."""
    from importlib import metadata

    versions = {}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "missing"
    return versions


#: FAILED_JSON (picker/layout.py): the file a diverged run leaves in its run folder (not a rule output,
#: so a failed job does not delete it).


class Divergence(ValueError):
    """A run whose losses, actions, observations or returns became NaN or infinite.

    ``quantity`` names what diverged, ``step`` the training env step where it was seen, ``value`` what it was.
    """

    def __init__(self, quantity: str, step: int, value: Any) -> None:
        super().__init__(f"diverged: {quantity} is {value} at training env step {step}")
        self.quantity, self.step, self.value = quantity, int(step), str(value)


def write_failure(out: str | os.PathLike, run: str, kind: str, exc: Divergence) -> Path:
    """Record a diverged run in ``out/failed.json``: the DAG leaves it out on the next run and the report lists it."""
    path = Path(out) / FAILED_JSON
    write_json(path, {"run": run, "kind": kind, "quantity": exc.quantity, "step": exc.step, "value": exc.value,
                      "message": f"{run}: {exc}"})
    return path
