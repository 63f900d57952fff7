"""The driver emulation's pure logic: which sensor messages drop, the joint_states stamp offsets,
and which parameter combinations the bridge refuses (huhr_sim_bridge.emulation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from huhr_sim_bridge.emulation import NOTHING, SENSOR_TOPICS, Emulation, SensorDraws, check

PERIOD = 0.02
REALTIME = {"mode": "realtime", "publish_clock": False, "real_time_factor": 1.0, "period_s": PERIOD}


def _draws(e: Emulation, seed: int, n: int) -> list:
    d = SensorDraws(e, seed)
    return [d.next() for _ in range(n)]


def test_the_default_emulates_nothing() -> None:
    e = Emulation()
    assert not e.active and not e.unsynchronised
    assert all(d is NOTHING for d in _draws(e, 0, 1000))
    assert check(e, mode="lockstep", publish_clock=True, real_time_factor=1.0, period_s=PERIOD) is None


def test_drops_happen_at_the_rate_independently_per_topic() -> None:
    n, rate = 100_000, 0.01
    draws = _draws(Emulation(drop_rate=rate), 3, n)
    dropped = {t: np.array([t in d.dropped for d in draws]) for t in SENSOR_TOPICS}
    sigma = math.sqrt(n * rate * (1 - rate))  # binomial: 31.5 drops
    for t, mask in dropped.items():
        assert abs(mask.sum() - n * rate) < 5 * sigma, (t, mask.sum())
    # independent: two topics drop together at rate^2 (10 in 100,000), not at rate (1,000)
    both = dropped["imu"] & dropped["joint_states"]
    assert both.sum() < n * rate**2 + 5 * math.sqrt(n * rate**2), both.sum()
    # no offsets asked: none drawn
    assert all(d.joint_offset_ns == 0 for d in draws)


def test_drop_rate_one_drops_everything() -> None:
    assert all(d.dropped == frozenset(SENSOR_TOPICS) for d in _draws(Emulation(drop_rate=1.0), 0, 100))


def test_a_topics_drops_do_not_depend_on_the_offsets() -> None:
    """Each topic has a generator of its own: asking for offsets moves no drop."""
    plain = _draws(Emulation(drop_rate=0.05), 7, 5000)
    jittered = _draws(Emulation(drop_rate=0.05, joint_stamp_offset_min=0.002, joint_stamp_offset_max=0.008), 7, 5000)
    assert [d.dropped for d in plain] == [d.dropped for d in jittered]


def test_offsets_are_uniform_in_the_range_in_whole_ns() -> None:
    lo, hi, n = 0.002, 0.008, 50_000
    offsets = np.array([d.joint_offset_ns for d in _draws(Emulation(joint_stamp_offset_min=lo, joint_stamp_offset_max=hi), 1, n)])
    assert offsets.dtype.kind == "i"
    assert offsets.min() >= round(lo * 1e9) and offsets.max() <= round(hi * 1e9)
    # uniform on [2, 8] ms: mean 5 ms, standard deviation 6 / sqrt(12) = 1.732 ms
    mean_sigma = (hi - lo) / math.sqrt(12) / math.sqrt(n) * 1e9
    assert abs(offsets.mean() - 5e6) < 5 * mean_sigma, offsets.mean()
    assert abs(offsets.std() - (hi - lo) / math.sqrt(12) * 1e9) < 0.02 * 1.732e6, offsets.std()
    # jitter: every 1-ms bin of the range is used, about equally
    counts = np.histogram(offsets, bins=6, range=(2e6, 8e6))[0]
    assert counts.min() > 0.9 * n / 6 and counts.max() < 1.1 * n / 6, counts


def test_a_fixed_offset_when_min_equals_max() -> None:
    assert {d.joint_offset_ns for d in _draws(Emulation(joint_stamp_offset_min=0.004, joint_stamp_offset_max=0.004), 0, 100)} == {4_000_000}


def test_the_seed_decides_and_reset_starts_over() -> None:
    e = Emulation(drop_rate=0.1, joint_stamp_offset_min=0.002, joint_stamp_offset_max=0.008)
    a, b, c = _draws(e, 5, 500), _draws(e, 5, 500), _draws(e, 6, 500)
    assert a == b and a != c
    d = SensorDraws(e, 5)
    first = [d.next() for _ in range(100)]
    d.reset()
    assert [d.next() for _ in range(100)] == first == a[:100]


def test_the_draws_are_not_the_simulators_noise_stream() -> None:
    """The sim draws its noise from default_rng(seed): the emulation's generators are others."""
    sim = np.random.default_rng(0).random(20)
    d = SensorDraws(Emulation(drop_rate=0.5), 0)
    ours = np.array([d._rngs[0].random() for _ in range(20)])
    assert not np.any(np.isin(ours, sim))


