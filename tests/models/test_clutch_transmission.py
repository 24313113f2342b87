"""Clutch and transmission (§5.3, eqs 3–7), the §8.2 validation case, gear changes, brake stiction."""

import math

import pytest

from eco_sim.models.clutch_transmission import (ClutchTransmissionBlock, DrivetrainMode as M,
                                                clutch_torque_nm,
                                                exerted_torque_nm, locked_acceleration,
                                                slipping_derivatives)
from eco_sim.models.parameters import ClutchParams, EngineParams, GearboxParams, WheelParams

IE, BE, IW, BW = 1.0, 0.4, 2.0, 0.1
PORTS = ("engine_torque_nm", "wheel_torque_nm", "clutch_pedal", "gear", "brake_torque_capacity_nm")


def block(**kw):
    return ClutchTransmissionBlock("dt", EngineParams(), WheelParams(), ClutchParams(),
                                   GearboxParams(), **kw)


def test_eq_2_coulomb_clutch():
    assert clutch_torque_nm(300.0, 200.0, 0.5, 1000.0) == 500.0
    assert clutch_torque_nm(100.0, 200.0, 1.4, 1000.0) == -1000.0     # γ clamped to 1
    assert clutch_torque_nm(100.0, 200.0, -0.2, 1000.0) == 0.0        # and to 0
    assert clutch_torque_nm(200.0, 200.0, 1.0, 1000.0) == 0.0


def test_slipping_golden_derivatives_eq_3():
    de, dw = slipping_derivatives(300.0, 20.0, 150.0, 100.0, 50.0, 8.0, IE, BE, IW, BW)
    assert de == pytest.approx((150.0 - 0.4 * 300.0 - 100.0) / 1.0)
    assert dw == pytest.approx((8.0 * 100.0 - 0.1 * 20.0 - 50.0) / 2.0)


def test_locked_eq_5_equals_slipping_pair_at_t_cl_equal_t_ex():
    """With T_cl = T_ex (eq 7), eqs 3a/3b give ω̇_e = G ω̇_w = eq 5: the locked model is the
    slipping model with the clutch transmitting exactly the exerted torque."""
    g, w = 5.33, 400.0
    t_e, load = 180.0, 420.0
    t_ex = exerted_torque_nm(w, t_e, load, g, IE, BE, IW, BW)
    de, dw = slipping_derivatives(w, w / g, t_e, t_ex, load, g, IE, BE, IW, BW)
    a = locked_acceleration(w, t_e, load, g, IE, BE, IW, BW)
    assert de == pytest.approx(a, rel=1e-12)
    assert g * dw == pytest.approx(a, rel=1e-12)
    assert a == pytest.approx((g * g * t_e - (g * g * BE + BW) * w - g * load) / (IW + g * g * IE))


def test_block_locked_derivative_is_eq_5():
    blk = block()
    g = 8.0
    x = (g * 30.0, 30.0)
    u = (150.0, 300.0, 1.0, 2.0, 0.0)
    de, dw = blk.derivatives(0.0, x, u, M(True, 2, False, 0.0, 1.0))
    assert de == pytest.approx(locked_acceleration(x[0], 150.0, 300.0, g, IE, BE, IW, BW))
    assert de == pytest.approx(g * dw)


def test_neutral_has_no_connection():
    blk = block()
    x = (300.0, 40.0)
    for gamma in (0.0, 1.0):
        de, dw = blk.derivatives(0.0, x, (100.0, 50.0, gamma, 0.0, 0.0), M(False, 0, False, 0.0, 1.0))
        assert de == pytest.approx((100.0 - 0.4 * 300.0) / 1.0)
        assert dw == pytest.approx((-0.1 * 40.0 - 50.0) / 2.0)
    assert blk.output(0.0, x, None, M(False, 0, False, 0.0, 1.0)) == (300.0, 0.0, 40.0, 0.0, 0.0)


def test_gear_input_rounded_and_clamped():
    blk = block()
    assert [blk.gear_index(v) for v in (-2.0, 0.4, 0.6, 2.0, 4.6, 9.0)] == [0, 0, 1, 2, 5, 5]


