"""A corrupt or unreadable input (model zip, vecnormalize.pkl, result files) is refused in one line naming the file."""

from __future__ import annotations

import io
import json
import pickle
import zipfile
from pathlib import Path

import pytest
import torch

from picker.imports.sb3zip import ZipFormatError, read_zip

DATA = json.dumps({"policy_class": {":type:": "<class 'abc.ABCMeta'>"}, "pad": "a" * 64}).encode()


def write_zip(path: Path) -> Path:
    """A minimal SB3-layout zip, stored uncompressed as SB3 saves it (policy.pth is itself a zip inside it)."""
    weights = io.BytesIO()
    torch.save({"w": torch.arange(64, dtype=torch.float32)}, weights)
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("data", DATA)
        archive.writestr("policy.pth", weights.getvalue())
        archive.writestr("_stable_baselines3_version", "2.3.2")
    return path


def test_the_fixture_reads(tmp_path: Path) -> None:
    contents = read_zip(write_zip(tmp_path / "ok.zip"))
    assert contents.sb3_version == "2.3.2" and torch.equal(contents.state_dict["w"], torch.arange(64.0))


def _one_line(exc: pytest.ExceptionInfo, path: Path) -> str:
    message = str(exc.value)
    assert "\n" not in message and message.startswith(str(path))
    return message


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ZipFormatError) as exc:
        read_zip(tmp_path / "nowhere.zip")
    assert "missing file" in _one_line(exc, tmp_path / "nowhere.zip")


def test_not_a_zip(tmp_path: Path) -> None:
    path = tmp_path / "model.zip"
    path.write_text("<html>404 Not Found</html>")
    with pytest.raises(ZipFormatError) as exc:
        read_zip(path)
    assert "not a zip file" in _one_line(exc, path)


@pytest.mark.parametrize("keep", [0.5, 0.9, 0.99])
def test_truncated(tmp_path: Path, keep: float) -> None:
    path = write_zip(tmp_path / "model.zip")
    raw = path.read_bytes()
    path.write_bytes(raw[: int(len(raw) * keep)])
    with pytest.raises(ZipFormatError) as exc:
        read_zip(path)
    message = _one_line(exc, path)
    assert "truncated" in message
    assert "archive/" not in message  # never the entries of the archive stored inside it


@pytest.mark.parametrize("entry, needle", [("data", b"a" * 64), ("policy.pth", None)])
def test_bad_crc_in_any_entry(tmp_path: Path, entry: str, needle: bytes | None) -> None:
    path = write_zip(tmp_path / "model.zip")
    raw = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo(entry)
    # the entry's bytes start after its local header (30 bytes + name + extra)
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    at = raw.index(needle, start) + 10 if needle else start + info.file_size // 2
    raw[at] ^= 0x01
    path.write_bytes(bytes(raw))
    with pytest.raises(ZipFormatError) as exc:
        read_zip(path)
    assert f"entry {entry!r} fails its CRC-32 check" in _one_line(exc, path)


def test_sb3_version_it_cannot_read(tmp_path: Path) -> None:
    path = write_zip(tmp_path / "model.zip")
    with zipfile.ZipFile(path) as src:
        entries = {n: src.read(n) for n in src.namelist()}
    entries["_stable_baselines3_version"] = b"3.0.0a1"
    with zipfile.ZipFile(path, "w") as archive:
        for name, raw in entries.items():
            archive.writestr(name, raw)
    with pytest.raises(ZipFormatError) as exc:
        read_zip(path)
    assert "saved by stable-baselines3 3.0.0a1, which this importer cannot read; accepted: SB3 1.x and 2.x" in \
        _one_line(exc, path)


@pytest.mark.parametrize("content, expected", [
    (b"this is not a pickle", "not a pickle"),
    (pickle.dumps({"obs_rms": None})[:-5], "truncated"),
    (pickle.dumps({"obs_rms": None}), "expected a pickled VecNormalize, found"),
], ids=["text", "truncated", "a-dict"])
def test_vecnormalize_that_is_not_one(tmp_path: Path, content: bytes, expected: str) -> None:
    from picker.imports.safe_pickle import load_vecnormalize

    path = tmp_path / "vecnormalize.pkl"
    path.write_bytes(content)
    with pytest.raises(ValueError) as exc:
        load_vecnormalize(path)
    assert expected in _one_line(exc, path)
    with pytest.raises(ValueError) as exc:
        load_vecnormalize(tmp_path / "gone.pkl")
    assert "missing file" in _one_line(exc, tmp_path / "gone.pkl")


def test_unreadable_result_files_for_external_results(tmp_path: Path) -> None:
    """An evaluations.npz that is not one, a truncated one, a ragged result CSV and a missing file."""
    from picker.stats.ingest import IngestError, read_evaluations_npz, read_picker_curve_csv

    npz = tmp_path / "evaluations.npz"
    npz.write_text("timesteps,results\n")
    with pytest.raises(IngestError) as exc:
        read_evaluations_npz(npz)
    assert "not a readable .npz" in _one_line(exc, npz)
    import numpy as np

    np.savez(npz, timesteps=np.arange(3), results=np.ones((3, 2)))
    npz.write_bytes(npz.read_bytes()[:-40])
    with pytest.raises(IngestError) as exc:
        read_evaluations_npz(npz)
    assert "not a readable .npz" in _one_line(exc, npz)
    csv = tmp_path / "k6.csv"
    csv.write_text("index,mean,std\n2,900,100\n4,1026.0\n")
    with pytest.raises(IngestError) as exc:
        read_picker_curve_csv(csv)
    assert "ragged rows: line 3 has 2 fields" in _one_line(exc, csv)
    with pytest.raises(IngestError) as exc:
        read_picker_curve_csv(tmp_path / "gone.csv")
    assert "missing file" in _one_line(exc, tmp_path / "gone.csv")
