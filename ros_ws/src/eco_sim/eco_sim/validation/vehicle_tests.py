"""§8.4: the full vehicle — gear sets (Table 2, fig 32) and fuel efficiency (Tables 4, 5, fig 33).

Both run the complete vehicle diagram (:func:`eco_sim.models.vehicle.build_vehicle_diagram`) with
the default transient tyre. Reference values come from the steady-state balance of the drivetrain
(eq 5 with ω̇ = 0), the Magic Formula (eq 8), the slip ratio (eq 9) and the body (eq 10), evaluated
on the engine map by :func:`steady_state`.
"""

from __future__ import annotations

import dataclasses
import math

from eco_sim.framework.block import DynamicBlock
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.road import Road
from eco_sim.models.tyre import magic_formula
from eco_sim.models.vehicle import DRIVER_PORTS, build_vehicle_diagram
from eco_sim.framework.simulator import Simulator
from eco_sim.scenario.runner import run, run_scenario
from eco_sim.validation.paths import validation_file
from eco_sim.validation.result import Check, ValidationResult
from eco_sim.validation.schemas import load_validation_file
from eco_sim.validation.subsystem_tests import Trace

RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)
ACCEL_SPEED_M_S = 30.0
"""Speed at which the gear sets' accelerations in top gear are compared (below every terminal speed)."""


def _load(test, name):
    return load_validation_file(validation_file(name)) if test is None else test


# ---------------------------------------------------------------------------------------------
# Steady-state physics on the map


def inverse_magic_formula(force_ratio: float, tyre) -> float:
    """Slip k ≥ 0 on the rising branch of eq 8 with F_w/F_z = ``force_ratio`` (bisection)."""
    b, c, d, e = tyre.magic_formula_b, tyre.magic_formula_c, tyre.magic_formula_d, tyre.magic_formula_e
    sign = 1.0 if force_ratio >= 0.0 else -1.0
    target = abs(force_ratio)
    lo, hi = 0.0, 0.0
    # peak of eq 8 where C atan(...) = π/2; march up to it
    k = 0.0
    while magic_formula(k + 1e-3, 1.0, b, c, d, e) > magic_formula(k, 1.0, b, c, d, e) and k < 1.0:
        k += 1e-3
    if target >= magic_formula(k, 1.0, b, c, d, e):
        raise ValueError(f"force ratio {force_ratio} exceeds the tyre's peak")
    hi = k
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if magic_formula(mid, 1.0, b, c, d, e) < target else (lo, mid)
    return sign * 0.5 * (lo + hi)


def resistance_n(body, speed_m_s: float) -> float:
    """F_aero + F_RR on the flat (eq 10), for ẋ > 0."""
    return (0.5 * body.air_density_kg_m3 * body.frontal_area_m2 * body.drag_coefficient * speed_m_s ** 2
            + body.mass_kg * body.gravity_m_s2 * body.rolling_resistance_coefficient)


def locked_wheel_force_n(vehicle, engine_map, ratio, wheel_speed_rad_s, throttle) -> float:
    """Quasi-static F_w with the clutch locked: [G(T_e − b_e ω_e) − b_w ω_w]/r (eq 5, ω̇ = 0)."""
    we = ratio * wheel_speed_rad_s
    te, _ = engine_map.lookup(we, throttle)
    return (ratio * (te - vehicle.engine.viscous_friction_nm_s_rad * we)
            - vehicle.wheel.viscous_friction_nm_s_rad * wheel_speed_rad_s) / vehicle.tyre.radius_m


