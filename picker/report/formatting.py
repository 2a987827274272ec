"""The report's tables as one data model, rendered both to HTML and to booktabs LaTeX, and the number formats.

A ``Table`` is a list of rows of ``Cell``s. A cell keeps the exact numbers it shows (``values``: the table cells it
was formatted from) beside its text, so the HTML carries them as ``data-*`` attributes and a test can check that the
report shows what the statistics say. The ``fmt*`` and ``*_cell`` functions here are the only place a number becomes
text; the table builders (``board``, ``claim_tables``, ``paper_tables``, ``extension_tables``, ``run_tables``) only
select, order and format rows of the statistics tables, and compute nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from picker.report.data import is_missing

@dataclass
class Cell:
    """One table cell: ``text`` as shown, ``values`` the source numbers (name -> float), ``css`` a class."""

    text: str
    values: dict[str, float] = field(default_factory=dict)
    css: str = ""
    link: str = ""  # an anchor in the report this cell links to ("" for none)


@dataclass
class Table:
    """A captioned table. ``id`` names its files (tables/<id>.tex) and its HTML anchor."""

    id: str
    title: str
    caption: str
    columns: list[str]
    rows: list[list[Cell]]
    align: str = ""  # LaTeX column spec; default: first column left, others right
    row_css: list[str] = field(default_factory=list)
    row_ids: list[str] = field(default_factory=list)  # HTML anchors of rows ("" for none)

    def __post_init__(self) -> None:
        self.row_css = list(self.row_css) + [""] * (len(self.rows) - len(self.row_css))
        self.row_ids = list(self.row_ids) + [""] * (len(self.rows) - len(self.row_ids))

    def col_spec(self) -> str:
        return self.align or ("l" + "r" * (len(self.columns) - 1))

    def col_classes(self) -> list[str]:
        """HTML class of each column from the LaTeX spec: ``l`` left, ``r`` right, ``p{..}`` wrapped text."""
        spec, out, i = self.col_spec(), [], 0
        while i < len(spec):
            ch = spec[i]
            if ch == "p":
                depth, i = 0, i + 1
                while i < len(spec):
                    depth += {"{": 1, "}": -1}.get(spec[i], 0)
                    i += 1
                    if depth == 0:
                        break
                out.append("w")
                continue
            if ch in "lrc":
                out.append({"l": "l", "r": "r", "c": "c"}[ch])
            i += 1
        return out + ["r"] * (len(self.columns) - len(out))


# ---- the only place numbers become text ----
def as_float(value: Any) -> float:
    """A cell's number as a float, NaN where it is missing (the ``values`` a cell carries)."""
    return float("nan") if is_missing(value) else float(value)


def fmt(value: Any, digits: int = 1) -> str:
    """A number with ``digits`` decimals; "–" for a missing value."""
    v = as_float(value)
    return "–" if math.isnan(v) else f"{v:.{digits}f}"


def fmt_int(value: Any) -> str:
    """A number rounded to an integer with thousands separators ("12,000"); "–" for a missing value."""
    v = as_float(value)
    return "–" if math.isnan(v) else f"{round(v):,}"


def fmt_sig(value: Any, digits: int = 3) -> str:
    """A number to ``digits`` significant figures ("1.23e+05", "0.0412"), for values of any scale (variances);
    "–" for a missing value, "inf" for an infinite one."""
    v = as_float(value)
    return "–" if math.isnan(v) else ("inf" if math.isinf(v) else f"{v:.{digits}g}")


def fmt_pct(value: Any, digits: int = 0) -> str:
    """A fraction (0.42) shown as a percentage ("42%")."""
    v = as_float(value)
    return "–" if math.isnan(v) else f"{100 * v:.{digits}f}%"


def num_cell(value: Any, digits: int = 1) -> Cell:
    """A number cell (:func:`fmt`)."""
    return Cell(fmt(value, digits), {"value": as_float(value)})


def int_cell(value: Any) -> Cell:
    """An integer cell (:func:`fmt_int`)."""
    return Cell(fmt_int(value), {"value": as_float(value)})


def pct_cell(value: Any, digits: int = 0) -> Cell:
    """A fraction shown as a percentage (:func:`fmt_pct`)."""
    return Cell(fmt_pct(value, digits), {"value": as_float(value)})


def text_cell(value: Any, css: str = "") -> Cell:
    """A text cell, empty for a missing value."""
    return Cell("" if is_missing(value) else str(value), {}, css)


def interval_cell(value: Any, low: Any, high: Any, digits: int = 1, pct: bool = False) -> Cell:
    """``value [low, high]``: an estimate and its interval, as given by the statistics stage."""
    f = (lambda x: fmt_pct(x, digits)) if pct else (lambda x: fmt(x, digits))
    text = f(value) if is_missing(low) else f"{f(value)} [{f(low)}, {f(high)}]"
    return Cell(text, {"value": as_float(value), "low": as_float(low), "high": as_float(high)})


def term_text(value: Any) -> str:
    """A picking term as text ("3"); "" for a missing one."""
    return "" if is_missing(value) else str(int(value))
