"""Topic-by-topic, field-by-field comparison of two recordings of the same steps.

Messages are matched by header stamp; each is flattened (huhr_bag.msgtools.flatten) and
every field is compared over every element of every matched message. What "equal" means
depends on the field's kind and on the :class:`Tolerance`:

- **discrete** fields (booleans, integers, strings: stance flags, mode, wall index, cycle,
  saturated flags, frame ids; and the plane pitches of :data:`CHOSEN`) are always compared
  exactly;
- **continuous** fields (float32/float64) pass when ``|a - b| <= atol + rtol * scale``, where
  ``scale`` is the largest ``|value|`` of that field over the expected messages. The default
  :data:`PORTABLE` tolerance is sized from the last-bit drift between CPUs (docs below);
  :data:`EXACT` is bit for bit, a claim about one machine;
- **angles** wrapped into (-pi, pi] (:data:`WRAPPED`) are compared modulo 2 pi, so that a value
  at pi on one CPU and just above -pi on another is the same angle.

Why a tolerance: numpy's SIMD loops and OpenBLAS's kernels are chosen at run time for the CPU,
and they change the last bits of the controller's arithmetic (docs: ``shared/notes/portability.md``).
Replayed on another CPU, the golden bags differ by 2e-16 to 5e-13 from the first step on; the
largest drift measured over the longest golden bag (``yaw_step``, 14 s) is 4.9e-13 N on
``thrust.requested.force.z`` (scale 40 N) under an emulated X86_V2/Sandybridge CPU, and 7e-15 on an
AVX-512 machine. The open-loop replay does not amplify it: the oscillators sit on a stable
limit cycle and every filter is stable. :data:`PORTABLE` allows 1e-9 + 1e-9 * scale: at least
2,000 times the measured drift on every field (10^5 times on most), and 10^7 times below what a
10 % gain change moves (0.1 N m and more). The table reports, per field, the largest |diff| and
the largest distance in units in the last place (ULP), so that the margin can be read off.

A string field that differs, a field whose length differs, or NaN against a number counts as an
infinite difference; NaN against NaN, or an infinity against the same infinity, as none.
``header.stamp`` is the matching key, so it is not compared (the stamps are compared exactly by
matching: a message that one side has and the other has not is reported by count, missing or
extra).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from huhr_bag.msgtools import field_kinds, flatten

SKIPPED = ("header.stamp.sec", "header.stamp.nanosec")
WRAPPED = {"CpgState": ("phase", "heading_error", "desired_heading")}
"""Message type -> fields that hold an angle wrapped into (-pi, pi] (huhr_msgs/CpgState.msg)."""
CHOSEN = {"GaitMode": ("wall_pitch", "leg_wall_pitch"), "HipTargets": ("wall_pitch",)}
"""Message type -> float fields that are chosen, not computed: a plane's pitch copied from the
scenario. They are discrete: any difference is a decision (which plane), compared exactly."""
DISCRETE, CONTINUOUS, ANGLE = "discrete", "continuous", "angle"


@dataclass(frozen=True)
class Tolerance:
    """How close two values of a continuous field must be: ``atol + rtol * scale``."""

    atol: float
    rtol: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.atol) and math.isfinite(self.rtol) and self.atol >= 0 and self.rtol >= 0):
            raise ValueError(f"atol and rtol must be finite and >= 0, got {self.atol}, {self.rtol}")

    @property
    def exact(self) -> bool:
        return self.atol == 0.0 and self.rtol == 0.0

    def bound(self, kind: str, scale: float) -> float:
        """The largest |diff| allowed for a field of ``kind`` whose values reach ``scale``."""
        return 0.0 if kind == DISCRETE or self.exact else self.atol + self.rtol * scale

    def describe(self) -> str:
        if self.exact:
            return "exact: every field bit for bit (a claim about this machine)"
        return (f"portable: continuous fields within {self.atol:g} + {self.rtol:g} x the field's scale, angles modulo 2 pi; "
                "discrete fields (flags, modes, indices, counts, stamps) exact")

    def as_dict(self) -> dict[str, Any]:
        return {"atol": self.atol, "rtol": self.rtol, "exact": self.exact}


PORTABLE = Tolerance(atol=1e-9, rtol=1e-9)
"""The default of ``huhr replay`` and ``huhr golden check``: machine noise passes, a change does not."""
EXACT = Tolerance(atol=0.0, rtol=0.0)
"""``--exact``: bit for bit, for a replay on the machine (and CPU features) that recorded the bag."""


@dataclass
class FieldDiff:
    """One field over the matched messages of a topic: its largest difference and where."""

    name: str
    kind: str = CONTINUOUS
    max_abs: float = 0.0
    max_ulp: float = 0.0
    """The largest distance in units in the last place (float64; 0 for a discrete field)."""
    scale: float = 0.0
    """The largest |value| of the field in the expected messages (the base of rtol)."""
    bound: float = 0.0
    at_ns: int | None = None
    first_ns: int | None = None
    """First stamp where the difference passes the bound."""
    first_index: int | None = None
    """The element that passes it there (for an array field)."""

    @property
    def beyond(self) -> bool:
        return self.max_abs > self.bound


@dataclass
class TopicDiff:
    """One topic: counts and the per-field differences."""

    topic: str
    expected: int
    actual: int
    missing: list[int] = field(default_factory=list)
    """Stamps the expected side has and the actual side has not."""
    extra: list[int] = field(default_factory=list)
    fields: list[FieldDiff] = field(default_factory=list)

    def beyond(self) -> list[FieldDiff]:
        return [f for f in self.fields if f.beyond]

    def ok(self) -> bool:
        return not (self.missing or self.extra or self.beyond())


def ulp_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per element, how many float64 values lie between a and b (0 where equal; +0 and -0 equal).

    The bit patterns are mapped to integers that are ordered like the floats they encode, so the
    difference of two of them counts the representable values in between."""
    def ordered(x: np.ndarray) -> np.ndarray:
        i = np.ascontiguousarray(x, dtype=np.float64).view(np.int64)
        return np.where(i < 0, np.int64(-(2**63)) - i, i)

    oa, ob = ordered(np.asarray(a)), ordered(np.asarray(b))
    same_side = (oa >= 0) == (ob >= 0)
    with np.errstate(invalid="ignore", over="ignore"):
        exact = np.abs(np.where(same_side, oa - ob, 0)).astype(np.float64)  # no overflow on one side of zero
        across = np.abs(oa.astype(np.float64) - ob.astype(np.float64))  # across zero: huge, to float precision
        return np.where(np.asarray(a) == np.asarray(b), 0.0, np.where(same_side, exact, across))


