"""Engine blocks (§5.2): map look-up in SI units, fuel integration, the free-engine idle point."""

import math

import pytest

from eco_sim.models.engine import EngineMapBlock, FuelIntegratorBlock
from eco_sim.models.clutch_transmission import ClutchTransmissionBlock
from eco_sim.models.parameters import ClutchParams, EngineParams, GearboxParams, WheelParams


def test_engine_map_block_converts_grams_to_kilograms(seed_map):
    blk = EngineMapBlock("engine", seed_map)
    torque, fuel_g = seed_map.lookup(300.0, 0.4)
    assert blk.output((300.0, 0.4)) == (torque, fuel_g / 1000.0)


def test_fuel_integrator_derivative_and_litres():
    blk = FuelIntegratorBlock("fuel", 0.7489)
    assert blk.derivatives(0.0, (0.0,), (0.002,), None) == (0.002,)
    kg, litres = blk.output(0.0, (0.7489,), None, None)
    assert kg == 0.7489 and litres == pytest.approx(1.0, rel=1e-15)
    with pytest.raises(ValueError, match="fuel density"):
        FuelIntegratorBlock("fuel", 0.0)


def test_fuel_integrated_over_a_run(run, source_cls):
    src = source_cls("src", ("fuel_rate_kg_s",), lambda t: (0.003,))
    ctx, rows = run([src, FuelIntegratorBlock("fuel", 0.75)], [], 1_000_000, 2000,
                    ["fuel.fuel_used_kg", "fuel.fuel_used_l"])
    assert rows[-1][1] == pytest.approx(0.006, rel=1e-12)        # 3 g/s for 2 s
    assert rows[-1][2] == pytest.approx(0.006 / 0.75, rel=1e-12)


def test_idle_speed_is_the_free_engine_fixed_point(run, source_cls, seed_map):
    """At zero throttle the map gives 10π N m everywhere: a free engine settles at
    ω_e = 31.416 / b_e = 78.54 rad/s (SOURCE.md). Check the derivative there (golden value 0) and a
    run from 200 rad/s, which follows ω_e(t) = ω* + (200 − ω*) e^{−b_e t / I_e}."""
    engine = EngineParams()
    dt = ClutchTransmissionBlock("drivetrain", engine, WheelParams(), ClutchParams(), GearboxParams())
    t_e = seed_map.torque_nm_at(78.54, 0.0)
    omega_star = t_e / engine.viscous_friction_nm_s_rad
    assert omega_star == pytest.approx(78.54, abs=5e-3)
    de, dw = dt.derivatives(0.0, (omega_star, 0.0), (t_e, 0.0, 0.0, 0.0, 0.0), dt.initial_mode())
    assert de == pytest.approx(0.0, abs=1e-12) and dw == 0.0

    src = source_cls("src", ("throttle", "wheel_torque_nm", "clutch_pedal", "gear",
                             "brake_torque_capacity_nm"), lambda t: (0.0, 0.0, 0.0, 0.0, 0.0))
    ctx, rows = run([src, EngineMapBlock("engine", seed_map), dt], [], 1_000_000, 30_000,
                    ["drivetrain.engine_speed_rad_s"])
    expected = omega_star + (200.0 - omega_star) * math.exp(-0.4 * 30.0)
    # tolerance: the engine torque is held over each 1 ms step (ZOH), and is constant here
    assert rows[-1][1] == pytest.approx(expected, rel=1e-6)
