"""A corrupt or unreadable model zip is refused in one line that names the file and what is wrong."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import pytest
import torch

from picker.external.sb3zip import ZipFormatError, read_zip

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
