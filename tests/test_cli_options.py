"""picker/cli.py: command-line options generated from a dataclass, and every command's options through it."""

from __future__ import annotations

import argparse
import importlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

from picker import cli
from picker.__main__ import COMMANDS
from picker.__main__ import main as picker_main
from picker.config import schema_default

ROOT = Path(__file__).resolve().parent.parent


@dataclass(kw_only=True)
class Sample:
    """Every mapping of picker/cli.py once."""

    kind: Literal["alpha", "beta"] = field(metadata={"positional": True})
    """what to run"""
    name: str
    """the run's name"""
    count: int = 3
    """how many times"""
    ratio: float | None = None
    """an optional ratio"""
    tags: list[str] = field(default_factory=list)
    """any number of tags"""
    needed: list[int]
    """at least one integer"""
    flag: bool = False
    """switch it on"""
    pick: str = field(default="x", metadata={"choices": ("x", "y")})
    """one of x, y"""
    where: Path | None = None
    """a folder"""
    params: dict = field(default_factory=dict, metadata={"parse": json.loads})
    """a JSON object"""
    seed: int = schema_default("evaluation.seed")
    """first reset seed, 100% the schema's"""
    hidden: float = field(default=1.5, metadata={"cli": False})
    """not an option"""


@dataclass
class Child(Sample):
    extra: int = 0
    """a field of the subclass"""


@dataclass
class Undocumented:
    documented: int = 1
    """has help"""
    bare: int = 2


@dataclass
class TrueFlag:
    on: bool = True
    """a flag that is on by default"""


@dataclass
class Unmapped:
    table: dict[str, int] = field(default_factory=dict)
    """no option type for this"""


def _parse(argv: list[str], cls: type = Sample):
    return cli.parse(cls, argv, "prog")


def _help(cls: type = Sample) -> str:
    return " ".join(cli.parser(cls, "prog", "the description").format_help().split())


def test_defaults_required_and_types() -> None:
    args = _parse(["alpha", "--name", "n", "--needed", "1", "2"])
    assert args == Sample(kind="alpha", name="n", needed=[1, 2])
    assert (args.count, args.ratio, args.tags, args.flag, args.pick, args.where, args.params) == (3, None, [], False, "x",
                                                                                                   None, {})
    assert args.seed == 1_000_000 and args.hidden == 1.5
    full = _parse(["beta", "--name", "n", "--count", "4", "--ratio", "0.5", "--tags", "a", "b", "--needed", "7", "--flag",
                   "--pick", "y", "--where", "d", "--params", '{"lr": 1}', "--seed", "5"])
    assert (full.kind, full.count, full.ratio, full.tags, full.needed, full.flag, full.pick, full.where, full.params,
            full.seed) == ("beta", 4, 0.5, ["a", "b"], [7], True, "y", Path("d"), {"lr": 1}, 5)
    assert _parse(["alpha", "--name", "n", "--needed", "1", "--tags"]).tags == []  # "*": no values is fine


