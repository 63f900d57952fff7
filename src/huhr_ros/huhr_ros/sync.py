"""The stamp join: a node computes control step k from the inputs stamped for step k.

One input is the *primary* (its stamps define the steps); the others are joined to it:

- **exact**: a sample of every input carries the primary's stamp (lockstep, replay): the step
  is computed as soon as the last of them arrives, whatever order they came in;
- **within tolerance** (a real driver, sensors not stamped together): once an input's exact
  sample can no longer come (a later sample of it has arrived: each topic arrives in stamp
  order), or after ``timeout_s`` wall seconds, the step takes the latest sample of that input
  whose stamp lies within ``tolerance_ns`` of the step's; without one, the step is dropped
  (counted). Waiting for the exact sample first keeps lockstep runs deterministic.

An *optional* input (the range sensor) is waited for only while its ``present(t)`` says a source
exists for step t; otherwise the step gets ``None`` for it. Any input for which ``silent(name, t)``
is true (the node's watchdog: it has been silent too long) is not waited for either: the step
gets ``None`` for it, and the node computes its safe output.

:meth:`StampJoin.expire_older_than` gives up, in sim time, on pending steps that can no longer
complete (their inputs' publisher died): they resolve as after a wall timeout.

**Two messages for one stamp.** Any process may publish on an input topic (DDS has no notion of
the one right publisher without DDS Security, and rclpy Jazzy tells a callback nothing about who
sent a message), so the join must give the same steps whatever a stray publisher sends:

- a *rejected* sample (non-finite, malformed: :meth:`StampJoin.reject`) is as if it had not
  come. It neither completes, drops nor replaces anything, and it does not move the timeline:
  a rejected primary sample starts no step and is never a time reset (else a stray's garbage
  stamped 0 restarts the CPG network, and garbage stamped for the next step drops that step and
  makes the real sample a duplicate). The step waits for a valid sample as for a late one, so a
  required input whose samples for step t were all rejected drops step t once a later sample
  of it has come (or after the timeout); a primary stamp that only ever had rejected samples
  counts as a dropped step once a later step begins;
- of two *valid* samples for a stamp not yet computed, the first stays and the second is
  counted as a duplicate, for every input as for the primary. A sample for a stamp already
  computed (an old timeline's, before a reset) is replaced.

So garbage, whatever its stamp, never changes a step computed from the real samples. A
well-formed message with a plausible stamp cannot be told from the driver's: that is what DDS
Security's permissions are for (docs/jazzy-apt.md, "Isolation and DDS security").

Steps are produced in stamp order. A primary stamp older than the newest one is either a reset
or out of order:

- back to 0, or back by more than ``reset_ns`` (default 1 s): sim time went back (the simulator
  was reset, a bag restarts): the join starts over and ``on_time_reset`` is called;
- otherwise: a late, out-of-order sample. It is dropped and counted (``out_of_order``); the
  timeline goes on. (A single stale message must not reset a running CPG.)

Pure Python, no ROS: ``now`` comes from ``clock`` (``time.monotonic``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

_WAIT = object()
_DROP = object()


@dataclass(frozen=True)
class Joined:
    """The inputs of one step: ``values[name]`` (None for an absent optional input)."""

    stamp_ns: int
    values: dict[str, Any]
    exact: bool


@dataclass
class JoinStats:
    """Counters of the join, for /diagnostics."""

    exact: int = 0
    approximate: int = 0
    dropped: int = 0
    timeouts: int = 0
    duplicates: int = 0
    overflow: int = 0
    time_resets: int = 0
    out_of_order: int = 0

    def as_dict(self) -> dict[str, int]:
        return {
            "joined_exact": self.exact,
            "joined_within_tolerance": self.approximate,
            "steps_dropped": self.dropped,
            "join_timeouts": self.timeouts,
            "duplicate_stamps": self.duplicates,
            "pending_overflow": self.overflow,
            "time_resets": self.time_resets,
            "out_of_order": self.out_of_order,
        }


class StampJoin:
    """Joins inputs by header stamp (integer nanoseconds)."""

    def __init__(
        self,
        primary: str,
        others: Iterable[str] = (),
        *,
        tolerance_ns: int,
        timeout_s: float,
        optional: Mapping[str, Callable[[int], bool]] | None = None,
        depth: int = 16,
        clock: Callable[[], float] = time.monotonic,
        on_time_reset: Callable[[], None] | None = None,
        reset_ns: int = 1_000_000_000,
        silent: Callable[[str, int], bool] | None = None,
    ) -> None:
        if tolerance_ns < 0 or not timeout_s > 0 or depth < 1:
            raise ValueError(f"need tolerance_ns >= 0, timeout_s > 0, depth >= 1; got {tolerance_ns}, {timeout_s}, {depth}")
        self.primary = primary
        self.others = tuple(others)
        self.optional = dict(optional or {})
        unknown = set(self.optional) - set(self.others)
        if unknown or primary in self.others:
            raise ValueError(f"optional inputs must be among the others, and the primary not: {sorted(unknown)}")
        self.tolerance_ns = int(tolerance_ns)
        self.timeout_s = float(timeout_s)
        self.depth = int(depth)
        self.clock = clock
        self.on_time_reset = on_time_reset
        self.reset_ns = int(reset_ns)
        self.silent = silent
        self.stats = JoinStats()
        self.last_ns: int | None = None
        self._samples: dict[str, dict[int, Any]] = {name: {} for name in (primary, *self.others)}
        self._pending: dict[int, float] = {}  # primary stamp -> wall arrival; insertion order is stamp order
        self._rejected: set[int] = set()  # primary stamps ahead of the timeline with only rejected samples so far

    # --- input ---

    def add(self, name: str, stamp_ns: int, value: Any) -> list[Joined]:
        """Store a sample of ``name`` stamped ``stamp_ns``; return the steps it completes."""
        self._store(name, int(stamp_ns), value)
        return self.poll()

    def reject(self, name: str, stamp_ns: int) -> list[Joined]:
        """Note that a sample of ``name`` stamped ``stamp_ns`` was rejected: as if it had not come
        (module docstring); return the steps that can be computed now."""
        t = int(stamp_ns)
        if name == self.primary:
            newest = max(self._pending, default=self.last_ns)
            if newest is None or t > newest:
                self._rejected.add(t)
                while len(self._rejected) > self.depth:
                    self._rejected.discard(max(self._rejected))  # the farthest ahead: the least likely a real step
        return self.poll()

    def _store(self, name: str, t: int, value: Any) -> None:
        buf = self._samples[name]
        if name == self.primary:
            newest = max(self._pending, default=self.last_ns)
            if t in self._pending or t == self.last_ns:
                self.stats.duplicates += 1
                return
            if newest is not None and t < newest:
                if t != 0 and newest - t <= self.reset_ns:
                    self.stats.out_of_order += 1
                    return
                self._time_reset(t)
            self._pending[t] = self.clock()
            while len(self._pending) > self.depth:
                del self._pending[next(iter(self._pending))]
                self.stats.overflow += 1
                self.stats.dropped += 1
            if self._rejected:
                never = [s for s in self._rejected if s <= t]
                self.stats.dropped += sum(s < t for s in never)  # stamps that had only rejected samples
                self._rejected.difference_update(never)
        elif t in buf and (self.last_ns is None or t > self.last_ns):
            self.stats.duplicates += 1  # the first valid sample of a step not yet computed stays
            return
        buf.pop(t, None)
        buf[t] = value
        while len(buf) > self.depth:
            del buf[next(iter(buf))]

    def _time_reset(self, t: int) -> None:
        """Sim time went back to t: forget the old timeline (pending steps, samples after t, and a
        sample at t that came before the timeline passed t: the new timeline's came after)."""
        self.stats.time_resets += 1
        self._pending.clear()
        self._rejected.clear()
        self.last_ns = None
        for name, buf in self._samples.items():
            stamps = list(buf)  # in arrival order
            if name != self.primary and t in buf and not any(s > t for s in stamps[:stamps.index(t)]):
                del buf[t]
            for s in [s for s in stamps if s > t]:
                del buf[s]
        if self.on_time_reset is not None:
            self.on_time_reset()

    # --- output ---

    def poll(self) -> list[Joined]:
        """The steps that can be computed now, oldest first (also call it from a wall timer)."""
        out: list[Joined] = []
        now = self.clock()
        while self._pending:
            t, arrived = next(iter(self._pending.items()))
            value = self._samples[self.primary].get(t, _DROP)  # _DROP: pushed out of the buffer (depth)
            expired = now - arrived >= self.timeout_s
            values: dict[str, Any] = {self.primary: value}
            exact, drop, wait, timed_out = True, value is _DROP, False, False
            for name in self.others:
                if drop:
                    break
                v, is_exact, by_timeout = self._resolve(name, t, expired)
                if v is _WAIT:
                    wait = True
                    break
                if v is _DROP:
                    drop = True
                    break
                values[name] = v
                exact = exact and is_exact
                timed_out = timed_out or by_timeout
            if wait:
                break
            del self._pending[t]
            self.last_ns = t
            self.stats.timeouts += int(timed_out)
            if drop:
                self.stats.dropped += 1
                continue
            if exact:
                self.stats.exact += 1
            else:
                self.stats.approximate += 1
            out.append(Joined(t, values, exact))
        return out

    def _resolve(self, name: str, t: int, expired: bool) -> tuple[Any, bool, bool]:
        """(value or _WAIT or _DROP, exact, resolved by the timeout)."""
        buf = self._samples[name]
        optional = name in self.optional
        if t in buf:
            return buf[t], True, False
        if optional and not self.optional[name](t):
            return None, True, False
        if self.silent is not None and self.silent(name, t):
            return None, True, False
        superseded = any(s > t for s in buf)
        if not (superseded or expired):
            return _WAIT, False, False
        best = None
        for s in buf:
            if abs(s - t) <= self.tolerance_ns and (best is None or s > best):
                best = s
        if best is None:
            return (None if optional else _DROP), False, not superseded
        return buf[best], False, not superseded

    def expire_older_than(self, t_ns: int) -> list[Joined]:
        """Treat the pending steps stamped before ``t_ns`` as timed out (each takes an input within
        the tolerance, or is dropped); return the steps that resolve now."""
        expired = [s for s in self._pending if s < t_ns]
        for s in expired:
            self._pending[s] = float("-inf")
        return self.poll() if expired else []

    @property
    def pending(self) -> int:
        """Steps waiting for inputs."""
        return len(self._pending)
