"""The validation machinery itself: checks decide pass/fail correctly on both sides, scenario
files are validated on load (unknown keys rejected), run_all writes the figures and the summary."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from eco_sim.config.loader import load
from eco_sim.errors import ConfigError
from eco_sim.validation.result import Check, ValidationResult
from eco_sim.validation.schemas import (SCHEMA_OF_FILE, BodyTestScenario, ClutchTestScenario,
                                        load_validation_file)

VALIDATION_DIR = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "validation"


def test_check_at_most_both_sides():
    assert Check.at_most("x", 1.0, 1.0).passed
    assert not Check.at_most("x", 1.0 + 1e-12, 1.0).passed
    assert not Check.at_most("x", math.nan, 1.0).passed
    assert not Check.at_most("x", math.inf, 1.0).passed


def test_check_at_least_both_sides():
    assert Check.at_least("x", 0.0, 0.0).passed
    assert not Check.at_least("x", -1e-300, 0.0).passed


def test_check_ordered_both_sides():
    assert Check.ordered("o", [("a", 3.0), ("b", 2.0), ("c", 1.0)]).passed
    assert not Check.ordered("o", [("a", 3.0), ("b", 3.0), ("c", 1.0)]).passed   # strict
    assert not Check.ordered("o", [("a", 1.0), ("b", 2.0)]).passed
    assert Check.ordered("o", [("a", 1.0), ("b", 2.0)], decreasing=False).passed
    c = Check.ordered("o", [("long", 42.0), ("base", 40.0)])
    assert c.limit_text() == "long > base" and "long 42" in c.value_text()


def test_result_without_checks_does_not_pass():
    assert not ValidationResult("k", "t", "§").passed


def test_every_validation_file_loads_with_its_schema():
    files = sorted(p.name for p in VALIDATION_DIR.glob("*.yaml"))
    assert files == sorted(SCHEMA_OF_FILE)
    for name in files:
        assert isinstance(load_validation_file(VALIDATION_DIR / name), SCHEMA_OF_FILE[name])


def test_unknown_key_is_rejected(tmp_path):
    text = (VALIDATION_DIR / "clutch_transmission.yaml").read_text()
    bad = tmp_path / "clutch_transmission.yaml"
    bad.write_text(text + "\nclutch_pedal_typo: 1.0\n")
    with pytest.raises(ConfigError, match="clutch_pedal_typo"):
        load(ClutchTestScenario, bad)


def test_schedule_times_must_increase(tmp_path):
    text = (VALIDATION_DIR / "body_gravity.yaml").read_text().replace(
        "points: [[0.0, -0.1], [20.0, 0.0], [40.0, 0.1]]", "points: [[0.0, -0.1], [20.0, 0.0], [20.0, 0.1]]")
    bad = tmp_path / "body_gravity.yaml"
    bad.write_text(text)
    with pytest.raises(ConfigError, match=r"gradient_rad.*points\[2\]\[0\]"):
        load(BodyTestScenario, bad)


def test_swept_values_are_bounds_checked(tmp_path):
    text = (VALIDATION_DIR / "body_inertia.yaml").read_text().replace("500.0, 1000.0", "-500.0, 1000.0")
    bad = tmp_path / "body_inertia.yaml"
    bad.write_text(text)
    with pytest.raises(ConfigError, match="sweep.values"):
        load(BodyTestScenario, bad)


def test_run_all_writes_figures_and_summary(tmp_path, capsys):
    from eco_sim.validation import cli_main
    failed = cli_main(["--out", str(tmp_path), "--only", "clutch_transmission", "body_gravity"])
    assert failed == 0
    for key in ("clutch_transmission", "body_gravity"):
        png = tmp_path / f"{key}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = (tmp_path / "summary.md").read_text()
    assert "| clutch_transmission | §8.2 | lock instant error" in summary
    assert "17 of 17 checks pass" in summary
    assert "[2/2] body_gravity: 7/7 checks pass" in capsys.readouterr().out


def test_cli_rejects_unknown_test(tmp_path):
    from eco_sim.validation import cli_main
    with pytest.raises(SystemExit):
        cli_main(["--out", str(tmp_path), "--only", "no_such_test"])