def acceleration_m_s2(vehicle, engine_map, ratio, speed_m_s, throttle) -> float:
    """ẍ in a locked gear from eqs 5, 8, 9, 10 with quasi-steady slip (rigid drivetrain +
    effective mass m + I_eff/r², I_eff = I_w + G² I_e); slip found by fixed-point iteration."""
    r = vehicle.tyre.radius_m
    f_z = vehicle.tyre_normal_force_n
    m_eff = vehicle.body.mass_kg + (vehicle.wheel.inertia_kg_m2 + ratio ** 2 * vehicle.engine.inertia_kg_m2) / r ** 2
    k = 0.0
    for _ in range(30):
        wheel = speed_m_s * (1.0 + k) / r
        drive = locked_wheel_force_n(vehicle, engine_map, ratio, wheel, throttle)
        acc = (drive - resistance_n(vehicle.body, speed_m_s)) / m_eff
        tyre_force = vehicle.body.mass_kg * acc + resistance_n(vehicle.body, speed_m_s)
        k = inverse_magic_formula(tyre_force / f_z, vehicle.tyre)
    return acc


def terminal_speed_m_s(vehicle, engine_map, ratio, throttle=1.0) -> float:
    """Steady ẋ in a locked gear: F_w(ω_w) = F_aero + F_RR with v = r ω_w/(1 + k), k from eq 8.

    Scans ω_w upward for the first sign change of the force balance and bisects it.
    """
    r = vehicle.tyre.radius_m
    f_z = vehicle.tyre_normal_force_n

    def balance(wheel):
        f = locked_wheel_force_n(vehicle, engine_map, ratio, wheel, throttle)
        k = inverse_magic_formula(f / f_z, vehicle.tyre)
        v = r * wheel / (1.0 + k)
        return f - resistance_n(vehicle.body, v), v

    wheel, step = 20.0, 0.5
    prev = balance(wheel)[0]
    while prev > 0.0:
        wheel += step
        cur = balance(wheel)[0]
        if cur <= 0.0:
            lo, hi = wheel - step, wheel
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if balance(mid)[0] > 0.0 else (lo, mid)
            return balance(0.5 * (lo + hi))[1]
        prev = cur
        if wheel > 1e4:
            break
    raise ValueError("no terminal speed found")


def _first_index(t, condition):
    return next(i for i, ti in enumerate(t) if condition(i, ti))


# ---------------------------------------------------------------------------------------------
# §8.4 gear sets


