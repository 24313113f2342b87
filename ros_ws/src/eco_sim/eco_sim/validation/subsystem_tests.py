"""§8.2 and §8.3: the clutch and transmission and the vehicle dynamics, each alone, against the
closed-form solutions of their equations.

Every function loads its scenario file from ``config/scenarios/validation/`` (or takes a loaded
one), runs the model's own block with prescribed inputs (:mod:`eco_sim.validation.subsystems`) and
returns a :class:`~eco_sim.validation.result.ValidationResult` whose checks compare the run with
the analytic values below; each check's tolerance is derived in the function's docstring.
"""

from __future__ import annotations

import math

from eco_sim.validation.paths import validation_file
from eco_sim.validation.result import Check, ValidationResult
from eco_sim.validation.schemas import load_validation_file
from eco_sim.validation.subsystems import run_body_test, run_clutch_test

NS = 1_000_000_000


class Trace:
    """A run's recorded columns, with look-up by exact recorded time."""

    def __init__(self, result):
        self.result = result
        self.t_s = result.times_s
        self._index = {t: i for i, t in enumerate(result.times_ns)}

    def col(self, signal):
        return self.result.column(signal)

    def at(self, signal: str, t_s: float) -> float:
        i = self._index.get(int(round(t_s * NS)))
        if i is None:
            raise KeyError(f"{t_s} s is not a recorded time")
        return self.result.rows[i][self.result.signal_names.index(signal)]

    def events(self, witness: str) -> list[float]:
        return [e.time_ns / NS for e in self.result.events if e.witness == witness]


def _load(test, name):
    return load_validation_file(validation_file(name)) if test is None else test


def _rel(value: float, reference: float) -> float:
    return abs(value - reference) / abs(reference)


# ---------------------------------------------------------------------------------------------
# §8.2 clutch and transmission


def _decay(w0: float, w_inf: float, rate: float, dt: float) -> float:
    """Solution of ω̇ = −rate (ω − ω_inf) from ω0 after dt."""
    return w_inf + (w0 - w_inf) * math.exp(-rate * dt)