def _difference(a: Any, b: Any, kind: str) -> tuple[np.ndarray | float, np.ndarray | float]:
    """(|a - b|, ULP distance) of two flattened field values: per element, or one number when the
    two cannot be compared element by element (strings, lengths, NaN against a number)."""
    if isinstance(a, (str, tuple)) or isinstance(b, (str, tuple)):
        return (0.0, 0.0) if a == b else (math.inf, math.inf)
    if a.shape != b.shape:
        return math.inf, math.inf
    if a.size == 0:
        return 0.0, 0.0
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    if np.any(nan_a != nan_b):
        return math.inf, math.inf
    with np.errstate(invalid="ignore"):  # inf - inf: equal infinities are caught by ==
        same = (a == b) | nan_a
        d = np.where(same, 0.0, np.abs(a - b))
        if kind == ANGLE:
            d = np.where(same, 0.0, np.abs(np.remainder(a - b + math.pi, 2.0 * math.pi) - math.pi))
    if kind == DISCRETE:
        ulp = np.zeros_like(d)
    elif kind == ANGLE:  # in units of the last place of the larger value, as the difference is taken modulo 2 pi
        ulp = np.where(same, 0.0, d / np.spacing(np.maximum(np.abs(a), np.abs(b))))
    else:
        ulp = np.where(same, 0.0, ulp_distance(a, b))
    return d, ulp


def _kinds(msg: Any) -> dict[str, str]:
    kinds = field_kinds(msg)
    for name in WRAPPED.get(type(msg).__name__, ()):
        kinds[name] = ANGLE
    for name in CHOSEN.get(type(msg).__name__, ()):
        kinds[name] = DISCRETE
    return kinds


