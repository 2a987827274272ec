"""A long table is set in the PDF part by part (picker.report.latex.latex_parts): one box of hundreds of rows
(claims_levels over four tasks: 404 rows) is taller than TeX can scale, and the report's compile failed on it
("Dimension too large", config/tasks.yaml's run at a1aca45)."""

from __future__ import annotations

from picker.report.formatting import Cell, Table
from picker.report.latex import LONG_TABLE_ROWS, latex_parts, latex_tabular


def _table(n: int) -> Table:
    return Table(id="t", title="T", caption="c", columns=["a", "b"],
                 rows=[[Cell(f"r{i}"), Cell(str(i))] for i in range(n)], row_css=["warn" if i == 3 else "" for i in range(n)])


def _body(tex: str) -> list[str]:
    lines = tex.splitlines()
    return lines[lines.index(r"\midrule") + 1:lines.index(r"\bottomrule")]


def test_a_short_table_is_one_part() -> None:
    table = _table(LONG_TABLE_ROWS)
    assert latex_parts(table) == [latex_tabular(table)]


def test_a_long_table_is_cut_into_parts_with_every_row_once_and_the_header_in_each() -> None:
    table = _table(2 * LONG_TABLE_ROWS + 1)
    parts = latex_parts(table)
    assert len(parts) == 3
    header = [line for line in latex_tabular(table).splitlines() if line.startswith(r"\textbf{a}")]
    assert all(header[0] in part for part in parts)
    assert sum((_body(p) for p in parts), []) == _body(latex_tabular(table))  # the rows, in order, styles kept
    assert [len(_body(p)) for p in parts] == [LONG_TABLE_ROWS, LONG_TABLE_ROWS, 1]