def clutch_lock_analytic(test) -> dict:
    """Closed-form §8.2 trajectory (eqs 3a, 3b, 5) for the schedule of the shipped file.

    Open clutch (γ = 0, T_e = 0) until t1 = 5 s: ω_e = ω_e0 e^(−b_e t/I_e), ω_w = ω_w0 e^(−b_w t/I_w).
    Slipping with γ = 1 from t1: T_cl = T_cl,max sign(ω_e − G ω_w) is constant until the plates
    match, so eqs 3a, 3b are linear with constant forcing::

        ω_e(τ) = ω_e∞ + (ω_e1 − ω_e∞) e^(−b_e τ/I_e),   ω_e∞ = (T_e − T_cl)/b_e
        ω_w(τ) = ω_w∞ + (ω_w1 − ω_w∞) e^(−b_w τ/I_w),   ω_w∞ = G T_cl/b_w

    and the lock instant solves ω_e(τ) = G ω_w(τ) (closed form when b_e/I_e = b_w/I_w = a, as in
    §8.2: τ = ln[(ω_e1 − ω_e∞ − G(ω_w1 − ω_w∞)) / (G ω_w∞ − ω_e∞)] / a; bisection otherwise).
    Locked (eq 5): I_eff ω̇_w = G T_e − (G² b_e + b_w) ω_w. After the pedal goes down the two sides
    decay separately again (eqs 3a, 3b with T_cl = 0).
    """
    e, w = test.engine, test.wheel
    i_e, b_e, i_w, b_w = e.inertia_kg_m2, e.viscous_friction_nm_s_rad, w.inertia_kg_m2, w.viscous_friction_nm_s_rad
    g = test.gearbox.gear_ratios[0]
    t_max = test.clutch.peak_torque_nm
    (t_up, t_down) = (test.clutch_pedal.times_ns[1] / NS, test.clutch_pedal.times_ns[2] / NS)
    t_torque = test.engine_torque_nm.times_ns[1] / NS
    torque = test.engine_torque_nm.values[1]
    a_e, a_w = b_e / i_e, b_w / i_w
    we1 = e.initial_speed_rad_s * math.exp(-a_e * t_up)
    ww1 = test.initial_wheel_speed_rad_s * math.exp(-a_w * t_up)
    t_cl = t_max * math.copysign(1.0, we1 - g * ww1)
    we_inf = (0.0 - t_cl) / b_e
    ww_inf = g * t_cl / b_w

    def slip(tau):
        return _decay(we1, we_inf, a_e, tau) - g * _decay(ww1, ww_inf, a_w, tau)

    if math.isclose(a_e, a_w):
        tau = math.log((we1 - we_inf - g * (ww1 - ww_inf)) / (g * ww_inf - we_inf)) / a_e
    else:
        lo, hi = 0.0, t_torque - t_up
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if slip(mid) * slip(0.0) > 0 else (lo, mid)
        tau = hi
    t_lock = t_up + tau
    if not t_lock < t_torque:
        raise ValueError("the closed form assumes the plates lock before the engine torque starts")
    ww_lock = _decay(ww1, ww_inf, a_w, tau)
    i_eff = i_w + g * g * i_e
    lam = (g * g * b_e + b_w) / i_eff
    ww_torque = _decay(ww_lock, 0.0, lam, t_torque - t_lock)
    ww_down = _decay(ww_torque, g * torque / (g * g * b_e + b_w), lam, t_down - t_torque)
    exerted = (i_w * torque + (i_e * b_w - i_w * b_e) * g * ww_down) / i_eff   # eq 7, T_w = 0
    return {"t_up_s": t_up, "t_down_s": t_down, "t_torque_s": t_torque, "t_lock_s": t_lock,
            "engine_speed_at_lock_rad_s": g * ww_lock, "wheel_speed_at_torque_rad_s": ww_torque,
            "wheel_speed_at_pedal_down_rad_s": ww_down, "exerted_torque_locked_nm": exerted,
            "clutch_capacity_nm": t_max, "rates": (a_e, a_w), "torque_nm": torque, "ratio": g}


