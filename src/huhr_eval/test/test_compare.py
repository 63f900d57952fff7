"""huhr_eval.compare and huhr_eval.edges on hand-made messages: the portable bounds, ULP
distances, angles modulo 2 pi, discrete fields compared exactly, and a stance flag flipped by
noise named with its margin."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from huhr_bag.reader import RunBag
from huhr_core.params import load_params
from huhr_eval.compare import EXACT, PORTABLE, Tolerance, compare_topic, failures, first_difference, table, ulp_distance
from huhr_eval.edges import NOISE, Edges, explain
from huhr_msgs.msg import CpgState, GaitMode, ThrusterCommand
from huhr_ros.msgs import time_from_ns

MS = 1_000_000


def _cpg(stamp: int, v: list[float], phase: float = 0.5) -> CpgState:
    m = CpgState()
    m.header.stamp = time_from_ns(stamp)
    m.u = [0.5] * 6
    m.v = [float(x) for x in v]
    m.phase = [phase] * 6
    m.stance = [x <= 0.0 for x in v]
    m.cycle = [3] * 6
    return m


def test_ulp_distance_counts_the_floats_between_two_values() -> None:
    a = np.array([1.0, 1.0, 0.0, -1.0, 1e300])
    b = np.array([np.nextafter(1.0, 2.0), 1.0, -0.0, np.nextafter(np.nextafter(-1.0, 0.0), 0.0), 1e300])
    assert ulp_distance(a, b).tolist() == [1.0, 0.0, 0.0, 2.0, 0.0]
    tiny = np.array([5e-324])
    assert ulp_distance(tiny, -tiny).tolist() == [2.0]  # across zero: -min, (+-0), +min


def test_the_portable_bound_passes_noise_and_catches_a_change() -> None:
    v = [0.3, -0.2, 0.1, -0.4, 0.25, -0.05]
    expected = {s: _cpg(s, v) for s in (0, 20 * MS)}
    noisy = {s: _cpg(s, [x + 3e-16 for x in v]) for s in (0, 20 * MS)}
    d = compare_topic("cpg_state", expected, noisy)
    f = {x.name: x for x in d.fields}["v"]
    assert d.ok() and f.kind == "continuous" and 0 < f.max_abs <= f.bound == pytest.approx(1e-9 + 1e-9 * 0.4)
    assert f.max_ulp >= 1
    assert not compare_topic("cpg_state", expected, noisy, EXACT).ok()  # bit for bit: the noise fails
    changed = {s: _cpg(s, [x + 1e-6 for x in v]) for s in (0, 20 * MS)}
    bad = compare_topic("cpg_state", expected, changed)
    assert [x.name for x in bad.beyond()] == ["u", "v"][1:] and "cpg_state.v" in failures([bad])[0]
    with pytest.raises(ValueError):
        Tolerance(-1.0, 0.0)


def test_angles_compare_modulo_two_pi_and_discrete_fields_exactly() -> None:
    expected = {0: _cpg(0, [0.1] * 6, phase=math.pi)}
    wrapped = {0: _cpg(0, [0.1] * 6, phase=-math.pi + 4e-16)}  # the same angle, rounded to the other side of the cut
    d = compare_topic("cpg_state", expected, wrapped)
    phase = {x.name: x for x in d.fields}["phase"]
    assert d.ok() and phase.kind == "angle" and phase.max_abs < 1e-15
    m = GaitMode()
    m.leg_wall_pitch = [0.0] * 6
    m2 = GaitMode()
    m2.leg_wall_pitch = [0.0, 0.0, 1e-12, 0.0, 0.0, 0.0]  # a chosen plane pitch: exact, however small the change
    g = compare_topic("gait_mode", {0: m}, {0: m2}, Tolerance(1.0, 1.0))
    assert [(x.name, x.kind, x.first_index) for x in g.beyond()] == [("leg_wall_pitch", "discrete", 2)]
    t, t2 = ThrusterCommand(), ThrusterCommand()
    t2.saturated = [False, True] + [False] * 6
    th = compare_topic("thrust", {0: t}, {0: t2}, Tolerance(1.0, 1.0))
    assert [x.name for x in th.beyond()] == ["saturated"]
    assert "discrete" in table([th]) and "max ULP" in table([th])


def test_a_stance_flag_flipped_within_noise_is_named_first_with_its_margin(tmp_path: Path) -> None:
    v = [0.3, -0.2, -3e-15, -0.4, 0.25, -0.05]  # leg 3's v_i is 3e-15 below the stance threshold
    stamps = [0, 20 * MS, 40 * MS]
    expected = {s: _cpg(s, v) for s in stamps}
    flipped = dict(expected)
    other = _cpg(40 * MS, [x + (6e-15 if i == 2 else 1e-6) for i, x in enumerate(v)])  # the flip, and what follows it
    flipped[40 * MS] = other
    d = compare_topic("cpg_state", expected, flipped)
    stamp, topic, field = first_difference([d])
    assert (stamp, topic.topic, field.name, field.first_index) == (40 * MS, "cpg_state", "stance", 2)
    run = RunBag(path=tmp_path, run_dir=None, namespace="/huhr", types={"cpg_state": "huhr_msgs/msg/CpgState"})
    run.stepped = {"cpg_state": {s: serialize_message(m) for s, m in expected.items()}}
    edge = Edges(run, load_params(), (0.0, math.pi / 2)).for_field("cpg_state", "stance", 2, stamp)
    assert edge is not None and edge.margin == pytest.approx(3e-15) and edge.margin < NOISE
    text = explain(edge, "cpg_state.stance[2]", stamp)
    assert text.startswith("leg 3's stance flag flipped at t = 0.04 s") and "3e-15 from the threshold" in text
    assert "rounding noise" in text
    far = Edges(run, load_params(), (0.0, math.pi / 2)).for_field("cpg_state", "stance", 0, stamp)
    assert "a change of behaviour" in explain(far, "cpg_state.stance[0]", stamp)


def test_the_default_comparison_is_the_portable_one() -> None:
    assert PORTABLE.atol == PORTABLE.rtol == 1e-9 and not PORTABLE.exact and EXACT.exact
    assert "portable" in PORTABLE.describe() and "this machine" in EXACT.describe()
