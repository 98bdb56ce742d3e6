"""Build progress: a ``tqdm.auto`` bar (a widget in Jupyter, text in a terminal) when tqdm is
installed, else one line per computed node on standard error, as the CLI logs without a
terminal. Warnings of the runner (a corrupt artifact rebuilt, a remote unreachable) become
:class:`RnpipeWarning`."""

from __future__ import annotations

import sys
import time
import warnings
from typing import Any, Callable, Dict, Optional, Tuple, Union

Callback = Callable[[str, str, Any, Any], None]
ProgressArg = Union[bool, Callback, None]


class RnpipeWarning(UserWarning):
    """Something worth telling that is not an error: a configuration value outside its usual
    range (at load), a corrupt artifact moved to quarantine and rebuilt, a remote store that
    could not be reached (during a build)."""


class NodeBar:
    """The build's events as one bar over the nodes, the running nodes and their progress in
    its postfix."""

    def __init__(self, total: int, desc: str = "rnpipe build") -> None:
        self.running: Dict[str, Tuple[int, int]] = {}
        self.last = 0.0
        try:
            from tqdm.auto import tqdm
        except ImportError:
            self.bar = None
        else:
            # A widget in a notebook; in a terminal a bar; in a log (not a TTY) none, only the
            # lines of the nodes computed.
            self.bar = tqdm(
                total=total,
                unit="node",
                desc=desc,
                dynamic_ncols=True,
                disable=False if in_notebook() else None,
            )

    def __call__(self, event: str, node: str, a: Any, b: Any) -> None:
        if event == "warning":
            warnings.warn(node, RnpipeWarning, stacklevel=2)
        elif event == "study":
            self._write(f"study {a + 1}/{b}: {node}")
        elif event == "total":
            if self.bar is not None:
                self.bar.reset(total=a)
        elif event == "started":
            self.running[node] = (0, 0)
            self._postfix(force=True)
        elif event == "progress":
            self.running[node] = (a, b)
            self._postfix()
        elif event == "finished":
            self.running.pop(node, None)
            if self.bar is not None:
                self.bar.update(1)
                self._postfix(force=True)
            if a in ("built", "failed", "skipped", "pulled"):
                self._write(f"{a:<8} {node:<34} {b:8.2f} s")

    def _postfix(self, force: bool = False) -> None:
        if self.bar is None:
            return
        now = time.monotonic()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        parts = [
            f"{n} {d}/{t}" if t else n for n, (d, t) in sorted(self.running.items())
        ]
        self.bar.set_postfix_str(", ".join(parts)[:80], refresh=True)

    def _write(self, line: str) -> None:
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def in_notebook() -> bool:
    """Whether IPython runs a kernel here (Jupyter, VS Code notebooks)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    ip = get_ipython()
    return ip is not None and getattr(ip, "kernel", None) is not None


def observer(progress: ProgressArg, total: int, desc: str) -> Tuple[Optional[Callback], Optional[NodeBar]]:
    """The callback for ``progress`` (True: a :class:`NodeBar`; a callable: itself; False or
    None: only warnings) and the bar to close afterwards."""
    if callable(progress):
        return progress, None
    if progress:
        bar = NodeBar(total, desc)
        return bar, bar

    def quiet(event: str, node: str, a: Any, b: Any) -> None:
        if event == "warning":
            warnings.warn(node, RnpipeWarning, stacklevel=2)

    return quiet, None
