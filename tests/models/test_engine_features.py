"""Engine control unit and engine block (eco_sim.models.engine), gear-shift indicator, alone.

Every feature is checked on its passing and its failing side: the cut-off starts and stops at its
two speeds (hysteresis), the clutch opening ends it; a stall needs the clutch closed below the
stall speed and the key restarts; stop-start stops only at standstill with the brake held; a
restart's fuel integrates to restart_fuel_g; the report's engine gives the bare map bit for bit.
"""

from dataclasses import replace
from pathlib import Path

import pytest

from eco_sim.config.loader import load
from eco_sim.models.engine import (CRANKING, RUNNING, STALLED, STOPPED, EngineBlock,
                                   EngineControlBlock, EngineMapBlock, EngineMode,
                                   RESTART_FUEL_WINDOW_NS)
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.parameters import EngineParams, VehicleParams
from eco_sim.models.shift_indicator import recommend_gear

ROOT = Path(__file__).resolve().parents[2]
HATCH = load(VehicleParams, ROOT / "config" / "vehicles" / "hatchback.yaml")
HMAP = EngineMap.from_json(HATCH.engine.map_file)
P = HATCH.engine
ACC = HATCH.accessory          # its 700 W accessory load (eco_sim.models.accessory)

# ECU inputs: (w, throttle, gear_ratio, clutch_pedal, brake, speed, override, clutch_demand, key)
def u(w=200.0, throttle=0.0, ratio=5.6, clutch=1.0, brake=0.0, speed=10.0, override=0.0,
      demand=0.0, key=0.0):
    return (w, throttle, ratio, clutch, brake, speed, override, demand, key)


def step(ecu, mode, inputs, t_s=1.0):
    return ecu.update_mode(t_s, (), inputs, mode)[0]


def test_fuel_cutoff_hysteresis_and_clutch():
    ecu = EngineControlBlock("ecu", P)
    m = ecu.initial_mode()
    assert m.state == RUNNING and not m.fuel_cut
    m = step(ecu, m, u(w=P.fuel_cutoff_speed_rad_s - 1.0))         # below omega_cut: no cut yet
    assert not m.fuel_cut
    m = step(ecu, m, u(w=P.fuel_cutoff_speed_rad_s + 1.0))         # above: cut
    assert m.fuel_cut
    mid = 0.5 * (P.fuel_cutoff_speed_rad_s + P.fuel_cutoff_resume_speed_rad_s)
    m = step(ecu, m, u(w=mid))                                     # between: still cut (hysteresis)
    assert m.fuel_cut
    assert not step(ecu, m, u(w=P.fuel_cutoff_resume_speed_rad_s - 1.0)).fuel_cut
    assert not step(ecu, m, u(w=mid, clutch=0.2)).fuel_cut          # clutch opens: fuel back
    assert not step(ecu, m, u(w=mid, throttle=0.1)).fuel_cut        # throttle: fuel back
    assert not step(ecu, ecu.initial_mode(), u(w=300.0, ratio=0.0)).fuel_cut   # neutral: never
    off = EngineControlBlock("ecu", replace(P, fuel_cutoff=False))
    assert not step(off, off.initial_mode(), u(w=300.0)).fuel_cut


def test_cut_gives_motoring_torque_and_no_fuel():
    eng = EngineBlock("engine", HMAP, P, ACC)
    t, fuel, alpha, isc = eng.output((300.0, 0.0, RUNNING, 1.0, 0.0))
    assert fuel == 0.0 and alpha == 0.0
    assert t == HMAP.torque_nm_at(300.0, 0.0)       # the accessory load takes its share after
    assert t < 0.0                                                  # engine braking
    t2, fuel2, *_ = eng.output((300.0, 0.0, RUNNING, 0.0, 0.0))     # no cut: the idle air burns fuel
    assert fuel2 > 0.0


