"""``python -m picker verify --digest RESULTS``: one line that stands for a run's results, and a golden check.

Two readers compare their runs by the digest alone, without exchanging files: it is the sha256 over every
result file's sha256 (picker/compare.py's :func:`~picker.compare.run_digest`: tables by content, timing keys
and columns dropped, model files by their byte-stable bytes, ``results/config.json`` left out because it
describes the machine). The printout is also the golden file's format:

    <sha256>  results/<file>          one line a file, in path order
    digest <sha256> (<n> files)

``--against GOLDEN`` compares the run with such a file (CI: ``tests/portable/golden-portable.txt``, the
smoke-size portable run). When they differ it prints, per stage (:func:`picker.layout.stage`: sub-policies,
scenarios, pickers, ..., stats), how many files are equal, differ, or only one side has, so that a reader
sees where two runs part; then the first file that differs, the files only one side has, and the CPU and
versions this ran on, so that a failure on a new CI machine says which machine broke the promise.
"""

from __future__ import annotations

import platform
from pathlib import Path

from picker.compare import run_digest
from picker.io import package_versions, sha256_file
from picker.layout import STAGES, root_candidates, stage

#: the packages whose versions a digest depends on (all of them are pinned by constraints.txt)
VERSIONED = ("torch", "numpy", "stable-baselines3", "sb3-contrib", "gymnasium", "pybullet", "pybullet_envs_gymnasium")


class DigestError(ValueError):
    """A golden file that cannot be read: the message names it and the format expected."""


def format_digest(digest: str, shas: dict[str, str]) -> str:
    return "".join(f"{sha}  {rel}\n" for rel, sha in shas.items()) + f"digest {digest} ({len(shas)} files)\n"


def parse_digest(path: Path) -> tuple[str, dict[str, str]]:
    """(digest, {file: sha256}) of a golden file in :func:`format_digest`'s format."""
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise DigestError(f"--against {path}: cannot be read ({exc.strerror})") from exc
    shas, digest = {}, None
    for number, line in enumerate(lines, start=1):
        if line.startswith("digest "):
            digest = line.split()[1]
        elif line.strip() and not line.startswith(("#", "verify:")):  # verify: the command's own notes
            sha, _, rel = line.partition("  ")
            if len(sha) != 64 or not rel:
                raise DigestError(f"--against {path}, line {number}: {line!r} is not '<sha256>  <path>'; expected "
                                  "the output of python -m picker verify --digest")
            shas[rel] = sha
    if digest is None:
        raise DigestError(f"--against {path}: no 'digest <sha256>' line; expected the output of "
                          "python -m picker verify --digest")
    return digest, shas


def machine() -> str:
    """This machine's CPU model and the kernels torch and numpy run, and the versions a digest depends on."""
    import torch

    from picker.reproducibility import _numpy_dispatch

    from picker.report.provenance import machine_info

    cpu = machine_info()["cpu"]
    versions = package_versions()
    listed = ", ".join(f"{name} {versions.get(name, 'absent')}" for name in VERSIONED)
    active = "+".join(_numpy_dispatch()[1]) or "baseline"
    return (f"CPU {cpu} (in this process, unpinned: torch kernels {torch.backends.cpu.get_cpu_capability()}, numpy {active}); "
            f"Python {platform.python_version()}; {listed}")


def compare(golden: tuple[str, dict[str, str]], digest: str, shas: dict[str, str]) -> list[str]:
    """What differs between a golden digest and this run's, in path order (empty when the digests agree)."""
    want_digest, want = golden
    if want_digest == digest and want == shas:
        return []
    out = [f"{rel}: sha256 {shas[rel][:16]} here, {want[rel][:16]} in the golden file"
           for rel in sorted(set(want) & set(shas)) if want[rel] != shas[rel]]
    out += [f"{rel}: in the golden file, not in this run" for rel in sorted(set(want) - set(shas))]
    out += [f"{rel}: in this run, not in the golden file" for rel in sorted(set(shas) - set(want))]
    return out or [f"digest {digest[:16]} here, {want_digest[:16]} in the golden file (its lines do not add up to it)"]


#: the columns of :func:`stage_table`, after the stage's name
STAGE_COLUMNS = ("equal", "differ", "only in run", "only in golden")


def stage_counts(want: dict[str, str], shas: dict[str, str]) -> dict[str, tuple[int, int, int, int]]:
    """Stage -> (equal, differ, only in this run, only in the golden file) file counts of a golden file's
    ``{file: sha256}`` and this run's, in :data:`~picker.layout.STAGES` order, for each stage either side has a
    file of."""
    counts = {name: [0, 0, 0, 0] for name in STAGES}
    for rel in set(want) | set(shas):
        column = (2 if rel not in want else 3 if rel not in shas else 0 if want[rel] == shas[rel] else 1)
        counts[stage(rel)][column] += 1
    return {name: tuple(row) for name, row in counts.items() if any(row)}


def stage_table(counts: dict[str, tuple[int, int, int, int]]) -> list[str]:
    """:func:`stage_counts` as aligned lines (a header, then one row a stage), each starting ``verify:`` so
    that a captured output read as a golden file skips them."""
    rows = [("stage", *STAGE_COLUMNS), *((name, *map(str, row)) for name, row in counts.items())]
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = []
    for name, *cells in rows:  # the stage's name to the left, the counts to the right
        lines.append("verify: " + "  ".join([name.ljust(widths[0]), *(c.rjust(w) for c, w in zip(cells, widths[1:]))]))
    return lines


def results_root(path: str | Path) -> Path:
    """The project root of ``path`` (a root holding results/, its results/ or results/report/, as
    :func:`picker.layout.root_candidates`): a digest needs no config.json, so a run stopped early
    (``--until pickers``) has one too."""
    for root in root_candidates(path):
        if (root / "results").is_dir():
            return root
    raise DigestError(f"{path}: no results/ folder there; give a project root holding results/, its results/ "
                      "folder, or results/report/")


def main(root: Path, under: str, against: str) -> int:
    """Print the digest of ``root``'s results (only paths starting with ``under``); with ``against``, compare."""
    golden = parse_digest(Path(against)) if against else None
    digest, shas = run_digest(root, under)
    if not shas:
        print(f"verify: no result file under {root / 'results'}" + (f" starting with {under!r}" if under else ""))
        return 2
    print(format_digest(digest, shas), end="")
    config_json = root / "results" / "config.json"
    if config_json.is_file():
        print(f"verify: results/config.json's sha256 {sha256_file(config_json)[:16]} (not in the digest)")
    if golden is None:
        return 0
    differences = compare(golden, digest, shas)
    if not differences:
        print(f"verify: the digest equals {against} ({len(shas)} files) on {machine()}")
        return 0
    for line in stage_table(stage_counts(golden[1], shas)):
        print(line)
    print(f"verify: the digest DIFFERS from {against}: {len(differences)} file(s); the first: {differences[0]}")
    for line in differences[1:6]:
        print(f"verify:     {line}")
    print(f"verify: ran on {machine()}")
    return 1
