"""huhr_bringup.run._Decoded: what the supervisor keeps of a topic, decoded on first read."""

from __future__ import annotations

import pytest

pytest.importorskip("rclpy")

from rclpy.serialization import serialize_message  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

from huhr_bringup.run import _Decoded  # noqa: E402
from huhr_ros.msgs import time_from_ns  # noqa: E402


def _joints(stamp_ns: int, q: float) -> bytes:
    m = JointState(name=["hip_1"], position=[q])
    m.header.stamp = time_from_ns(stamp_ns)
    return serialize_message(m)


def test_messages_are_kept_by_stamp_and_decoded_once_when_read() -> None:
    calls = []

    def position(m: JointState) -> tuple[float, ...]:
        calls.append(m)
        return tuple(m.position)

    kept = _Decoded(JointState, position)
    for k in range(5):
        kept.put(_joints(20_000_000 * k, 0.1 * k))
    assert list(kept) == [0, 20_000_000, 40_000_000, 60_000_000, 80_000_000] and len(kept) == 5
    assert max(kept) == 80_000_000 and not calls  # the stamps need no decoding
    assert kept[40_000_000] == (0.1 * 2,) and kept[40_000_000] == (0.1 * 2,) and len(calls) == 1
    assert dict(kept.items())[80_000_000] == (0.1 * 4,) and len(calls) == 5
    del kept[0]
    assert 0 not in kept and len(kept) == 4
    kept.put(_joints(40_000_000, 7.0))  # a second message for a stamp replaces the first
    assert kept[40_000_000] == (7.0,)
    kept.put(b"\x00\x01")  # too short to hold a stamp: not kept
    assert len(kept) == 4