def test_stall_needs_closed_clutch_and_key_restarts():
    ecu = EngineControlBlock("ecu", P)
    m = ecu.initial_mode()
    low = P.stall_speed_rad_s - 1.0
    assert step(ecu, m, u(w=low, clutch=0.0)).state == RUNNING     # clutch open: no stall
    assert step(ecu, m, u(w=low, ratio=0.0)).state == RUNNING      # neutral: no stall
    m = step(ecu, m, u(w=low))
    assert m.state == STALLED
    assert step(ecu, m, u(w=0.0)).state == STALLED                  # stays stalled without the key
    m = step(ecu, m, u(w=0.0, key=1.0, clutch=0.0), t_s=2.0)
    assert m.state == CRANKING
    assert step(ecu, m, u(w=10.0, clutch=0.0), t_s=2.5).state == CRANKING
    assert step(ecu, m, u(w=10.0, clutch=0.0), t_s=2.0 + P.crank_time_max_s).state == STALLED
    m = step(ecu, m, u(w=P.start_speed_rad_s + 1.0, clutch=0.0), t_s=2.3)
    assert m.state == RUNNING and m.since_ns == 2_300_000_000
    eng = EngineBlock("engine", HMAP, P)
    assert eng.output((50.0, 0.5, CRANKING, 0.0, 0.0))[0] == pytest.approx(
        P.starter_torque_nm + eng.motoring_torque_nm(50.0))
    t, fuel, *_ = eng.output((50.0, 0.5, STALLED, 0.0, 0.0))
    assert fuel == 0.0 and t == eng.motoring_torque_nm(50.0) and t < 0.0
    assert eng.motoring_torque_nm(0.0) == 0.0                       # a stopped engine stays stopped


def test_stop_start_stops_only_at_standstill_with_brake_and_restarts():
    p = replace(P, stop_start=True)
    ecu = EngineControlBlock("ecu", p)
    m = ecu.initial_mode()
    at_rest = dict(w=P.idle_speed_rad_s, clutch=0.0, speed=0.0, brake=0.5)
    assert step(ecu, m, u(**{**at_rest, "speed": 1.0})).state == RUNNING     # moving
    assert step(ecu, m, u(**{**at_rest, "brake": 0.0})).state == RUNNING     # brake not held
    assert step(ecu, m, u(**{**at_rest, "throttle": 0.2})).state == RUNNING  # throttle
    m = step(ecu, m, u(**at_rest))
    assert m.state == STOPPED
    assert ecu.output(0.0, (), None, m)[1] == 0.0                   # not running
    assert step(ecu, m, u(**{**at_rest, "w": 0.0})).state == STOPPED
    assert step(ecu, m, u(**{**at_rest, "w": 0.0, "brake": 0.0})).state == CRANKING
    assert step(ecu, m, u(**{**at_rest, "w": 0.0, "override": 1.0, "demand": 0.0})).state == CRANKING
    off = EngineControlBlock("ecu", P)
    assert step(off, off.initial_mode(), u(**at_rest)).state == RUNNING


