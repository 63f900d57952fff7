"""The restart policy of ``huhr run``'s supervisor: bounded retries with exponential backoff.

A crashed controller node (or the recorder) is started again after ``backoff_s * factor**(n-1)``
wall seconds for its n-th restart, at most ``max_restarts`` times per process over a run; past
that the run fails, naming the process. The sim bridge is never restarted: it is the robot. Pure
bookkeeping, no ROS; the events end up in ``OUT/faults.json``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

MAX_RESTARTS = 3
BACKOFF_S = 0.5
FACTOR = 2.0


@dataclass
class Event:
    """One crash of a process and what the supervisor did about it (sim times in s)."""

    process: str
    status: int | None
    died_at: float
    """The step the bridge was on when the supervisor found the process dead: the process published
    nothing stamped later, its restart nothing stamped earlier or at it."""
    attempt: int
    delay_s: float
    killed_by_scenario: bool = False
    back_at: float | None = None
    """The first step after ``died_at`` with the restart back: for a node whose output the supervisor
    collects, the first it has whole (every topic of the run's record), else the step it was on
    when the restart said it was up."""
    wall_to_back_s: float | None = None
    wall_died: float = 0.0
    """time.monotonic() when the supervisor saw it dead."""

    @property
    def sim_to_back_s(self) -> float | None:
        return None if self.back_at is None else self.back_at - self.died_at


@dataclass
class RestartPolicy:
    max_restarts: int = MAX_RESTARTS
    backoff_s: float = BACKOFF_S
    factor: float = FACTOR
    events: list[Event] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.max_restarts < 0 or self.backoff_s < 0 or self.factor < 1:
            raise ValueError(f"need max_restarts >= 0, backoff_s >= 0, factor >= 1; got {self.max_restarts}, {self.backoff_s}, "
                             f"{self.factor}")

    def attempts(self, process: str) -> int:
        return sum(e.process == process for e in self.events)

    def crashed(self, process: str, status: int | None, died_at: float, killed_by_scenario: bool = False) -> Event | None:
        """Record a crash; the restart to do (with its delay), or None when the retries are used up."""
        n = self.attempts(process) + 1
        if n > self.max_restarts:
            return None
        event = Event(process, status, died_at, n, self.backoff_s * self.factor ** (n - 1), killed_by_scenario)
        self.events.append(event)
        return event

    def as_json(self) -> list[dict[str, Any]]:
        out = []
        for e in self.events:
            d = asdict(e)
            del d["wall_died"]
            out.append({**d, "sim_to_back_s": e.sim_to_back_s})
        return out
