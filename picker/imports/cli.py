"""``python -m picker imports {fetch,convert}``: the import stage's two steps.

``fetch`` downloads and verifies a ``url:``/``hub:`` entry (the only step that reaches the network);
``convert`` loads, verifies and re-evaluates an entry as an SB3 2.x policy (picker/imports/convert.py).
"""

from __future__ import annotations

import sys

STEPS = {"fetch": "picker.imports.fetch", "convert": "picker.imports.convert"}


def main(argv: list[str]) -> int:
    import importlib

    if not argv or argv[0] in ("-h", "--help"):
        print(f"usage: python -m picker imports {{{','.join(STEPS)}}} [options]\n\n{__doc__}")
        return 0
    if argv[0] not in STEPS:
        print(f"python -m picker imports: unknown step {argv[0]!r}; known: {', '.join(STEPS)}", file=sys.stderr)
        return 2
    return int(importlib.import_module(STEPS[argv[0]]).main(argv[1:]) or 0)
