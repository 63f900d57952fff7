"""What both replays share: ``huhr replay`` over DDS (huhr_eval.replay) and ``--in-process``
(huhr_eval.replay_inprocess) feed the same topics, give the nodes the same parameters, send the
operator's commands at the same steps, wait for the same outputs, time and report the stepping
loop the same way and compare the outputs the same way.

The topics come from the graph (huhr_core.graph): the bag's sensor topics that have messages are
fed, its controller outputs compared.
"""

from __future__ import annotations

import bisect
import math
import os
import random
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from rclpy.serialization import deserialize_message

from huhr_bag.msgtools import message_class
from huhr_bag.reader import RunBag, decode
from huhr_core.errors import HuhrError
from huhr_core.graph import CONTROLLER_OUTPUTS, SENSORS, topic_type
from huhr_eval.compare import Tolerance, TopicDiff, compare_topic

MAX_TIMEOUTS = 3
"""Steps without their outputs before the replay gives up."""


class ReplayError(HuhrError):
    """A user mistake in the replay's options or files."""


@dataclass
class ReplayResult:
    """What a replay found."""

    diffs: list[TopicDiff]
    steps: int
    sim_s: float
    wall_s: float
    timeouts: list[int] = field(default_factory=list)
    """Stamps of the steps whose outputs did not all come within the step timeout."""
    problems: list[str] = field(default_factory=list)
    """Nodes that died, operator commands that were not confirmed."""

    def ok(self) -> bool:
        return not self.problems and all(d.ok() for d in self.diffs)

    @property
    def speed(self) -> float:
        """Sim seconds per wall second of the stepping loop."""
        return self.sim_s / self.wall_s if self.wall_s > 0 else math.inf

    def timed_out(self, stamp: int, where: str = "") -> bool:
        """Count step ``stamp`` as a timeout; True when it is the MAX_TIMEOUTS-th, with the problem
        that stops the replay (``where`` follows its "stopped", e.g. where the logs are)."""
        self.timeouts.append(stamp)
        if len(self.timeouts) < MAX_TIMEOUTS:
            return False
        self.problems.append(f"the nodes gave no outputs for {MAX_TIMEOUTS} steps (last at t = {stamp / 1e9:.2f} s); stopped{where}")
        return True


def fed_inputs(run: RunBag) -> list[str]:
    """The sensor topics the replay sends: those of the graph the bag has messages on, in the order
    the bridge publishes them."""
    return [t for t in SENSORS if run.stepped.get(t)]


def compared_outputs(run: RunBag) -> list[str]:
    """The controller outputs the bag has, the ones a step waits for and the comparison covers."""
    return [t for t in CONTROLLER_OUTPUTS if t in run.stepped]


def node_parameters(params_file: str, scenario: str, overrides: dict[str, Any], inputs: list[str]) -> dict[str, Any]:
    """The parameters the replayed nodes get: the parameter file, the scenario, the overrides, and
    no range sensor when the bag has no ``wall_distance``."""
    params: dict[str, Any] = {"params_file": params_file, "scenario": scenario, **overrides}
    if "wall_distance" not in inputs:
        params["use_range"] = False
    return params


def join_local_domain() -> None:
    """A ROS domain of this machine for the replay's graph: ``$ROS_DOMAIN_ID``, else a random one,
    with discovery on localhost only."""
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(1, 100)))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"


def operator_schedule(run: RunBag, steps: list[int]) -> dict[int, list[tuple[str, bytes]]]:
    """Step index -> operator messages to send after its outputs: those logged at or after its
    stamp and before the next step's (before step 0: after step 0)."""
    out: dict[int, list[tuple[str, bytes]]] = {}
    for log_time, topic, data in run.operator:
        i = max(bisect.bisect_right(steps, log_time) - 1, 0)
        out.setdefault(i, []).append((topic, data))
    return out


def due_outputs(run: RunBag, stamp: int, outputs: list[str]) -> list[str]:
    """The outputs step ``stamp`` waits for, in both replay modes: those the bag has at its stamp
    (all of them when it has none). A tick of a sensor dropout (no IMU at the stamp) waits only for
    what the bag has: its outputs may come with a later tick, when a watchdog trips, and it is not
    a timeout when they do not come now (the comparison finds anything missing)."""
    recorded = [t for t in outputs if stamp in run.stepped[t]]
    return recorded or (outputs if run.sensed(stamp) else [])


def progress_line(stamp: int, steps: list[int], started: float, last_print: float) -> float:
    """Print where the replay is, every 10 s of wall time; returns the time of the last line."""
    now = time.monotonic()
    if now - last_print <= 10.0:
        return last_print
    print(f"  replay: t = {stamp / 1e9:6.2f} / {steps[-1] / 1e9:g} s ({stamp / 1e9 / (now - started):.1f}x real time)", flush=True)
    return now


def finish_timing(result: ReplayResult, steps: list[int], started: float) -> None:
    """The stepping loop's wall time, and the sim time it covered (the last step counts one period)."""
    result.wall_s = time.monotonic() - started
    period = steps[1] - steps[0] if len(steps) > 1 else 0
    result.sim_s = (steps[-1] - steps[0] + period) / 1e9


def step_through(steps: list[int], step: Callable[[int, int], bool], result: ReplayResult, progress: bool = True) -> None:
    """``step(index, stamp)`` for each control step until it returns False, with a progress line
    every 10 s (``progress``); the loop's wall and sim time go into ``result``."""
    started = last_print = time.monotonic()
    for i, stamp in enumerate(steps):
        if not step(i, stamp):
            break
        last_print = progress_line(stamp, steps, started, last_print) if progress else last_print
    finish_timing(result, steps, started)


def decode_outputs(raw: dict[str, dict[int, bytes]]) -> dict[str, dict[int, Any]]:
    """Topic -> stamp -> CDR bytes of the outputs received, deserialised (topic -> stamp -> message)."""
    received: dict[str, dict[int, Any]] = {}
    for t, by_stamp in raw.items():
        msg_type = message_class(topic_type(t))
        received[t] = {stamp: deserialize_message(data, msg_type) for stamp, data in by_stamp.items()}
    return received


def compare_outputs(run: RunBag, received: dict[str, dict[int, Any]], tolerance: Tolerance) -> list[TopicDiff]:
    """Field-by-field differences of each output topic the bag has, against what the nodes published."""
    return [compare_topic(t, {s: decode(run, t, data) for s, data in run.stepped[t].items()}, received[t], tolerance)
            for t in compared_outputs(run)]
