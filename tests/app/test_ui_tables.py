"""Table columns sized on the server: the shown text (as assets/app.js heaSig writes it) and the widths."""

from __future__ import annotations

import re

import pandas as pd

from hea.app import ui


def test_shown_text_is_heasig_in_python():
    # hand-worked from heaSig (assets/app.js): integers as they are, 4 significant digits, trailing zeros
    # dropped, exponent form below 1e-3 and from 1e6 on
    for v, shown in (
        (None, ""),
        ("PDMS", "PDMS"),
        (240, "240"),
        (500000.0, "500000"),
        (0.7914, "0.7914"),
        (0.0123456, "0.01235"),
        (123456.7, "123500"),
        (1.5, "1.5"),
        (3.3e11, "3.3e+11"),
        (2.5e-5, "2.5e-5"),
        (-1.23456e-4, "-1.235e-4"),
        (1234567.8, "1.235e+6"),
    ):
        assert ui.shown_text(v, 4) == shown, v


def test_column_width_fits_the_longest_value_or_header_word():
    # 10 characters of value: 10 x 7.8 + 34 = 112 px; the header's longest word 'fiber' (5): 5 x 7.8 + 66 = 105
    assert ui.column_width("fiber turns", ["1234567890", "12"]) == 112
    # the header's word wins: 'residuals' 9 x 7.8 + 66 = 136.2
    assert ui.column_width("residuals", ["1"]) == 136
    assert ui.column_width("n", ["1"]) == 73  # 1 x 7.8 + 66
    assert ui.column_width("", [""]) == ui.MIN_WIDTH_PX
    assert ui.column_width("note", ["x" * 500]) == ui.MAX_WIDTH_PX


def test_header_lines_wrap_at_words():
    # room for (120 - 66) / 7.8 = 6 characters a line: 'bending' | 'at the' | 'top'
    assert ui.header_lines("bending at the top", 120) == 3
    assert ui.header_lines("value", 120) == 1
    assert ui.header_lines("at the", 120) == 1


def test_the_grid_gets_widths_and_header_height_not_the_browser():
    df = pd.DataFrame({"material": ["PDMS", "NR"], "bending at the top pressure (deg)": [1.0, 268.123456]})
    grid = ui.table("t", df).children[1]
    widths = {c["field"]: c["width"] for c in grid.columnDefs}
    assert widths["material"] == ui.column_width("material", ["PDMS", "NR"])
    assert not hasattr(grid, "columnSize") or grid.columnSize is None
    assert "autoHeaderHeight" not in grid.defaultColDef
    lines = ui.header_lines("bending at the top pressure (deg)", widths["bending at the top pressure (deg)"])
    assert lines > 1 and grid.dashGridOptions["headerHeight"] == ui.HEADER_PX + ui.HEADER_LINE_PX * (lines - 1)
    assert re.fullmatch(r"heaSig\(params\.value, 4\)", grid.columnDefs[1]["valueFormatter"]["function"])
