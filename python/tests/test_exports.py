"""Every public table through Python equals the CLI's export of the same store, bit for bit,
in each of the package's forms (xarray, pandas, plain numpy)."""

from __future__ import annotations

import numpy as np
import pytest

import rnpipe
from rnpipe import _study
from conftest import cli

#: The options a table needs on the tiny grid (as in tests/cli.rs).
OPTIONS = {"wheelset.surface_velocity": {"frequency_hz": 200.0}}
NAMES = [t["name"] for t in rnpipe.tables()]
LAYOUT = {t["name"]: t for t in rnpipe.tables()}


def cli_npy(rnpipe_bin, store, tmp_path, table, options):
    out = tmp_path / (table + ".npy")
    args = ["export", table, "--format", "npy", "-o", str(out)]
    for k, v in options.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    cli(rnpipe_bin, store, *args)
    return np.load(out)


def same(a, b) -> bool:
    """Equal bit for bit (NaN where NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fc":
        return a.shape == b.shape and a.tobytes() == np.asarray(b, dtype=a.dtype).tobytes()
    return a.shape == b.shape and bool(np.all(a == b))


def test_every_public_table_is_listed_with_its_layout():
    assert "track.receptance" in NAMES and "noise.fit" in NAMES
    assert "wheelset.mesh" not in NAMES
    for t in rnpipe.tables():
        assert t["columns"], t["name"]
        for c in t["columns"]:
            assert c["about"], (t["name"], c["name"])


@pytest.mark.parametrize("table", NAMES)
def test_table_equals_the_cli_export(built, rnpipe_bin, tmp_path, table):
    options = OPTIONS.get(table, {})
    ref = cli_npy(rnpipe_bin, built.store, tmp_path, table, options)
    assert len(ref) > 0, table
    lab = built.export(table, output="numpy", **options)
    layout = LAYOUT[table]
    columns = list(ref.dtype.names)
    if not layout["dims"]:
        # A row table: each column as it is.
        assert lab.dims == ("row",)
        for c in columns:
            if c == "im" or c.endswith("_im"):
                continue
            if c == "re" or (c.endswith("_re") and c[:-3] + "_im" in columns):
                name = layout["complex"] if c == "re" else c[:-3]
                im = "im" if c == "re" else c[:-3] + "_im"
                assert same(lab.data[name].real, ref[c]) and same(lab.data[name].imag, ref[im])
            else:
                assert same(lab.data[c], ref[c]), (table, c)
        df = built.export(table)
        assert list(df.columns)[: len(lab.data)] == list(lab.data)
        for c in lab.data:
            assert same(df[c].to_numpy(), lab.data[c]), (table, c)
        return
    # An array table: each CLI row is the cell at its coordinates.
    dims, axes = layout["dims"], layout["axes"]
    assert lab.dims == tuple(axes) and lab.columns == dict(zip(axes, dims))
    index = []
    for d, a in zip(dims, axes):
        where = {x: i for i, x in enumerate(lab.coords[a].tolist())}
        index.append(np.array([where[x] for x in ref[d].tolist()]))
    index = tuple(index)
    # Each row has a cell of its own; the cells no row fills (a ragged grid: the β range of
    # track.rstf grows with frequency) are NaN.
    cells = int(np.prod([len(lab.coords[a]) for a in axes]))
    assert len(set(zip(*[i.tolist() for i in index]))) == len(ref), table
    first = next(iter(lab.data.values()))
    assert int(np.isnan(first).sum()) == cells - len(ref), table
    ds = built.export(table, **options)
    assert set(ds.dims) == set(axes)
    for d, a in zip(dims, axes):
        assert ds[a].attrs["column"] == d
        assert ds[a].attrs.get("units", "") == rnpipe._labelled.describe(layout, d)[0]
    for c in columns:
        if c in dims or c == "im" or c.endswith("_im"):
            continue
        if c == "re" or (c.endswith("_re") and c[:-3] + "_im" in columns):
            name = layout["complex"] if c == "re" else c[:-3]
            im = "im" if c == "re" else c[:-3] + "_im"
            for v in (lab.data[name], ds[name].transpose(*axes).values):
                assert v.dtype == np.complex128
                assert same(v[index].real, ref[c]) and same(v[index].imag, ref[im]), (table, name)
            unit = ds[name].attrs["units"]
        else:
            for v in (lab.data[c], ds[c].transpose(*axes).values):
                assert same(v[index], ref[c]), (table, c)
            unit = ds[c].attrs.get("units", "")
        expected = rnpipe._labelled.describe(layout, c)[0]
        assert unit == expected, (table, c, unit)


def test_units_and_complex_values_are_labelled(built):
    ds = built.export("track.receptance", speed_kmh=350.0, loading="sym")
    r = ds["receptance"]
    assert r.dtype == np.complex128 and r.attrs["units"] == "m/N"
    assert "Eq. 2" in r.attrs["long_name"]
    assert ds["frequency"].attrs["units"] == "Hz" and ds["frequency"].attrs["column"] == "frequency_hz"
    bands = built.export("noise.bands", speed_kmh=350.0)
    assert set(bands.dims) == {"speed", "receiver", "band"}
    # In long form (pandas), the coordinates are the CLI's columns again.
    long = built.export("noise.bands", output="pandas")
    assert list(long.columns)[:3] == ["speed_kmh", "receiver", "band_hz"]
    assert bands["total_dba"].attrs["units"] == "dB(A) re 20 uPa"
    assert list(bands["receiver"].values) == [r["name"] for r in built.config["receivers"]]
    overall = built.export("noise.overall")
    assert overall.attrs["units"]["total_lpafmax_dba"] == "dB(A) re 20 uPa"
    assert list(overall["receiver"][:4]) == [r["name"] for r in built.config["receivers"]]


def test_without_xarray_and_pandas_the_arrays_come_with_their_coordinates(built, monkeypatch):
    monkeypatch.setattr(_study, "_has", lambda module: False)
    lab = built.export("noise.bands")
    assert isinstance(lab, rnpipe.Labelled)
    assert lab.dims == ("speed", "receiver", "band")
    assert lab["total_dba"].shape == tuple(len(lab.coords[d]) for d in lab.dims)
    assert lab.units["band"] == "Hz"
    rows = built.export("noise.fit")
    assert isinstance(rows, rnpipe.Labelled) and rows.dims == ("row",)
    assert isinstance(built.status(), list)


def test_a_wrong_option_or_table_is_a_usage_error_with_the_cli_message(built, rnpipe_bin):
    with pytest.raises(rnpipe.UsageError) as e:
        built.export("track.decay", loading="anti")
    r = cli(rnpipe_bin, built.store, "export", "track.decay", "--loading", "anti", check=False)
    assert r.returncode == 2 and str(e.value) in r.stderr
    assert "--loading" in str(e.value)
    with pytest.raises(rnpipe.UsageError, match="no public table"):
        built.export("track.nothing")
    with pytest.raises(rnpipe.UsageError, match="not an option of export"):
        built.export("track.decay", speed=3)
    with pytest.raises(rnpipe.UsageError, match="must be one of sym, anti, single"):
        built.export("track.receptance", loading="both")


BARE = """
import sys
for m in ("pandas", "xarray", "tqdm", "tqdm.auto"):
    sys.modules[m] = None  # import raises ImportError: as if not installed
