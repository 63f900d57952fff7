"""Shared fixtures: the real parameter file, loaded once."""

from __future__ import annotations

import pytest

from huhr_core.params import Params, load_params


@pytest.fixture(scope="session")
def params() -> Params:
    return load_params()
