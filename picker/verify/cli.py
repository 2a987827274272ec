"""``python -m picker verify RESULTS``: rerun a sample of a recorded run's jobs and compare them bit for bit.

How a reader checks a cited report without rerunning everything (issue 21). ``RESULTS`` is a project root
holding ``results/``, that ``results/`` folder, or its ``results/report/``. From the recorded config
(``results/config.json``) it reruns, each in a scratch copy of this checkout's tree, with the recorded
upstream files copied in so that nothing else reruns:

- one sub-policy (by default the config's cheapest algorithm by the job-cost model, at its first arch and
  seed), every checkpoint of it;
- one picker (by default the first scenario and variant, at the term the cost model rates cheapest, and the
  first picker seed), on the recorded scenario and members.

Each rerun job's outputs are compared with the recorded ones by picker/compare.py's rules (tables exactly,
timing columns aside; checkpoints and Q-nets byte for byte, so by sha256). The answer per job is "bitwise
equal" or "differs from step N": the first checkpoint or curve evaluation that differs ("at the final
evaluation" when only that does). Exit status 0 when every job is equal, 1 when one differs, 2 for bad input.

What equality needs: this checkout's code (the report's provenance names its commit), the recorded package
versions (listed if they differ), and in ``reproducibility: machine`` the same CPU; in ``avx2`` any x86-64 CPU
with AVX2 and FMA; in ``portable`` any x86-64 CPU. The record is ``results/``: the sha256 of a checkpoint stands for its bytes, because checkpoints are
written byte-stable.

    python -m picker verify results                  # the defaults above
    python -m picker verify results --subpolicy results/AntBulletEnv-v0/subpolicies/sac-mlp/seed1 --picker ''
    python -m picker verify --digest results         # reruns nothing: the digest of the results (digest.py)
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from picker import cli, layout
from picker.compare import COMPARED_SUFFIXES, MODEL_SUFFIXES, compare_file
from picker.config import Config, ConfigError, check_config
from picker.io import package_versions, read_json, write_json

PROG = "python -m picker verify"
#: where this checkout lives (its Snakefile, workflow/, envs/ and picker/ are what reruns)
PROJECT = Path(__file__).resolve().parents[2]
#: never copied into a scratch tree: run outputs and local environments
NOT_TREE = ("results/", "logs/", "benchmarks/", ".snakemake/", ".venv/", ".git/")


class VerifyError(ValueError):
    """Bad input to verify: the message names the value, where it came from and what is accepted."""


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker verify``."""

    results: str = field(metadata={"positional": True})
    """a project root holding results/, that results/ folder, or its results/report/"""
    subpolicy: str | None = None
    """sub-policy folder to rerun (results/<env>/subpolicies/<algo>-<arch>/seed<s>; '' for none); default: the
    config's cheapest by the job-cost model"""
    picker: str | None = None
    """picker folder to rerun (results/<env>/pickers/<scenario>/<variant>/k<term>/seed<s>; '' for none); default:
    the first scenario and variant at the cheapest term, first picker seed"""
    cores: int = 2
    """cores for the rerun jobs (Snakemake --cores)"""
    work: str = ""
    """scratch folder for the reruns (default: a new temporary folder, removed afterwards unless --keep)"""
    keep: bool = False
    """keep the scratch trees (the rerun outputs and their logs)"""
    out: str = ""
    """also write the answer as JSON here"""
    digest: bool = False
    """rerun nothing: print the digest of the run's result files (one sha256 a file, then one for all), so that two
    readers compare runs without exchanging files (picker/verify/digest.py)"""
    under: str = ""
    """with --digest: only the files whose path starts with this (e.g. results/Pendulum-v1/)"""
    against: str = ""
    """with --digest: a golden file (an earlier --digest output) to compare with; exit status 1 if it differs"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, __doc__)


def project_root(path: str | Path) -> Path:
    """The project root of ``path`` (a root, its results/ or results/report/), or a VerifyError."""
    for root in layout.root_candidates(path):
        if (root / layout.CONFIG_JSON).is_file():
            return root
    raise VerifyError(f"{path}: no {layout.CONFIG_JSON} found there; give a project root holding results/, "
                      f"its results/ folder, or results/report/ (the run's config.json is the record verify reruns)")


def recorded_config(root: Path) -> tuple[dict[str, Any], Config, dict[str, Any]]:
    """The recorded config (raw, typed) and the whole ``results/config.json`` record."""
    record = read_json(root / layout.CONFIG_JSON)
    if not isinstance(record, dict) or "config" not in record:
        raise VerifyError(f"{root / layout.CONFIG_JSON}: no 'config' key; expected the config rule's record "
                          "{config, sha256, resolved, versions, reproducibility}")
    raw = record["config"]
    try:
        check_config(raw, str(root / layout.CONFIG_JSON))
    except ConfigError as exc:
        raise VerifyError(f"the recorded config does not pass this checkout's schema: {exc}") from exc
    return raw, Config.from_dict(raw), record


@dataclass
class Job:
    """One job to rerun: its kind ("subpolicy" | "picker"), its folder (relative to the root), the recorded
    upstream folders and files copied into its scratch tree, and the rule it must be the only job of."""

    kind: str
    folder: str
    upstream: list[str]
    rule: str

    @property
    def target(self) -> str:
        return f"{self.folder}/{layout.RUN_FILES[self.kind][1]}"


def default_jobs(config: Config) -> tuple[str | None, str | None]:
    """The default sample: the cheapest sub-policy by the cost model, and the first scenario's first variant at
    the cheapest term (the first picker seed)."""
    from picker.workflow import Stages

    stages = Stages(config)
    subpolicies = stages.subpolicy_dirs()
    sub = None
    if subpolicies:
        parsed = [(layout.parse(f"{d}/summary.json")[1], d) for d in subpolicies]
        sub = min(parsed, key=lambda pd: (stages.train_seconds(_ns(pd[0])), subpolicies.index(pd[1])))[1]
    pickers = [(fields, layout.PICKER_DIR.format(**fields)) for kind, fields in stages.seeded_runs(config.picker_seeds)
               if kind == "picker"]
    pick = None
    if pickers:
        first = pickers[0][0]
        same = [(f, d) for f, d in pickers if (f["env"], f["scenario"], f["variant"], f["seed"]) ==
                (first["env"], first["scenario"], first["variant"], first["seed"])]
        pick = min(same, key=lambda fd: (stages.job_seconds("picker", fd[0]), fd[0]["term"]))[1]
    return sub, pick


def _ns(fields: dict[str, Any]) -> Any:
    from types import SimpleNamespace

    return SimpleNamespace(**fields)


def plan(root: Path, config: Config, subpolicy: str | None, picker: str | None) -> list[Job]:
    """The jobs to rerun, each checked against the record before any compute."""
    default_sub, default_pick = default_jobs(config)
    subpolicy = default_sub if subpolicy is None else subpolicy
    picker = default_pick if picker is None else picker
    jobs = []
    for kind, folder, rule in (("subpolicy", subpolicy, "subpolicies"), ("picker", picker, "pickers")):
        if not folder:
            continue
        folder = folder.rstrip("/")
        parsed = layout.parse(f"{folder}/{layout.RUN_FILES[kind][1]}")
        if parsed is None or parsed[0] != kind:
            other = [k for k, (_, name) in layout.RUN_FILES.items() if (layout.parse(f"{folder}/{name}") or ("",))[0] == k]
            what = f"a {other[0]} folder" if other else "not a results folder"
            raise VerifyError(f"--{kind} {folder!r}: {what}; expected {layout.RUN_FILES[kind][0]} (relative to the "
                              "project root)")
        fields = parsed[1]
        recorded = root / folder / layout.RUN_FILES[kind][1]
        if not recorded.is_file():
            raise VerifyError(f"--{kind} {folder!r}: {recorded} is not in the record; verify compares a rerun with "
                              "recorded outputs, so the job must have run there")
        upstream = [layout.CONFIG_JSON]
        if kind == "picker":
            upstream.append(layout.SCENARIO_JSON.format(**fields))
            subs = root / layout.RESULTS / fields["env"] / "subpolicies"
            external = root / layout.RESULTS / fields["env"] / "external"
            upstream += [str(p.relative_to(root)) for base in (subs, external) if base.is_dir()
                         for p in sorted(base.glob("*/*" if base == subs else "*"))]
        jobs.append(Job(kind, folder, upstream, rule))
    if not jobs:
        raise VerifyError("nothing to rerun: the config has no sub-policy or picker, and none was named")
    return jobs


def tree_files(root: Path) -> list[str]:
    """This checkout's files (tracked and untracked, not ignored), without run outputs."""
    try:
        listed = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                                capture_output=True, check=True).stdout.decode().split("\0")
    except (OSError, subprocess.CalledProcessError):
        listed = [str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()]
    return sorted(f for f in listed if f and not f.startswith(NOT_TREE) and "__pycache__/" not in f
                  and (root / f).is_file())