def test_restart_fuel_integrates_to_restart_fuel_g():
    ecu = EngineControlBlock("ecu", P)
    start_ns = 5_000_000_000
    mode = EngineMode(RUNNING, False, start_ns)
    step_ns = 2_500_000
    total_kg = sum(ecu.output((start_ns + k * step_ns) * 1e-9, (), None, mode)[3] * step_ns * 1e-9
                   for k in range(2 * RESTART_FUEL_WINDOW_NS // step_ns))
    assert total_kg * 1000.0 == pytest.approx(P.restart_fuel_g, rel=1e-9)


def test_idle_feedforward_holds_idle_and_accessory_torque():
    """The feed-forward opening holds idle against the vehicle's accessory load: at ω_idle the
    engine gives T_acc (700 W / 83.57 rad/s = 8.4 N m), so the crankshaft torque is 0."""
    eng = EngineBlock("engine", HMAP, P, ACC)
    w_idle = P.idle_speed_rad_s
    assert eng.accessory_torque_nm(w_idle) == pytest.approx(700.0 / 83.57, rel=1e-12)
    t, *_ = eng.output((w_idle, 0.0, RUNNING, 0.0, 0.0))
    assert t - eng.accessory_torque_nm(w_idle) == pytest.approx(0.0, abs=1e-6)   # it holds
    t_low, _, alpha_low, isc = eng.output((0.8 * w_idle, 0.0, RUNNING, 0.0, 0.0))
    assert t_low - eng.accessory_torque_nm(0.8 * w_idle) > 0.0 and isc == 1.0  # below: opens
    t_high, *_ = eng.output((1.5 * w_idle, 0.0, RUNNING, 0.0, 0.0))
    assert t_high - eng.accessory_torque_nm(1.5 * w_idle) < 0.0                # above: closes
    assert eng.accessory_torque_nm(200.0) == 700.0 / 200.0
    assert eng.accessory_torque_nm(0.0) == 0.0
    # without the load the feed-forward opening is smaller
    assert EngineBlock("engine", HMAP, P).idle_feedforward < eng.idle_feedforward


def test_report_engine_gives_the_bare_map_bit_for_bit(seed_map):
    report = EngineParams()
    assert not report.has_features
    eng = EngineBlock("engine", seed_map, report)
    bare = EngineMapBlock("engine", seed_map)
    for w, a in ((0.0, 0.0), (150.0, 0.3), (420.0, 0.95), (700.0, 1.2)):
        t, f, *_ = eng.output((w, a, RUNNING, 0.0, 0.0))
        assert (t, f) == bare.output((w, a))


def test_shift_indicator_recommends_least_fuel_gear_within_speed_limits():
    ratios = HATCH.gearbox.gear_ratios
    r = HATCH.tyre.radius_m
    assert recommend_gear(HMAP, P, ratios, 0.0, 5000.0) == 1        # standstill
    w_w = 50.0 / 3.6 / r                                            # 50 km/h cruising, 5 kW
    g = recommend_gear(HMAP, P, ratios, w_w, 5000.0)
    speeds = [ratios[k - 1] * w_w for k in range(1, 6)]
    assert P.shift_min_speed_rad_s <= speeds[g - 1] <= P.shift_max_speed_rad_s
    fuel_of = {}
    for k in range(1, 6):
        if P.shift_min_speed_rad_s <= speeds[k - 1] <= P.shift_max_speed_rad_s:
            need = 5000.0 / speeds[k - 1] + ACC.power_w / speeds[k - 1]
            lo, hi = 0.0, 1.0
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if HMAP.torque_nm_at(speeds[k - 1], mid) < need else (lo, mid)
            fuel_of[k] = HMAP.fuel_g_s_at(speeds[k - 1], hi)
    assert g == min(fuel_of, key=fuel_of.get)
    assert g >= 3                                                   # a high gear at light load
    assert recommend_gear(HMAP, P, ratios, w_w, 60000.0) < g         # hard acceleration: lower
    assert recommend_gear(HMAP, P, ratios, w_w, -2000.0) == max(fuel_of)   # coasting: highest


def test_full_car_stalls_when_the_clutch_is_dropped_and_the_key_restarts_it():
    """Hatchback at rest, idling, 3rd gear: the driver lets the clutch up at once (override) without
    throttle; the engine is dragged below its stall speed and stalls (no fuel, dashboard state 0);
    clutch down and the key (engine_start) crank it back to idle."""
    from eco_sim.config.scenario import load_scenario
    from eco_sim.models.vehicle import DriverInputBlock
    from eco_sim.scenario.runner import build_simulation

    sc = load_scenario(ROOT / "config" / "scenarios" / "pull_away_flat.yaml",
                       [f"vehicle={ROOT / 'config' / 'vehicles' / 'hatchback.yaml'}",
                        "initial.engine_speed_rad_s=null", "duration_s=10"])
    sim, ctx = build_simulation(sc, driver=DriverInputBlock("driver", gear=0))
    ctx.set_source_state("driver", (0.0, 0.0, 3.0, 1.0, 1.0, 0.0))      # clutch up in 3rd
    sim.refresh_outputs(ctx)
    sim.advance(ctx, 800)                                              # 2 s
    assert ctx.get("ecu.engine_state") == STALLED
    assert ctx.get("engine.fuel_rate_kg_s") == 0.0
    ctx.set_source_state("driver", (0.0, 0.0, 3.0, 1.0, 0.0, 0.0))      # clutch down, no key
    sim.refresh_outputs(ctx)
    sim.advance(ctx, 400)
    assert ctx.get("ecu.engine_state") == STALLED                       # stays stalled
    ctx.set_source_state("driver", (0.0, 0.0, 3.0, 1.0, 0.0, 1.0))      # key
    sim.refresh_outputs(ctx)
    sim.advance(ctx, 400)
    ctx.set_source_state("driver", (0.0, 0.0, 3.0, 1.0, 0.0, 0.0))
    sim.refresh_outputs(ctx)
    sim.advance(ctx, 800)
    assert ctx.get("ecu.engine_state") == RUNNING
    assert ctx.get("drivetrain.engine_speed_rad_s") == pytest.approx(P.idle_speed_rad_s, rel=0.02)
