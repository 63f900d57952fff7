"""huhr_bringup.restarts: bounded retries with exponential backoff."""

from __future__ import annotations

import pytest

from huhr_bringup.restarts import RestartPolicy


def test_backoff_doubles_and_the_retries_run_out() -> None:
    policy = RestartPolicy(max_restarts=3, backoff_s=0.5, factor=2.0)
    delays = [policy.crashed("cpg", -9, 10.0 + i).delay_s for i in range(3)]
    assert delays == [0.5, 1.0, 2.0]
    assert policy.crashed("cpg", -9, 14.0) is None  # the fourth crash: the run fails
    first = policy.crashed("allocator", 1, 5.0)  # counted per process
    assert first is not None and first.attempt == 1 and first.delay_s == 0.5
    first.back_at = 5.4
    row = policy.as_json()[-1]
    assert row["process"] == "allocator" and abs(row["sim_to_back_s"] - 0.4) < 1e-12 and "wall_died" not in row


def test_bad_policy_is_refused() -> None:
    with pytest.raises(ValueError, match="max_restarts"):
        RestartPolicy(max_restarts=-1)