import numpy as np
import rnpipe
s = rnpipe.Study(profile="smoke", set=sys.argv[2:], store=sys.argv[1])
bands = s.export("noise.bands")
assert isinstance(bands, rnpipe.Labelled), type(bands)
assert bands["total_dba"].shape == tuple(len(bands.coords[d]) for d in bands.dims)
fit = s.export("noise.fit")
assert isinstance(fit, rnpipe.Labelled) and fit.dims == ("row",)
a = s.array("forces@350kmh", "forces_group")
assert isinstance(a, rnpipe.Labelled) and a.dims == ("loading", "wheelset", "frequency")
assert isinstance(s.status(), list) and isinstance(s.build(progress=True), list)
print("bare ok")
"""


def test_without_the_extras_installed_every_call_returns_numpy(built):
    import subprocess
    import sys

    from conftest import TINY_SETS

    r = subprocess.run(
        [sys.executable, "-c", BARE, str(built.store), *TINY_SETS], capture_output=True, text=True
    )
    assert r.returncode == 0 and "bare ok" in r.stdout, r.stderr


def cli_export(rnpipe_bin, store, tmp_path, table, fmt, options, array=None):
    out = tmp_path / f"{table}.{fmt}"
    args = ["export", table, "--format", fmt, "-o", str(out)]
    if array:
        args += ["--array", array]
    for k, v in options.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    cli(rnpipe_bin, store, *args)
    return out


def nc_names(var) -> list[str]:
    """A NetCDF-3 `char (row, strlen)` variable's UTF-8 names."""
    return [b"".join(r).decode("utf-8").rstrip("\x00") for r in var.data]