def compare_topic(topic: str, expected: Mapping[int, Any], actual: Mapping[int, Any], tolerance: Tolerance = PORTABLE) -> TopicDiff:
    """Compare the messages of one topic, both keyed by stamp (ns)."""
    out = TopicDiff(topic, len(expected), len(actual), missing=sorted(set(expected) - set(actual)),
                    extra=sorted(set(actual) - set(expected)))
    stamps = sorted(set(expected) & set(actual))
    if not stamps:
        return out
    kinds = _kinds(expected[stamps[0]])
    flat = {s: (flatten(expected[s]), flatten(actual[s])) for s in stamps}
    fields: dict[str, FieldDiff] = {}
    for a, _ in flat.values():  # the scales first: the bound of a field depends on all its values
        for name, value in a.items():
            if name in SKIPPED:
                continue
            f = fields.setdefault(name, FieldDiff(name, kinds.get(name, DISCRETE)))
            if isinstance(value, np.ndarray) and value.size:
                finite = value[np.isfinite(value)]
                if finite.size:
                    f.scale = max(f.scale, float(np.max(np.abs(finite))))
    for f in fields.values():
        f.bound = tolerance.bound(f.kind, f.scale)
    for stamp in stamps:
        a, b = flat[stamp]
        for name in dict.fromkeys([*a, *b]):
            if name in SKIPPED:
                continue
            f = fields.setdefault(name, FieldDiff(name, DISCRETE))
            if name in a and name in b:
                d, ulp = _difference(a[name], b[name], f.kind)
            else:
                d, ulp = math.inf, math.inf
            worst = float(np.max(d)) if np.ndim(d) else float(d)
            if worst > f.max_abs:
                f.max_abs, f.at_ns = worst, stamp
            f.max_ulp = max(f.max_ulp, float(np.max(ulp)) if np.ndim(ulp) else float(ulp))
            if worst > f.bound and f.first_ns is None:
                f.first_ns = stamp
                f.first_index = int(np.argmax(np.asarray(d) > f.bound)) if np.ndim(d) and np.size(d) > 1 else None
    out.fields = list(fields.values())
    return out


def _num(x: float) -> str:
    if x == 0:
        return "0"
    return "inf (differs)" if math.isinf(x) else f"{x:.3g}"


def _t(ns: int | None) -> str:
    return "" if ns is None else f"{ns / 1e9:.2f}"


def table(diffs: list[TopicDiff], only_changed: bool = False) -> str:
    """The comparison as a text table: one row per topic and field (``only_changed``: the fields
    beyond their bound, and the count mismatches)."""
    rows = [("topic", "field", "kind", "messages", "max |diff|", "max ULP", "bound", "at t (s)", "first > bound (s)")]
    for d in diffs:
        count = f"{d.actual}/{d.expected}" if d.actual != d.expected else str(d.expected)
        if d.missing or d.extra:
            what = ", ".join(x for x in (d.missing and f"{len(d.missing)} missing from t = {_t(d.missing[0])} s",
                                         d.extra and f"{len(d.extra)} extra from t = {_t(d.extra[0])} s") if x)
            rows.append((d.topic, "(messages)", DISCRETE, count, what, "", "0", "", ""))
        for f in d.fields:
            if only_changed and not f.beyond:
                continue
            ulp = "" if f.kind == DISCRETE else _num(f.max_ulp)
            rows.append((d.topic, f.name, f.kind, count, _num(f.max_abs), ulp, _num(f.bound), _t(f.at_ns) if f.max_abs > 0 else "",
                         _t(f.first_ns)))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for i, r in enumerate(rows):
        lines.append("  ".join(c.ljust(w) if j < 3 else c.rjust(w) for j, (c, w) in enumerate(zip(r, widths))).rstrip())
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def failures(diffs: list[TopicDiff]) -> list[str]:
    """One short text per topic/field beyond its bound: ``hip_efforts.effort: 0.0123 at t = 0.02 s``."""
    out = []
    for d in diffs:
        if d.missing:
            out.append(f"{d.topic}: {len(d.missing)} messages missing (first at t = {_t(d.missing[0])} s)")
        if d.extra:
            out.append(f"{d.topic}: {len(d.extra)} extra messages (first at t = {_t(d.extra[0])} s)")
        for f in d.beyond():
            out.append(f"{d.topic}.{f.name}: max |diff| {_num(f.max_abs)} at t = {_t(f.at_ns)} s (first beyond {_num(f.bound)} at "
                       f"t = {_t(f.first_ns)} s)")
    return out


def first_difference(diffs: list[TopicDiff]) -> tuple[int, TopicDiff, FieldDiff | None] | None:
    """The earliest stamp at which anything passes its bound: (stamp, topic, field); the field is
    None for a message that one side lacks. Among fields beyond it at that stamp a discrete one
    comes first: a flipped decision explains the continuous differences that follow it."""
    best: tuple[int, int, TopicDiff, FieldDiff | None] | None = None
    for d in diffs:
        for stamp in d.missing[:1] + d.extra[:1]:
            if best is None or (stamp, 0) < best[:2]:
                best = (stamp, 0, d, None)
        for f in d.beyond():
            if f.first_ns is None:
                continue
            key = (f.first_ns, 1 if f.kind == DISCRETE else 2)
            if best is None or key < best[:2]:
                best = (*key, d, f)
    return None if best is None else (best[0], best[2], best[3])