def clutch_transmission(test=None) -> ValidationResult:
    """§8.2 (fig 27): the clutch and transmission alone, against the closed form of
    :func:`clutch_lock_analytic`.

    Checks and tolerances:

    * **lock instant** within 1 µs of the analytic value. The crossing of ω_e − G ω_w is located by
      bisection to 1 ns; the RK4 error of these exponentials, (a h)^5/120 per step with a = 0.05/s
      and h = 10 ms, is ~1e-18 relative, and ω_e − G ω_w crosses zero at ~50 rad/s², so the state
      error moves the crossing by far less than 1 ns. 1 µs leaves room for the inputs, which switch
      exactly on the step grid.
    * **speed at lock** and the locked speeds at 20 s and 30 s within 1e-8 relative (RK4 global
      error ~ (a h)^4 a t/120 ≪ 1e-8).
    * **ω_w = ω_t/G** at every step to 1e-12 of the plate speed (an identity of the block's outputs,
      up to rounding).
    * **stays locked** from the lock to the pedal going down: T_ex (eq 7) is 0 before 20 s and
      I_w T_e/I_eff = 2 N m after, below T_cl,max = 10 N m (value: number of unlocked samples, 0).
    * **unlocks when the pedal goes down**: T_ex = 2 N m > γ T_cl,max = 0; unlocking is decided at
      the start of the step, so the first unlocked sample is at most one step h after 30 s.
    * **after unlock** ω_e → T_e/b_e and ω_w decays, each by its own eq 3a/3b: at the end of the
      run within 1e-8 relative of the closed form.

    Deliberate difference from the report: T_cl,max = 10 N m is not in the report; it is the
    original code's value (see the scenario file).
    """
    test = _load(test, "clutch_transmission.yaml")
    ref = clutch_lock_analytic(test)
    tr = Trace(run_clutch_test(test))
    h = test.step_ns / NS
    res = ValidationResult("clutch_transmission", "Clutch and transmission subsystem", "§8.2")
    locks = tr.events("clutch_plates_match")
    t_lock = locks[0] if locks else float("nan")
    res.add(Check.at_most("lock instant error |t_lock - t_analytic|", abs(t_lock - ref["t_lock_s"]),
                          1e-6, "s"))
    # state at the lock: the first recorded sample at or after the event, propagated back exactly
    a_e, a_w = ref["rates"]
    t = tr.t_s
    i_after = next(i for i, ti in enumerate(t) if ti >= t_lock) if locks else 0
    we = tr.col("drivetrain.engine_speed_rad_s")
    wt = tr.col("drivetrain.clutch_plate_speed_rad_s")
    ww = tr.col("drivetrain.wheel_speed_rad_s")
    locked = tr.col("drivetrain.clutch_locked")
    g = ref["ratio"]
    lam = (g * g * test.engine.viscous_friction_nm_s_rad + test.wheel.viscous_friction_nm_s_rad) / (
        test.wheel.inertia_kg_m2 + g * g * test.engine.inertia_kg_m2)
    we_lock_sim = we[i_after] * math.exp(lam * (t[i_after] - t_lock))  # locked, T_e = 0: pure decay
    res.add(Check.at_most("engine speed at lock, relative error", _rel(we_lock_sim,
                          ref["engine_speed_at_lock_rad_s"]), 1e-8))
    res.add(Check.at_most("locked wheel speed at 20 s, relative error",
                          _rel(tr.at("drivetrain.wheel_speed_rad_s", ref["t_torque_s"]),
                               ref["wheel_speed_at_torque_rad_s"]), 1e-8))
    res.add(Check.at_most("locked wheel speed at 30 s, relative error",
                          _rel(tr.at("drivetrain.wheel_speed_rad_s", ref["t_down_s"]),
                               ref["wheel_speed_at_pedal_down_rad_s"]), 1e-8))
    res.add(Check.at_most("max |omega_w - omega_t/G| / max|omega_t|",
                          max(abs(a - b / g) for a, b in zip(ww, wt)) / max(abs(b) for b in wt),
                          1e-12))
    unlocked_while_up = sum(1 for ti, lk in zip(t, locked)
                            if t_lock + h <= ti <= ref["t_down_s"] and lk != 1.0)
    res.add(Check.at_most("unlocked samples between lock and pedal down", unlocked_while_up, 0))
    res.add(Check.at_most("exerted torque while locked (eq 7) minus capacity",
                          abs(ref["exerted_torque_locked_nm"]) - ref["clutch_capacity_nm"], 0.0, "N m"))
    down_ns = test.clutch_pedal.times_ns[2]
    unlock_ns = next((ti for ti, lk in zip(tr.result.times_ns, locked) if ti > down_ns and lk == 0.0),
                     None)
    t_unlock = math.inf if unlock_ns is None else unlock_ns / NS
    delay_steps = math.inf if unlock_ns is None else (unlock_ns - down_ns) / test.step_ns
    res.add(Check.at_most("unlock delay after the pedal goes down, in steps", delay_steps, 1.0))
    t_end = t[-1]
    dt = t_end - ref["t_down_s"]
    w30 = ref["wheel_speed_at_pedal_down_rad_s"]
    we_end = _decay(g * w30, ref["torque_nm"] / test.engine.viscous_friction_nm_s_rad, a_e, dt)
    ww_end = _decay(w30, 0.0, a_w, dt)
    res.add(Check.at_most(f"engine speed at {t_end:g} s after unlock, relative error",
                          _rel(we[-1], we_end), 1e-8))
    res.add(Check.at_most(f"wheel speed at {t_end:g} s after unlock, relative error",
                          _rel(ww[-1], ww_end), 1e-8))
    res.series = {"t_s": t, "engine_speed_rad_s": we, "clutch_plate_speed_rad_s": wt,
                  "wheel_speed_rad_s": ww, "clutch_locked": locked}
    res.meta = dict(ref, t_lock_sim_s=t_lock, t_unlock_sim_s=t_unlock, step_s=h)
    res.notes.append("T_cl,max = 10 N m is the original code's value; the report does not state it.")
    return res