#: the modification time every copied code file gets: older than any record, so that Snakemake never takes a
#: checkout newer than the results (an env spec an input of the scenarios) for a reason to rerun their upstream
CODE_MTIME = 946684800  # 2000-01-01


def scratch_tree(dest: Path, root: Path, job: Job, raw_config: dict[str, Any]) -> None:
    """``dest``: this checkout's tree, the recorded config as config/verify.yaml, the job's recorded upstream."""
    code = [*tree_files(PROJECT)]
    for rel in code:
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(PROJECT / rel, dest / rel)
    (dest / "config").mkdir(exist_ok=True)
    (dest / "config" / "verify.yaml").write_text(yaml.safe_dump(raw_config, sort_keys=False))
    for rel in [*code, "config/verify.yaml"]:
        os.utime(dest / rel, (CODE_MTIME, CODE_MTIME))
    for rel in job.upstream:  # copy2 keeps modification times: Snakemake sees them as up to date
        source, target = root / rel, dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        if source.is_dir():
            shutil.copytree(source, target, copy_function=shutil.copy2)
        elif source.is_file():
            shutil.copy2(source, target)


def snakemake(tree: Path, job: Job, cores: int, *extra: str) -> subprocess.CompletedProcess:
    # the target first: --configfile, --rerun-triggers and --quiet would each take a later positional as theirs
    command = [sys.executable, "-m", "snakemake", job.target, "--cores", str(cores), "--configfile",
               "config/verify.yaml", "--rerun-triggers", "mtime", *extra]
    return subprocess.run(command, cwd=tree, capture_output=True, text=True)


