"""§8.4: full vehicle with the three gear sets of Table 2, and fuel efficiency (Tables 4, 5).

Tolerances are derived in the docstrings of eco_sim.validation.vehicle_tests.gear_sets and
fuel_efficiency; here every check must pass and the report's findings are pinned by name.
"""

from __future__ import annotations

import pytest


def _assert_all_pass(result, expected_count):
    assert len(result.checks) >= expected_count
    failed = [f"{c.name}: {c.value_text()} (limit {c.limit_text()})" for c in result.failures]
    assert not failed, "\n".join(failed)


def test_gear_sets_all_checks(validation_result):
    _assert_all_pass(validation_result("gear_sets"), 17)


def test_gear_sets_terminal_speed_order_and_values(validation_result):
    """Long > base > short in top speed; each at the steady state of eqs 5, 8-10 (1e-5)."""
    r = validation_result("gear_sets")
    assert r.check("terminal speed: long > base > short").passed
    refs = [r.meta[g]["terminal_ref_m_s"] for g in ("long", "base", "short")]
    assert refs == sorted(refs, reverse=True)
    for g in ("short", "base", "long"):
        assert r.check(f"{g}: terminal speed vs steady state (eqs 5, 8-10), relative").value <= 1e-5


def test_gear_sets_acceleration_other_way_and_engine_braking(validation_result):
    r = validation_result("gear_sets")
    assert r.check("acceleration at 30 m/s in 5th: short > base > long").passed
    for g in ("short", "base", "long"):
        assert r.check(f"{g}: mean tyre force 1-3 s after the 5->4 downshift").value < 0.0


def test_fuel_efficiency_orderings(validation_result):
    """Higher gear better at every speed; lower speed better in every gear (fig 33)."""
    r = validation_result("fuel_efficiency")
    _assert_all_pass(r, 12)
    rises = [c for c in r.checks if c.name.endswith("km/L rises with gear")]
    falls = [c for c in r.checks if c.name.endswith("km/L falls with speed")]
    assert len(rises) >= 5 and len(falls) >= 5
    table = r.meta["table"]
    assert table["6,15"] > table["5,15"] > table["4,15"] > table["3,15"]
    assert table["5,10"] > table["5,20"] > table["5,30"]


def test_fuel_efficiency_units():
    """η = ẋ ρ_f / ḟ (eq 25): 20 m/s at 2 g/s of petrol is 20 · 0.7489 / 0.002 m/L = 7.489 km/L."""
    eta_km_l = 20.0 * 0.7489 / 0.002 / 1000.0
    assert eta_km_l == pytest.approx(7.489)
    assert 100.0 / eta_km_l == pytest.approx(13.35292, rel=1e-6)   # L/100 km