# ---------------------------------------------------------------------------------------------
# §8.3 vehicle dynamics: closed forms of eq 10 on a flat road


def speed_from_rest(force_n, mass_kg, drag_n_s2_m2, rolling_n, t_s):
    """m v̇ = F − R − c v² from v(0) = 0 (F > R): v = V tanh(t/T), V = √((F−R)/c), T = m/√(c(F−R))."""
    net = force_n - rolling_n
    if drag_n_s2_m2 == 0.0:
        return net * t_s / mass_kg
    v_t = math.sqrt(net / drag_n_s2_m2)
    return v_t * math.tanh(t_s * math.sqrt(drag_n_s2_m2 * net) / mass_kg)


def coast_down(v0, mass_kg, drag_n_s2_m2, rolling_n, t_s):
    """m v̇ = −c v² − R from v0 > 0, and the stop time (inf if it never stops).

    R > 0, c > 0: v = √(R/c) tan(atan(v0 √(c/R)) − t √(cR)/m), stops at m atan(v0 √(c/R))/√(cR);
    R = 0: v = v0/(1 + c v0 t/m); c = 0: v = v0 − R t/m, stops at m v0/R. Zero after the stop.
    """
    c, r, m = drag_n_s2_m2, rolling_n, mass_kg
    if r == 0.0:
        return v0 / (1.0 + c * v0 * t_s / m), math.inf
    if c == 0.0:
        t_stop = m * v0 / r
        return max(0.0, v0 - r * t_s / m), t_stop
    t_stop = m * math.atan(v0 * math.sqrt(c / r)) / math.sqrt(c * r)
    if t_s >= t_stop:
        return 0.0, t_stop
    return math.sqrt(r / c) * math.tan(math.atan(v0 * math.sqrt(c / r)) - t_s * math.sqrt(c * r) / m), t_stop


def _body_constants(body):
    c = 0.5 * body.air_density_kg_m3 * body.frontal_area_m2 * body.drag_coefficient
    r = body.mass_kg * body.gravity_m_s2 * body.rolling_resistance_coefficient
    return c, r


def _release(test):
    """Force F and the time it is removed, for the 'F for 200 s then 0' tests."""
    f = test.tyre_force_n
    return f.values[0], f.times_ns[1] / NS


def _series(runs, label_fmt):
    return {label_fmt(v): {"t_s": Trace(r).t_s, "speed_m_s": r.column("body.speed_m_s")}
            for v, _, r in runs}