@pytest.mark.parametrize("table", NAMES)
def test_netcdf_export_reads_back_as_the_npy_export(built, rnpipe_bin, tmp_path, table):
    """`--format nc` of every public table, read by scipy's NetCDF-3 reader and by xarray, holds
    the NPY export's columns bit for bit along `row`, each number with a `units` attribute where
    its name carries one."""
    from scipy.io import netcdf_file
    import xarray as xr

    options = OPTIONS.get(table, {})
    ref = np.load(cli_export(rnpipe_bin, built.store, tmp_path, table, "npy", options))
    path = cli_export(rnpipe_bin, built.store, tmp_path, table, "nc", options)
    with netcdf_file(path, "r", mmap=False) as f:
        assert f.dimensions["row"] == len(ref), table
        for c in ref.dtype.names:
            v = f.variables[c]
            if ref[c].dtype.kind in "US":
                assert v.dimensions == ("row", c + "_strlen")
                assert nc_names(v) == [str(x) for x in ref[c]], (table, c)
            else:
                assert v.dimensions == ("row",)
                assert same(v.data, ref[c]), (table, c)
                assert v.long_name.decode() == c
    ds = xr.open_dataset(path, engine="scipy")
    for c in ref.dtype.names:
        if ref[c].dtype.kind not in "US":
            assert same(ds[c].values, ref[c]), (table, c)
            if c.endswith("_hz"):
                assert ds[c].attrs["units"] == "Hz", (table, c)
            if c.endswith("_dba"):
                assert ds[c].attrs["units"] == "dB(A) re 20 uPa", (table, c)
    ds.close()


def test_netcdf_array_export_has_the_axes_and_both_parts(built, rnpipe_bin, tmp_path):
    """A complex raw array (`--array`) as `<name>_re` / `<name>_im` over its axes, the
    frequency axis with its coordinate, equal to the NPY export of the same array."""
    from scipy.io import netcdf_file

    node = "track.point_receptance@0kmh"
    ref = np.load(cli_export(rnpipe_bin, built.store, tmp_path, node, "npy", {}, "receptance"))
    freq = np.load(cli_export(rnpipe_bin, built.store, tmp_path, node, "npy", {}, "frequency_hz"))
    path = cli_export(rnpipe_bin, built.store, tmp_path, node, "nc", {}, "receptance")
    with netcdf_file(path, "r", mmap=False) as f:
        re, im = f.variables["receptance_re"], f.variables["receptance_im"]
        assert re.dimensions == ("loading", "position", "frequency") == im.dimensions
        assert re.units.decode() == "m/N"
        assert same(re.data, ref.real) and same(im.data, ref.imag)
        assert same(f.variables["frequency"].data, freq)
        assert f.variables["frequency"].units.decode() == "Hz"
