"""The README and docs/ say nothing that does not exist: every link resolves and every command parses.

Which text counts:

- **links**: every inline Markdown link or image, ``[text](target)`` / ``![alt](target)``, outside code, in
  ``README.md`` and ``docs/*.md``. A relative target must be an existing file or folder (relative to the page);
  a ``#anchor`` must be a heading of the target page (GitHub's slugs). ``http(s):`` and ``mailto:`` links are not
  fetched.
- **commands**: every line of a fenced ``bash`` block (the fence may be indented; ``\\`` continues a line, ``#``
  starts a comment, ``&&`` joins commands, ``VAR=value`` prefixes are dropped). Each command is checked by the
  cheapest run that shows it parses:

  | command | check |
  |---|---|
  | ``python -m picker SUBCOMMAND ...`` | ``python -m picker SUBCOMMAND --help`` |
  | ``python -m MODULE ...`` (``tools.fixtures``, ...) | ``python -m MODULE --help`` |
  | ``python -m picker.reproducibility MODE`` (only prints ``export`` lines) | run as written |
  | ``python tools/X.py ...``, ``python bench/X.py ...`` | ``python tools/X.py --help`` |
  | ``snakemake ...`` | the same arguments as a dry run: ``-n --nolock ... --quiet all`` |
  | ``snakemake --unlock`` / ``--cleanup-metadata`` (they change ``.snakemake/``) | each option is in ``snakemake --help`` |
  | ``bash X.sh [--flag]`` | the script exists and handles each flag |
  | ``pytest [PATH ...]`` | each path exists |
  | ``eval "$(COMMAND)"`` | ``COMMAND``, as above |

  Anything else fails, naming the page and line: teach this table the new kind of command.
- **YAML**: every fenced ``yaml`` block parses.
- **paths**: a path in inline code that starts with a folder of the tree (``picker/``, ``tools/``, ``config/``, ...)
  and has no placeholder (``{env}``, ``<Name>``, ``*``) exists.

A dry run of ``config/external.yaml`` needs the checkpoints that the docs' preceding command makes
(``python -m tools.fixtures fixtures/external``); the test makes them there once if they are missing.

The two set-up-and-go lines that ``.ci/run`` runs must stay in the README, exactly, and the README links every
page of ``docs/``.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import pytest
import yaml
from tiers import TIERS

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: the README's set-up-and-go commands, which .ci/run runs as the README gives them
SETUP_LINES = ["bash install.sh && .venv/bin/snakemake --cores 2", "bash install.sh --test && .venv/bin/pytest"]
#: snakemake options that change .snakemake/ (locks, metadata) even with -n: checked against --help only
NOT_DRY_RUNNABLE = {"--unlock", "--cleanup-metadata"}
#: modules whose command only prints, so it is run as written
RUN_AS_WRITTEN = {"picker.reproducibility"}
#: what a dry run of a config needs made first, by the command the docs give before it
PREPARE = {"config/external.yaml": (Path("fixtures/external/manifest.json"),
                                    [PYTHON, "-m", "tools.fixtures", "fixtures/external"])}

FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>```+|~~~+)[ \t]*(?P<info>[\w+-]*)[^\n]*$")
LINK = re.compile(r"!?\[(?P<text>[^\]]*)\]\((?P<target>[^)\s]+)(?:\s+\"[^\"]*\")?\)")
INLINE_CODE = re.compile(r"(`+)(?:(?!\1).)+?\1")


@dataclass
class Block:
    page: Path
    line: int  # 1-based line of the block's first content line
    info: str
    lines: list[str]


@dataclass
class Check:
    """One subprocess that shows a command parses, with every place in the docs that gives such a command."""

    argv: tuple[str, ...]
    expect: str = "exit 0"  # or "options in help", "exports"
    options: tuple[str, ...] = ()
    prepare: tuple | None = None
    sources: list[str] = field(default_factory=list)


def where(page: Path, line: int) -> str:
    return f"{page.relative_to(ROOT)}:{line}"


def blocks(page: Path) -> list[Block]:
    """Fenced code blocks of a page, in order."""
    found, current, closing, indent = [], None, None, ""
    for number, text in enumerate(page.read_text().splitlines(), start=1):
        match = FENCE.match(text)
        if current is None:
            if match:
                current = Block(page, number + 1, match["info"].lower(), [])
                closing, indent = match["fence"], match["indent"]
        elif match and match["fence"].startswith(closing) and not match["info"]:
            found.append(current)
            current = None
        else:  # a fenced block inside a list item is indented as the item: drop the fence's indent
            current.lines.append(text[len(indent):] if text.startswith(indent) else text.lstrip())
    assert current is None, f"{where(page, current.line - 1)}: a code block is never closed"
    return found


def prose(page: Path, keep_code: bool = False) -> list[tuple[int, str]]:
    """(line number, text) of every line outside code blocks, inline code removed unless keep_code."""
    inside, lines = None, []
    for number, text in enumerate(page.read_text().splitlines(), start=1):
        match = FENCE.match(text)
        if inside is None and match:
            inside = match["fence"]
        elif inside is not None:
            if match and match["fence"].startswith(inside) and not match["info"]:
                inside = None
        else:
            lines.append((number, text if keep_code else INLINE_CODE.sub("", text)))
    return lines


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = INLINE_CODE.sub(lambda m: m.group(0).strip("`"), heading.strip()).lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


@cache
def anchors(page: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for _, text in prose(page, keep_code=True):
        if match := re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", text):
            base = slug(match[1])
            n = seen.get(base, 0)
            seen[base] = n + 1
            out.add(base if n == 0 else f"{base}-{n}")
    return out


def links() -> list[tuple[str, Path, str]]:
    """(where, page, target) of every link in the README and docs/."""
    out = []
    for page in PAGES:
        for number, text in prose(page):
            for match in LINK.finditer(text):
                out.append((where(page, number), page, match["target"]))
    return out


def link_problem(page: Path, target: str) -> str | None:
    if re.match(r"^(https?|mailto):", target):
        return None
    path, _, anchor = target.partition("#")
    resolved = (page.parent / path).resolve() if path else page
    if not resolved.exists():
        return f"{target}: no file {resolved.relative_to(ROOT) if resolved.is_relative_to(ROOT) else resolved}"
    if anchor:
        if resolved.suffix != ".md":
            return f"{target}: an anchor into {resolved.name}, which is not a Markdown page"
        if anchor not in anchors(resolved):
            return f"{target}: {resolved.relative_to(ROOT)} has no heading with anchor #{anchor}"
    return None


def commands(block: Block) -> list[tuple[int, str]]:
    """(line, command) of a bash block: continuations joined, blank and comment-only lines dropped."""
    out, pending, start = [], "", None
    for offset, text in enumerate(block.lines):
        if start is None:
            start = block.line + offset
        text = text.strip()
        if text.endswith("\\"):
            pending += text[:-1] + " "
            continue
        line = (pending + text).strip()
        pending = ""
        if line and not line.startswith("#"):
            out.append((start, line))
        start = None
    return out


def simple_commands(line: str) -> list[list[str]]:
    """A shell line's commands (split on &&), each without leading VAR=value assignments."""
    lexer = shlex.shlex(line, posix=True, punctuation_chars="&|;")
    lexer.whitespace_split = True
    lexer.commenters = "#"
    tokens = list(lexer)
    parts, current = [], []
    for token in tokens:
        if token in ("&&", "||", ";"):
            parts.append(current)
            current = []
        else:
            current.append(token)
    parts.append(current)
    out = []
    for part in parts:
        while part and re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", part[0]):
            part = part[1:]
        if part:
            out.append(part)
    return out