def test_unlock_at_step_start_both_sides_of_the_capacity():
    blk = block()
    g = 8.0
    x = (g * 30.0, 30.0)
    t_ex = exerted_torque_nm(x[0], 200.0, 300.0, g, IE, BE, IW, BW)
    gamma_hold = abs(t_ex) / 1000.0 * 1.001
    gamma_slip = abs(t_ex) / 1000.0 * 0.999
    locked = M(True, 2, False, 0.0, 1.0)
    mode, _ = blk.update_mode(0.0, x, (200.0, 300.0, gamma_hold, 2.0, 0.0), locked)
    assert mode == locked
    mode, _ = blk.update_mode(0.0, x, (200.0, 300.0, gamma_slip, 2.0, 0.0), locked)
    # slips, the engine side ahead (T_ex > 0: the engine pushes more than the clutch holds)
    assert mode == M(False, 2, False, 1.0, 1.0) and t_ex > 0


def test_lock_handler_both_sides():
    blk = block()
    g = 8.0
    x = (g * 30.0 + 1e-9, 30.0)
    t_ex = exerted_torque_nm(g * 30.0, 200.0, 300.0, g, IE, BE, IW, BW)
    u_ok = (200.0, 300.0, abs(t_ex) / 1000.0 * 1.001, 2.0, 0.0)
    u_weak = (200.0, 300.0, abs(t_ex) / 1000.0 * 0.999, 2.0, 0.0)
    slipping = M(False, 2, False, -1.0, 1.0)
    mode, x1 = blk._on_plates_match(0.0, x, u_ok, slipping)
    assert mode == M(True, 2, False, 0.0, 1.0) and x1 == (g * 30.0, 30.0)
    assert blk._on_plates_match(0.0, x, u_weak, slipping)[0] == M(False, 2, False, 1.0, 1.0)


def test_gear_change_keeps_wheel_speed_and_slips():
    """Bug 4: on a change 2 → 3 while locked the wheel speed stays; the clutch slips."""
    blk = block()
    x = (8.0 * 30.0, 30.0)
    mode, x1 = blk.update_mode(0.0, x, (150.0, 300.0, 1.0, 3.0, 0.0), M(True, 2, False, 0.0, 1.0))
    # engine 240 rad/s, plate now 5.33 × 30 = 159.9 rad/s: slipping with the engine ahead
    assert mode == M(False, 3, False, 1.0, 1.0) and x1 == x
    assert blk.output(0.0, x1, None, mode)[1:] == (5.33 * 30.0, 30.0, 0.0, 5.33)


def test_section_8_2_clutch_validation(run, source_cls):
    """§8.2: I_e = I_w = 1, b_e = b_w = 0.05, G = 2, T_cl,max = 10 N m; ω_e(0) = 100, ω_w(0) = 300;
    T_e = 10 N m after 20 s; γ = 1 for 5 ≤ t < 30, else 0.

    Analytic: slipping from 5 s with T_cl = −10 N m, ω_e = 200 + (ω_e5 − 200) E and
    ω_w = −400 + (ω_w5 + 400) E with E = e^{−0.05 (t−5)}; the plates meet at
    E* = 1000 / (2 ω_w5 − ω_e5 + 1000). Locked (T_ex = 0 < 10) the speed decays at 0.05/s, then
    rises with eq 5 towards 160 rad/s after 20 s; at 30 s T_ex = 2 N m > 0 = capacity: unlocks.
    Tolerance: RK4 at 1 ms on smooth exponentials (error ~1e-12) plus the 1 ns event location."""
    engine = EngineParams(inertia_kg_m2=1.0, viscous_friction_nm_s_rad=0.05, initial_speed_rad_s=100.0)
    wheel = WheelParams(inertia_kg_m2=1.0, viscous_friction_nm_s_rad=0.05)
    blk = ClutchTransmissionBlock("dt", engine, wheel, ClutchParams(peak_torque_nm=10.0),
                                  GearboxParams(gear_ratios=(2.0,), initial_gear=1),
                                  initial_wheel_speed_rad_s=300.0)
    eps = 1e-9

    def sched(t):
        gamma = 1.0 if 5.0 - eps <= t < 30.0 - eps else 0.0
        return (10.0 if t >= 20.0 - eps else 0.0, 0.0, gamma, 1.0, 0.0)

    src = source_cls("src", PORTS, sched)
    ctx, rows = run([src, blk], [], 1_000_000, 35_000,
                    ["dt.engine_speed_rad_s", "dt.clutch_plate_speed_rad_s", "dt.wheel_speed_rad_s",
                     "dt.clutch_locked"])
    w_e5, w_w5 = 100.0 * math.exp(-0.25), 300.0 * math.exp(-0.25)
    e_star = 1000.0 / (2.0 * w_w5 - w_e5 + 1000.0)
    t_lock = 5.0 - math.log(e_star) / 0.05
    w_lock = 200.0 + (w_e5 - 200.0) * e_star
    assert 11.0 < t_lock < 12.0
    locks = [e for e in ctx.events if e.witness == "clutch_plates_match"]
    assert len(locks) == 1
    assert locks[0].time_ns * 1e-9 == pytest.approx(t_lock, abs=1e-6)
    for t, w_e, w_t, w_w, locked in rows:
        assert w_w == pytest.approx(w_t / 2.0, rel=1e-15)          # ω_w = ω_t / G throughout
        assert locked == (1.0 if t_lock < t <= 30.0 + 1e-9 else 0.0)
    by_t = {round(r[0], 6): r for r in rows}
    w20 = w_lock * math.exp(-0.05 * (20.0 - t_lock))
    assert by_t[20.0][1] == pytest.approx(w20, rel=1e-8)
    w30 = 160.0 + (w20 - 160.0) * math.exp(-0.05 * 10.0)
    assert by_t[30.0][1] == pytest.approx(w30, rel=1e-8)
    assert by_t[30.0][2] == pytest.approx(w30, rel=1e-8)
    # after the unlock the engine accelerates freely (towards 200) and the wheel decays
    assert by_t[35.0][1] > by_t[30.0][1] and by_t[35.0][3] < by_t[30.0][3]


