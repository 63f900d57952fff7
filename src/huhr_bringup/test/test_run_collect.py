"""huhr_bringup.run._Decoded: what the supervisor keeps of a topic: checked as its consumers check it, decoded on first
read, the first valid message of each stamp."""

from __future__ import annotations

import pytest

pytest.importorskip("rclpy")

from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from huhr_bringup.run import _Decoded  # noqa: E402
from huhr_ros.msgs import JOINT_NAMES, joint_reading, time_from_ns  # noqa: E402


def _joints(stamp_ns: int, q: float, n: int = 6) -> bytes:
    m = JointState(name=list(JOINT_NAMES[:n]), position=[q] * n)
    m.header.stamp = time_from_ns(stamp_ns)
    return serialize_message(m)


def test_messages_are_kept_by_stamp_and_decoded_once_when_read() -> None:
    calls = []

    def position(m: JointState, _value: object) -> tuple[float, ...]:
        calls.append(m)
        return tuple(m.position)

    kept = _Decoded(JointState, position, joint_reading)
    for k in range(5):
        kept.put(_joints(20_000_000 * k, 0.1 * k))
    assert kept.raw_stamps() == [0, 20_000_000, 40_000_000, 60_000_000, 80_000_000] and not calls  # the stamps need no decoding
    assert kept.newest(-1) == 80_000_000 and len(calls) == 1  # only the newest is checked
    assert kept[40_000_000] == (0.1 * 2,) * 6 and kept[40_000_000] == (0.1 * 2,) * 6 and len(calls) == 2
    assert list(kept) == [0, 20_000_000, 40_000_000, 60_000_000, 80_000_000] and len(kept) == 5 and len(calls) == 5
    del kept[0]
    assert 0 not in kept and len(kept) == 4
    kept.put(b"\x00\x01")  # too short to hold a stamp: not kept, counted
    assert len(kept) == 4 and kept.counts()["rejected"] == 1


def test_what_the_nodes_reject_is_skipped_and_counted_and_the_first_valid_message_of_a_stamp_stays() -> None:
    """A stray publisher's garbage never replaces the real message of a step, nor breaks the arrays."""
    kept = _Decoded(JointState, lambda _m, value: tuple(value[0]), joint_reading)
    kept.put(_joints(20_000_000, 0.5, n=5))  # a joint missing: the nodes' check rejects it, before the real one
    kept.put(_joints(20_000_000, 1.0))  # the real one
    kept.put(_joints(20_000_000, 2.0))  # a second valid one for the stamp: the first stays
    kept.put(_joints(40_000_000, 3.0))
    kept.put(_joints(40_000_000, 0.5, n=5))
    kept.put(_joints(60_000_000, 0.5, n=5))  # no valid message for the stamp: it is absent
    assert kept.newest(-1) == 40_000_000 and list(kept) == [20_000_000, 40_000_000]
    assert kept[20_000_000] == (1.0,) * 6 and kept[40_000_000] == (3.0,) * 6
    counts = kept.counts()
    assert counts["rejected"] == 3 and counts["duplicates"] == 1, counts
    assert counts["reasons"] == {"joint_states: no joint named hip_6": 3}