def gear_sets(test=None) -> ValidationResult:
    """§8.4 gear-set test (fig 32): full throttle up to terminal speed in 5th, then 25 % throttle
    down through the gears; short, base and long gear sets (Table 2, exact ratios).

    Checks and tolerances:

    * **terminal speed** at the end of full throttle (400 s) against the steady state of eqs 5, 8,
      9, 10 in 5th (:func:`terminal_speed_m_s`), within 1e-5 relative. A steady state is a fixed
      point of the discrete scheme as well (every derivative is zero, whatever the step), so only
      the remaining approach counts: the residual acceleration must be below 1e-6 m/s², which
      with |da/dv| ≳ 0.02 /s near the terminal speed leaves < 5e-5 m/s (≈ 1e-6 relative).
    * **terminal speeds ordered** long > base > short (the report's finding).
    * **acceleration** in 5th at full throttle as the car passes 30 m/s with the clutch locked and
      the gear-change blend over (every set is then in 5th, below its terminal speed, and far from
      the tyre's grip limit): against
      :func:`acceleration_m_s2` within 1 % (it takes the slip as quasi-steady, neglecting k̇ and
      the transient tyre's lag σ/ẋ ≈ 10 ms, each well below 1 % of the acceleration), and **ordered short > base > long** (the other way).
    * **engine braking on the 5 → 4 downshift**: the mean tyre force over the 2 s after the
      gear-change blend (τ_trig) is negative, and the mean deceleration there exceeds the one the
      car would have kept in 5th at 25 % throttle at the same speed (:func:`acceleration_m_s2`).

    Deliberate differences from the report: the tyre is the transient-slip model (its steady state
    is eq 9, so the steady values are the report's), tyre load F_z = m g/2 as in the original
    code (the report says m g); with that load the launch in 1st and 2nd is grip-limited, which
    is why the acceleration is compared in 5th.
    """
    test = _load(test, "gear_sets.yaml")
    res = ValidationResult("gear_sets", "Full vehicle: gear sets", "§8.4")
    throttle_sched = test.drive.inputs.throttle
    t_part = throttle_sched.times_ns[1] / 1e9
    part_throttle = throttle_sched.values[1]
    terminal, accel, engine_brake = [], [], []
    for label in test.gear_sets:
        scenario = test.scenario_for(label)
        vehicle = scenario.vehicle
        engine_map = EngineMap.from_json(vehicle.engine.map_file)
        tr = Trace(run_scenario(scenario))
        t, v = tr.t_s, tr.col("body.speed_m_s")
        gear = tr.col("drivetrain.gear_ratio")
        top = vehicle.gearbox.gear_ratios[-1]
        # terminal speed
        v_end = tr.at("body.speed_m_s", t_part)
        i_end = t.index(min(t, key=lambda x: abs(x - t_part)))
        a_res = (v[i_end] - v[i_end - 10]) / (t[i_end] - t[i_end - 10])
        v_ref = terminal_speed_m_s(vehicle, engine_map, top)
        res.add(Check.at_most(f"{label}: residual acceleration before 400 s", abs(a_res), 1e-6, "m/s^2"))
        res.add(Check.at_most(f"{label}: terminal speed vs steady state (eqs 5, 8-10), relative",
                              abs(v_end - v_ref) / v_ref, 1e-5))
        terminal.append((label, v_end))
        # acceleration at 28 m/s in top gear
        locked, blend = tr.col("drivetrain.clutch_locked"), tr.col("controller.blend")
        i = _first_index(t, lambda i, ti: v[i] >= ACCEL_SPEED_M_S and all(
            gear[j] == top and locked[j] == 1.0 and blend[j] == 0.0 for j in range(i - 5, i + 6)))
        a_sim = (v[i + 5] - v[i - 5]) / (t[i + 5] - t[i - 5])
        a_ref = acceleration_m_s2(vehicle, engine_map, top, v[i], 1.0)
        res.add(Check.at_most(f"{label}: acceleration at {ACCEL_SPEED_M_S:g} m/s in 5th vs eqs 5, 8-10, relative",
                              abs(a_sim - a_ref) / a_ref, 0.01))
        accel.append((label, a_sim))
        # engine braking after the 5 -> 4 downshift
        tau = vehicle.controller.gear_change_time_s
        window = [j for j, tj in enumerate(t) if t_part + tau <= tj <= t_part + tau + 2.0]
        f_mean = sum(tr.col("tyre.tyre_force_n")[j] for j in window) / len(window)
        j0, j1 = window[0], window[-1]
        a_down = (v[j1] - v[j0]) / (t[j1] - t[j0])
        a_fifth = acceleration_m_s2(vehicle, engine_map, top, 0.5 * (v[j0] + v[j1]), part_throttle)
        res.add(Check.at_most(f"{label}: mean tyre force 1-3 s after the 5->4 downshift",
                              f_mean, 0.0, "N"))
        res.add(Check.at_most(f"{label}: deceleration after 5->4 minus staying in 5th (negative: "
                              "engine braking)", a_down - a_fifth, 0.0, "m/s^2"))
        engine_brake.append((label, a_down))
        res.series[label] = {"t_s": t, "speed_m_s": v,
                             "engine_speed_rpm": [w * RAD_S_TO_RPM for w in tr.col("drivetrain.engine_speed_rad_s")],
                             "gear": tr.col("driver.gear")}
        res.meta[label] = {"terminal_ref_m_s": v_ref, "accel_ref_m_s2": a_ref}
    res.add(Check.ordered("terminal speed: long > base > short",
                          sorted(terminal, key=lambda p: ["long", "base", "short"].index(p[0])
                                 if p[0] in ("long", "base", "short") else 9), decreasing=True, unit="m/s"))
    res.add(Check.ordered(f"acceleration at {ACCEL_SPEED_M_S:g} m/s in 5th: short > base > long",
                          sorted(accel, key=lambda p: ["short", "base", "long"].index(p[0])
                                 if p[0] in ("short", "base", "long") else 9), decreasing=True,
                          unit="m/s^2"))
    res.meta["part_throttle_from_s"] = t_part
    res.notes.append("Transient-slip tyre (steady state = eq 9); F_z = m g/2 as in the original code.")
    return res


