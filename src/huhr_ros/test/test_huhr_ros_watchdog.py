"""huhr_ros.watchdog: which inputs are silent at a step, judged on stamps before the step only."""

from __future__ import annotations

import pytest

from huhr_ros.sync import StampJoin
from huhr_ros.watchdog import RobotClock, Watchdog

MS = 1_000_000
TIMEOUT = 100 * MS


def test_silent_only_after_the_timeout_and_only_once_seen() -> None:
    wd = Watchdog(["imu", "joint_states"], TIMEOUT)
    assert wd.silent_at(0) == ()
    for k in range(6):
        wd.seen("imu", 20 * MS * k)  # 0 .. 100 ms
    assert wd.silent_at(120 * MS) == ()  # newest before 120 ms is 100 ms: 20 ms old
    assert wd.silent_at(200 * MS) == ()  # exactly the timeout: not yet
    assert wd.silent_at(220 * MS) == ("imu",)  # 120 ms: silent
    # joint_states was never seen: not judged (the rig may have no encoders)
    assert "joint_states" not in wd.silent_at(10_000 * MS)


def test_a_steps_own_sample_does_not_count() -> None:
    """The answer for step t must not depend on whether step t's message came before its tick."""
    wd = Watchdog(["imu"], TIMEOUT)
    wd.seen("imu", 0)
    before = wd.silent_at(500 * MS)
    wd.seen("imu", 500 * MS)  # the first sample after a 500 ms outage
    assert wd.silent_at(500 * MS) == before == ("imu",)
    assert wd.silent_at(520 * MS) == ()  # the next step is normal again


def test_late_samples_keep_the_stamps_sorted() -> None:
    wd = Watchdog(["imu"], TIMEOUT)
    for t in (0, 40, 20, 60):
        wd.seen("imu", t * MS)
    assert wd.silent_at(160 * MS) == ()  # newest before: 60 ms
    assert wd.silent_at(161 * MS) == ("imu",)
    assert wd.silent_at(50 * MS) == ()  # newest before 50 ms: the late 40 ms sample


def test_time_going_back_starts_over() -> None:
    wd = Watchdog(["imu"], TIMEOUT)
    wd.seen("imu", 5_000 * MS)
    assert wd.silent_at(6_000 * MS) == ("imu",)
    assert not wd.tick(6_000 * MS)
    assert wd.tick(0)  # a reset: sim time back to 0
    assert wd.silent_at(6_000 * MS) == ()
    wd.seen("imu", 0)
    assert wd.silent_at(20 * MS) == ()


def test_a_stray_old_sample_neither_resets_nor_refreshes() -> None:
    wd = Watchdog(["imu", "joint_states"], TIMEOUT)
    for k in range(100):
        wd.seen("imu", 20 * MS * k)
        wd.seen("joint_states", 20 * MS * k)
    wd.seen("imu", 0)  # an unstamped message: ignored
    assert wd.silent_at(2_000 * MS) == ()
    assert wd.silent_at(2_200 * MS) == ("imu", "joint_states")  # still judged


def test_optional_inputs_are_tracked_but_are_no_fault() -> None:
    wd = Watchdog(["imu"], TIMEOUT, optional=["wall_distance"])
    wd.seen("imu", 0)
    wd.seen("wall_distance", 0)
    wd.seen("imu", 200 * MS)
    assert wd.silent_at(220 * MS) == ("wall_distance",) and wd.faults_at(220 * MS) == ()
    assert wd.faults_at(500 * MS) == ("imu",)


def test_note_counts_trips_and_safe_steps() -> None:
    wd = Watchdog(["imu", "thrust"], TIMEOUT)
    assert wd.note(0, ()) is None
    change = wd.note(20 * MS, ("imu",))
    assert change is not None and change.silent == ("imu",) and change.before == ()
    assert wd.note(40 * MS, ("imu",)) is None
    change = wd.note(60 * MS, ("imu", "thrust"))
    assert change is not None and change.before == ("imu",)
    back = wd.note(80 * MS, ())
    assert back is not None and back.silent == () and back.before == ("imu", "thrust")
    assert wd.trips == 1 and wd.safe_steps == 3


