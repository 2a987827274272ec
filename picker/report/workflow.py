"""Snakemake-side helper of the report stage (kept out of the .smk so the workflow lints clean)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from snakemake.io import apply_wildcards


def stage_benchmarks(rules: Iterable[Any], products: Iterable[str], exclude: Iterable[str] = ()) -> list[str]:
    """Benchmark TSV paths of the jobs that produce ``products`` (concrete file paths).

    For each rule with a ``benchmark:``, every product one of its outputs matches gives the
    wildcards of that job's benchmark file; rules without wildcards count when any output is
    requested. Nothing about other stages' path patterns is repeated here.
    """
    products = list(products)
    skip = set(exclude)
    found: set[str] = set()
    for rule in rules:
        if rule.name in skip or not rule.benchmark or callable(rule.benchmark):
            continue
        pattern = str(rule.benchmark)
        for path in products:
            for output in rule.output:
                match = output.match(path)
                if match:
                    found.add(apply_wildcards(pattern, match.groupdict()) if rule.wildcard_names else pattern)
                    break
    return sorted(found)
