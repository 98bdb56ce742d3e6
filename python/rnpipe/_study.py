"""The study: the CLI's commands as methods, the results as labelled arrays."""

from __future__ import annotations

import json
import os
import warnings as _warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _labelled, _native, _progress
from ._toml import Sets, axis_args, set_args, study_args

PathLike = Union[str, "os.PathLike[str]"]

#: How ``export`` returns a table: ``"auto"`` (an ``xarray.Dataset`` for array tables, a
#: ``pandas.DataFrame`` for row tables, each when the package is installed, else a
#: :class:`Labelled`), or always ``"xarray"``, ``"pandas"`` or ``"numpy"`` (a Labelled).
OUTPUTS = ("auto", "xarray", "pandas", "numpy")


def tables() -> List[Dict[str, Any]]:
    """The public tables: ``name``, the ``options`` export takes, ``dims`` (the columns that
    index an array table's rows; empty for a row table), ``axes`` (the dimensions they are, as
    the artifacts name them), ``complex`` and ``columns`` (``name``, ``unit``, ``about`` each)."""
    return json.loads(_native.tables())


_LAYOUTS = {t["name"]: t for t in tables()}


def _jobs(jobs: Optional[int]) -> int:
    """``jobs`` as the native layer takes it: a count of threads, 0 for every core."""
    if jobs is None:
        return 0
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 0 <= jobs <= _native.MAX_JOBS:
        raise _native.UsageError(
            f"error: jobs = {jobs!r}: a number of threads, at most {_native.MAX_JOBS}"
            " (None or 0: every core)"
        )
    return jobs


