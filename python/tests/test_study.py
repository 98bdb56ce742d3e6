"""The study's commands through Python agree with the CLI on the same store: keys, freshness,
errors, artifacts, figures and sweeps."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

import rnpipe
from conftest import TINY_SETS, cli, cli_json, tiny_study


def test_status_and_keys_agree_with_the_cli(built, rnpipe_bin, tmp_path):
    ours = built.status()
    theirs = cli_json(rnpipe_bin, built.store, "status", "--format", "json")
    assert list(ours["node"]) == [n["node"] for n in theirs]
    assert list(ours["key"]) == [n["key"] for n in theirs]
    assert list(ours["state"]) == [n["state"] for n in theirs] == ["fresh"] * len(theirs)
    # A changed pad: the same nodes stale for both, with the same reasons.
    soft = tiny_study(built.store, {"track.pad_stiffness_n_per_m": 5e7})
    mine = soft.status()
    cli_soft = cli_json(
        rnpipe_bin, built.store, "--set=track.pad_stiffness_n_per_m=5e7", "status", "--format", "json"
    )
    assert list(mine["state"]) == [n["state"] for n in cli_soft]
    assert list(mine["reasons"]) == [n["reasons"] for n in cli_soft]
    assert {"fresh", "stale"} <= set(mine["state"])
    nodes = built.nodes()
    assert list(nodes["key"]) == list(ours["key"])
    assert all(set(i) <= set(nodes["node"]) for i in nodes["inputs"])


def test_why_names_the_inputs_and_the_reasons(built, rnpipe_bin):
    w = built.why("track.decay")
    text = cli(rnpipe_bin, built.store, "why", "track.decay").stdout
    assert f"key      {w['key']}" in text
    assert w["state"] == "fresh" and w["stage"] == "track.decay"
    for node, key in w["inputs"].items():
        assert f"input    {node} = {key[:16]}" in text
    params = next(l for l in text.splitlines() if l.startswith("params   "))
    assert json.loads(params[len("params   "):]) == w["params"]
    with pytest.raises(rnpipe.UsageError, match="track.nothing"):
        built.why("track.nothing")


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("track.pad_stiffness_n_per_m", -1.0, "track.pad_stiffness_n_per_m"),
        ("track.pad_stiffness_n_per_m", float("nan"), "track.pad_stiffness_n_per_m"),
        ("air.sound_speed_m_per_s", 90.0, "study.speeds_kmh"),
        ("track.no_such_key", 1.0, "no_such_key"),
        ("receivers", "7.5", "receivers"),
    ],
)
def test_a_bad_set_raises_config_error_with_the_cli_message(rnpipe_bin, tmp_path, key, value, needle):
    with pytest.raises(rnpipe.ConfigError) as e:
        tiny_study(tmp_path, {key: value})
    msg = str(e.value)
    assert needle in msg, msg
    r = cli(rnpipe_bin, tmp_path, "status", sets=[f"{key}={rnpipe._toml.toml_value(value)}"], check=False)
    assert r.returncode == 2
    assert msg in r.stderr, (msg, r.stderr)
    assert not (tmp_path / "objects").exists()


def test_a_missing_configuration_file_names_it(tmp_path):
    with pytest.raises(rnpipe.ConfigError, match="--config"):
        rnpipe.Study(config=tmp_path / "nope.toml", store=tmp_path)


def test_arrays_come_with_their_coordinates_and_units(built):
    f = built.array("forces@350kmh", "forces_group")
    assert f.dims == ("loading", "wheelset", "frequency")
    assert f.attrs["units"] == "N" and f.dtype == np.complex128
    assert f["frequency"].attrs["long_name"] == "frequency_hz"
    assert f["wheelset"].attrs["long_name"] == "positions_group"
    art = built.artifact("forces@350kmh")
    raw = {a["name"]: a for a in art.arrays}
    assert np.array_equal(f.values, raw["forces_group"]["values"])
    assert art.meta["node"] == "forces@350kmh" and art.meta["key"] == built.why("forces@350kmh")["key"]
    with pytest.raises(KeyError, match="forces_single"):
        art["nothing"]


def test_a_matrix_has_distinct_dimensions(built, recwarn):
    r = built.array("wheel.radiation", "r0")
    assert r.dims == ("frequency", "mode", "mode_2")
    assert r.shape[1] == r.shape[2] and r.attrs["units"] == "W s2/m2"
    assert not [w for w in recwarn if "Duplicate dimension" in str(w.message)]


def test_an_artifact_not_built_is_named(built):
    soft = tiny_study(built.store, {"track.pad_stiffness_n_per_m": 5e7})
    with pytest.raises(rnpipe.NotBuiltError, match="track.decay"):
        soft.export("track.decay")
    with pytest.raises(rnpipe.NotBuiltError, match="forces@350kmh"):
        soft.array("forces@350kmh", "frequency_hz")


def test_open_artifact_verifies_as_the_store_does(built, tmp_path):
    src = built.object_path("track.decay")
    a = rnpipe.open_artifact(src)
    assert a.meta["node"] == "track.decay"
    assert np.array_equal(a["decay_db_per_m"].values, built.array("track.decay", "decay_db_per_m").values)
    copy = tmp_path / src.name
    shutil.copy(src, copy)
    with pytest.raises(rnpipe.ArtifactError, match="checksum file"):
        rnpipe.open_artifact(copy)
    shutil.copy(str(src) + ".b3", str(copy) + ".b3")
    assert rnpipe.open_artifact(copy).meta["key"] == a.meta["key"]
    data = bytearray(copy.read_bytes())
    data[len(data) // 2] ^= 0x01
    copy.write_bytes(bytes(data))
    with pytest.raises(rnpipe.ArtifactError, match="checksum mismatch"):
        rnpipe.open_artifact(copy)
    # Another key's artifact under this key's name is refused even with a matching sidecar.
    other = built.object_path("track.slab_modes")
    shutil.copy(other, copy)
    shutil.copy(str(other) + ".b3", str(copy) + ".b3")
    with pytest.raises(rnpipe.ArtifactError, match="metadata names key"):
        rnpipe.open_artifact(copy)


def test_figures_are_written_and_found_by_name(built, tmp_path):
    files = built.figures(tmp_path)
    assert files and all(p.is_file() for p in files)
    stem = files[0].stem
    p = built.figure(stem, out=tmp_path, display=False)
    assert p.is_file() and p.stem == stem
    with pytest.raises(rnpipe.UsageError, match="no figure"):
        built.figure("no_such_figure", out=tmp_path, display=False)


def test_a_sweep_builds_each_study_and_returns_the_cli_results(built, rnpipe_bin, tmp_path):
    base = tiny_study(built.store, {"study.speeds_kmh": [350.0], "study.bays_per_roughness_period": [1]})
    r = base.sweep(axes={"track.pad_stiffness_n_per_m": [5e7, 8e7]}, progress=False)
    assert list(r["study"]) == [0, 1]
    assert list(r["track.pad_stiffness_n_per_m"]) == [5e7, 8e7]
    out = tmp_path / "sweep"
    cli(
        rnpipe_bin,
        built.store,
        "--set=study.speeds_kmh=[350.0]",
        "--set=study.bays_per_roughness_period=[1]",
        "--set=track.pad_stiffness_n_per_m=5e7,8e7",
        "sweep",
        "--collect",
        "--out",
        str(out),
    )
    theirs = json.loads((out / "sweep_results.json").read_text())
    assert list(r.columns) == theirs["columns"]
    assert r.values.tolist() == theirs["rows"]
    level = [c for c in r.columns if c.startswith("total_dba_")]
    assert level and np.all(np.isfinite(r[level].to_numpy(dtype=float)))
    assert r[level[0]][0] != r[level[0]][1]


def test_the_study_reads_like_the_cli(built, rnpipe_bin):
    assert built.source == "<embedded pipeline.toml>"
    assert built.config["study"]["speeds_kmh"] == [300.0, 350.0]
    for f in ("dot", "mermaid"):
        assert built.dag(f) == cli(rnpipe_bin, built.store, "dag", "--format", f).stdout
    assert repr(built).startswith("<rnpipe.Study <embedded pipeline.toml> profile='smoke'")
    assert TINY_SETS[0] in repr(built)
    with pytest.raises(rnpipe.UsageError):
        built.dag("png")


def test_an_unusual_value_is_a_warning_with_the_cli_message(rnpipe_bin, tmp_path):
    with pytest.warns(rnpipe.RnpipeWarning, match="outside the usual range") as w:
        s = tiny_study(tmp_path, {"track.pad_stiffness_n_per_m": 3e9})
    msg = str(w[0].message)
    assert "`track.pad_stiffness_n_per_m` = 3e9" in msg and "[1e7, 1e9]" in msg
    assert s.warnings == [msg]
    r = cli(rnpipe_bin, tmp_path, "status", sets=["track.pad_stiffness_n_per_m=3000000000.0"])
    assert f"warning: {msg}" in r.stderr
    s.build(only="track.decay", progress=False)
    assert s.artifact("track.decay").meta["warnings"] == [msg]


def test_a_store_must_be_a_folder_named(tmp_path):
    """As the CLI's ``--store``: an empty name or a file is a usage error naming ``store``."""
    with pytest.raises(rnpipe.UsageError, match=r"`store` = \"\": empty"):
        rnpipe.Study(profile="smoke", store="")
    f = tmp_path / "a-file"
    f.write_text("x")
    with pytest.raises(rnpipe.UsageError, match="exists and is not a folder"):
        rnpipe.Study(profile="smoke", store=f)


