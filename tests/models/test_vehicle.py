"""The full vehicle diagram (fig 4): wiring, standstill without chatter, holding on a slope,
pull-away, gear changes, and the step sizes it is stable at."""

import math
from pathlib import Path

import pytest

from eco_sim.config.scenario import load_scenario
from eco_sim.errors import ConfigError
from eco_sim.framework.simulator import Simulator
from eco_sim.models.parameters import VehicleParams
from eco_sim.models.road import Road
from eco_sim.models.tyre import stable_step_limit_s
from eco_sim.models.vehicle import DRIVER_PORTS, DriverInputBlock, build_vehicle_diagram
from eco_sim.scenario.runner import run_scenario

FLAT = Road([0.0, 20000.0], [0.0, 0.0], [0.0, 0.0])
REPO = Path(__file__).resolve().parents[2]
SLOPE_10 = Road([0.0, 1000.0], [0.0, 0.0], [0.0, 100.0])      # 10 % grade


def drive(seed_map, schedule, t_end_s, step_ms=1, substeps=1, road=FLAT, params=None, tyre=None,
          record=("body.speed_m_s", "body.position_m", "drivetrain.wheel_speed_rad_s",
                  "drivetrain.engine_speed_rad_s", "tyre.tyre_force_n"),
          initial_wheel_speed_rad_s=None):
    params = params or VehicleParams()
    diagram = build_vehicle_diagram(params, road, DriverInputBlock("driver"), seed_map,
                                    tyre_model=tyre,
                                    initial_wheel_speed_rad_s=initial_wheel_speed_rad_s)
    step_ns = int(round(step_ms * 1_000_000))
    sim = Simulator(diagram, step_ns=step_ns, substeps=substeps)
    ctx = sim.create_context()
    rows = []
    for _ in range(int(round(t_end_s * 1e9 / step_ns))):
        ctx.set_source_state("driver", schedule(ctx.time_s))
        sim.advance(ctx, 1)
        rows.append((ctx.time_s,) + tuple(ctx.get(s) for s in record))
    return ctx, rows


def test_diagram_is_wired_and_ordered(seed_map):
    d = build_vehicle_diagram(VehicleParams(), FLAT, DriverInputBlock("driver"), seed_map)
    order = d.update_order
    assert order.index("controller") < order.index("engine")      # throttle feeds the map
    # the function blocks and the feedthrough ones (controller; tyre: semi-implicit, its output
    # uses the new wheel and body speeds)
    # (ignition: the driver's key, a function block when the driver has one)
    assert set(order) == {"controller", "engine", "brake", "tyre", "road", "accessory", "ignition"}
    assert order.index("engine") < order.index("accessory")       # the load acts on T_e
    for name in ("driver.gear", "tyre.tyre_force_n", "body.speed_m_s", "road.road_z_m",
                 "fuel.fuel_used_l", "drivetrain.clutch_locked", "controller.blend"):
        d.signal_index(name)
    with pytest.raises(ValueError, match="lacks output port"):
        build_vehicle_diagram(VehicleParams(), FLAT, type("D", (DriverInputBlock,),
                              {"output_ports": DRIVER_PORTS[:2]})("driver"), seed_map)
    with pytest.raises(ValueError, match="tyre model"):
        build_vehicle_diagram(VehicleParams(), FLAT, DriverInputBlock("driver"), seed_map,
                              tyre_model="linear")


