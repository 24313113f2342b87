"""Shared helpers of the driver tests: repository paths."""

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
DRIVERS_DIR = REPO_ROOT / "config" / "drivers"
CYCLES_DIR = REPO_ROOT / "config" / "cycles"
SCENARIO = REPO_ROOT / "config" / "scenarios" / "pull_away_flat.yaml"


@pytest.fixture
def repo_root():
    return REPO_ROOT