@pytest.mark.parametrize("argv, message", [
    (["alpha", "--needed", "1"], "the following arguments are required: --name"),
    (["alpha", "--name", "n"], "the following arguments are required: --needed"),
    (["alpha", "--name", "n", "--needed"], "argument --needed: expected at least one argument"),
    (["gamma", "--name", "n", "--needed", "1"], "argument kind: invalid choice: 'gamma'"),
    (["alpha", "--name", "n", "--needed", "1", "--pick", "z"], "argument --pick: invalid choice: 'z'"),
    (["alpha", "--name", "n", "--needed", "x"], "argument --needed: invalid int value: 'x'"),
    (["alpha", "--name", "n", "--needed", "1", "--hidden", "2"], "unrecognized arguments: --hidden 2"),
    (["alpha", "--name", "n", "--needed", "1", "--params", "{"], "argument --params: invalid loads value"),
])
def test_bad_command_lines_exit_2(argv: list[str], message: str, capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as exc:
        _parse(argv)
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_docstrings_and_defaults_are_the_help() -> None:
    text = _help()
    assert "usage: prog [-h] --name NAME" in text and "{alpha,beta}" in text and "the description" in text
    for expected in ("{alpha,beta} what to run", "--name NAME the run's name", "--count COUNT how many times (default: 3)",
                     "--ratio RATIO an optional ratio", "--tags [TAGS ...] any number of tags",
                     "--needed NEEDED [NEEDED ...] at least one integer", "--flag switch it on",
                     "--pick {x,y} one of x, y (default: x)", "--params PARAMS a JSON object",
                     "--seed SEED first reset seed, 100% the schema's (default: 1000000)"):
        assert expected in text
    assert "--hidden" not in text and "(default: None)" not in text and "(default: False)" not in text


def test_docstrings_follow_the_mro() -> None:
    assert cli.field_docs(Child)["name"] == "the run's name" and cli.field_docs(Child)["extra"] == "a field of the subclass"
    assert "--extra EXTRA a field of the subclass (default: 0)" in _help(Child)
    assert _parse(["alpha", "--name", "n", "--needed", "1", "--extra", "2"], Child).extra == 2


@pytest.mark.parametrize("cls, message", [
    (Undocumented, r"Undocumented\.bare has no docstring"),
    (TrueFlag, r"TrueFlag\.on: a bool field is a --flag and must default to False"),
    (Unmapped, r"Unmapped\.table: type .* has no option mapping"),
])
def test_unusable_dataclasses_fail_when_the_parser_is_built(cls: type, message: str) -> None:
    with pytest.raises(cli.ArgsError, match=message):
        cli.parser(cls, "prog")


# ---- the commands ----

STAGES = list(COMMANDS)


def _parsers(parser: argparse.ArgumentParser, prog: str = ""):
    """(prog, parser) of ``parser`` and of each of its sub-commands."""
    yield parser.prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _parsers(sub)


def _stage_parser(name: str) -> argparse.ArgumentParser:
    return importlib.import_module(COMMANDS[name][0]).parser()


def test_every_stage_has_a_cli_module() -> None:
    assert [COMMANDS[name][0] for name in STAGES] == [f"picker.{name}.cli" for name in STAGES]


@pytest.mark.parametrize("name", STAGES)
def test_every_option_of_every_command_has_help(name: str) -> None:
    progs = []
    for prog, parser in _parsers(_stage_parser(name)):
        progs.append(prog)
        assert parser.prog.startswith(f"python -m picker {name}")
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            assert action.help and action.help.strip(), f"{prog} {action.option_strings or action.dest}: no help"
    assert progs == ([f"python -m picker {name}"] + ([f"python -m picker {name} fetch", f"python -m picker {name} convert"]
                                                      if name == "imports" else []))


def _shell_commands() -> list[tuple[str, list[str]]]:
    """(command, --flags) of every ``python -m picker`` call in the Snakemake rules' shell strings."""
    calls = []
    for smk in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        for block in re.findall(r"shell:\n((?:\s+\"[^\n]*\"\n)+)", smk.read_text()):
            shell = "".join(re.findall(r"\"(.*)\"", block))
            found = re.search(r"python -m picker (\w+)(?: (fetch|convert|batch))?", shell)
            if found:
                calls.append((" ".join(filter(None, found.groups())), re.findall(r"(--[a-z0-9-]+)", shell)))
    return calls


def test_the_rules_flags_are_the_commands_options() -> None:
    calls = _shell_commands()
    assert {c for c, _ in calls} >= {"config", "subpolicies", "imports fetch", "imports convert", "scenarios", "pickers", "baselines",
                                      "baselines batch",
                                      "audit", "stats", "report"}
    parsers = {prog.removeprefix("python -m picker "): p for name in STAGES for prog, p in _parsers(_stage_parser(name))}
    parsers["baselines batch"] = importlib.import_module("picker.baselines.cli").batch_parser()  # argv[0] == "batch"
    for command, flags in calls:
        known = {s for action in parsers[command]._actions for s in action.option_strings}
        assert set(flags) <= known, f"{command}: the rules pass {sorted(set(flags) - known)}, unknown to the command"


def _command_help(argv: list[str], capsys: pytest.CaptureFixture) -> str:
    with pytest.raises(SystemExit) as exc:
        picker_main([*argv, "--help"])
    assert exc.value.code == 0
    return " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize("argv, expected", [
    (["subpolicies"], ["--eval-seed EVAL_SEED reset seed of each evaluation's first episode (never a training seed) "
                       "(default: 1000000)", "--preset PRESET hyperparameter preset in the env spec (default: paper)",
                       "--hyperparams HYPERPARAMS JSON object of extra algorithm keyword arguments"]),
    (["imports", "fetch"], ["--sha256-policy {require,trust-on-first-use} external.sha256_policy (an entry's own "
                            "sha256_policy wins) (default: require)", "--retries RETRIES download attempts in all (default: 4)"]),
    (["imports", "convert"], ["--episodes EPISODES deterministic evaluation episodes (default: 10)",
                              "--threads THREADS torch threads (default: 1)"]),
    (["scenarios"], ["--summaries SUMMARIES [SUMMARIES ...] sub-policy and/or external summary.json files"]),
    (["pickers"], ["--final-seed FINAL_SEED base; the run uses final_seed + 1000 * seed (default: 2000000)",
                   "--final-episodes FINAL_EPISODES greedy episodes of the final evaluation (default: 50)",
                   "--td-update {auto,fused,reference} how the TD update is computed", "(default: auto)"]),
    (["baselines"], ["{member,random-picker,random-actions,oracle} the baseline:",
                     "--final-seed FINAL_SEED base; episodes start at final_seed + 1000 * seed (default: 2000000)"]),
    (["stats"], ["files result files to read (default: discover under --results)",
                 "--config CONFIG resolved config (written by the config rule) (default: results/config.json)"]),
    (["report"], ["--no-pdf write report.tex but do not compile it", "--benchmarks [BENCHMARKS ...] Snakemake benchmark"]),
])
def test_help_shows_the_docstrings_and_defaults(argv: list[str], expected: list[str], capsys: pytest.CaptureFixture) -> None:
    text = _command_help(argv, capsys)
    for snippet in expected:
        assert snippet in text


