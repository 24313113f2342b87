"""Tyre (§5.4): Magic Formula (eq 8), slip ratio (eq 9), the transient slip model."""

import math

import pytest

from eco_sim.models.parameters import TyreParams
from eco_sim.models.tyre import (SLIP_LIMIT, SteadySlipTyreBlock, TransientSlipTyreBlock,
                                 low_speed_damping_n_s_m, magic_formula, magic_formula_slope,
                                 slip_ratio_steady, transient_slip_derivative)

T = TyreParams()
FZ = 7357.5
B, C, D, E = 10.0, 1.9, 1.0, 0.97


def mf(k):
    return magic_formula(k, FZ, B, C, D, E)


def test_magic_formula_peak_and_where():
    """Peak F_z D where C atan(Bk − E(Bk − atan Bk)) = π/2; found by bisection on that argument."""
    target = math.tan(math.pi / (2 * C))
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        bk = B * mid
        if bk - E * (bk - math.atan(bk)) < target:
            lo = mid
        else:
            hi = mid
    k_peak = lo
    assert mf(k_peak) == pytest.approx(FZ * D, rel=1e-12)
    assert 0.1 < k_peak < 0.25
    grid = [i * 1e-4 for i in range(10001)]
    assert max(mf(k) for k in grid) == pytest.approx(FZ * D, rel=1e-6)
    assert mf(-k_peak) == pytest.approx(-FZ * D, rel=1e-12)        # odd


def test_magic_formula_slope_at_zero():
    h = 1e-7
    assert (mf(h) - mf(-h)) / (2 * h) == pytest.approx(magic_formula_slope(FZ, B, C, D), rel=1e-6)
    assert mf(0.0) == 0.0


def test_slip_ratio_eq_9_both_branches_and_continuity():
    assert slip_ratio_steady(110.0, 20.0, 0.2, 0.001) == pytest.approx((22.0 - 20.0) / 20.0)
    assert slip_ratio_steady(90.0, -20.0, 0.2, 0.001) == pytest.approx((18.0 + 20.0) / 20.0)
    # |ẋ| ≤ ẋ_th: 2 (rω − ẋ)/(ẋ_th + ẋ²/ẋ_th)
    assert slip_ratio_steady(0.01, 0.0005, 0.2, 0.001) == pytest.approx(
        2 * (0.002 - 0.0005) / (0.001 + 0.0005 ** 2 / 0.001))
    v = 0.001
    assert slip_ratio_steady(1.0, v, 0.2, 0.001) == pytest.approx(
        slip_ratio_steady(1.0, v * (1 + 1e-12), 0.2, 0.001), rel=1e-9)


def test_steady_block_outputs():
    blk = SteadySlipTyreBlock("tyre", T, FZ)
    f, torque, k = blk.output((105.0, 20.0))
    assert k == pytest.approx(0.05) and f == pytest.approx(mf(0.05)) and torque == pytest.approx(0.2 * f)
    assert not blk.input_ports == ()


def test_transient_steady_state_is_eq_9_at_speed():
    """dk/dt = 0 exactly where k = (rω − ẋ)/|ẋ|: the relaxation model's steady state is eq 9."""
    k_ss = slip_ratio_steady(105.0, 20.0, 0.2, 0.001)
    assert transient_slip_derivative(k_ss, 105.0, 20.0, 0.2, 0.3) == pytest.approx(0.0, abs=1e-12)
    # golden value: k = 0, ω = 105, ẋ = 20: (21 − 20)/0.3
    assert transient_slip_derivative(0.0, 105.0, 20.0, 0.2, 0.3) == pytest.approx(1.0 / 0.3)


def test_transient_slip_cap_both_sides():
    assert transient_slip_derivative(SLIP_LIMIT, 50.0, 0.0, 0.2, 0.3) == 0.0     # would grow: held
    assert transient_slip_derivative(SLIP_LIMIT, -50.0, 0.0, 0.2, 0.3) < 0.0     # may shrink
    assert transient_slip_derivative(-SLIP_LIMIT, -50.0, 0.0, 0.2, 0.3) == 0.0
    assert transient_slip_derivative(0.99, 50.0, 0.0, 0.2, 0.3) > 0.0


def test_low_speed_damping_fades():
    assert low_speed_damping_n_s_m(0.0, 4000.0, 6.0) == 4000.0
    assert low_speed_damping_n_s_m(-3.0, 4000.0, 6.0) == 2000.0
    assert low_speed_damping_n_s_m(6.0, 4000.0, 6.0) == 0.0
    assert low_speed_damping_n_s_m(30.0, 4000.0, 6.0) == 0.0


def test_transient_block_derivatives_and_output():
    blk = TransientSlipTyreBlock("tyre", T, FZ)
    dk, dfd = blk.derivatives(0.0, (0.01, 100.0), (105.0, 3.0), None)
    assert dk == pytest.approx((21.0 - 3.0 - 3.0 * 0.01) / 0.3)
    c = 4000.0 * (1 - 3.0 / 6.0)
    assert dfd == pytest.approx((c * 18.0 - 100.0) / 0.004)
    f, torque, k = blk.output(0.0, (0.01, 100.0), None, None)
    assert f == pytest.approx(mf(0.01) + 100.0) and torque == pytest.approx(0.2 * f) and k == 0.01
    # the total force is clamped to the friction limit F_z D
    assert blk.output(0.0, (0.2, 5000.0), None, None)[0] == pytest.approx(FZ * D)
    assert blk.output(0.0, (-0.2, -5000.0), None, None)[0] == pytest.approx(-FZ * D)
    assert not blk.direct_feedthrough


def test_transient_converges_to_the_steady_force(run, source_cls):
    """Constant ω, ẋ = 20 m/s: after 20 time constants σ/|ẋ| = 15 ms (residual e^-20 ≈ 2e-9) the force
    equals eq 8 of eq 9's slip (the damping has faded at this speed)."""
    src = source_cls("src", ("wheel_speed_rad_s", "vehicle_speed_m_s"), lambda t: (102.0, 20.0))
    ctx, rows = run([src, TransientSlipTyreBlock("tyre", T, FZ)], [], 1_000_000, 300,
                    ["tyre.tyre_force_n", "tyre.slip_ratio"])
    assert rows[-1][2] == pytest.approx(0.02, rel=1e-6)
    assert rows[-1][1] == pytest.approx(mf(0.02), rel=1e-5)


def test_transient_holds_a_static_load_at_rest():
    """At ẋ = 0 and ω = 0, dk/dt = 0 for any k: the deflection spring holds (no creep)."""
    blk = TransientSlipTyreBlock("tyre", T, FZ)
    assert blk.derivatives(0.0, (0.0105, 0.0), (0.0, 0.0), None) == (0.0, 0.0)
