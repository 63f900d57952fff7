"""huhr_core's own error types: they name the file, the key and the rule, and survive pickling."""

from __future__ import annotations

import pickle

import pytest

from huhr_core.errors import FileRuleError, ParameterError, ResumeError, ScenarioError


@pytest.mark.parametrize("cls", [FileRuleError, ParameterError, ScenarioError, ResumeError])
def test_error_round_trips_through_pickle(cls) -> None:
    """A worker of a process pool raises it; the parent must get the same error, not a broken pool."""
    err = cls("huhr.params.yaml", "hip_motor.kp", "must be >= 0 N m/rad, got -1")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls
    assert (back.source, back.key, back.rule) == (err.source, err.key, err.rule)
    assert str(back) == str(err) and "hip_motor.kp" in str(back) and "huhr.params.yaml" in str(back)