#: pytest options that take a value (the next argument is not a path)
PYTEST_VALUED = ("--tier", "-m", "-k", "-n", "-p", "--dist")


def pytest_check(args: list[str]) -> str | Check:
    """A pytest command's paths exist, and its ``--tier`` is one of tests/tiers.py's."""
    paths, bad = [], []
    for i, arg in enumerate(args):
        if i and args[i - 1] in PYTEST_VALUED:
            if args[i - 1] == "--tier" and arg not in TIERS:
                bad.append(f"--tier {arg} (accepted: {', '.join(TIERS)})")
        elif not arg.startswith("-"):
            paths.append(arg)
    missing = [a for a in paths if not (ROOT / a.split("::")[0]).exists()]
    if missing:
        bad.append(f"paths that do not exist: {missing}")
    return f"pytest with {'; '.join(bad)}" if bad else Check(("true",))


def check_for(tokens: list[str], line: str) -> Check | str:
    """The check of one command, or why it cannot be checked."""
    program = Path(tokens[0]).name
    args = tokens[1:]
    if program == "eval":
        inner = re.fullmatch(r"\$\((.*)\)", " ".join(args).strip())
        if not inner:
            return f"eval of something other than $(COMMAND): {line}"
        parts = simple_commands(inner[1])
        return check_for(parts[0], line) if len(parts) == 1 else f"eval of more than one command: {line}"
    if program == "time":  # /usr/bin/time [-v] [-o FILE] COMMAND: check the command it times
        while args and args[0].startswith("-"):
            args = args[2:] if args[0] in ("-o", "-f", "--output", "--format") else args[1:]
        return check_for(args, line) if args else f"time of no command: {line}"
    if program in ("python", "python3"):
        if args[:1] == ["-m"] and len(args) >= 2:
            module, rest = args[1], args[2:]
            if module == "picker":
                sub = [rest[0]] if rest and not rest[0].startswith("-") else []
                return Check((PYTHON, "-m", "picker", *sub, "--help"))
            if module in RUN_AS_WRITTEN:
                return Check((PYTHON, "-m", module, *rest), expect="exports")
            return Check((PYTHON, "-m", module, "--help"))
        if args and args[0].endswith(".py"):
            script = Path(args[0])
            if script.parts[0] not in ("tools", "bench") or not (ROOT / script).is_file():
                return f"a script outside tools/ and bench/, or missing: {args[0]}"
            return Check((PYTHON, str(script), "--help"))
        return f"a python command this test does not know: {line}"
    if program == "snakemake":
        options = tuple(a.split("=")[0] for a in args if a.startswith("--"))
        if NOT_DRY_RUNNABLE & set(options):
            return Check((SNAKEMAKE, "--help"), expect="options in help", options=options)
        configfile = next((args[i + 1] for i, a in enumerate(args[:-1]) if a == "--configfile"), None)
        prepare = PREPARE.get(configfile)
        return Check((SNAKEMAKE, "-n", "--nolock", *args, "--quiet", "all"), prepare=prepare)
    if program == "bash":
        script = ROOT / args[0]
        if not script.is_file():
            return f"no script {args[0]}"
        text = script.read_text()
        missing = [flag for flag in args[1:] if flag.startswith("-") and flag not in text]
        return f"{args[0]} does not handle {missing}" if missing else Check(("true",))
    if program == "lint-imports":  # the import contracts (pyproject.toml), which tests/test_architecture.py runs
        return Check((str(Path(SNAKEMAKE).parent / "lint-imports"), "--help"))
    if program == "pytest":
        return pytest_check(args)
    return f"a command this test does not know how to check (teach tests/test_docs.py): {line}"