def test_brake_holds_a_wheel_at_rest_on_a_10_percent_slope():
    """Tyre load r m g sin(atan 0.1) = 292.9 N m < 1000 N m brake: the held wheel has zero
    acceleration; with 250 N m of brake it is released and turns."""
    blk = block()
    t_w = 0.2 * 1500 * 9.81 * math.sin(math.atan(0.1))
    held = M(False, 0, True, 0.0, 0.0)
    mode, x = blk.update_mode(0.0, (200.0, 0.0), (31.4, t_w, 0.0, 0.0, 1000.0), held)
    assert mode == held
    de, dw = blk.derivatives(0.0, x, (31.4, t_w, 0.0, 0.0, 1000.0), mode)
    assert dw == 0.0
    mode, x = blk.update_mode(0.0, (200.0, 0.0), (31.4, t_w, 0.0, 0.0, 250.0), held)
    assert mode == M(False, 0, False, 0.0, -1.0)        # released, turning backwards
    dw = blk.derivatives(0.0, x, (31.4, t_w, 0.0, 0.0, 250.0), mode)[1]
    assert dw == pytest.approx(-(t_w - 250.0) / 2.0)      # brake at its capacity, opposing


def test_brake_stop_handler_both_sides():
    blk = block()
    rolling = M(False, 0, False, 0.0, 1.0)
    mode, x = blk._on_wheel_stop(0.0, (200.0, -1e-12), (0.0, 100.0, 0.0, 0.0, 500.0), rolling)
    assert mode == M(False, 0, True, 0.0, 0.0) and x == (200.0, 0.0)
    mode, x = blk._on_wheel_stop(0.0, (200.0, -1e-12), (0.0, 600.0, 0.0, 0.0, 500.0), rolling)
    assert mode == M(False, 0, False, 0.0, -1.0)         # the tyre load reverses it


def test_moving_wheel_brake_opposes_rotation():
    blk = block()
    dw_fwd = blk.derivatives(0.0, (0.0, 10.0), (0.0, 0.0, 0.0, 0.0, 400.0), M(False, 0, False, 0.0, 1.0))[1]
    dw_back = blk.derivatives(0.0, (0.0, -10.0), (0.0, 0.0, 0.0, 0.0, 400.0),
                              M(False, 0, False, 0.0, -1.0))[1]
    assert dw_fwd == pytest.approx((-0.1 * 10.0 - 400.0) / 2.0)
    assert dw_back == pytest.approx((0.1 * 10.0 + 400.0) / 2.0)
