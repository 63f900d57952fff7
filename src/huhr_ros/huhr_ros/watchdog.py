"""The input watchdog of a controller node: which inputs are silent at a step, in robot time.

An input is *silent at step t* when no sample of it stamped in [t - timeout, t) has arrived
(``safety.watchdog_timeout``, default 0.1 s). Only samples stamped before t count, so the answer
for a step does not depend on whether that step's own messages or its ``/clock`` tick came
first: a node that decides step t from :meth:`Watchdog.silent_at` decides it the same way in a
run and in its replay. An input never seen is not judged (the rig may have no such source, and a
node that never got its primary input computes nothing anyway); once seen, its silence counts.

The node asks at every step it computes, and at every tick (to act for a step whose primary
input is the one that went silent). A step at which any watched input is silent gets the node's
safe output (huhr_ros.node); :meth:`note` follows the transitions for logs and /diagnostics.

The ticks: on sim time each ``/clock`` message is one. On wall time (``use_sim_time`` false: a
real driver, no ``/clock``) a steady timer ticks every control period at the robot time that
:class:`RobotClock` estimates from the driver's own stamps, so the watchdog works whatever the
offset between the driver's clock and this machine's. Pure Python, no ROS.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterable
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
        """A tick (a /clock message, or the wall-time timer at the estimated robot time): time goes
        on even when no input comes. True when the time went back (to 0, or by more than 1 s: a
        reset) and the watchdog started over."""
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


class RobotClock:
    """The robot's time on this machine, for a node on wall time: the newest stamp of the anchor
    input (the join's primary, a sensor of the driver) plus the steady seconds elapsed since that
    sample arrived. Its stamps are the driver's clock, this machine's steady clock only measures
    the time since; so the estimate works whatever the offset between the two clocks (ROS does
    not require them to agree), and it lags the driver's clock by the transport latency of the
    anchor sample (milliseconds). The stamp plausibility check of the node compares with it
    (:meth:`reference_ns`).

    A time reset of the join (the driver's stamps went back: it restarted) re-anchors on the
    latest sample (:meth:`restart`); a driver whose stamps jumped ahead is followed once its
    anchor input has had no accepted sample for ``stale_s`` (its samples are then unchecked).
    """

    def __init__(self, stale_s: float, clock: Callable[[], float] = time.monotonic) -> None:
        self.stale_s = float(stale_s)
        self.clock = clock
        self._anchor: tuple[int, float] | None = None
        self._last: tuple[int, float] | None = None

    def seen(self, t_ns: int) -> None:
        """An accepted sample of the anchor input stamped ``t_ns``, arrived now."""
        now = self.clock()
        self._last = (int(t_ns), now)
        if self._anchor is None or t_ns >= self._anchor[0]:
            self._anchor = self._last

    def restart(self) -> None:
        """The driver's time went back: anchor on the latest sample (the new timeline's)."""
        self._anchor = self._last

    def now_ns(self) -> int | None:
        """The estimated robot time now (ns); None before the first anchor sample."""
        if self._anchor is None:
            return None
        t, arrived = self._anchor
        return t + round((self.clock() - arrived) * 1e9)

    def reference_ns(self, anchor_input: bool) -> int | None:
        """What a stamp of an input is checked against (None: not checked): the estimate, except
        before the first anchor sample and, for the anchor input itself, once it has had no
        accepted sample for more than ``stale_s`` (the driver's clock may have jumped ahead)."""
        if self._last is None or (anchor_input and self.clock() - self._last[1] > self.stale_s):
            return None
        return self.now_ns()
