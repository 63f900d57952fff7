"""``huhr seeds``: the seed list, the worst of each figure and the per-scenario verdict."""

from __future__ import annotations

import pytest

from huhr_eval.seeds import SeedsError, parse_seeds, summarise, table_md


def test_seed_lists_and_ranges() -> None:
    assert parse_seeds("0-7") == list(range(8))
    assert parse_seeds("3") == [3]
    assert parse_seeds("5,0-2,2") == [0, 1, 2, 5]


@pytest.mark.parametrize("text", ["x", "7-3", "-1", "1-", "0.5"])
def test_a_bad_seed_list_is_named(text: str) -> None:
    with pytest.raises(SeedsError, match="--seeds"):
        parse_seeds(text)


def _row(scenario: str, seed: int, success: bool, slip: float, climb: float, failures=()) -> dict:
    return {"scenario": scenario, "seed": seed, "success": success, "max_stance_slip_ratio": slip, "climb_height_m": climb,
            "transition_duration_s": 3.0 + seed, "failures": list(failures)}


def test_the_worst_is_the_largest_error_and_the_smallest_climb() -> None:
    rows = [_row("a", 0, True, 0.03, 7.5), _row("a", 1, True, 0.04, 7.1), _row("a", 2, False, 0.02, 7.9, ["slip"]),
            _row("b", 0, True, 0.01, 1.0)]
    a, b = summarise(rows)
    assert (a["scenario"], a["seeds"], a["succeeded"], a["failures"]) == ("a", 3, 2, ["slip"])
    assert a["max_stance_slip_ratio"] == {"median": 0.03, "worst": 0.04}
    assert a["climb_height_m"] == {"median": 7.5, "worst": 7.1}
    assert a["transition_duration_s"]["worst"] == 5.0
    assert b["succeeded"] == b["seeds"] == 1
    md = table_md([a, b], "realistic", [0, 1, 2])
    assert "Plant `realistic`, seeds 0-2 (3)" in md and "| `a` | 2 of 3 |" in md and "0.03 / 0.04" in md


def test_the_pitch_spread_is_taken_after_the_first_c1() -> None:
    import numpy as np

    from huhr_core.mode import TRANSITION
    from huhr_eval.seeds import pitch_after_c1

    class Trace:
        t = np.arange(0.0, 10.0, 0.02)
        mode = np.where(t >= 2.0, TRANSITION, 0)
        pitch = 0.1 * t

    assert pitch_after_c1(Trace()) == pytest.approx([0.3, 0.4, 0.5, 0.6], abs=1e-9)
    Trace.mode = np.zeros_like(Trace.t)
    assert pitch_after_c1(Trace()) is None
    rows = [{**_row("a", k, True, 0.03, 7.0), "pitch_after_c1": [0.1 * k, 0.2, 0.3, 0.4]} for k in range(3)]
    (a,) = summarise(rows)
    assert a["pitch_after_c1"]["min"][0] == 0.0 and a["pitch_after_c1"]["max"][0] == pytest.approx(0.2)
    assert "0.00-0.20" in table_md([a], "nominal", [0, 1, 2])