def test_imports_help_lists_its_steps(capsys: pytest.CaptureFixture) -> None:
    assert picker_main(["imports"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "fetch download and verify a url:/hub: entry" in text and "convert verify, convert and re-evaluate" in text
    assert picker_main(["imports", "bogus"]) == 2
    assert "python -m picker imports: unknown step 'bogus'; known: fetch, convert" in capsys.readouterr().err


@pytest.mark.parametrize("name, dest, key", [
    ("subpolicies", "eval_seed", "evaluation.seed"), ("subpolicies", "eval_episodes", "evaluation.episodes"),
    ("subpolicies", "threads", "threads"), ("subpolicies", "preset", "subpolicies.preset"),
    ("pickers", "final_seed", "evaluation.final_seed"), ("pickers", "final_episodes", "evaluation.final_episodes"),
    ("pickers", "td_update", "picker.td_update"), ("baselines", "final_seed", "evaluation.final_seed"),
    ("imports fetch", "sha256_policy", "external.sha256_policy"), ("imports convert", "eval_seed", "evaluation.seed"),
])
def test_restated_defaults_come_from_the_schema(name: str, dest: str, key: str) -> None:
    parsers = {prog.removeprefix("python -m picker "): p for stage in STAGES for prog, p in _parsers(_stage_parser(stage))}
    assert parsers[name].get_default(dest) == schema_default(key)
