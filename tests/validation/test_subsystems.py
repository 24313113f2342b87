"""§8.2 and §8.3: clutch and transmission, vehicle dynamics — each subsystem alone.

Every check compares the run with the closed-form solution of the subsystem's equations; the
tolerance of each is derived in the docstring of the function that makes it
(eco_sim.validation.subsystem_tests). These tests assert that every check passed and pin the
physically important ones by name, so a renamed or dropped check fails here too.
"""

from __future__ import annotations

import math

import pytest


def _assert_all_pass(result, expected_count):
    assert len(result.checks) >= expected_count
    failed = [f"{c.name}: {c.value_text()} (limit {c.limit_text()})" for c in result.failures]
    assert not failed, "\n".join(failed)


def test_clutch_transmission_lock_instant_matches_closed_form(validation_result):
    """§8.2: plates lock at t1 + ln[(ω_e1 − ω_e∞ − G(ω_w1 − ω_w∞))/(Gω_w∞ − ω_e∞)]/a ≈ 11.577 s,
    within 1 µs (docstring of clutch_transmission)."""
    r = validation_result("clutch_transmission")
    we1, ww1 = 100.0 * math.exp(-0.25), 300.0 * math.exp(-0.25)   # after 5 s of free decay
    we_inf, ww_inf = 10.0 / 0.05, 2 * -10.0 / 0.05                  # T_cl = -10 N m while slipping
    tau = math.log((we1 - we_inf - 2 * (ww1 - ww_inf)) / (2 * ww_inf - we_inf)) / 0.05
    assert r.meta["t_lock_s"] == pytest.approx(5.0 + tau, abs=1e-12)
    assert 5.0 + tau == pytest.approx(11.5774456, abs=1e-6)
    assert r.check("lock instant error |t_lock - t_analytic|").passed
    assert abs(r.meta["t_lock_sim_s"] - r.meta["t_lock_s"]) <= 1e-6


def test_clutch_transmission_all_checks(validation_result):
    """§8.2: ω_w = ω_t/G throughout, locked until the pedal goes down, unlocked within a step."""
    r = validation_result("clutch_transmission")
    _assert_all_pass(r, 10)
    assert r.check("max |omega_w - omega_t/G| / max|omega_t|").value <= 1e-12
    assert r.check("unlock delay after the pedal goes down, in steps").value <= 1.0


@pytest.mark.parametrize("name, count", [("vehicle_inertia", 18), ("vehicle_aero", 20),
                                         ("vehicle_rolling", 31), ("vehicle_gravity", 7)])
def test_vehicle_dynamics_all_checks(validation_result, name, count):
    """§8.3 inertia, aero (eq 24), rolling (constant C_RR g, no reversing) and gravity."""
    _assert_all_pass(validation_result(name), count)


def test_aero_terminal_speeds_follow_eq_24(validation_result):
    """Eq 24, √(2F/ρAC_d): 282.8, 200, 141.4, 100, 70.7 m/s for 10 kN."""
    r = validation_result("vehicle_aero")
    expected = {k: math.sqrt(2 * 10000.0 / k) for k in (0.25, 0.5, 1.0, 2.0, 4.0)}
    assert r.meta["terminal_speeds_m_s"] == pytest.approx(expected, rel=1e-12)
    for k, v in expected.items():
        final = r.series[f"rho A C_d = {k:g} kg/m"]["speed_m_s"]
        i200 = r.series[f"rho A C_d = {k:g} kg/m"]["t_s"].index(200.0)
        assert final[i200] == pytest.approx(v, rel=2e-4)


def test_rolling_stops_at_40_over_crr_g_and_stays(validation_result):
    r = validation_result("vehicle_rolling")
    for crr in (0.01, 0.02, 0.04, 0.08, 0.16):
        assert r.check(f"C_RR = {crr:g}: stop time vs 40/(C_RR g)").value <= 1e-6
        assert r.check(f"C_RR = {crr:g}: max |speed| after the stop").value == 0.0
        assert r.check(f"C_RR = {crr:g}: lowest speed").value >= 0.0


def test_gravity_back_to_rest_at_60_s(validation_result):
    r = validation_result("vehicle_gravity")
    assert r.check("stop instant vs 60 s").value <= 1e-6
    assert r.check("|v(100 s) - v(80 s)| under the balancing force").passed