def collect() -> tuple[list[Check], list[str]]:
    """Every check of every command in a bash block (one per distinct argv), and what could not be checked."""
    checks: dict[tuple, Check] = {}
    problems = []
    for page in PAGES:
        for block in blocks(page):
            if block.info != "bash":
                continue
            for number, line in commands(block):
                try:
                    parts = simple_commands(line)
                except ValueError as error:  # unbalanced quotes
                    problems.append(f"{where(page, number)}: {error}: {line}")
                    continue
                for tokens in parts:
                    check = check_for(tokens, line)
                    if isinstance(check, str):
                        problems.append(f"{where(page, number)}: {check}")
                        continue
                    kept = checks.setdefault((check.argv, check.expect), check)  # one `snakemake --help` for all options
                    kept.options = tuple(dict.fromkeys(kept.options + check.options))
                    kept.sources.append(f"{where(page, number)}: {line}")
    return [c for c in checks.values() if c.argv != ("true",)], problems


CHECKS, UNCHECKABLE = collect()


def run(check: Check) -> str | None:
    """None if the check passes, else what went wrong."""
    if check.prepare is not None:
        marker, argv = check.prepare
        if not (ROOT / marker).exists():
            made = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
            if made.returncode != 0:
                return f"preparing with {' '.join(argv)} failed:\n{made.stdout[-2000:]}{made.stderr[-2000:]}"
    out = subprocess.run(check.argv, cwd=ROOT, capture_output=True, text=True, timeout=600)
    text = out.stdout + out.stderr
    if out.returncode != 0:
        return f"exit {out.returncode} from {' '.join(check.argv)}:\n{text[-3000:]}"
    if check.expect == "options in help":
        unknown = [o for o in check.options if o not in out.stdout]
        return f"options not in snakemake --help: {unknown}" if unknown else None
    if check.expect == "exports":
        lines = out.stdout.strip().splitlines()
        bad = [line for line in lines if not line.startswith("export ")]
        return f"prints other than export lines: {bad[:3]}" if bad else None
    return None


