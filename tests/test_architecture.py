"""The import contracts (pyproject.toml, ``[tool.importlinter]``): no import circles, commands on top, shared
helpers below the stages (issue 37). ``lint-imports`` checks them; these tests run it, check that every
top-level module of picker/ is in a layer, and check module circles over grimp's graph, which also sees the one
kind its contracts cannot (a package's ``__init__`` and one of its own modules importing each other)."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import grimp

ROOT = Path(__file__).resolve().parents[1]


def import_circles(graph: grimp.ImportGraph) -> list[list[str]]:
    """The strongly connected components of more than one module of ``graph``: each holds an import circle."""
    edges = {m: sorted(graph.find_modules_directly_imported_by(m)) for m in sorted(graph.modules)}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []
    for start in edges:  # Tarjan's algorithm, iterative (no recursion limit)
        if start in index:
            continue
        work = [(start, iter(edges[start]))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, successors = work[-1]
            for nxt in successors:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(edges[nxt])))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        circles.append(sorted(component))
    return circles


def describe(graph: grimp.ImportGraph, circle: list[str]) -> str:
    """The imports inside one circle, one a line with its line number: what to move to break it."""
    lines = []
    for importer in circle:
        for imported in sorted(set(graph.find_modules_directly_imported_by(importer)) & set(circle)):
            for detail in graph.get_import_details(importer=importer, imported=imported):
                lines.append(f"  {importer}:{detail['line_number']}: {detail['line_contents']}")
    return "\n".join(lines)


def test_the_import_contracts_are_kept():
    lint = Path(sys.executable).with_name("lint-imports")
    done = subprocess.run([str(lint), "--no-cache", "--no-logo"], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, f"lint-imports (pyproject.toml [tool.importlinter]) failed:\n{done.stdout}{done.stderr}"
    assert "0 broken" in done.stdout, done.stdout


def test_every_top_level_module_is_in_a_layer():
    # the helpers contract names the shared helpers and the stages one by one: a new module must join one of them
    contracts = {c["id"]: c for c in tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]}
    helpers = contracts["helpers-below-stages"]
    placed = set(helpers["source_modules"]) | set(helpers["forbidden_modules"]) | {"picker.__main__"}
    graph = grimp.build_graph("picker", include_external_packages=False)
    unplaced = sorted(graph.find_children("picker") - placed)
    assert not unplaced, (f"{unplaced}: in no layer of pyproject.toml's [tool.importlinter]; add each to the "
                          "helpers-below-stages contract, as a shared helper (source_modules) or a stage (forbidden_modules)")


def test_no_module_of_picker_is_in_an_import_circle():
    graph = grimp.build_graph("picker", include_external_packages=False)
    circles = import_circles(graph)
    assert not circles, "import circles (each breaks when one of its imports moves):\n" + "\n\n".join(
        describe(graph, circle) for circle in circles)


def test_a_circle_is_found_and_named():
    # the check above must be able to fail: one added import back from a shared helper closes a circle
    graph = grimp.build_graph("picker", include_external_packages=False)
    graph.add_import(importer="picker.layout", imported="picker.io", line_number=1, line_contents="from picker import io")
    assert ["picker.io", "picker.layout"] in import_circles(graph)
    assert "picker.layout:1: from picker import io" in describe(graph, ["picker.io", "picker.layout"])
