"""Tables and arrays with their names, dimensions and units.

A public table arrives from the native module as ``columns``, a ``values`` matrix (float64,
rows x columns, bit for bit what ``rnpipe export`` writes) and the names of its label columns.
Its layout (``rnpipe.tables()``) says which columns index the rows (an *array table*: xarray
dimensions) and the unit and meaning of every column. Here they become an ``xarray.Dataset``
(array tables) or a ``pandas.DataFrame`` (row tables), or, without those packages, a
:class:`Labelled` of plain numpy arrays with the coordinates beside them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np


@dataclass
class Labelled:
    """Named numpy arrays over named dimensions, with units: what an ``xarray.Dataset`` holds,
    for use without xarray.

    ``data[name]`` has the shape ``tuple(len(coords[d]) for d in dims)``; the dimensions are
    named as the artifacts' axes (``frequency``, ``band``, ``receiver``), ``columns[d]`` is the
    table column that holds a dimension's coordinates (``frequency_hz``). A row table has the
    single dimension ``row`` and no coordinates. ``units[name]`` and ``about[name]`` describe
    every variable and coordinate.
    """

    name: str
    dims: Tuple[str, ...]
    coords: Dict[str, np.ndarray]
    data: Dict[str, np.ndarray]
    units: Dict[str, str] = field(default_factory=dict)
    about: Dict[str, str] = field(default_factory=dict)
    attrs: Dict[str, Any] = field(default_factory=dict)
    columns: Dict[str, str] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.data:
            return self.data[name]
        return self.coords[name]

    def to_xarray(self):
        """The ``xarray.Dataset`` (needs xarray)."""
        import xarray as xr

        def var(k, v, dims):
            return (dims, v, _attrs(self, k))

        if self.dims == ("row",):
            return xr.Dataset({k: var(k, v, ("row",)) for k, v in self.data.items()}, attrs=self.attrs)
        coords = {
            d: (d, self.coords[d], dict(_attrs(self, d), column=self.columns.get(d, d)))
            for d in self.dims
        }
        data = {k: var(k, v, self.dims) for k, v in self.data.items()}
        return xr.Dataset(data, coords=coords, attrs=self.attrs)

    def to_pandas(self):
        """A ``pandas.DataFrame``: a row table as it is, an array table in long form (one row per
        combination of its coordinates, the coordinates under their table columns' names, as
        ``rnpipe export`` writes them). Units are in ``df.attrs["units"]``."""
        import pandas as pd

        if self.dims == ("row",):
            df = pd.DataFrame(self.data)
        else:
            grids = np.meshgrid(*[self.coords[d] for d in self.dims], indexing="ij")
            cols = {self.columns.get(d, d): g.ravel() for d, g in zip(self.dims, grids)}
            cols.update({k: v.ravel() for k, v in self.data.items()})
            df = pd.DataFrame(cols)
        df.attrs = dict(self.attrs, units=dict(self.units))
        return df


def _attrs(lab: Labelled, key: str) -> Dict[str, str]:
    a = {}
    if lab.units.get(key):
        a["units"] = lab.units[key]
    if lab.about.get(key):
        a["long_name"] = lab.about[key]
    return a


def describe(layout: Mapping[str, Any], column: str) -> Tuple[str, str]:
    """The unit and meaning of ``column`` in a table's layout (``*suffix`` entries match
    every column ending so; the first match counts, as in the Rust ``Layout::column``)."""
    for c in layout["columns"]:
        n = c["name"]
        if (n.startswith("*") and column.endswith(n[1:])) or n == column:
            return c["unit"], c["about"]
    return "", ""


def _column_values(raw: Mapping[str, Any]) -> Dict[str, np.ndarray]:
    """Each column as an array: numbers as float64, label columns as their names (``str``)."""
    values = np.asarray(raw["values"])
    out = {}
    for i, c in enumerate(raw["columns"]):
        col = values[:, i] if values.size else np.zeros(0)
        if c in raw["labels"]:
            names = np.asarray(raw["labels"][c], dtype=str)
            col = names[col.astype(np.int64)] if col.size else names[:0]
        out[c] = col
    return out


def _variables(columns: List[str], layout: Mapping[str, Any]) -> List[Tuple[str, List[str]]]:
    """The table's variables: ``(name, [columns])``, a complex one from its ``_re``/``_im``
    pair (the bare pair ``re``/``im`` named by the layout's ``complex``)."""
    out = []
    for c in columns:
        if c in layout["dims"] or c == "im" or c.endswith("_im"):
            continue
        if c == "re" and "im" in columns:
            out.append((layout["complex"] or "value", ["re", "im"]))
        elif c.endswith("_re") and c[:-3] + "_im" in columns:
            out.append((c[:-3], [c, c[:-3] + "_im"]))
        else:
            out.append((c, [c]))
    return out


def _first_appearance(v: np.ndarray) -> np.ndarray:
    """The distinct values of ``v`` in the order they first appear."""
    seen: Dict[Any, None] = {}
    for x in v.tolist():
        seen.setdefault(x, None)
    return np.asarray(list(seen), dtype=v.dtype)


def table(raw: Mapping[str, Any], layout: Mapping[str, Any], attrs: Mapping[str, Any]) -> Labelled:
    """A public table as a :class:`Labelled`: dense arrays over the layout's dimensions (named
    as the artifacts' axes; a cell no row fills is NaN), or one row dimension for a row table."""
    cols = _column_values(raw)
    columns = list(raw["columns"])
    n = len(next(iter(cols.values()))) if cols else 0
    index_columns = list(layout["dims"])
    dims = tuple(layout["axes"])
    by_axis = dict(zip(dims, index_columns))
    units, about = {}, {}
    variables = _variables(columns, layout)
    for name, parts in variables:
        units[name], about[name] = describe(layout, parts[0])
    for d, c in by_axis.items():
        units[d], about[d] = describe(layout, c)
    data: Dict[str, np.ndarray] = {}
    if not dims:
        for name, parts in variables:
            c = cols[parts[0]]
            data[name] = c + 1j * cols[parts[1]] if len(parts) == 2 else c
        return Labelled(layout["name"], ("row",), {}, data, units, about, dict(attrs))
    coords = {d: _first_appearance(cols[c]) for d, c in by_axis.items()}
    index = []
    for d, c in by_axis.items():
        where = {x: i for i, x in enumerate(coords[d].tolist())}
        index.append(np.fromiter((where[x] for x in cols[c].tolist()), dtype=np.int64, count=n))
    shape = tuple(len(coords[d]) for d in dims)
    for name, parts in variables:
        if len(parts) == 2:
            a = np.full(shape, np.nan + 1j * np.nan, dtype=np.complex128)
            a[tuple(index)] = cols[parts[0]] + 1j * cols[parts[1]]
        else:
            a = np.full(shape, np.nan)
            a[tuple(index)] = cols[parts[0]]
        data[name] = a
    return Labelled(layout["name"], dims, coords, data, units, about, dict(attrs), by_axis)


def _coordinate(arrays: List[Mapping[str, Any]], of: Mapping[str, Any], axis: str) -> Optional[Mapping[str, Any]]:
    """The 1-D float array that labels ``axis`` of array ``of`` in the same artifact: one whose
    only axis is ``axis`` and whose name starts with it (``frequency_hz`` for ``frequency``;
    the shortest if several), else one sharing ``of``'s name after its first ``_``
    (``positions_group`` for ``forces_group``); ``None`` if there is none."""
    cands = [
        a
        for a in arrays
        if list(a["axes"]) == [axis] and a["dtype"] == "<f8" and a["name"] != of["name"]
    ]
    named = [a for a in cands if a["name"].startswith(axis)]
    if named:
        return min(named, key=lambda a: len(a["name"]))
    tail = of["name"].partition("_")[2]
    shared = [a for a in cands if tail and a["name"].partition("_")[2] == tail]
    return shared[0] if len(shared) == 1 else None


def _distinct(axes: List[str]) -> tuple:
    """The axes as distinct dimension names: a repeated axis (the two ``mode`` axes of a
    matrix) gets ``_2``, ``_3``, ... on its later occurrences."""
    seen: dict = {}
    dims = []
    for a in axes:
        seen[a] = seen.get(a, 0) + 1
        dims.append(a if seen[a] == 1 else f"{a}_{seen[a]}")
    return tuple(dims)


def array(raw: Mapping[str, Any], arrays: List[Mapping[str, Any]], attrs: Mapping[str, Any]):
    """One artifact array as an ``xarray.DataArray`` (coordinates from the artifact's other
    arrays, see :func:`_coordinate`) if xarray is installed, else as a :class:`Labelled` of one
    variable. A repeated axis is a distinct dimension (:func:`_distinct`) with the same
    coordinate."""
    dims = _distinct(list(raw["axes"]))
    coords = {}
    for d, axis in zip(dims, raw["axes"]):
        c = _coordinate(arrays, raw, axis)
        if c is not None and c is not raw:
            coords[d] = (c["name"], np.asarray(c["values"]), c["unit"])
    attrs = dict(attrs, units=raw["unit"]) if raw["unit"] else dict(attrs)
    try:
        import xarray as xr
    except ImportError:
        return Labelled(
            raw["name"],
            dims,
            {d: v for d, (_, v, _) in coords.items()},
            {raw["name"]: np.asarray(raw["values"])},
            {raw["name"]: raw["unit"], **{d: u for d, (_, _, u) in coords.items()}},
            {d: n for d, (n, _, _) in coords.items()},
            attrs,
        )
    xc = {d: xr.Variable(d, v, {"units": u, "long_name": n}) for d, (n, v, u) in coords.items()}
    return xr.DataArray(np.asarray(raw["values"]), dims=dims, coords=xc, name=raw["name"], attrs=attrs)