# ---------------------------------------------------------------------------------------------
# §8.4 fuel efficiency


class CruiseDriverBlock(DynamicBlock):
    """A test driver that holds a speed in one gear: feed-forward throttle plus PI on speed.

    ====================  =====  ================================================
    port                  unit   meaning
    ====================  =====  ================================================
    in  speed_m_s          m/s   ẋ (from body.speed_m_s)
    out driver ports        -    throttle α_in = clamp(α_ff + K_p e + K_i ∫e, 0, 1),
                                 e = ẋ_target − ẋ; brake 0; the gear; clutch held up
    ====================  =====  ================================================

    State: ``speed_error_integral_m`` (m). Direct feedthrough (throttle uses the speed).
    """

    input_ports = ("speed_m_s",)
    output_ports = DRIVER_PORTS
    state_names = ("speed_error_integral_m",)
    direct_feedthrough = True

    def __init__(self, name, target_m_s, gear, feed_forward, kp_s_m, ki_1_m):
        super().__init__(name)
        self.target = float(target_m_s)
        self.gear = float(gear)
        self.ff = float(feed_forward)
        self.kp = float(kp_s_m)
        self.ki = float(ki_1_m)

    def initial_state(self):
        return (0.0,)

    def derivatives(self, t_s, x, u, mode):
        return (self.target - u[0],)

    def output(self, t_s, x, u, mode):
        speed = self.target if u is None else u[0]
        a = self.ff + self.kp * (self.target - speed) + self.ki * x[0]
        a = 0.0 if a < 0.0 else (1.0 if a > 1.0 else a)
        return (a, 0.0, self.gear, 1.0, 1.0)


def feed_forward_throttle(vehicle, engine_map, ratio, speed_m_s):
    """Throttle at which the locked drivetrain holds ``speed_m_s`` (eq 5 with ω̇ = 0, eq 10), or
    None if full throttle cannot. Bisection on the map."""
    r = vehicle.tyre.radius_m
    wheel = speed_m_s / r
    we = ratio * wheel
    need = (vehicle.engine.viscous_friction_nm_s_rad * we
            + (vehicle.wheel.viscous_friction_nm_s_rad * wheel + r * resistance_n(vehicle.body, speed_m_s)) / ratio)
    if engine_map.lookup(we, 1.0)[0] < need:
        return None
    lo, hi = 0.0, 1.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if engine_map.lookup(we, mid)[0] < need else (lo, mid)
    return hi


def fuel_point(test, gear: int, speed_m_s: float, engine_map, road):
    """Run one steady point; returns (series dict, mean eta km/L, max |speed error| in the window)
    or None if the point is outside the engine-speed range or beyond full throttle."""
    vehicle = test.vehicle
    ratio = vehicle.gearbox.gear_ratios[gear - 1]
    r = vehicle.tyre.radius_m
    we = ratio * speed_m_s / r
    lo, hi = test.engine_speed_range_rpm
    if not lo <= we * RAD_S_TO_RPM <= hi:
        return None
    ff = feed_forward_throttle(vehicle, engine_map, ratio, speed_m_s)
    if ff is None:
        return None
    v = dataclasses.replace(
        vehicle,
        engine=dataclasses.replace(vehicle.engine, initial_speed_rad_s=we),
        gearbox=dataclasses.replace(vehicle.gearbox, initial_gear=gear),
        body=dataclasses.replace(vehicle.body, initial_speed_m_s=speed_m_s, initial_position_m=0.0))
    driver = CruiseDriverBlock("driver", speed_m_s, gear, ff, test.cruise.proportional_gain_s_m,
                               test.cruise.integral_gain_1_m)
    sim = Simulator(build_vehicle_diagram(v, road, driver, engine_map), step_ns=test.step_ns)
    tr = Trace(run(sim, sim.create_context(), test.step_count, test.output_decimation))
    t = tr.t_s
    t0 = t[-1] - test.measure_s
    window = [i for i, ti in enumerate(t) if ti >= t0]
    speed = tr.col("body.speed_m_s")
    fuel = tr.col("fuel.fuel_used_kg")
    i0, i1 = window[0], window[-1]
    distance_km = (tr.col("body.position_m")[i1] - tr.col("body.position_m")[i0]) / 1000.0
    litres = (fuel[i1] - fuel[i0]) / vehicle.engine.fuel_density_kg_l
    eta_km_l = distance_km / litres   # eq 25 averaged: ∫ẋ ρ_f dt / ∫ḟ dt
    err = max(abs(speed[i] - speed_m_s) for i in window)
    return eta_km_l, err, ff


