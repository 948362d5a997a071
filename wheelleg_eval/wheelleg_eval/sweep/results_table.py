"""A study's results: one CSV row per case (``key``, ``status``, ``outcome``, the
parameters under their dotted names, every figure, ``error``, ``sim_time`` [s],
``wall_time`` [s]).

CSV, not Parquet: pandas (``pd.read_csv``) and polars (``pl.read_csv``) read it with no
further dependency (Parquet needs pyarrow, ~40 MB, for tables of at most some thousand
rows here), a person can read it, and a study killed half-way leaves a valid file: the
table is written again (to a temporary file, then renamed) after each result.
"""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
from typing import Any, Iterable

FIRST_COLUMNS = ("key", "status", "outcome")
LAST_COLUMNS = ("error", "sim_time", "wall_time")


def _cell(value: Any) -> str:
    """A value as CSV text: lists as JSON, NaN as empty (what pandas reads as NaN)."""
    if isinstance(value, float) and math.isnan(value):
        return ""
    if isinstance(value, (list, tuple)):
        return json.dumps(list(value))
    return str(value)


def _value(text: str) -> Any:
    """CSV text back to a number, a boolean, a list or text."""
    if text == "":
        return math.nan
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        pass
    if text.startswith("["):
        try:
            return json.loads(text)
        except ValueError:
            pass
    return text


def columns(rows: Iterable[dict[str, Any]], parameters: Iterable[str] = ()) -> list[str]:
    """The table's columns: the first ones, the parameters, the figures in the order
    they first appear, the last ones."""
    order = list(FIRST_COLUMNS) + [p for p in parameters if p not in FIRST_COLUMNS]
    for row in rows:
        order += [c for c in row if c not in order and c not in LAST_COLUMNS]
    return order + list(LAST_COLUMNS)


def write_table(path: Path, rows: list[dict[str, Any]], parameters: Iterable[str] = ()
                ) -> None:
    """Write ``rows`` to the CSV file ``path`` (atomically: a reader never sees half)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    header = columns(rows, parameters)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow([_cell(row.get(c, math.nan)) for c in header])
    os.replace(tmp, path)


def read_table(path: Path) -> list[dict[str, Any]]:
    """The rows of a results CSV ([] if there is none)."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return [{k: _value(v) for k, v in row.items()} for row in csv.DictReader(f)]
