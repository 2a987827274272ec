"""picker/cli.py: command-line options generated from a dataclass."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

from picker import cli
from picker.config import schema_default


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
