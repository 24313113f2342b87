"""Validation tests run the §8 scenarios once per session and share the results."""

from __future__ import annotations

import functools

import pytest


@functools.lru_cache(maxsize=None)
def _cached(name: str):
    import eco_sim.validation as v
    return getattr(v, name)()


@pytest.fixture(scope="session")
def validation_result():
    """``validation_result("gear_sets")``: that test's ValidationResult, computed once."""
    return _cached
