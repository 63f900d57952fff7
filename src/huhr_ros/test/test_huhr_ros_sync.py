"""huhr_ros.sync.StampJoin: exact joins in any arrival order, the tolerance join once the exact
sample can no longer come, optional inputs, rejections and sim-time resets."""

from __future__ import annotations

import pytest

from huhr_ros.sync import StampJoin

MS = 1_000_000


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def make(**kw) -> StampJoin:
    kw.setdefault("tolerance_ns", 5 * MS)
    kw.setdefault("timeout_s", 1.0)
    kw.setdefault("clock", FakeClock())
    return StampJoin("a", ("b", "c"), **kw)


def test_exact_join_in_any_order() -> None:
    j = make()
    assert j.add("b", 20 * MS, "b0") == []
    assert j.add("a", 20 * MS, "a0") == []
    [step] = j.add("c", 20 * MS, "c0")
    assert step.stamp_ns == 20 * MS and step.exact and step.values == {"a": "a0", "b": "b0", "c": "c0"}
    assert j.add("c", 40 * MS, "c1") == [] and j.add("b", 40 * MS, "b1") == []
    [step] = j.add("a", 40 * MS, "a1")
    assert step.values == {"a": "a1", "b": "b1", "c": "c1"}
    assert j.stats.exact == 2 and j.stats.dropped == 0


def test_waits_for_the_exact_sample_then_joins_within_tolerance() -> None:
    j = make()
    j.add("a", 100 * MS, "a")
    j.add("c", 100 * MS, "c")
    assert j.add("b", 97 * MS, "b-early") == []  # not exact: the exact one may still come
    [step] = j.add("b", 103 * MS, "b-late")  # a later b: the exact one will not come
    assert not step.exact and step.values["b"] == "b-late"  # the latest within 5 ms
    assert j.stats.approximate == 1


def test_drops_a_step_without_any_sample_within_tolerance() -> None:
    j = make()
    j.add("a", 100 * MS, "a")
    j.add("c", 100 * MS, "c")
    assert j.add("b", 120 * MS, "b") == []
    assert j.stats.dropped == 1 and j.pending == 0


def test_timeout_resolves_a_step_when_nothing_newer_comes() -> None:
    clock = FakeClock()
    j = make(clock=clock)
    j.add("b", 99 * MS, "b")
    j.add("c", 100 * MS, "c")
    j.add("a", 100 * MS, "a")
    assert j.poll() == []
    clock.now = 1.5
    [step] = j.poll()
    assert step.values["b"] == "b" and j.stats.timeouts == 1


def test_steps_come_out_in_stamp_order() -> None:
    j = make()
    j.add("a", 20 * MS, "a0")
    j.add("a", 40 * MS, "a1")
    j.add("b", 20 * MS, "b0")
    j.add("b", 40 * MS, "b1")
    assert j.pending == 2
    [first] = j.add("c", 20 * MS, "c0")
    [second] = j.add("c", 40 * MS, "c1")
    assert (first.stamp_ns, first.values["b"], second.stamp_ns, second.values["b"]) == (20 * MS, "b0", 40 * MS, "b1")
    assert first.exact and second.exact


def test_a_rejected_sample_is_as_if_it_had_not_come() -> None:
    """A stray publisher's garbage for a step neither drops it nor takes the place of the real sample."""
    j = make()
    j.add("a", 20 * MS, "a")
    j.add("c", 20 * MS, "c")
    assert j.reject("b", 20 * MS) == [] and j.pending == 1 and j.stats.dropped == 0  # the valid one may still come
    [step] = j.add("b", 20 * MS, "b")
    assert step.values == {"a": "a", "b": "b", "c": "c"} and step.exact
    j.add("b", 40 * MS, "b1")
    assert j.reject("b", 40 * MS) == []  # after the valid one: it replaces nothing
    j.add("a", 40 * MS, "a1")
    [step] = j.add("c", 40 * MS, "c1")
    assert step.values["b"] == "b1" and j.stats.dropped == 0 and j.stats.exact == 2


def test_a_required_input_with_only_rejected_samples_drops_the_step_once_a_later_one_comes() -> None:
    j = make()
    j.add("a", 20 * MS, "a")
    j.add("c", 20 * MS, "c")
    assert j.reject("b", 20 * MS) == [] and j.pending == 1
    assert j.add("b", 40 * MS, "b1") == [] and j.stats.dropped == 1 and j.pending == 0