def planned_rules(tree: Path, job: Job) -> dict[str, int]:
    """Rule -> job count of a dry run of the rerun: it must be exactly ``{job.rule: 1}``."""
    out = snakemake(tree, job, 1, "-n", "--quiet", "rules")
    if out.returncode != 0:
        raise VerifyError(f"dry run of {job.target} in {tree} failed:\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
    counts = {}
    for line in (out.stdout + out.stderr).splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] not in {"total", "count"}:
            counts[parts[0]] = int(parts[1])
    return counts


@dataclass
class Answer:
    """One rerun job's comparison: ``equal`` files, ``differences`` (file -> first difference), the step of the
    first difference (None when equal, or when it is only at the final evaluation)."""

    kind: str
    folder: str
    files: int = 0
    differences: dict[str, str] = field(default_factory=dict)
    first_step: int | None = None
    missing: list[str] = field(default_factory=list)

    @property
    def equal(self) -> bool:
        return self.files > 0 and not self.differences and not self.missing

    @property
    def verdict(self) -> str:
        if self.equal:
            return f"bitwise equal ({self.files} files)"
        if self.missing:
            return f"differs: the rerun lacks {', '.join(self.missing)}"
        where = f"from step {self.first_step}" if self.first_step is not None else "at the final evaluation"
        tables = [rel for rel in self.differences if Path(rel).suffix not in MODEL_SUFFIXES]
        if not tables:  # every return, length and selection is equal: only an archive's bytes
            where = (f"in its model files' bytes only, from step {self.first_step}" if self.first_step is not None
                     else "in its model files' bytes only") + " (every evaluation table is equal)"
        return f"differs {where} ({len(self.differences)} of {self.files} files)"


def _step(name: str) -> int | None:
    digits = "".join(ch for ch in Path(name).stem if ch.isdigit())
    return int(digits) if Path(name).stem.startswith("step") and digits else None


def first_curve_step(recorded: Path, rerun: Path) -> int | None:
    """The first ``timesteps`` entry of two evaluations.npz whose returns (or lengths) differ."""
    with np.load(recorded, allow_pickle=False) as a, np.load(rerun, allow_pickle=False) as b:
        steps = a["timesteps"]
        if a["timesteps"].shape != b["timesteps"].shape or not np.array_equal(a["timesteps"], b["timesteps"]):
            return int(steps[0]) if steps.size else None
        for i, step in enumerate(steps):
            if any(not np.array_equal(a[k][i], b[k][i], equal_nan=True) for k in ("results", "ep_lengths", "decisions")
                   if k in a.files and k in b.files):
                return int(step)
    return None


