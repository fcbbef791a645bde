"""Tables as DataFrames: pandas if installed, else polars, else plain columnar dicts.

Every table covey writes as CSV or JSON Lines comes back here with one dtype per column, the
same whichever backend builds it: integers (nullable where a value is missing), floats, bools,
strings, and lists for the list-valued cells (`members`, `position`; in polars typed lists, of
numbers or of structs). A field that event kinds use with different meanings is split, one
column per meaning (`members`, the ids, beside `members_credit_update`, its list of changes;
`completed`, a bool, beside `completed_end`, a count), so no column mixes types.
"""

from __future__ import annotations

import csv
import io
import json
from typing import AbstractSet, Any, Dict, List, Optional

Columns = Dict[str, List[Any]]

BACKENDS = ("auto", "pandas", "polars", "dict")


def backend(name: Optional[str]) -> str:
    """The backend `name` asks for (`auto`: pandas, then polars, then dict)."""
    name = name or "auto"
    if name not in BACKENDS:
        raise ValueError(f"frames: expected one of {', '.join(BACKENDS)}, got {name!r}")
    if name != "auto":
        return name
    for module in ("pandas", "polars"):
        try:
            __import__(module)
            return module
        except ImportError:
            continue
    return "dict"


def _cell(text: str) -> Any:
    if text == "":
        return None
    if text == "true":
        return True
    if text == "false":
        return False
    if text[0] == "[":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _unify(values: List[Any]) -> List[Any]:
    """A column with ints and floats mixed is all floats (`1` and `1.5` in one column)."""
    kinds = {type(v) for v in values if v is not None}
    if kinds == {int, float}:
        return [None if v is None else float(v) for v in values]
    return values


def csv_columns(text: str) -> Columns:
    """A CSV table (header first) as columns of typed values."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    cols: Columns = {h: [] for h in header}
    for r in body:
        if len(r) != len(header):
            raise ValueError(f"CSV row has {len(r)} fields, the header {len(header)}: {r!r}")
        for h, v in zip(header, r):
            cols[h].append(_cell(v))
    return {h: _unify(v) for h, v in cols.items()}


def _shape(v: Any) -> Any:
    """What a JSON value is, for telling meanings apart: numbers alike, a list by its first
    element (an empty list fits any), an object by its keys."""
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, list):
        return ("list", _shape(v[0])) if v else ("list", None)
    if isinstance(v, dict):
        return ("object", tuple(sorted(v)))
    return type(v).__name__


def _fits(a: Any, b: Any) -> bool:
    return a == b or (isinstance(a, tuple) and isinstance(b, tuple) and a[0] == b[0] == "list" and None in (a[1], b[1]))


def jsonl_columns(data: bytes, kind: Optional[str] = None) -> Columns:
    """JSON Lines records (only those of `kind`, if given) as columns: keys in first-seen order,
    None where a record lacks one; a key whose values differ in shape between event kinds is
    split, the first meaning keeping the name and each other `KEY_KIND` (the first kind that
    uses it so)."""
    records = [json.loads(line) for line in data.splitlines() if line.strip()]
    if kind is not None:
        records = [r for r in records if r.get("kind") == kind]
    keys: Dict[str, None] = {}
    for r in records:
        for k in r:
            keys.setdefault(k, None)
    cols: Columns = {}
    for k in keys:
        meanings: List[Any] = []  # (shape, column name)
        names = []
        for r in records:
            v = r.get(k)
            if v is None:
                names.append(None)
                continue
            s = _shape(v)
            found = next((i for i, (m, _) in enumerate(meanings) if _fits(m, s)), None)
            if found is None:
                name = k if not meanings else f"{k}_{r.get('kind')}"
                meanings.append((s, name))
                found = len(meanings) - 1
            elif meanings[found][0][1:] == (None,) and s != meanings[found][0]:
                meanings[found] = (s, meanings[found][1])
            names.append(meanings[found][1])
        for _, name in meanings or [(None, k)]:
            cols[name] = _unify([r.get(k) if n == name else None for r, n in zip(records, names)])
    return cols


# Columns that hold ids: integers (nullable) even when every value is missing.
ID_COLUMNS = {"uav", "task", "leader", "other", "from", "to", "detector", "without", "attempt",
              "handed_over_from", "id", "round", "run", "point", "replicate", "executed"}
TEXT_COLUMNS = {"reason", "method", "status"}


def _kind(values: List[Any], name: str = "", ints: AbstractSet[str] = frozenset()) -> str:
    kinds = {type(v) for v in values if v is not None}
    if not kinds and (name in ID_COLUMNS or name in ints):
        return "int"
    if not kinds and name in TEXT_COLUMNS:
        return "str"
    if kinds == {int, float}:
        return "float"
    if kinds == {bool}:
        return "bool"
    if kinds == {int}:
        return "int"
    if kinds <= {float} and kinds:
        return "float"
    if kinds == {str}:
        return "str"
    if kinds == {list}:
        return "list"
    if not kinds:
        return "empty"
    return "object"


def _floats_if_mixed(v: List[Any]) -> List[Any]:
    """A list of numbers mixing ints and floats as floats, so polars types it one way."""
    kinds = {type(x) for x in v}
    if kinds == {int, float}:
        return [float(x) for x in v]
    return v


def frame(cols: Columns, name: Optional[str], ints: AbstractSet[str] = frozenset()) -> Any:
    """`cols` as a DataFrame of the backend `name` asks for; the columns named in `ints` hold
    integers, even where every value is missing."""
    which = backend(name)
    if which == "dict":
        return cols
    if which == "pandas":
        import pandas as pd

        data = {}
        for k, v in cols.items():
            kind = _kind(v, k, ints)
            missing = any(x is None for x in v)
            if kind == "int":
                data[k] = pd.array(v, dtype="Int64") if missing else pd.array(v, dtype="int64")
            elif kind in ("float", "empty"):
                # A column with no values at all is a numeric one left empty (no impacts).
                data[k] = pd.array([float("nan") if x is None else x for x in v], dtype="float64")
            elif kind == "bool":
                data[k] = pd.array(v, dtype="boolean") if missing else pd.array(v, dtype="bool")
            else:
                col = pd.Series(v, dtype="object")
                data[k] = col
        return pd.DataFrame(data)
    import polars as pl

    dtypes = {"int": pl.Int64, "float": pl.Float64, "empty": pl.Float64, "bool": pl.Boolean, "str": pl.Utf8}
    series = []
    for k, v in cols.items():
        kind = _kind(v, k, ints)
        if kind == "float":
            series.append(pl.Series(k, [None if x is None else float(x) for x in v], dtype=pl.Float64))
        elif kind in dtypes:
            series.append(pl.Series(k, v, dtype=dtypes[kind]))
        elif kind == "list":
            # Lists of ids and positions, and lists of records as lists of structs.
            series.append(pl.Series(k, [None if x is None else _floats_if_mixed(x) for x in v], strict=False))
        else:
            series.append(pl.Series(k, v, dtype=pl.Object))
    return pl.DataFrame(series)