@pytest.mark.parametrize("emulation, context, name, words", [
    (Emulation(sensor_reliability="sometimes"), REALTIME, "sensor_reliability", "'reliable' or 'best_effort'"),
    (Emulation(stamp_clock="gps"), REALTIME, "stamp_clock", "'sim' or 'wall'"),
    (Emulation(joint_stamp_offset_min=0.008, joint_stamp_offset_max=0.002), REALTIME, "joint_stamp_offset_max",
     ">= joint_stamp_offset_min = 0.008 s"),
    (Emulation(joint_stamp_offset_max=0.02), REALTIME, "joint_stamp_offset_max", "below the control period (0.02 s)"),
    (Emulation(drop_rate=1.5), REALTIME, "drop_rate", "[0, 1]"),
    (Emulation(stamp_clock="wall"), {**REALTIME, "mode": "lockstep"}, "stamp_clock", "needs mode 'realtime'"),
    (Emulation(joint_stamp_offset_max=0.004), {**REALTIME, "mode": "lockstep"}, "joint_stamp_offset_max", "needs mode 'realtime'"),
    (Emulation(drop_rate=0.01), {**REALTIME, "mode": "lockstep"}, "drop_rate", "needs mode 'realtime'"),
    (Emulation(stamp_clock="wall"), {**REALTIME, "publish_clock": True}, "stamp_clock", "publish_clock false"),
    (Emulation(stamp_clock="wall"), {**REALTIME, "real_time_factor": 2.0}, "stamp_clock", "real_time_factor 1.0"),
])
def test_a_combination_that_cannot_hold_names_the_parameter(emulation, context, name, words) -> None:
    broken = check(emulation, **context)
    assert broken is not None and broken[0] == name and words in broken[1], broken


def test_best_effort_alone_holds_in_lockstep() -> None:
    e = Emulation(sensor_reliability="best_effort")
    assert e.active and not e.unsynchronised
    assert check(e, mode="lockstep", publish_clock=True, real_time_factor=1.0, period_s=PERIOD) is None
    robot = Emulation(sensor_reliability="best_effort", stamp_clock="wall", joint_stamp_offset_min=0.002,
                      joint_stamp_offset_max=0.008, drop_rate=0.01)
    assert check(robot, **REALTIME) is None


def test_the_first_three_topics_and_the_offsets_keep_their_streams() -> None:
    """depth, which the contract gained after imu, joint_states and wall_distance, draws from a stream
    after the offsets' (3): a seed drops those three and offsets joint_states as without it."""
    from huhr_sim_bridge.emulation import STREAM_TAG

    assert SENSOR_TOPICS[:3] == ("imu", "joint_states", "wall_distance") and "depth" in SENSOR_TOPICS
    e, seed, n = Emulation(drop_rate=0.1, joint_stamp_offset_min=0.001, joint_stamp_offset_max=0.009), 4, 200
    streams = {i: np.random.default_rng([STREAM_TAG, seed, i]) for i in range(5)}
    expected = []
    for _ in range(n):
        r = {t: streams[i].random() for i, t in zip((0, 1, 2, 4), SENSOR_TOPICS)}
        offset = streams[3].uniform(0.001, 0.009)
        expected.append((frozenset(t for t, v in r.items() if v < e.drop_rate), round(offset * 1e9)))
    assert [(d.dropped, d.joint_offset_ns) for d in _draws(e, seed, n)] == expected