def test_bad_timeout_is_refused() -> None:
    with pytest.raises(ValueError, match="timeout_ns"):
        Watchdog(["imu"], 0)


def test_a_silent_input_is_not_waited_for() -> None:
    silent = {"b"}
    j = StampJoin("a", ("b",), tolerance_ns=0, timeout_s=1e9, silent=lambda name, t: name in silent)
    [step] = j.add("a", 20 * MS, "A")
    assert step.values == {"a": "A", "b": None}
    silent.clear()
    assert j.add("a", 40 * MS, "A2") == []  # b is expected again
    [step] = j.add("b", 40 * MS, "B")
    assert step.values == {"a": "A2", "b": "B"}


def test_a_step_whose_samples_of_an_input_were_all_rejected_is_still_dropped() -> None:
    j = StampJoin("a", ("b",), tolerance_ns=0, timeout_s=1e9, silent=lambda name, t: False)
    j.add("a", 20 * MS, "A")
    assert j.reject("b", 20 * MS) == []
    assert j.add("b", 40 * MS, "B") == []
    assert j.stats.dropped == 1


def test_expire_gives_up_on_steps_that_cannot_complete() -> None:
    j = StampJoin("a", ("b",), tolerance_ns=5 * MS, timeout_s=1e9)
    j.add("a", 20 * MS, "A1")
    j.add("a", 40 * MS, "A2")
    assert j.pending == 2  # b's publisher died: both wait (the wall timeout is far off)
    assert j.expire_older_than(30 * MS) == [] and j.pending == 1 and j.stats.dropped == 1
    assert j.add("b", 38 * MS, "B") == []  # within the tolerance of 40 ms, but the exact one may still come
    [step] = j.expire_older_than(50 * MS)
    assert step.stamp_ns == 40 * MS and step.values["b"] == "B" and not step.exact


class _Steady:
    """A steady clock the test moves (seconds)."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_robot_clock_is_the_newest_primary_stamp_plus_the_steady_time_since() -> None:
    steady = _Steady()
    rc = RobotClock(stale_s=0.1, clock=steady)
    assert rc.now_ns() is None and rc.reference_ns(True) is None  # nothing before the first sample
    offset = 5_000_000 * MS  # the driver's clock: 5,000 s from anything on this machine
    for k in range(5):
        rc.seen(offset + 20 * MS * k)
        steady.now += 0.020
    assert rc.now_ns() == offset + 100 * MS  # 80 ms stamp, arrived 20 ms ago
    rc.seen(offset + 70 * MS)  # a late one does not move it back
    assert rc.now_ns() == offset + 100 * MS
    steady.now += 0.5  # silence: the estimate goes on with the steady clock
    assert rc.now_ns() == offset + 600 * MS


def test_robot_clock_reference_and_restart() -> None:
    steady = _Steady()
    rc = RobotClock(stale_s=0.1, clock=steady)
    rc.seen(10_000 * MS)
    steady.now += 0.05
    assert rc.reference_ns(True) == rc.reference_ns(False) == 10_050 * MS
    steady.now += 0.06  # the primary silent for more than stale_s: its next sample is not checked
    assert rc.reference_ns(True) is None and rc.reference_ns(False) == 10_110 * MS
    rc.seen(90_000 * MS)  # the driver's clock jumped ahead: followed
    assert rc.now_ns() == 90_000 * MS
    rc.seen(2_000 * MS)  # then back (the driver restarted): the join resets and the node restarts the clock
    assert rc.now_ns() == 90_000 * MS
    rc.restart()
    steady.now += 0.01
    assert rc.now_ns() == 2_010 * MS
