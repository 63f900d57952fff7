"""The input watchdog of a controller node: which inputs are silent at a step, in sim time.

An input is *silent at step t* when no sample of it stamped in [t - timeout, t) has arrived
(``safety.watchdog_timeout``, default 0.1 s). Only samples stamped before t count, so the answer
for a step does not depend on whether that step's own messages or its ``/clock`` tick came
first: a node that decides step t from :meth:`Watchdog.silent_at` decides it the same way in a
run and in its replay. An input never seen is not judged (the rig may have no such source, and a
node that never got its primary input computes nothing anyway); once seen, its silence counts.

The node asks at every step it computes, and at every ``/clock`` tick (to act for a step whose
primary input is the one that went silent). A step at which any watched input is silent gets the
node's safe output (huhr_ros.node); :meth:`note` follows the transitions for logs and
/diagnostics. Pure Python, no ROS.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

KEEP = 8
"""Newest stamps kept per input (a few steps are enough to answer for any step in flight)."""
RESET_NS = 1_000_000_000
"""A /clock tick this far back (or back to 0) is a reset; a sample this far behind is stray."""


@dataclass(frozen=True)
class Change:
    """A transition: ``silent`` the inputs now silent (empty: all back), at step ``t_ns``."""

    t_ns: int
    silent: tuple[str, ...]
    before: tuple[str, ...]


class Watchdog:
    """Silence of named inputs on their header stamps (integer ns)."""

    def __init__(self, names: Iterable[str], timeout_ns: int, optional: Iterable[str] = ()) -> None:
        """``names``: the inputs whose silence puts the node in its safe state; ``optional``: also
        tracked (the join need not wait for them when silent), but their silence is no fault."""
        if timeout_ns <= 0:
            raise ValueError(f"timeout_ns must be > 0, got {timeout_ns}")
        self.required = tuple(names)
        self.names = (*self.required, *(n for n in optional if n not in self.required))
        self.timeout_ns = int(timeout_ns)
        self._stamps: dict[str, deque[int]] = {n: deque(maxlen=KEEP) for n in self.names}
        self._latest_ns: int | None = None
        self.silent: tuple[str, ...] = ()
        """The inputs silent at the last step :meth:`note` was given."""
        self.trips = 0
        self.safe_steps = 0

    def seen(self, name: str, t_ns: int) -> None:
        """A valid sample of ``name`` stamped ``t_ns``. One much older than the newest stamp (a
        stray or unstamped message) is ignored: only a /clock tick (:meth:`tick`) restarts."""
        if self._latest_ns is not None and t_ns < self._latest_ns - RESET_NS:
            return
        self._latest_ns = max(self._latest_ns or 0, int(t_ns))
        buf = self._stamps[name]
        if not buf or t_ns > buf[-1]:
            buf.append(int(t_ns))
        elif t_ns not in buf:  # late: keep the buffer sorted
            items = sorted({*buf, int(t_ns)})[-KEEP:]
            buf.clear()
            buf.extend(items)

    def restart(self) -> None:
        """Forget the stamps (sim time went back). ``silent`` stays, so that the next
        :meth:`note` reports the way back to normal."""
        for buf in self._stamps.values():
            buf.clear()
        self._latest_ns = None

    def tick(self, t_ns: int) -> bool:
        """A /clock tick: time goes on even when no input comes. True when sim time went back
        (to 0, or by more than 1 s: a reset) and the watchdog started over."""
        back = self._latest_ns is not None and (t_ns < self._latest_ns - RESET_NS or (t_ns == 0 and self._latest_ns > 0))
        if back:
            self.restart()
        self._latest_ns = max(self._latest_ns or 0, int(t_ns))
        return back

    def silent_at(self, t_ns: int) -> tuple[str, ...]:
        """The tracked inputs (required and optional) with no sample stamped in [t - timeout, t)."""
        out = []
        for name in self.names:
            newest = next((s for s in reversed(self._stamps[name]) if s < t_ns), None)
            if newest is not None and t_ns - newest > self.timeout_ns:  # None: not seen before t, not judged
                out.append(name)
        return tuple(out)

    @property
    def latest_ns(self) -> int:
        """The newest sim time seen (tick or sample); 0 before any."""
        return self._latest_ns or 0

    def faults_at(self, t_ns: int) -> tuple[str, ...]:
        """The required inputs silent at step t: non-empty means the safe output."""
        return tuple(n for n in self.silent_at(t_ns) if n in self.required)

    def note(self, t_ns: int, silent: tuple[str, ...]) -> Change | None:
        """Record the decision for step ``t_ns``; the transition, if it is one."""
        if silent:
            self.safe_steps += 1
        if silent == self.silent:
            return None
        change = Change(int(t_ns), silent, self.silent)
        if silent and not self.silent:
            self.trips += 1
        self.silent = silent
        return change