@pytest.fixture(scope="module")
def outcomes() -> list[str | None]:
    """Every check run once, a few at a time (a dry run mostly waits on Snakemake's start-up), in CHECKS' order."""
    with ThreadPoolExecutor(max_workers=4) as pool:
        return list(pool.map(run, CHECKS))


def test_there_are_pages_links_and_commands() -> None:
    assert (ROOT / "README.md") in PAGES and len(PAGES) > 5
    assert len(links()) > 20 and len(CHECKS) > 20


@pytest.mark.parametrize("where_, page, target", links(), ids=[f"{w} {t}" for w, _, t in links()])
def test_link_resolves(where_: str, page: Path, target: str) -> None:
    problem = link_problem(page, target)
    assert problem is None, f"{where_}: {problem}"


def test_every_command_is_one_this_test_can_check() -> None:
    assert UNCHECKABLE == []


@pytest.mark.parametrize("check", CHECKS, ids=[" ".join(Path(a).name if i == 0 else a for i, a in
                                                        enumerate(c.argv))[:120] for c in CHECKS])
@pytest.mark.slow
def test_command_parses(check: Check, outcomes: list) -> None:
    problem = outcomes[CHECKS.index(check)]
    assert problem is None, "\n".join(check.sources) + "\n" + problem


def test_yaml_blocks_parse() -> None:
    problems = []
    for page in PAGES:
        for block in blocks(page):
            if block.info in ("yaml", "yml"):
                try:
                    yaml.safe_load("\n".join(block.lines))
                except yaml.YAMLError as error:
                    problems.append(f"{where(page, block.line)}: {error}")
    assert problems == []


def test_readme_keeps_the_setup_lines_ci_runs() -> None:
    readme_bash = [line for block in blocks(ROOT / "README.md") if block.info == "bash" for line in block.lines]
    assert [line for line in SETUP_LINES if line not in readme_bash] == []
    ci = (ROOT / ".ci" / "run").read_text()
    assert "bash install.sh --test\n" in ci and ".venv/bin/pytest" in ci


def test_the_readme_links_every_docs_page() -> None:
    readme = ROOT / "README.md"
    linked = {(readme.parent / target.partition("#")[0]).resolve() for _, page, target in links() if page == readme}
    assert [p.name for p in PAGES[1:] if p.resolve() not in linked] == []


#: top-level folders of this repository: a path in inline code that starts with one names a file of the tree
TREE_FOLDERS = ("picker/", "tools/", "bench/", "tests/", "config/", "envs/", "workflow/", "docs/", "profiles/",
                "data/", "report/", ".ci/")


def test_paths_in_inline_code_exist() -> None:
    """`picker/stats/`, `tools/cpu_paths.py`, ...: a file or folder the docs name in code must be in the tree."""
    missing = []
    for page in PAGES:
        for number, text in prose(page, keep_code=True):
            for match in INLINE_CODE.finditer(text):
                for word in match.group(0).strip("`").split():
                    word = word.rstrip(",.;:)").split("::")[0]
                    if word.startswith(TREE_FOLDERS) and not re.search(r"[{}<>*|$]", word) \
                            and not (ROOT / word).exists():
                        missing.append(f"{where(page, number)}: {word}")
    assert missing == []