def vehicle_inertia(test=None) -> ValidationResult:
    """§8.3 inertia test (fig 28): 10 kN for 200 s then 0, five masses, with drag and rolling.

    With c = ½ρAC_d and R = m g C_RR, eq 10 on the flat has the closed forms of
    :func:`speed_from_rest` and :func:`coast_down`. Checks and tolerances:

    * **speed at release** (200 s) within 1e-6 relative of V tanh(200/T): RK4 at h = 20 ms on time
      constants T ≥ 7 s has a global error ~ (h/T)^4 ≪ 1e-6.
    * **terminal speed** V = √(2(F − m g C_RR)/(ρAC_d)) (eq 10 in the steady state, with rolling
      resistance): |v(200)/V − 1| ≤ 2e^(−400/T) + 1e-6, since 1 − tanh x ≤ 2e^(−2x).
    * **ordering**: terminal speed falls with mass (more rolling resistance); the initial
      acceleration (F − R)/m falls with mass; the deceleration just after release, c v²/m + R/m,
      falls with mass.
    * **coast-down** after release: the speed 100 s later, or the stop time where the car stops,
      against :func:`coast_down` from the simulated speed at release: 1e-6 relative (speed) and
      1e-4 s (stop, located by the body's witness to 1 ns).

    Deliberate difference from the report: at the stop rolling resistance holds the car at rest
    (stiction) instead of the report's sign(0) = +1 Coulomb model; in this test it only matters
    after the stop, where the report's car would chatter.
    """
    test = _load(test, "body_inertia.yaml")
    runs = run_body_test(test)
    force, t_rel = _release(test)
    h = test.step_ns / NS * test.output_decimation
    res = ValidationResult("body_inertia", "Vehicle dynamics: inertia", "§8.3")
    terminal, accel0, decel = [], [], []
    for value, body, r in runs:
        tr = Trace(r)
        c, rr = _body_constants(body)
        m = body.mass_kg
        label = f"m = {m:g} kg"
        net = force - rr
        v_t = math.sqrt(net / c)
        t_const = m / math.sqrt(c * net)
        v_rel = tr.at("body.speed_m_s", t_rel)
        res.add(Check.at_most(f"{label}: speed at release vs closed form, relative",
                              _rel(v_rel, speed_from_rest(force, m, c, rr, t_rel)), 1e-6))
        res.add(Check.at_most(f"{label}: |v(200 s)/V_terminal(eq 10) - 1|", _rel(v_rel, v_t),
                              2 * math.exp(-2 * t_rel / t_const) + 1e-6))
        terminal.append((f"{m:g} kg", v_rel))
        accel0.append((f"{m:g} kg", tr.at("body.speed_m_s", h) / h))
        decel.append((f"{m:g} kg", (v_rel - tr.at("body.speed_m_s", t_rel + h)) / h))
        later = t_rel + 100.0
        v_later, t_stop = coast_down(v_rel, m, c, rr, 100.0)
        if t_stop < tr.t_s[-1] - t_rel:
            stops = [t for t in tr.events("stop") if t > t_rel]
            sim_stop = stops[0] - t_rel if stops else math.inf
            res.add(Check.at_most(f"{label}: stop time after release vs closed form",
                                  abs(sim_stop - t_stop), 1e-4, "s"))
        else:
            res.add(Check.at_most(f"{label}: speed 100 s after release vs closed form, relative",
                                  _rel(tr.at("body.speed_m_s", later), v_later), 1e-6))
    res.add(Check.ordered("terminal speed falls with mass", terminal, decreasing=True, unit="m/s"))
    res.add(Check.ordered("initial acceleration falls with mass", accel0, decreasing=True, unit="m/s^2"))
    res.add(Check.ordered("deceleration at release falls with mass", decel, decreasing=True,
                          unit="m/s^2"))
    res.series = _series(runs, lambda v: f"m = {v:g} kg")
    res.meta = {"release_s": t_rel}
    res.notes.append("Rolling resistance has stiction at rest (the report's sign(0) = +1 made a "
                     "stopped car chatter).")
    return res