@pytest.mark.parametrize("step_ms", [1, 5, 10, 1000 / 60])
def test_braked_car_on_a_10_percent_slope_stays_put(seed_map, step_ms):
    """Neutral, brake fully on, from rest on a 10 % grade: the tyre deflects until it carries
    m g sin θ − F_RR ... + F_RR (1243..1685 N), then nothing moves: the wheel is held by brake
    stiction, the body by rolling stiction. Tolerance: the settling travel is the tyre deflection
    (F/(F_z B C D/σ) ≈ 3 mm) plus the rock back; 1 cm is the bound."""
    ctx, rows = drive(seed_map, lambda t: (0.0, 1.0, 0.0, 0.0, 0.0), 10.0, step_ms, road=SLOPE_10)
    m, g = 1500.0, 9.81
    f_grav = m * g * math.sin(math.atan(0.1))
    f_rr = m * g * 0.015
    tail = rows[len(rows) // 2:]
    assert all(r[1] == 0.0 and r[3] == 0.0 for r in tail)                # speed and wheel at 0
    assert len({r[2] for r in tail}) == 1                                 # position constant
    assert abs(rows[-1][2]) < 0.01
    assert f_grav - f_rr <= rows[-1][5] <= f_grav + f_rr
    assert ctx.mode_of("drivetrain").wheel_held and ctx.mode_of("body") == 0


def _brake_to_rest(t):
    """Pull away in 1st, brake (β = 0.6) at 6 s, neutral at 7 s."""
    if t < 6.0:
        return (0.4, 0.0, 1.0, 0.0, 0.0)
    return (0.0, 0.6, 1.0 if t < 7.0 else 0.0, 0.0, 0.0)


@pytest.mark.parametrize("step_ms", [1, 5, 10, 1000 / 60])
def test_brake_to_rest_then_no_chatter(seed_map, step_ms):
    """The car stops and, in the last 3 s, speed, wheel speed and tyre force are exactly constant
    (no chatter), at steps up to a 1/60 s game frame, without sub-steps."""
    ctx, rows = drive(seed_map, _brake_to_rest, 15.0, step_ms)
    assert max(r[1] for r in rows) > 3.0
    tail = [r for r in rows if r[0] >= 12.0]
    assert {(r[1], r[3], r[5]) for r in tail} == {(0.0, 0.0, tail[0][5])}
    assert abs(tail[0][5]) <= 1500 * 9.81 * 0.015 + 1e-6    # residual tyre force within stiction
    assert ctx.mode_of("drivetrain").wheel_held and ctx.mode_of("body") == 0


def _accepted_steps():
    return [1, 2.5, 4, 5, 10, 1000 / 60, "largest"]


DOWN_5 = Road([0.0, 1000.0], [0.0, 0.0], [0.0, -50.0])      # 5 % downhill
UP_5 = Road([0.0, 1000.0], [0.0, 0.0], [0.0, 50.0])         # 5 % uphill


@pytest.mark.parametrize("step_ms", _accepted_steps())
@pytest.mark.parametrize("road, grade", [(FLAT, 0.0), (DOWN_5, -0.05), (UP_5, 0.05)],
                         ids=["flat", "downhill", "uphill"])
def test_car_stays_where_it_braked_to_rest(seed_map, step_ms, road, grade):
    """Pull away, brake (β = 0.6) to rest, hold the brake for 60 s: the car stays where it
    stopped. At the stop the tyre is still deflected by the braking force F_b ≈ 2.7 kN (u₀ = F_b/K,
    K = F_z B C D/σ = 466 kN/m); released into the body, that deflection rolled the car back once,
    at 0.43 F_b/√(K m) = 0.047 m/s, by u₀ ≈ 6 mm. Now the deflection settles to the static load
    while the brake holds the wheel and the body is at rest (TransientSlipTyreBlock.static_hold):
    peak reverse speed after the stop below 5 mm/s (it is 0), drift over 60 s below 1 mm, at
    every step the loader accepts, on the flat and on ±5 % grades, where the tyre then carries
    m g sin θ (the rolling stiction carries the rest: within m g C_RR)."""
    if step_ms == "largest":
        step_ms = _largest_accepted_step_ms()

    def schedule(t):
        if t < 6.0:
            return (0.6, 0.0, 1.0, 0.0, 0.0)
        return (0.0, 0.6, 1.0 if t < 7.0 else 0.0, 0.0, 0.0)

    ctx, rows = drive(seed_map, schedule, 75.0, step_ms, road=road)
    assert max(r[1] for r in rows) > 5.0
    i_stop = next(i for i, r in enumerate(rows) if r[0] > 7.0 and r[1] <= 0.0)
    after = rows[i_stop:]
    assert rows[-1][0] - rows[i_stop][0] > 60.0
    assert min(r[1] for r in after) > -0.005                 # no roll back
    assert max(r[1] for r in after) <= 0.0                   # nor forward
    x_stop = rows[i_stop][2]
    assert max(abs(r[2] - x_stop) for r in after) < 1e-3     # drift over the 60 s held
    m, g = 1500.0, 9.81
    f_grav = m * g * math.sin(math.atan(grade))
    assert abs(rows[-1][5] - f_grav) <= m * g * 0.015 + 1e-6
    assert ctx.mode_of("drivetrain").wheel_held and ctx.mode_of("body") == 0


def _rest_in_gear(t):
    """In first gear, no throttle, no brake: the clutch controller keeps the clutch open."""
    return (0.0, 0.0, 1.0, 0.0, 0.0)


def _largest_accepted_step_ms() -> float:
    """The largest whole 0.1 ms step at or below the tyre's stable limit (the loader's bound)."""
    p = VehicleParams()
    limit_s = stable_step_limit_s(p.tyre, p.tyre_normal_force_n, p.wheel.inertia_kg_m2,
                                  p.body.mass_kg)
    return math.floor(limit_s * 1e4) / 10.0


@pytest.mark.parametrize("step_ms, substeps", [(1, 1), (2.5, 1), (4, 1), (5, 1), (10, 1), (10, 2),
                                               (1000 / 60, 1), ("largest", 1)])
def test_car_at_rest_stays_at_rest_at_every_accepted_step(seed_map, step_ms, substeps):
    """In gear with the clutch open, no throttle, no brake, the wheel nudged to 0.1 rad/s: the
    wheel rings on the tyre spring (ω₀ = r √(K/I_w) ≈ 97 rad/s) and settles; the car must not
    move: less than 1 mm and 0.01 m/s over 60 s, at every step the scenario loader accepts (up to
    the stable limit, 18.3 ms here). Before the semi-implicit tyre it drove 8.6 m off at 5 ms and
    rolled back at 3.3 m/s at 10 ms (also with two 5 ms sub-steps); 1/60 s crashed."""
    if step_ms == "largest":
        step_ms = _largest_accepted_step_ms()
        assert step_ms > 1000 / 60
    ctx, rows = drive(seed_map, _rest_in_gear, 60.0, step_ms, substeps,
                      initial_wheel_speed_rad_s=0.1)
    assert max(abs(r[2]) for r in rows) < 1e-3
    assert max(abs(r[1]) for r in rows) < 0.01
    assert abs(rows[-1][3]) < 1e-6                        # the wheel has settled too


def test_loader_rejects_a_step_above_the_stable_limit():
    """The scenario loader accepts sub-steps up to stable_step_limit_s and names it beyond."""
    scenario = REPO / "config" / "scenarios" / "pull_away_flat.yaml"
    ok = load_scenario(scenario, ["step_s=0.018", "duration_s=18.0"])
    assert ok.step_ns == 18_000_000
    with pytest.raises(ConfigError, match=r"field 'step_s': got 0\.02, expected a sub-step "
                                          r"\(step_s / substeps = 0\.02 / 1\) of at most 18\.35 ms"):
        load_scenario(scenario, ["step_s=0.02"])
    assert load_scenario(scenario, ["step_s=0.04", "substeps=4"]).substeps == 4


def _shipped_scenarios():
    return sorted((REPO / "config" / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("path", _shipped_scenarios(), ids=lambda p: p.stem)
def test_every_scenario_runs_at_a_game_frame(path):
    """Every shipped scenario (its first 60 s) runs at a 1/60 s step (16.667 ms; it crashed at
    6.5 s before) and agrees with its run at the default 5 ms: speed within 0.3 m/s every 0.5 s
    (the coupled scheme is first order: the step-convergence study's speed errors at 10 ms are
    0.06–0.35 m/s; the nearest 1/60 s sample is up to 8 ms off, 0.02 m/s at 3 m/s²), distance
    within 1 % (or 5 cm), fuel within 2 %."""
    def run_at(step_s, n_steps):
        sc = load_scenario(path, [f"step_s={step_s}", f"duration_s={n_steps * step_s:.6f}",
                                  "output_decimation=1"])
        return run_scenario(sc)

    frame, fine = run_at(0.016667, 3600), run_at(0.005, 12000)
    v_frame, v_fine = frame.column("body.speed_m_s"), fine.column("body.speed_m_s")
    times = [0.5 * i for i in range(120)]
    assert max(abs(v_frame[round(t / 0.016667)] - v_fine[round(t / 0.005)]) for t in times) < 0.3
    assert frame.final("body.position_m") == pytest.approx(fine.final("body.position_m"),
                                                          rel=0.01, abs=0.05)
    assert frame.final("fuel.fuel_used_kg") == pytest.approx(fine.final("fuel.fuel_used_kg"),
                                                            rel=0.02)


def test_stopped_car_in_neutral_stays_still_and_idles(seed_map):
    ctx, rows = drive(seed_map, lambda t: (0.0, 0.0, 0.0, 0.0, 0.0), 20.0, 1)
    assert {(r[1], r[2], r[3], r[5]) for r in rows} == {(0.0, 0.0, 0.0, 0.0)}
    omega_star = 31.4159 / 0.4
    expected = omega_star + (200.0 - omega_star) * math.exp(-0.4 * 20.0)
    assert rows[-1][4] == pytest.approx(expected, rel=1e-4)


def _pull_away(t):
    gear = 1.0 if t < 8.0 else (2.0 if t < 14.0 else 3.0)
    return (0.5 if t >= 0.5 else 0.0, 0.0, gear, 0.0, 0.0)


def test_pull_away_and_shifts_converge_with_step(seed_map):
    """Pull-away and two upshifts: speed and distance at 20 s at 2, 5 and 10 ms against 1 ms.
    The differences shrink with the step (the events and the ZOH coupling are first order)."""
    ref = drive(seed_map, _pull_away, 20.0, 1)[1][-1]
    errors = []
    for h in (2, 5, 10):
        r = drive(seed_map, _pull_away, 20.0, h)[1][-1]
        errors.append(abs(r[2] - ref[2]))
        assert r[1] == pytest.approx(ref[1], rel=2e-3)
    assert errors == sorted(errors) and errors[-1] < 1.0
    assert ref[1] > 10.0


def test_gear_change_keeps_wheel_speed_continuous(seed_map):
    """Bug 4: across the 1 → 2 change at 8 s the wheel speed moves only by its own dynamics in
    one step (|ω̇_w| h ≤ F_z r / I_w · h ≈ 0.74 rad/s at 1 ms), not by ω(1/G_2 − 1/G_1) ≈ 15 rad/s."""
    ctx, rows = drive(seed_map, _pull_away, 8.5, 1)
    by_t = {round(r[0], 6): r for r in rows}
    jump = abs(by_t[8.002][3] - by_t[8.001][3])
    bound = 7357.5 * 0.2 / 2.0 * 0.001
    assert jump <= bound
    assert by_t[8.001][4] > 300.0     # the engine was well above the plates it now slips against


def test_steady_tyre_model_runs_at_speed(seed_map):
    """The report's eq 9 tyre, kept for comparison: at 15 m/s (above its 1.4 m/s stability bound at
    1 ms) it agrees with the transient tyre."""
    params = VehicleParams()

    def cruise(t):
        return (0.3, 0.0, 3.0, 0.0, 0.0)

    from dataclasses import replace
    body = replace(params.body, initial_speed_m_s=15.0)
    eng = replace(params.engine, initial_speed_rad_s=15.0 / 0.2 * 5.33)
    p = replace(params, body=body, engine=eng)
    _, steady = drive(seed_map, cruise, 5.0, 1, params=p, tyre="steady")
    _, transient = drive(seed_map, cruise, 5.0, 1, params=p)
    assert steady[-1][1] == pytest.approx(transient[-1][1], rel=2e-3)
