"""Vehicle dynamics (§5.5, eq 10) and the §8.3 validation cases, with rolling stiction."""

import math

import pytest

from eco_sim.models.parameters import VehicleBodyParams
from eco_sim.models.vehicle_dynamics import (AT_REST, VehicleDynamicsBlock, aero_force_n,
                                             gravity_force_n, terminal_speed_m_s)

BODY = VehicleBodyParams()


def test_eq_10_golden_derivative():
    blk = VehicleDynamicsBlock("body", BODY)
    v, theta, f_w = 20.0, 0.05, 3000.0
    f = (f_w - 1500 * 9.81 * math.sin(theta) - 0.5 * 1.225 * 3.0 * 0.3 * v * v
         - 1500 * 9.81 * 0.015)
    assert blk.derivatives(0.0, (0.0, v), (f_w, theta), 1) == pytest.approx((v, f / 1500.0), rel=1e-14)
    # moving backwards: aero and rolling change sign
    f_back = (0.0 + 0.5 * 1.225 * 3.0 * 0.3 * 4.0 + 1500 * 9.81 * 0.015)
    assert blk.derivatives(0.0, (0.0, -2.0), (0.0, 0.0), -1)[1] == pytest.approx(f_back / 1500.0)


def test_force_helpers():
    assert aero_force_n(-10.0, 1.2, 2.0, 0.5) == pytest.approx(-60.0)
    assert gravity_force_n(math.asin(0.1), 1000.0, 10.0) == pytest.approx(1000.0)
    assert terminal_speed_m_s(10000.0, 1.0, 1.0, 1.0) == pytest.approx(math.sqrt(20000.0))


def test_stiction_at_rest_both_sides_of_the_limit():
    """At rest: stays while |F_w − F_grav| ≤ m g C_RR; starts when it exceeds it."""
    blk = VehicleDynamicsBlock("body", BODY)
    f_rr = 1500 * 9.81 * 0.015
    theta = math.atan(0.1)
    f_g = 1500 * 9.81 * math.sin(theta)
    for f_w in (f_g - f_rr, f_g, f_g + f_rr * 0.999):
        mode, x = blk.update_mode(0.0, (5.0, 0.0), (f_w, theta), AT_REST)
        assert mode == AT_REST and x == (5.0, 0.0)
        assert blk.derivatives(0.0, x, (f_w, theta), mode) == (0.0, 0.0)
    assert blk.update_mode(0.0, (5.0, 0.0), (f_g + f_rr * 1.001, theta), AT_REST)[0] == 1
    assert blk.update_mode(0.0, (5.0, 0.0), (f_g - f_rr * 1.001, theta), AT_REST)[0] == -1


def _run(run, source_cls, body, schedule, t_end_s, step_ns=1_000_000):
    src = source_cls("src", ("tyre_force_n", "gradient_rad"), schedule)
    n = int(round(t_end_s * 1e9 / step_ns))
    return run([src, VehicleDynamicsBlock("body", body)], [], step_ns, n,
               ["body.speed_m_s", "body.position_m"])


@pytest.mark.parametrize("rho_a_cd", [0.25, 1.0, 4.0])
def test_aero_terminal_speed_eq_24(run, source_cls, rho_a_cd):
    """§8.3: 10 kN for 200 s, C_RR = 0, m = 1500 kg: terminal speed √(2F/(ρAC_d)); tolerance: the
    approach is exponential with time constant m/(ρAC_d v_t) ≤ 53 s, so at 200 s the gap is
    below v_t·e^{-3.7}·2 (≈ 5 %); at 400 s the tyre force has been off for 200 s."""
    body = VehicleBodyParams(mass_kg=1500.0, frontal_area_m2=1.0, drag_coefficient=rho_a_cd,
                             air_density_kg_m3=1.0, rolling_resistance_coefficient=0.0)
    ctx, rows = _run(run, source_cls, body, lambda t: (10000.0 if t < 200.0 else 0.0, 0.0), 200.0,
                     step_ns=10_000_000)
    v_t = terminal_speed_m_s(10000.0, 1.0, 1.0, rho_a_cd)
    v_200 = rows[-1][1]
    # the exact solution of m v' = F − k v² from rest: v = v_t tanh(t k v_t / m)
    k = 0.5 * rho_a_cd
    assert v_200 == pytest.approx(v_t * math.tanh(200.0 * k * v_t / 1500.0), rel=1e-6)
    assert v_200 < v_t


@pytest.mark.parametrize("c_rr", [0.01, 0.04, 0.16])
def test_rolling_resistance_constant_deceleration_and_stops_at_zero(run, source_cls, c_rr):
    """§8.3: from 40 m/s, g = 10, m = 1000 kg, no aero: v = 40 − g C_RR t until it stops at
    t* = 40/(g C_RR), then stays at exactly 0 (no reversing); distance 40²/(2 g C_RR)."""
    body = VehicleBodyParams(mass_kg=1000.0, drag_coefficient=0.0, gravity_m_s2=10.0,
                             rolling_resistance_coefficient=c_rr, initial_speed_m_s=40.0)
    t_stop = 40.0 / (10.0 * c_rr)
    ctx, rows = _run(run, source_cls, body, lambda t: (0.0, 0.0), t_stop + 20.0, step_ns=10_000_000)
    for t, v, x in rows:
        if t < t_stop - 1e-6:
            assert v == pytest.approx(40.0 - 10.0 * c_rr * t, abs=1e-9)
    assert rows[-1][1] == 0.0 and min(r[1] for r in rows) == 0.0
    assert rows[-1][2] == pytest.approx(40.0 ** 2 / (2 * 10.0 * c_rr), rel=1e-9)
    assert ctx.mode_of("body") == AT_REST
    # the stop is located within the step, not at the next step boundary
    assert [e.time_ns for e in ctx.events] == [pytest.approx(t_stop * 1e9, abs=2)]


def test_gravity_case_energy_and_balance(run, source_cls):
    """§8.3: no resistances, m = 1000, g = 10; θ = −0.1 for 20 s, 0 for 20 s, +0.1 after;
    F_w = m g sin 0.1 from 80 s. Speed is 20 g sin 0.1 at 20..40 s, zero at 60 s, and constant
    (no acceleration) after 80 s."""
    body = VehicleBodyParams(mass_kg=1000.0, drag_coefficient=0.0, gravity_m_s2=10.0,
                             rolling_resistance_coefficient=0.0)
    f_bal = 1000.0 * 10.0 * math.sin(0.1)

    def sched(t):
        theta = -0.1 if t < 20.0 - 1e-9 else (0.0 if t < 40.0 - 1e-9 else 0.1)
        return (f_bal if t >= 80.0 - 1e-9 else 0.0, theta)

    ctx, rows = _run(run, source_cls, body, sched, 100.0, step_ns=10_000_000)
    by_t = {round(r[0], 6): r[1] for r in rows}
    v_peak = 20.0 * 10.0 * math.sin(0.1)
    assert by_t[30.0] == pytest.approx(v_peak, rel=1e-9)
    assert by_t[60.0] == pytest.approx(0.0, abs=1e-9)
    assert by_t[90.0] == pytest.approx(by_t[80.0], abs=1e-9)
    assert by_t[80.0] == pytest.approx(-v_peak, rel=1e-9)    # rolled back down for 20 s