def vehicle_aero(test=None) -> ValidationResult:
    """§8.3 aerodynamic test (fig 29): 10 kN for 200 s then 0, no rolling resistance, five ρAC_d.

    Checks and tolerances (c = ½ρAC_d, T = m/√(cF) the time constant, Δ the recorded step):

    * **terminal speed** against eq 24, V = √(2F/(ρAC_d)): |v(200)/V − 1| ≤ 2e^(−400/T) + 1e-6.
    * **same acceleration at rest**, F/m for every drag level: v(Δ)/Δ = (V/Δ) tanh(Δ/T), whose
      relative deficit is below (Δ/T)²/3; limit (Δ/T)²/3 + 1e-9.
    * **deceleration at release equals F/m**: −Δv/Δ over the first recorded step after release;
      drag c v(200)² is F tanh²(200/T) and falls by the relative Δ/T over the step, so
      |decel·m/F − 1| ≤ Δ/T + 4e^(−400/T).
    * **speed 200 s after release** against the closed form v0/(1 + c v0 t/m), 1e-6 relative.
    """
    test = _load(test, "body_aero.yaml")
    runs = run_body_test(test)
    force, t_rel = _release(test)
    d = test.step_ns / NS * test.output_decimation
    res = ValidationResult("body_aero", "Vehicle dynamics: aerodynamic drag", "§8.3")
    terminal = {}
    for value, body, r in runs:
        tr = Trace(r)
        c, rr = _body_constants(body)
        m = body.mass_kg
        k = 2 * c
        label = f"rho A C_d = {k:g} kg/m"
        v_24 = math.sqrt(2 * force / k)
        t_const = m / math.sqrt(c * force)
        v_rel = tr.at("body.speed_m_s", t_rel)
        terminal[k] = v_24
        res.add(Check.at_most(f"{label}: |v(200 s)/V(eq 24) - 1|", _rel(v_rel, v_24),
                              2 * math.exp(-2 * t_rel / t_const) + 1e-6))
        a0 = tr.at("body.speed_m_s", d) / d
        res.add(Check.at_most(f"{label}: |a(0) m/F - 1|", _rel(a0, force / m),
                              (d / t_const) ** 2 / 3 + 1e-9))
        decel = (v_rel - tr.at("body.speed_m_s", t_rel + d)) / d
        res.add(Check.at_most(f"{label}: |deceleration at release m/F - 1|", _rel(decel, force / m),
                              d / t_const + 4 * math.exp(-2 * t_rel / t_const)))
        t_end = tr.t_s[-1]
        v_end, _ = coast_down(v_rel, m, c, rr, t_end - t_rel)
        res.add(Check.at_most(f"{label}: speed at {t_end:g} s vs closed form, relative",
                              _rel(tr.at("body.speed_m_s", t_end), v_end), 1e-6))
    res.series = _series(runs, lambda v: f"rho A C_d = {v:g} kg/m")
    res.meta = {"terminal_speeds_m_s": terminal, "release_s": t_rel}
    res.notes.append("rho = C_d = 1 so that the swept frontal area is the product rho A C_d.")
    return res


def vehicle_rolling(test=None) -> ValidationResult:
    """§8.3 rolling-resistance test (fig 30): from 40 m/s, no force, no drag, g = 10 m/s².

    Checks and tolerances (the right-hand side is constant, −C_RR g, so RK4 is exact up to
    rounding):

    * **constant deceleration C_RR g**: the mean deceleration over the first half of the stopping
      time, and over the last quarter, each within 1e-9 relative of C_RR g.
    * **stop time** 40/(C_RR g) within 1 µs (the stop is located by the body's witness to 1 ns).
    * **stopping distance** v0²/(2 C_RR g), 1e-9 relative.
    * **no reversing**: the lowest speed of the run is ≥ 0, and the largest |speed| after the stop
      is 0 exactly (stiction holds the car).

    Deliberate difference from the report: rolling resistance is Coulomb friction *with stiction*;
    the report's sign(0) = +1 would have the stopped car chatter about zero.
    """
    test = _load(test, "body_rolling.yaml")
    runs = run_body_test(test)
    res = ValidationResult("body_rolling", "Vehicle dynamics: rolling resistance", "§8.3")
    decels = []
    for value, body, r in runs:
        tr = Trace(r)
        v0 = body.initial_speed_m_s
        a = body.rolling_resistance_coefficient * body.gravity_m_s2
        label = f"C_RR = {body.rolling_resistance_coefficient:g}"
        t_stop = v0 / a
        v = tr.col("body.speed_m_s")
        x = tr.col("body.position_m")
        t = tr.t_s
        half = max(i for i, ti in enumerate(t) if ti <= 0.5 * t_stop)
        q3 = max(i for i, ti in enumerate(t) if ti <= 0.75 * t_stop)
        q4 = max(i for i, ti in enumerate(t) if ti < t_stop)
        d1 = (v[0] - v[half]) / t[half]
        d2 = (v[q3] - v[q4]) / (t[q4] - t[q3])
        res.add(Check.at_most(f"{label}: deceleration, first half vs C_RR g, relative", _rel(d1, a), 1e-9))
        res.add(Check.at_most(f"{label}: deceleration, last quarter vs C_RR g, relative", _rel(d2, a), 1e-9))
        decels.append((label, d1))
        stops = tr.events("stop")
        res.add(Check.at_most(f"{label}: stop time vs 40/(C_RR g)",
                              abs((stops[0] if stops else math.inf) - t_stop), 1e-6, "s"))
        res.add(Check.at_most(f"{label}: stopping distance vs v0^2/(2 C_RR g), relative",
                              _rel(x[-1], v0 * v0 / (2 * a)), 1e-9))
        res.add(Check.at_least(f"{label}: lowest speed", min(v), 0.0, "m/s"))
        res.add(Check.at_most(f"{label}: max |speed| after the stop",
                              max(abs(vi) for ti, vi in zip(t, v) if ti > t_stop), 0.0, "m/s"))
    res.add(Check.ordered("deceleration doubles with C_RR (increasing)", decels, decreasing=False,
                          unit="m/s^2"))
    res.series = _series(runs, lambda v: f"C_RR = {v:g}")
    res.notes.append("Rolling resistance with stiction: the stopped car stays at rest.")
    return res