@pytest.mark.parametrize("jobs", [-1, 10**20, 2.5, "2", True])
def test_jobs_out_of_range_is_a_usage_error(built, jobs):
    with pytest.raises(rnpipe.UsageError, match="jobs = "):
        built.build(jobs=jobs, progress=False)


@pytest.mark.parametrize(
    "axes, studies, needle",
    [
        (["track.pad_stiffness_n_per_m"], None, "axes must be a mapping"),
        ({"track.pad_stiffness_n_per_m": "5e7,8e7"}, None, "give a list of values"),
        ({"track.pad_stiffness_n_per_m": 5e7}, None, "give a list of values"),
        (None, {"track.pad_stiffness_n_per_m": 5e7}, "a list of overrides"),
        (None, [3], r"studies\[0\]"),
    ],
)
def test_sweep_arguments_of_the_wrong_shape_are_refused(built, axes, studies, needle):
    """A string iterated as values, or a mapping taken for a list, would sweep something else
    without a word: refused before anything is built."""
    with pytest.raises(TypeError, match=needle):
        built.sweep(axes=axes, studies=studies, progress=False)


def test_figures_and_report_need_a_folder(built, tmp_path):
    f = tmp_path / "a-file"
    f.write_text("x")
    for write in (built.figures, built.report):
        with pytest.raises(rnpipe.UsageError, match="`out` = .*exists and is not a folder"):
            write(out=f)