def test_a_rejected_primary_sample_starts_no_step_and_moves_no_timeline() -> None:
    resets = []
    j = make(on_time_reset=lambda: resets.append(1))
    for name in ("a", "b", "c"):
        j.add(name, 20 * MS, name)
    assert j.reject("a", 0) == [] and j.reject("a", 10 * MS) == [] and j.reject("a", 20 * MS) == []  # 0: no reset
    assert j.reject("a", 40 * MS) == [] and j.pending == 0  # ahead: no step (it would make the real one a duplicate)
    assert j.reject("a", 900 * MS) == []  # far ahead: the real 40 ms is not out of order after it
    j.add("b", 40 * MS, "b1")
    j.add("c", 40 * MS, "c1")
    [step] = j.add("a", 40 * MS, "a1")
    assert step.values == {"a": "a1", "b": "b1", "c": "c1"}
    assert resets == [] and j.stats.time_resets == 0 and j.stats.out_of_order == 0 and j.stats.duplicates == 0
    assert j.stats.dropped == 0 and j.stats.exact == 2
    j.reject("a", 60 * MS)  # a step whose primary samples were all rejected counts as dropped once a later step begins
    j.add("a", 80 * MS, "a2")
    assert j.stats.dropped == 1


def test_the_first_valid_sample_of_a_stamp_stays() -> None:
    j = make()
    j.add("b", 20 * MS, "real b")
    j.add("b", 20 * MS, "stray b")
    j.add("a", 20 * MS, "real a")
    j.add("a", 20 * MS, "stray a")
    [step] = j.add("c", 20 * MS, "c")
    assert step.values == {"a": "real a", "b": "real b", "c": "c"} and j.stats.duplicates == 2


def test_optional_input_is_waited_for_only_while_present() -> None:
    present = {"value": False}
    j = StampJoin("a", ("r",), tolerance_ns=0, timeout_s=1.0, optional={"r": lambda _t: present["value"]}, clock=FakeClock())
    [step] = j.add("a", 20 * MS, "a")
    assert step.values["r"] is None
    present["value"] = True
    assert j.add("a", 40 * MS, "a") == []
    [step] = j.add("r", 40 * MS, 2.5)
    assert step.values["r"] == 2.5
    j.add("a", 60 * MS, "a")
    assert j.reject("r", 60 * MS) == []  # a rejected sample is as if it had not come: the valid one may still come
    [step] = j.add("r", 80 * MS, 3.0)  # it cannot any more: the step goes on without it
    assert step.values["r"] is None and not step.exact and j.stats.dropped == 0


def test_time_going_back_restarts_the_join() -> None:
    resets = []
    j = make(on_time_reset=lambda: resets.append(1))
    for k in (1, 2):
        for name in ("a", "b", "c"):
            j.add(name, k * 20 * MS, name)
    j.add("b", 0, "b-new")  # after a simulator reset, stamps restart at 0
    j.add("a", 0, "a-new")
    assert resets == [1] and j.stats.time_resets == 1
    [step] = j.add("c", 0, "c-new")
    assert step.values == {"a": "a-new", "b": "b-new", "c": "c-new"}


def test_after_a_reset_a_sample_of_the_new_timeline_replaces_the_old_one_of_its_stamp() -> None:
    j = make()
    for k in (0, 1):
        for name in ("a", "b", "c"):
            j.add(name, k * 20 * MS, f"{name}{k}")
    assert j.add("a", 0, "a-new") == [] and j.stats.time_resets == 1  # b0 and c0 of the old timeline are still held
    j.add("b", 0, "b-new")
    [step] = j.add("c", 0, "c-new")
    assert step.values == {"a": "a-new", "b": "b-new", "c": "c-new"}


def test_duplicates_are_ignored() -> None:
    j = make()
    for name in ("a", "b", "c"):
        j.add(name, 20 * MS, name)
    assert j.add("a", 20 * MS, "again") == []
    assert j.stats.duplicates == 1 and j.stats.exact == 1


def test_bad_configuration() -> None:
    with pytest.raises(ValueError):
        StampJoin("a", ("b",), tolerance_ns=-1, timeout_s=1.0)
    with pytest.raises(ValueError):
        StampJoin("a", ("b",), tolerance_ns=0, timeout_s=1.0, optional={"x": lambda _t: True})


def test_a_late_primary_sample_is_out_of_order_not_a_reset() -> None:
    """One stale message must not restart a running CPG: within reset_ns it is dropped and counted."""
    resets = []
    j = make(on_time_reset=lambda: resets.append(1))
    for k in (1, 2, 3):
        for name in ("a", "b", "c"):
            j.add(name, k * 20 * MS, name)
    assert j.add("a", 30 * MS, "late") == []
    assert resets == [] and j.stats.out_of_order == 1 and j.last_ns == 60 * MS
    for name in ("a", "b", "c"):  # and the timeline goes on
        out = j.add(name, 80 * MS, name)
    assert [s.stamp_ns for s in out] == [80 * MS]
    j.add("a", 80 * MS - 2_000 * MS, "far back")  # back by more than reset_ns: a reset
    assert resets == [1] and j.stats.time_resets == 1