def vehicle_gravity(test=None) -> ValidationResult:
    """§8.3 gravity test (fig 31): θ = −0.1 rad for 20 s, 0 for 20 s, +0.1 rad after; from 80 s
    a tyre force m g sin 0.1 balances gravity. No drag, no rolling resistance, g = 10 m/s².

    With a = g sin 0.1, the closed form is v = a t (0–20 s), a·20 (20–40 s), a(60 − t) (40–80 s),
    −20 a after 80 s; x(60) = 800 a. The right-hand side is piecewise constant and the gradient
    switches on the step grid, so RK4 is exact up to rounding: speed and position checks use
    1e-9 relative, "no acceleration" uses |Δv| ≤ 1e-9·20a, and the located stop (the body's
    witness, 1 ns) must be within 1 µs of 60 s.
    """
    test = _load(test, "body_gravity.yaml")
    ((_, body, r),) = run_body_test(test)
    tr = Trace(r)
    theta = test.gradient_rad.values[2]
    a = body.gravity_m_s2 * math.sin(theta)
    v = lambda t: tr.at("body.speed_m_s", t)  # noqa: E731
    res = ValidationResult("body_gravity", "Vehicle dynamics: gravity", "§8.3")
    v20 = 20.0 * a
    res.add(Check.at_most("speed at 20 s vs 20 g sin(0.1), relative", _rel(v(20.0), v20), 1e-9))
    res.add(Check.at_most("|v(40 s) - v(20 s)| on the level", abs(v(40.0) - v(20.0)), 1e-9 * v20, "m/s"))
    stops = tr.events("stop")
    res.add(Check.at_most("stop instant vs 60 s", abs((stops[0] if stops else math.inf) - 60.0), 1e-6, "s"))
    res.add(Check.at_most("|speed at 60 s|", abs(v(60.0)), 1e-9 * v20, "m/s"))
    res.add(Check.at_most("position at 60 s vs 800 g sin(0.1), relative",
                          _rel(tr.at("body.position_m", 60.0), 800.0 * a), 1e-9))
    res.add(Check.at_most("speed at 80 s vs -20 g sin(0.1), relative", _rel(v(80.0), -v20), 1e-9))
    t_end = tr.t_s[-1]
    res.add(Check.at_most(f"|v({t_end:g} s) - v(80 s)| under the balancing force",
                          abs(v(t_end) - v(80.0)), 1e-9 * v20, "m/s"))
    res.series = {"run": {"t_s": tr.t_s, "speed_m_s": r.column("body.speed_m_s"),
                          "gradient_rad": r.column("body_inputs.gradient_rad"),
                          "tyre_force_n": r.column("body_inputs.tyre_force_n")}}
    return res
