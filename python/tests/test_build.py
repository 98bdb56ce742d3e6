"""Building from Python: progress events, Ctrl-C, and two studies on one store at once."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections import Counter

import pytest

import rnpipe
from conftest import TINY_SETS, cli, cli_json, tiny_study


def test_progress_events_follow_each_node(tmp_path):
    s = tiny_study(tmp_path)
    events = []
    rep = s.build(progress=lambda *e: events.append(e))
    built = set(rep["node"][rep["action"] == "built"])
    assert built == set(s.nodes()["node"])
    started = {n for e, n, *_ in events if e == "started"}
    finished = {n: a for e, n, a, _ in events if e == "finished"}
    assert started == built and set(finished) == built
    assert set(finished.values()) == {"built"}
    for node in built:
        mine = [e for e in events if e[1] == node]
        assert mine[0][0] == "started" and mine[-1][0] == "finished", node
        done = [a for e, n, a, b in mine if e == "progress"]
        assert done == sorted(done), node
    # Again: every node reused, no node started.
    events.clear()
    rep = s.build(progress=lambda *e: events.append(e))
    assert set(rep["action"]) == {"reused"}
    assert not [e for e in events if e[0] == "started"]


def test_the_progress_bar_runs_in_a_terminal_and_says_what_it_built(tmp_path, capsys, monkeypatch):
    pytest.importorskip("tqdm")
    s = tiny_study(tmp_path)
    # In a log (not a terminal): a line per node computed, no bar.
    s.build(only="track.slab_modes", progress=True)
    err = capsys.readouterr().err
    assert err.startswith("built    track.slab_modes") and "rnpipe build" not in err, err
    # In a terminal: the bar over the nodes, and the same lines above it.
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    s.build(only="track.decay", progress=True)
    err = capsys.readouterr().err
    assert "rnpipe build" in err and "built    track.decay" in err, err
    assert "2/2" in err, err


SCRIPT = textwrap.dedent(
    """
    import signal
    import sys
    # A process started in the background by a non-interactive shell inherits SIGINT ignored,
    # and Python then installs no handler: restore the one that raises KeyboardInterrupt.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import rnpipe
    s = rnpipe.Study(profile="smoke", set=sys.argv[2:], store=sys.argv[1])
    def tell(event, node, a, b):
        if event == "finished":
            print("finished", node, flush=True)
    try:
        s.build(progress=tell)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(130)
    print("completed", flush=True)
    """
)


def test_ctrl_c_leaves_a_store_that_status_and_a_rebuild_accept(tmp_path, rnpipe_bin):
    store = tmp_path / "store"
    p = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(store), *TINY_SETS],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    finished = 0
    for line in p.stdout:
        if line.startswith("finished"):
            finished += 1
            if finished == 3:
                p.send_signal(signal.SIGINT)
                t0 = time.monotonic()
                break
    rest = p.stdout.read()
    code = p.wait(timeout=60)
    answered = time.monotonic() - t0
    assert code == 130 and "interrupted" in rest, (code, rest, p.stderr.read())
    assert answered < 10, f"KeyboardInterrupt took {answered:.1f} s"
    # The store: every artifact in it verifies, the rest is missing, and a rebuild completes.
    st = cli_json(rnpipe_bin, store, "status", "--format", "json")
    states = Counter(n["state"] for n in st)
    assert set(states) <= {"fresh", "missing"}, states
    assert states["fresh"] >= 3 and states["missing"] > 0, states
    rep = tiny_study(store).build(progress=False)
    assert Counter(rep["action"]) == Counter(reused=states["fresh"], built=states["missing"])
    st = cli_json(rnpipe_bin, store, "status", "--format", "json")
    assert {n["state"] for n in st} == {"fresh"}


def test_two_studies_on_one_store_in_two_threads_build_each_node_once(tmp_path):
    studies = [tiny_study(tmp_path), tiny_study(tmp_path)]
    reports, errors = [None, None], []

    def run(i):
        try:
            reports[i] = studies[i].build(progress=False)
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    per_node = {}
    for r in reports:
        for node, action in zip(r["node"], r["action"]):
            per_node.setdefault(node, []).append(action)
    assert len(per_node) == len(studies[0].nodes())
    for node, actions in per_node.items():
        assert sorted(actions) == ["built", "reused"], (node, actions)


def test_a_failed_node_raises_build_error_with_the_cli_message(tmp_path, rnpipe_bin):
    s = tiny_study(tmp_path)
    # The node's shard folder taken by a file: its artifact cannot be written.
    shard = s.object_path("track.slab_modes").parent
    shard.parent.mkdir(parents=True, exist_ok=True)
    shard.write_text("not a folder")
    with pytest.raises(rnpipe.BuildError) as e:
        s.build(only="track.slab_modes", progress=False)
    r = cli(rnpipe_bin, tmp_path, "build", "--only", "track.slab_modes", "--no-plots", check=False)
    assert r.returncode == 1 and "build failed: track.slab_modes (" in r.stderr
    assert str(e.value).startswith("error: build failed: track.slab_modes (")
    assert str(e.value).split(" (")[0] in r.stderr


def test_bad_build_requests_are_usage_errors(tmp_path):
    s = tiny_study(tmp_path)
    with pytest.raises(rnpipe.UsageError, match="no stage or node"):
        s.build(force="track.nothing")
    with pytest.raises(rnpipe.UsageError, match="track.nothing"):
        s.build(only="track.nothing")
    with pytest.raises(rnpipe.UsageError, match="at most 1024"):
        s.build(jobs=5000)
