"""Python values as the TOML text that ``--set KEY=VALUE`` takes."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Iterable, Mapping, Sequence, Union

import numpy as np

Sets = Union[Mapping[str, Any], Sequence[str], None]


def toml_value(v: Any) -> str:
    """One TOML value: numbers, booleans, strings, paths, lists and dicts (inline tables)."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, (str, os.PathLike)):
        return json.dumps(os.fspath(v))
    if isinstance(v, Mapping):
        items = ", ".join(f"{json.dumps(str(k))} = {toml_value(x)}" for k, x in v.items())
        return "{" + items + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"{v!r} ({type(v).__name__}) has no TOML form")


def set_args(sets: Sets) -> list[str]:
    """``{"track.pad_stiffness_n_per_m": 5e7}`` (or ``["KEY=TOML", ...]`` as on the command
    line) as the CLI's ``--set`` arguments."""
    if sets is None:
        return []
    if isinstance(sets, Mapping):
        return [f"{k}={toml_value(v)}" for k, v in sets.items()]
    if isinstance(sets, str):
        return [sets]
    return [str(s) for s in sets]


def axis_args(axes: Mapping[str, Iterable[Any]] | None) -> list[str]:
    """Sweep axes ``{"track.pad_stiffness_n_per_m": [5e7, 8e7]}`` as ``KEY=V1,V2`` arguments."""
    if axes is None:
        return []
    if not isinstance(axes, Mapping):
        raise TypeError(
            f"sweep axes must be a mapping {{KEY: [values]}}, not {type(axes).__name__}"
        )
    out = []
    for k, values in axes.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
            raise TypeError(
                f"sweep axis {k}: give a list of values, not {type(values).__name__} {values!r}"
            )
        vs = [toml_value(v) for v in values]
        if len(vs) < 2:
            raise ValueError(f"sweep axis {k}: give at least two values, got {vs}")
        out.append(f"{k}=" + ",".join(vs))
    return out


def study_args(studies: Iterable[Mapping[str, Any] | str] | None) -> list[str]:
    """Listed studies ``[{"KEY": value, ...}, ...]`` as ``KEY=VALUE;KEY=VALUE`` arguments."""
    if studies is None:
        return []
    if isinstance(studies, (str, bytes, Mapping)) or not isinstance(studies, Iterable):
        raise TypeError(
            f"sweep studies must be a list of overrides ([{{KEY: value}}, ...] or "
            f"[\"KEY=VALUE;KEY=VALUE\", ...]), not {type(studies).__name__}"
        )
    out = []
    for i, s in enumerate(studies):
        if isinstance(s, str):
            out.append(s)
        elif isinstance(s, Mapping):
            out.append(";".join(f"{k}={toml_value(v)}" for k, v in s.items()))
        else:
            raise TypeError(
                f"sweep studies[{i}]: a mapping {{KEY: value}} or a string "
                f"\"KEY=VALUE;KEY=VALUE\", not {type(s).__name__}"
            )
    return out
