"""Command-line options generated from a dataclass, so each argument is written once (issue 14).

A stage's ``Args`` is a dataclass whose every field is followed by a one-line attribute docstring
(CleanRL style); :func:`add_options` turns each field into an option whose help is that docstring::

    @dataclass
    class Args:
        env: str
        \"\"\"env spec name (envs/<env>.yaml)\"\"\"
        eval_seed: int = schema_default("evaluation.seed")
        \"\"\"reset seed of the first episode\"\"\"

Mapping: ``eval_seed`` -> ``--eval-seed``; ``int``/``float``/``str``/``Path`` -> ``type``; ``bool`` (default
False) -> a ``store_true`` flag; ``list[X]`` -> ``nargs`` (``+`` without a default, else ``*``); ``Literal[...]``
-> ``choices``; ``X | None = None`` -> optional; no default -> required. ``field(metadata=...)`` keys:
``positional`` (True: a positional argument), ``choices``, ``parse`` (the ``type`` callable, e.g.
``json.loads``) and ``cli`` (False: not an option; the field keeps its default). A field without a
docstring is an :class:`ArgsError` when the parser is built, so every option has help.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import textwrap
import types
import typing
from pathlib import Path
from typing import Any, Literal, TypeVar

T = TypeVar("T")
SCALARS = (int, float, str, Path)


class ArgsError(TypeError):
    """A dataclass that cannot become command-line options; the message names the class and the field."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the description's line breaks (module docstrings with examples); wraps the options' help."""


def field_docs(cls: type) -> dict[str, str]:
    """Field name -> its attribute docstring (whitespace collapsed), over the class's MRO (a subclass's wins)."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(klass)))
        except (OSError, TypeError) as exc:  # no source (an interactive or generated class)
            raise ArgsError(f"{klass.__qualname__}: cannot read its source for the field docstrings ({exc})") from exc
        body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
        for node, after in zip(body, body[1:]):
            if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(after, ast.Expr)
                    and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str)):
                docs[node.target.id] = " ".join(after.value.value.split())
    return docs


def _strip_none(hint: Any) -> Any:
    """``X | None`` -> X (any other hint unchanged)."""
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        rest = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(rest) == 1:
            return rest[0]
    return hint


def _option(cls: type, f: dataclasses.Field, hint: Any, doc: str) -> tuple[list[str], dict[str, Any]]:
    """The ``add_argument`` names and keyword arguments of one field."""
    where = f"{cls.__qualname__}.{f.name}"
    has_default = f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
    default = (f.default if f.default is not dataclasses.MISSING
               else f.default_factory() if f.default_factory is not dataclasses.MISSING else None)
    positional = bool(f.metadata.get("positional"))
    kwargs: dict[str, Any] = {"help": doc.replace("%", "%%")}
    hint = _strip_none(hint)
    origin = typing.get_origin(hint)
    if hint is bool:
        if default is not False or positional:
            raise ArgsError(f"{where}: a bool field is a --flag and must default to False")
        kwargs["action"] = "store_true"
    elif origin is list and typing.get_args(hint) and typing.get_args(hint)[0] in SCALARS:
        kwargs |= {"nargs": "*" if has_default else "+", "type": typing.get_args(hint)[0]}
    elif origin is Literal:
        values = typing.get_args(hint)
        kwargs |= {"choices": list(values), "type": type(values[0])}
    elif hint in SCALARS:
        kwargs["type"] = hint
    elif "parse" not in f.metadata:
        raise ArgsError(f"{where}: type {hint!r} has no option mapping; give field(metadata={{'parse': callable}})")
    if "parse" in f.metadata:
        kwargs["type"] = f.metadata["parse"]
    if "choices" in f.metadata:
        kwargs["choices"] = list(f.metadata["choices"])
    if has_default:
        kwargs["default"] = default
        if not (default is None or default is False or default in ("", [], {})):  # nothing worth showing
            kwargs["help"] += f" (default: {default})".replace("%", "%%")
        if positional and "nargs" not in kwargs:
            kwargs["nargs"] = "?"
    elif not positional:
        kwargs["required"] = True
    if positional:
        return [f.name], kwargs
    return ["--" + f.name.replace("_", "-")], kwargs | {"dest": f.name}


def add_options(parser: argparse.ArgumentParser, cls: type) -> argparse.ArgumentParser:
    """Add one argument per field of the dataclass ``cls`` to ``parser``; raise :class:`ArgsError` for a field
    without a docstring or with a type that has no mapping."""
    if not dataclasses.is_dataclass(cls):
        raise ArgsError(f"{cls!r} is not a dataclass")
    docs, hints = field_docs(cls), typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if f.metadata.get("cli", True) is False:
            continue
        if not docs.get(f.name):
            raise ArgsError(f"{cls.__qualname__}.{f.name} has no docstring; write its help as a \"\"\"...\"\"\" line "
                            f"below the field")
        names, kwargs = _option(cls, f, hints[f.name], docs[f.name])
        parser.add_argument(*names, **kwargs)
    return parser


def parser(cls: type, prog: str, description: str | None = None) -> argparse.ArgumentParser:
    """A parser with one option per field of ``cls`` (:func:`add_options`)."""
    return add_options(argparse.ArgumentParser(prog=prog, description=description, formatter_class=HelpFormatter), cls)


def from_namespace(cls: type[T], namespace: argparse.Namespace) -> T:
    """An instance of ``cls`` from the parsed values of its fields (other attributes, e.g. a sub-command, ignored)."""
    values = vars(namespace)
    return cls(**{f.name: values[f.name] for f in dataclasses.fields(cls) if f.name in values})


def parse(cls: type[T], argv: list[str], prog: str, description: str | None = None) -> T:
    """Parse ``argv`` into an instance of ``cls``; argparse exits with status 2 on a bad command line."""
    return from_namespace(cls, parser(cls, prog, description).parse_args(argv))


__all__ = ["ArgsError", "HelpFormatter", "add_options", "field_docs", "from_namespace", "parse", "parser"]
