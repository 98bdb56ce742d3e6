"""Shared by the package's tests: the CLI binary to compare with, and a tiny study built once.

The tiny grid is the Rust integration tests' (``tests/common/mod.rs``: the smoke profile to
300 Hz) with two speeds, so that every public table (``noise.fit`` needs two) has rows.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

import rnpipe
from rnpipe._toml import toml_value

REPO = Path(__file__).resolve().parents[2]

TINY_SETS = [
    "study.frequency_max_hz=300.0",
    "study.speeds_kmh=[300.0, 350.0]",
    "study.bays_per_roughness_period=[1, 1]",
    "track.numerics.plot_speeds_kmh=[0.0]",
    "track.numerics.plot_points=6",
    "track.numerics.decay_points_per_band=1",
]


def tiny_args() -> list[str]:
    return ["--profile=smoke"] + [f"--set={s}" for s in TINY_SETS]


def tiny_study(store: Path, extra: dict | None = None) -> rnpipe.Study:
    sets = list(TINY_SETS)
    if extra:
        sets += [f"{k}={toml_value(v)}" for k, v in extra.items()]
    return rnpipe.Study(profile="smoke", set=sets, store=store)


@pytest.fixture(scope="session")
def rnpipe_bin() -> Path:
    """The CLI of this checkout (``RNPIPE_BIN``, else ``target/release/rnpipe``, built by the
    README's test command)."""
    p = Path(os.environ.get("RNPIPE_BIN", REPO / "target" / "release" / "rnpipe"))
    if not p.is_file():
        subprocess.run(["cargo", "build", "--release", "--bin", "rnpipe"], cwd=REPO, check=True)
    return p


def cli(bin: Path, store: Path, *args: str, sets: list[str] | None = None, check: bool = True):
    """Run the CLI on the tiny grid (and ``sets``): the completed process."""
    cmd = [str(bin), "--store", str(store), *tiny_args()]
    cmd += [f"--set={s}" for s in sets or []]
    cmd += list(args)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"{cmd} exited {r.returncode}:\n{r.stderr}")
    return r


def cli_json(bin: Path, store: Path, *args: str):
    return json.loads(cli(bin, store, *args).stdout)


@pytest.fixture(scope="session")
def built(tmp_path_factory) -> rnpipe.Study:
    """The tiny study, built once into a session store."""
    store = tmp_path_factory.mktemp("store")
    s = tiny_study(store)
    s.build(progress=False)
    return s
