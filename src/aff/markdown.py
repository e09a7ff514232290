"""Markdown tables for the reports (``report.md``, ``planning/planning.md``)."""

from __future__ import annotations

import math

import pandas as pd


def table(df: pd.DataFrame, digits: int = 4) -> str:
    """``df`` as a markdown table: floats to ``digits`` significant digits, NaN as an empty cell."""
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_cell(v, digits) for v in row) + " |")
    return "\n".join(lines)


def _cell(v, digits: int) -> str:
    if not isinstance(v, float):
        return str(v)
    if math.isnan(v):
        return ""
    # counts that share a float column with fractions (n_rows, tuples searched, nodes) stay whole
    return f"{v:.0f}" if v.is_integer() and abs(v) >= 1000 else f"{v:.{digits}g}"