def _has(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def _frame_or_records(records: List[Dict[str, Any]]):
    """A DataFrame of the records when pandas is installed, else the list itself."""
    if _has("pandas"):
        import pandas as pd

        return pd.DataFrame.from_records(records)
    return records


@dataclass
class Artifact:
    """One artifact: its metadata (``node``, ``stage``, ``key``, ``params``, ``inputs``,
    ``code_version``, ``payload_blake3``, ...) and its arrays, each ``{name, values, axes,
    unit, dtype}``."""

    meta: Dict[str, Any]
    arrays: List[Dict[str, Any]]

    def names(self) -> List[str]:
        """The arrays' names, in stored order."""
        return [a["name"] for a in self.arrays]

    def __getitem__(self, name: str):
        """Array ``name`` labelled (:func:`rnpipe.Study.array`)."""
        for a in self.arrays:
            if a["name"] == name:
                return _labelled.array(a, self.arrays, {"node": self.meta["node"], "key": self.meta["key"]})
        raise KeyError(f"{name}: the artifact of {self.meta['node']} has {', '.join(self.names())}")


def _artifact(raw: Mapping[str, Any]) -> Artifact:
    return Artifact(json.loads(raw["meta"]), list(raw["arrays"]))


def open_artifact(path: PathLike) -> Artifact:
    """Read an ``.mcap`` artifact file, verified as the store verifies what it reads (the
    whole-file checksum against ``<file>.b3`` beside it, then the metadata and payload
    hashes); a file that fails raises :class:`rnpipe.ArtifactError`."""
    return _artifact(_native.open_artifact(os.fspath(path)))


class Study:
    """A study, loaded and validated as ``rnpipe`` loads it.

    ``Study(config="pipeline.toml", profile="smoke", set={"track.pad_stiffness_n_per_m": 5e7},
    store="artifacts")`` is ``rnpipe --config pipeline.toml --profile smoke --set
    track.pad_stiffness_n_per_m=5e7 --store artifacts``. ``config=None`` is the embedded
    default; ``set`` takes Python values (or the CLI's ``"KEY=TOML"`` strings); ``remote`` is a
    shared store's URL (default: ``[store] remote`` of the configuration). A bad key or value
    raises :class:`rnpipe.ConfigError` with the CLI's message; a value that is only unusual
    (outside its usual range) raises a :class:`rnpipe.RnpipeWarning` instead.

    Artifacts are content-addressed: a node is computed once for a given configuration and
    code, in this process, another process, or by a teammate sharing the store.
    """

    def __init__(
        self,
        config: Optional[PathLike] = None,
        profile: Optional[str] = None,
        set: Sets = None,
        store: PathLike = "artifacts",
        remote: Optional[str] = None,
    ) -> None:
        self._sets = set_args(set)
        self._native = _native.Study(
            os.fspath(config) if config is not None else None,
            profile,
            self._sets,
            os.fspath(store),
            remote,
        )
        self._profile = profile
        for w in self._native.warnings:
            _warnings.warn(w, _progress.RnpipeWarning, stacklevel=2)

    def __repr__(self) -> str:
        parts = [self.source]
        if self._profile:
            parts.append(f"profile={self._profile!r}")
        parts += [f"--set {s}" for s in self._sets]
        return f"<rnpipe.Study {' '.join(parts)} store={str(self.store)!r}>"

    @property
    def store(self) -> Path:
        """The artifact store's folder."""
        return Path(self._native.store)

    @property
    def warnings(self) -> List[str]:
        """What is possible but unusual in the configuration (values outside their usual
        ranges), as the CLI says it; each was also raised as a :class:`rnpipe.RnpipeWarning`
        when the study loaded, and is recorded in the metadata of the nodes it builds."""
        return list(self._native.warnings)

    @property
    def source(self) -> str:
        """Where the configuration came from: a file, or ``<embedded pipeline.toml>``."""
        return self._native.source

    @property
    def config(self) -> Dict[str, Any]:
        """The resolved configuration (profile and overrides applied), SI units as named."""
        return json.loads(self._native.config_json())

    def nodes(self):
        """The DAG's nodes in topological order: ``node``, ``stage``, ``inputs``, ``key`` (a
        DataFrame with pandas, else a list of dicts)."""
        return _frame_or_records(json.loads(self._native.nodes_json()))

    def status(self):
        """``rnpipe status``: each node ``fresh``, ``stale`` or ``missing``, its key and the
        reasons (a DataFrame with pandas, else a list of dicts)."""
        return _frame_or_records(json.loads(self._native.status_json()))

    def why(self, node: str) -> Dict[str, Any]:
        """``rnpipe why NODE``: what the node's key depends on (stage, code version, inputs'
        keys, parameters) and why it is stale."""
        return json.loads(self._native.why_json(node))

    def dag(self, format: str = "dot") -> str:
        """``rnpipe dag``: the graph as Graphviz ``dot`` or ``mermaid`` text."""
        return self._native.dag(format)

    def build(
        self,
        only: Union[str, Sequence[str], None] = None,
        jobs: Optional[int] = None,
        progress: _progress.ProgressArg = True,
        force: Union[str, Sequence[str], None] = None,
    ):
        """``rnpipe build --no-plots``: compute the stale nodes (of ``only`` and what they
        need, if given) on ``jobs`` threads (default: every core), reusing every artifact the
        store holds. The GIL is released while it works. ``progress``: True for a bar
        (``tqdm.auto`` if installed), False for none, or a callable receiving
        ``(event, node, a, b)``. Returns the report, one row per node with its ``action``
        (built, reused, pulled) and ``seconds``; a failed node raises
        :class:`rnpipe.BuildError`.

        Ctrl-C raises ``KeyboardInterrupt`` at once; no further node starts, the nodes already
        computing finish in the background and are stored whole, and the next build goes on
        from there."""
        only_l = [only] if isinstance(only, str) else list(only or [])
        force_l = [force] if isinstance(force, str) else list(force or [])
        cb, bar = _progress.observer(progress, self._native.count(only_l), "rnpipe build")
        try:
            rep = self._native.build_json(only_l, force_l, _jobs(jobs), cb)
        finally:
            if bar is not None:
                bar.close()
        return _frame_or_records(json.loads(rep)["nodes"])

    def export(self, table: str, output: str = "auto", **options: Any):
        """``rnpipe export TABLE``: a public table (``rnpipe.tables()`` lists them with their
        units), with the CLI's options as keywords: ``speed_kmh``, ``loading``
        (``"sym"``/``"anti"``/``"single"``), ``at``, ``x_prime``, ``frequency_hz``, ``order``,
        ``group``, ``rail``, ``speeds`` (``"200,250"``, ``"200..400"`` or a list),
        ``receiver``. An option the table does not take raises :class:`rnpipe.UsageError`.

        Array tables (``track.receptance``, ``noise.bands``, ...) come as an
        ``xarray.Dataset`` over the table's dimensions, named as the artifacts' axes
        (``frequency``, ``band``, ``receiver``, ``time``; each coordinate's ``column`` attribute
        is the CLI's column), complex quantities complex, ``units`` and ``long_name`` on every
        variable; row tables (``noise.fit``, ``noise.overall``,
        ...) as a ``pandas.DataFrame`` with ``df.attrs["units"]``; see ``output``."""
        if output not in OUTPUTS:
            raise _native.UsageError(f"error: output = {output!r}: must be one of {', '.join(OUTPUTS)}")
        if isinstance(options.get("speeds"), (list, tuple, np.ndarray)):
            options["speeds"] = ",".join(repr(float(v)) for v in options["speeds"])
        raw = self._native.export(table, **options)
        attrs = {"table": table, "source": self.source, "store": str(self.store)}
        attrs.update({k: v for k, v in options.items() if v is not None})
        lab = _labelled.table(raw, _LAYOUTS[table], attrs)
        row_table = lab.dims == ("row",)
        if output == "numpy":
            return lab
        if output == "pandas" or (output == "auto" and row_table):
            return lab.to_pandas() if _has("pandas") else lab
        if output == "xarray" or output == "auto":
            return lab.to_xarray() if _has("xarray") else lab
        return lab

    def array(self, node: str, name: str):
        """Array ``name`` of node ``node`` (``rnpipe show NODE`` lists them) for the current
        configuration: an ``xarray.DataArray`` with the artifact's axis names as dimensions,
        the coordinates the artifact holds (``frequency_hz`` for ``frequency``, ...) and
        ``units``; without xarray, a :class:`Labelled`."""
        return self.artifact(node)[name]

    def artifact(self, node: str) -> Artifact:
        """The node's artifact for the current configuration, verified; not built raises
        :class:`rnpipe.NotBuiltError`."""
        return _artifact(self._native.artifact(node))

    def object_path(self, node: str) -> Path:
        """The file of the node's current artifact (present once built)."""
        return Path(self._native.object_path(node))

    def figures(self, out: PathLike = "out") -> List[Path]:
        """``rnpipe plot --out OUT``: every figure whose artifacts are built (PNG and SVG)."""
        return [Path(p) for p in self._native.figures(os.fspath(out))]

    def figure(self, name: str, out: PathLike = "out", display: Optional[bool] = None) -> Path:
        """The figure ``name`` (``track_receptance``, ``noise_bands_350kmh``, or its file name)
        written into ``out``; in a notebook it is also shown (``display=None``: when IPython
        runs a kernel)."""
        files = self.figures(out)
        match = [p for p in files if p.name == name or p.stem == name]
        if not match:
            stems = sorted({p.stem for p in files})
            raise _native.UsageError(
                f"error: no figure {name!r} (built: {', '.join(stems) or 'none; build first'})"
            )
        path = next((p for p in match if p.suffix == ".svg"), match[0])
        if display is None:
            display = _progress.in_notebook()
        if display:
            from IPython.display import SVG, Image, display as show

            show(SVG(filename=str(path)) if path.suffix == ".svg" else Image(filename=str(path)))
        return path

    def report(self, out: PathLike = "out") -> Path:
        """``rnpipe report --out OUT``: the report (``index.html``, ``report.md``) and its
        figures; returns the path of ``index.html``."""
        self._native.report(os.fspath(out))
        return Path(out) / "index.html"

    def sweep(
        self,
        axes: Optional[Mapping[str, Iterable[Any]]] = None,
        studies: Optional[Iterable[Union[Mapping[str, Any], str]]] = None,
        differences: bool = False,
        collect: bool = False,
        jobs: Optional[int] = None,
        progress: _progress.ProgressArg = True,
    ):
        """``rnpipe sweep``: the cartesian product of ``axes`` (``{"track.pad_stiffness_n_per_m":
        [5e7, 8e7]}``) crossed with the listed ``studies`` (each a dict of overrides; with
        ``differences`` the report's hypotheses too) on top of this study's overrides, or
        ``[sweep]`` of the configuration if neither is given. Each study is built (shared nodes
        once) unless ``collect``; returns ``sweep.results``: a row per study, its parameters and
        the overall levels ``{source}_dba_{receiver}_{speed}`` (a DataFrame with pandas)."""
        cb, bar = _progress.observer(progress, 0, "rnpipe sweep")
        try:
            text = self._native.sweep_json(
                axis_args(axes), study_args(studies), differences, collect, _jobs(jobs), cb
            )
        finally:
            if bar is not None:
                bar.close()
        r = json.loads(text)
        if _has("pandas"):
            import pandas as pd

            return pd.DataFrame(r["rows"], columns=r["columns"])
        return r