def compare_job(root: Path, tree: Path, kind: str, folder: str) -> Answer:
    """Compare the rerun job folder in ``tree`` with the recorded one in ``root``, file by file."""
    answer = Answer(kind, folder)
    recorded_dir, rerun_dir = root / folder, tree / folder
    dropped: set[str] = set()
    steps = []
    for path in sorted(p for p in recorded_dir.rglob("*") if p.is_file()):
        rel = path.relative_to(recorded_dir)
        other = rerun_dir / rel
        if path.suffix not in COMPARED_SUFFIXES + MODEL_SUFFIXES:
            continue
        answer.files += 1
        if not other.is_file():
            answer.missing.append(str(rel))
            continue
        diff = compare_file(path, other, dropped, (root, tree))
        if diff is None:
            continue
        answer.differences[str(rel)] = diff
        if path.suffix == ".zip" and _step(path.name) is not None:
            steps.append(_step(path.name))
        elif path.name == "evaluations.npz":
            step = first_curve_step(path, other)
            if step is not None:
                steps.append(step)
    answer.first_step = min(steps) if steps else None
    return answer


def version_changes(record: dict[str, Any]) -> list[str]:
    recorded, now = record.get("versions") or {}, package_versions()
    return [f"{name} {recorded[name]} recorded, {now.get(name, 'absent')} here" for name in sorted(recorded)
            if now.get(name) != recorded[name]]


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    if args.digest:
        from picker.verify import digest

        try:
            return digest.main(digest.results_root(args.results), args.under, args.against)
        except (VerifyError, digest.DigestError) as exc:
            print(f"verify: {exc}", file=sys.stderr)
            return 2
    if args.under or args.against:
        print("verify: --under and --against go with --digest", file=sys.stderr)
        return 2
    try:
        root = project_root(args.results)
        raw, config, record = recorded_config(root)
        jobs = plan(root, config, args.subpolicy, args.picker)
        if args.cores < 1:
            raise VerifyError(f"--cores {args.cores}: must be at least 1")
    except VerifyError as exc:
        print(f"verify: {exc}", file=sys.stderr)
        return 2
    mode = (record.get("reproducibility") or {}).get("mode", "not recorded")
    determinism = (record.get("reproducibility") or {}).get("determinism", "not recorded")
    print(f"verify: {root / layout.CONFIG_JSON}: reproducibility {mode} ({determinism})")
    for change in version_changes(record):
        print(f"verify: versions differ, equality is not promised: {change}")
    work = Path(args.work) if args.work else Path(tempfile.mkdtemp(prefix="picker-verify-"))
    answers = []
    try:
        for job in jobs:
            tree = work / job.kind
            if tree.exists():
                shutil.rmtree(tree)
            scratch_tree(tree, root, job, raw)
            try:
                counts = planned_rules(tree, job)
            except VerifyError as exc:
                print(f"verify: {exc}", file=sys.stderr)
                return 2
            if counts != {job.rule: 1}:
                print(f"verify: rerunning {job.target} would run {counts}, not only one {job.rule} job: the record "
                      f"in {root} lacks an upstream file, or it is older than its inputs", file=sys.stderr)
                return 2
            print(f"verify: rerunning {job.folder} ...", flush=True)
            done = snakemake(tree, job, args.cores)
            (tree / "verify.log").write_text(done.stdout + done.stderr)
            if done.returncode != 0:
                print(f"verify: the rerun of {job.target} failed (log: {tree / 'verify.log'}):\n"
                      f"{done.stderr[-2000:]}", file=sys.stderr)
                return 1
            answer = compare_job(root, tree, job.kind, job.folder)
            answers.append(answer)
            print(f"verify: {job.folder}: {answer.verdict}")
            for rel, diff in list(answer.differences.items())[:5]:
                print(f"verify:     {rel}: {diff}")
    finally:
        if not args.keep and not args.work:
            shutil.rmtree(work, ignore_errors=True)
    if args.out:
        write_json(args.out, {"results": str(root), "reproducibility": mode, "versions_differ": version_changes(record),
                              "jobs": [{"kind": a.kind, "folder": a.folder, "verdict": a.verdict, "equal": a.equal,
                                        "first_step": a.first_step, "files": a.files, "differences": a.differences,
                                        "missing": a.missing} for a in answers]})
    return 0 if all(a.equal for a in answers) else 1