def fuel_efficiency(test=None) -> ValidationResult:
    """§8.4 fuel-efficiency test (fig 33): η = ẋ ρ_f / ḟ (eq 25) at steady speeds and gears.

    Each point starts at its speed, clutch locked, and is held there by :class:`CruiseDriverBlock`;
    η is averaged over the last ``measure_s`` as distance over fuel volume (the time average of
    eq 25's ratio). Reported in km/L and L/100 km; ρ_f is the real petrol density 0.7489 kg/L (the
    report scaled its density, so its absolute numbers differ).

    Checks:

    * **steady**: the speed stays within 0.02 m/s of the target over the window (the PI driver's
      job; without it η would not be a steady-state value).
    * **higher gear is better at a given speed**: η strictly increasing with gear at every speed
      with two or more feasible gears.
    * **lower speed is better in a given gear**: η strictly decreasing with speed in every gear
      with two or more feasible speeds.

    These are orderings, as in the report (its test is qualitative); the values depend only on the
    map and the steady force balance, shown in the summary.
    """
    test = _load(test, "fuel_efficiency.yaml")
    res = ValidationResult("fuel_efficiency", "Full vehicle: fuel efficiency against speed and gear", "§8.4")
    engine_map = EngineMap.from_json(test.vehicle.engine.map_file)
    road = Road.from_params(test.road, source="fuel test road")
    eta: dict[tuple[int, float], float] = {}
    worst = 0.0
    for speed in test.speeds_m_s:
        for gear in test.gears:
            point = fuel_point(test, gear, speed, engine_map, road)
            if point is None:
                continue
            eta[(gear, speed)], err, _ = point
            worst = max(worst, err)
    res.add(Check.at_most("max speed deviation from target in the window", worst, 0.02, "m/s"))
    for speed in test.speeds_m_s:
        row = [(f"gear {g}", eta[(g, speed)]) for g in test.gears if (g, speed) in eta]
        if len(row) >= 2:
            res.add(Check.ordered(f"{speed:g} m/s: km/L rises with gear", row, decreasing=False, unit="km/L"))
    for gear in test.gears:
        col = [(f"{s:g} m/s", eta[(gear, s)]) for s in test.speeds_m_s if (gear, s) in eta]
        if len(col) >= 2:
            res.add(Check.ordered(f"gear {gear}: km/L falls with speed", col, decreasing=True, unit="km/L"))
    res.series = {f"gear {g}": {"speed_m_s": [s for s in test.speeds_m_s if (g, s) in eta],
                                "km_per_l": [eta[(g, s)] for s in test.speeds_m_s if (g, s) in eta]}
                  for g in test.gears}
    res.meta = {"table": {f"{g},{s:g}": eta[(g, s)] for (g, s) in sorted(eta)}}
    res.notes.append("Real fuel density 0.7489 kg/L (the report scaled it); eta in km/L, "
                     "L/100 km = 100/eta.")
    return res
