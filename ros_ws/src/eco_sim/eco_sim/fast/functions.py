"""The blocks' equations as numba functions on floats: what the generated kernel calls.

Two kinds:

* **the models' own functions**, compiled from their very code (:func:`_jit`): eq 8
  (``magic_formula``), eq 9 (``slip_ratio_steady``), the transient tyre's exact updates
  (``relaxed_slip_ratio``, ``filtered_damping_force_n``, ``low_speed_damping_n_s_m``), eq 7
  (``exerted_torque_nm``), the brake, the accessory load, the controller's eq 12 and fig 13 pieces.
  A change to one of them in :mod:`eco_sim.models` is a change to the kernel too;
* **the block methods' control flow** (modes, witnesses, handlers), written here once more on flat
  floats: parameters in one ``float64`` array ``P`` from the block's offset ``b`` (the layouts are
  :mod:`eco_sim.fast.layouts`), modes as tuples of floats. Each follows its method statement by
  statement, in the same order of operations, so that the results are the same bits;
  ``tests/fast`` checks every shipped scenario against the Python path.

Nothing here runs at import but numba's decoration; compilation happens at the first call (or is
read from numba's on-disk cache).
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit

from eco_sim.models import accessory as _accessory
from eco_sim.models import brake as _brake
from eco_sim.models import clutch_transmission as _ct
from eco_sim.models import controller as _ctl
from eco_sim.models import tyre as _tyre

JIT = dict(cache=True, nogil=True, error_model="python", inline="always")
"""Small functions: written into their callers (numba IR inlining), as the Python step inlines."""
CALLED = dict(cache=True, nogil=True, error_model="python")
"""Large or rare ones (mode updates, handlers, the shift advice): called."""


def _jit(func, **deps):
    """``func`` compiled as it is written in its model module, its calls to other module
    functions bound to their compiled versions (``deps``)."""
    if deps:
        g = dict(func.__globals__)
        g.update(deps)
        func = types.FunctionType(func.__code__, g, func.__name__, func.__defaults__,
                                  func.__closure__)
    return njit(**JIT)(func)


# -- the models' own functions ------------------------------------------------------------------
magic_formula = _jit(_tyre.magic_formula)
slip_ratio_steady = _jit(_tyre.slip_ratio_steady)
relaxed_slip_ratio = _jit(_tyre.relaxed_slip_ratio)
filtered_damping_force_n = _jit(_tyre.filtered_damping_force_n)
low_speed_damping_n_s_m = _jit(_tyre.low_speed_damping_n_s_m)
sign = _jit(_ct.sign)
exerted_torque_eq7 = _jit(_ct.exerted_torque_nm)
brake_torque_capacity_nm = _jit(_brake.brake_torque_capacity_nm)
accessory_torque_nm = _jit(_accessory.accessory_torque_nm)
clamp01 = _jit(_ctl.clamp01)
launch_clutch = _jit(_ctl.launch_clutch, clamp01=clamp01)
linear_blend = _jit(_ctl.linear_blend)

RESTART_FUEL_WINDOW_NS = 1_000_000_000.0
UPDATE_PERIOD_NS = 100_000_000.0


@njit(**JIT)
def time_ns(t_s):
    """round(t_s · 1e9) as a float (exact: |t| < 2**53 ns)."""
    return np.rint(t_s * 1e9)


@njit(**JIT)
def bisect_right(P, start, n, v):
    """``bisect.bisect_right`` over ``P[start:start+n]``."""
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if v < P[start + mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


# -- schedules (eco_sim.config.scenario.schedule_value): [n, linear, times_ns..., values...] ------
@njit(**CALLED)
def schedule_value(P, s, t_ns):
    n = int(P[s])
    i = bisect_right(P, s + 2, n, t_ns) - 1
    if i < 0:
        return P[s + 2 + n]
    if i >= n - 1 or P[s + 1] == 0.0:
        return P[s + 2 + n + i]
    t0 = P[s + 2 + i]
    v0 = P[s + 2 + n + i]
    return v0 + (P[s + 2 + n + i + 1] - v0) * ((t_ns - t0) / (P[s + 2 + i + 1] - t0))


@njit(**JIT)
def pedals_at(P, b, t_ns, gear):
    """_Pedals.at: P[b] throttle offset, P[b+1] brake offset, P[b+2] clutch offset (−1: none)."""
    thr = schedule_value(P, int(P[b]), t_ns)
    brk = schedule_value(P, int(P[b + 1]), t_ns)
    c = int(P[b + 2])
    if c < 0:
        return (thr, brk, gear, 0.0, 0.0)
    return (thr, brk, gear, 1.0, schedule_value(P, c, t_ns))


# -- driver blocks ------------------------------------------------------------------------------
@njit(**JIT)
def scheduled_driver_output(P, b, t_s):
    """ScheduledDriverBlock.output: P[b..b+2] pedals, P[b+3] gear schedule (−1: none),
    P[b+4] initial gear."""
    t = time_ns(t_s)
    g = int(P[b + 3])
    gear = P[b + 4] if g < 0 else schedule_value(P, g, t)
    return pedals_at(P, b, t, gear)


@njit(**JIT)
def shift_gear(P, b, gear, w):
    """eco_sim.config.scenario.shift_gear: P[b+4] min_gear, +5 high, +6 up_rad_s, +7 down_rad_s."""
    if gear == 0.0:
        return P[b + 4]
    if w >= P[b + 6] and gear < P[b + 5]:
        return gear + 1.0
    if w <= P[b + 7] and gear > P[b + 4]:
        return gear - 1.0
    return gear


@njit(**JIT)
def shifting_driver_mode_u(P, b, t_s, u, m):
    """ShiftingDriverBlock.update_mode: m = (gear, last_ns); P[b+3] hold_ns; u = (ω_e,)."""
    w = u[0]
    gear, last_ns = m
    t = time_ns(t_s)
    if t - last_ns < P[b + 3]:
        return m
    new = shift_gear(P, b, gear, w)
    if new != gear:
        return (new, t)
    return m


@njit(**JIT)
def shifting_driver_output(P, b, t_s, m):
    return pedals_at(P, b, time_ns(t_s), m[0])


# -- vehicle controller (VehicleControllerBlock); P: α_min, γ0, ω_thr, τ_trig -------------------
@njit(**JIT)
def clutch_command(throttle_demand, gear, plate, P, b):
    if gear == 0.0:
        return 0.0
    if throttle_demand > P[b]:
        return launch_clutch(plate, P[b + 1], P[b + 2])
    return 1.0 if plate >= P[b + 2] else 0.0


@njit(**JIT)
def trigger_output(t_s, has_change, last_change_s, duration_s):
    if has_change == 0.0:
        return 0.0
    left = 1.0 - (t_s - last_change_s) / duration_s
    return 0.0 if left <= 0.0 else (1.0 if left >= 1.0 else left)


@njit(**JIT)
def controller_mode(P, b, t_s, u, m):
    """m = (last gear, has change, time of last change)."""
    gear = float(round(u[1]))
    if gear != m[0]:
        return (gear, 1.0, t_s)
    return m


@njit(**JIT)
def controller_output(P, b, t_s, u, m):
    gear = float(round(u[1]))
    has, last_change = m[1], m[2]
    if gear != m[0]:
        has, last_change = 1.0, t_s
    lam = trigger_output(t_s, has, last_change, P[b + 3])
    throttle = clamp01(u[0])
    if u[3] > 0.5:
        clutch = clamp01(u[4])
    elif u[5] < 0.5:
        clutch = 0.0
    else:
        clutch = clutch_command(throttle, gear, u[2], P, b)
    if lam == 0.0:
        return (throttle, clutch, lam)
    return (linear_blend(throttle, 0.0, lam), linear_blend(clutch, 0.0, lam), lam)


# -- engine control unit (EngineControlBlock) ----------------------------------------------------
# P: inert, cutoff, cut, resume, idle_control, stall, stop_start, start, crank_max_ns, restart_kg_s
STALLED, RUNNING, STOPPED, CRANKING = 0.0, 1.0, 2.0, 3.0


@njit(**JIT)
def ecu_output(P, b, t_s, m):
    if P[b] != 0.0:
        return (RUNNING, 1.0, 0.0, 0.0)
    state = m[0]
    extra = 0.0
    if state == RUNNING and time_ns(t_s) - m[2] < RESTART_FUEL_WINDOW_NS:
        extra = P[b + 9]
    return (state, 1.0 if state == RUNNING else 0.0, 1.0 if m[1] != 0.0 else 0.0, extra)


@njit(**JIT)
def ecu_mode(P, b, t_s, u, m):
    """m = (state, fuel_cut, since_ns)."""
    if P[b] != 0.0:
        return m
    state, cut, since = m
    w = u[0]
    closed_clutch = u[2] != 0.0 and u[3] >= 0.5
    if state == RUNNING:
        if P[b + 4] != 0.0 and w < P[b + 5] and closed_clutch:
            return (STALLED, 0.0, since)
        if (P[b + 6] != 0.0 and abs(u[5]) < 0.01 and u[4] > 0.05
                and u[1] <= 0.0 and not (u[6] > 0.5 and u[7] < 0.5)):
            return (STOPPED, 0.0, since)
        if P[b + 1] != 0.0:
            closed = u[1] <= 0.0
            if cut != 0.0:
                if not closed or not closed_clutch or w < P[b + 3]:
                    return (RUNNING, 0.0, since)
            elif closed and closed_clutch and w > P[b + 2]:
                return (RUNNING, 1.0, since)
        return m
    t = time_ns(t_s)
    if state == STOPPED:
        if u[4] <= 0.05 or u[1] > 0.0 or (u[6] > 0.5 and u[7] < 0.5):
            return (CRANKING, 0.0, t)
        return m
    if state == STALLED:
        if u[8] > 0.5:
            return (CRANKING, 0.0, t)
        return m
    if w >= P[b + 7]:
        return (RUNNING, 0.0, t)
    if t - since >= P[b + 8]:
        return (STALLED, 0.0, since)
    return m


# -- engine map (eco_sim.models.engine_map): [axis speed (4 + n), axis throttle (4 + n), tables] --
# axis: n, even, inv_step, values... ; then torque[j][i], fuel[j][i] row-major (throttle, speed)
@njit(**JIT)
def axis_locate(P, a, v):
    n = int(P[a])
    first = P[a + 3]
    last = P[a + 3 + n - 1]
    if v <= first:
        return 0, 0.0
    if v >= last:
        return n - 2, 1.0
    if P[a + 1] != 0.0:
        i = int((v - first) * P[a + 2])
        if i > n - 2:
            i = n - 2
    else:
        i = bisect_right(P, a + 3, n, v) - 1
    lo = P[a + 3 + i]
    return i, (v - lo) / (P[a + 3 + i + 1] - lo)


@njit(**JIT)
def map_lookup(P, e, w, alpha):
    """EngineMap.lookup at offset e: (torque N m, fuel g/s)."""
    ns = int(P[e])
    a_t = e + 3 + ns
    nt = int(P[a_t])
    tab = a_t + 3 + nt
    i, fs = axis_locate(P, e, w)
    j, ft = axis_locate(P, a_t, alpha)
    t0 = tab + j * ns
    t1 = tab + (j + 1) * ns
    f0 = t0 + nt * ns
    f1 = t1 + nt * ns
    gs = 1.0 - fs
    gt = 1.0 - ft
    torque = gt * (gs * P[t0 + i] + fs * P[t0 + i + 1]) + ft * (gs * P[t1 + i] + fs * P[t1 + i + 1])
    fuel = gt * (gs * P[f0 + i] + fs * P[f0 + i + 1]) + ft * (gs * P[f1 + i] + fs * P[f1 + i + 1])
    return torque, fuel


# -- engine (EngineBlock) -----------------------------------------------------------------------
# P: featured, brake_map, idle_control, idle, inv_idle, gain, idle_max, (unused), fade, starter,
#    idle_ff, then the map
@njit(**JIT)
def engine_motoring_torque(P, b, w):
    if P[b + 1] == 0.0:
        return 0.0
    t = map_lookup(P, b + 11, w, 0.0)[0]
    if w < P[b + 8]:
        return t * (w / P[b + 8] if w > 0.0 else 0.0)
    return t


@njit(**JIT)
def engine_output(P, b, u):
    if P[b] == 0.0:
        torque, fuel_g_s = map_lookup(P, b + 11, u[0], u[1])
        return (torque, fuel_g_s / 1000.0, u[1], 0.0)
    w, pedal, state = u[0], u[1], u[2]
    if state == RUNNING:
        if u[3] > 0.5:
            return (engine_motoring_torque(P, b, w), 0.0, 0.0, 0.0)
        alpha = pedal
        isc = 0.0
        if P[b + 2] != 0.0:
            ff = P[b + 10]
            a = ff + P[b + 5] * (P[b + 3] - w) * P[b + 4]
            if w < P[b + 3]:
                if a > ff + P[b + 6]:
                    a = ff + P[b + 6]
                if pedal > ff:
                    a += pedal - ff
                if a > 1.0:
                    a = 1.0
            elif a < 0.0:
                a = 0.0
            if a > alpha:
                alpha = a
                isc = 1.0
        torque, fuel_g_s = map_lookup(P, b + 11, w, alpha)
        return (torque, fuel_g_s / 1000.0 + u[4], alpha, isc)
    if state == CRANKING:
        return (P[b + 9] + engine_motoring_torque(P, b, w), 0.0, 0.0, 0.0)
    return (engine_motoring_torque(P, b, w), 0.0, 0.0, 0.0)


# -- shift indicator (ShiftIndicatorBlock, recommend_gear) ---------------------------------------
# P: shift_min, shift_max, indicated, b_e, has_acc, P_acc, ω_acc, n, ratios..., then the map
@njit(**JIT)
def _acc_of(P, b, w):
    return accessory_torque_nm(w, P[b + 5], P[b + 6])


@njit(**CALLED)
def recommend_gear(P, b, wheel_speed, power_w):
    if abs(wheel_speed) < 0.5:
        return 1.0
    lo, hi = P[b], P[b + 1]
    n = int(P[b + 7])
    r = b + 8
    e = r + n
    w_w = abs(wheel_speed)
    first_in, last_in = -1, -1
    for g in range(1, n + 1):
        s = P[r + g - 1] * w_w
        if lo <= s <= hi:
            if first_in < 0:
                first_in = g
            last_in = g
    if first_in < 0:
        best_g, best_k = 1, 0.0
        for g in range(1, n + 1):
            s = P[r + g - 1] * w_w
            k = (lo - s) if s < lo else (s - hi)
            if g == 1 or k < best_k:
                best_g, best_k = g, k
        return float(best_g)
    if power_w <= 0.0:
        return float(last_in)
    best = -1
    best_fuel = 0.0
    for g in range(1, n + 1):
        w = P[r + g - 1] * w_w
        if not (lo <= w <= hi):
            continue
        need = power_w / w
        if P[b + 4] != 0.0:
            need += _acc_of(P, b, w)
        if P[b + 2] != 0.0:
            need += P[b + 3] * w
        if map_lookup(P, e, w, 1.0)[0] < need:
            continue
        a_lo, a_hi = 0.0, 1.0
        if map_lookup(P, e, w, 0.0)[0] >= need:
            a_hi = 0.0
        else:
            for _ in range(20):
                mid = 0.5 * (a_lo + a_hi)
                if map_lookup(P, e, w, mid)[0] < need:
                    a_lo = mid
                else:
                    a_hi = mid
        fuel = map_lookup(P, e, w, a_hi)[1]
        if best < 0 or fuel <= best_fuel:
            best, best_fuel = g, fuel
    return float(best) if best >= 0 else float(first_in)


@njit(**CALLED)
def shift_indicator_mode(P, b, t_s, u, m):
    t = time_ns(t_s)
    if t - m[1] < UPDATE_PERIOD_NS:
        return m
    power = u[2] * u[1] if u[3] != 0.0 else 0.0
    return (recommend_gear(P, b, u[0], power), t)


@njit(**JIT)
def shift_indicator_output(P, b, m):
    return (m[0],)


# -- clutch and transmission (ClutchTransmissionBlock) -------------------------------------------
# P: i_e, b_e, i_w, b_w, peak, max_gear, ratios (N+1), inv_i_eff (N+1), locked damping (N+1)
# mode m = (locked, gear, held, slip_sign, wheel_sign) as floats
@njit(**JIT)
def dt_ratio(P, b, gear):
    return P[b + 6 + int(gear)]


@njit(**JIT)
def dt_capacity(P, b, u):
    g = u[2]
    return (0.0 if g <= 0.0 else (1.0 if g >= 1.0 else g)) * P[b + 4]


@njit(**JIT)
def dt_required_brake(P, b, x, u, locked, gear, slip_sign):
    if gear == 0.0:
        return -u[1]
    g = dt_ratio(P, b, gear)
    if locked != 0.0:
        return g * u[0] - u[1]
    return g * (slip_sign * dt_capacity(P, b, u)) - u[1]


@njit(**JIT)
def dt_exerted(P, b, x, u, gear, held, wheel_sign):
    if held != 0.0:
        return u[0]
    g = dt_ratio(P, b, gear)
    return exerted_torque_eq7(x[0], u[0], u[1] + wheel_sign * u[4], g, P[b], P[b + 1], P[b + 2],
                              P[b + 3])


@njit(**JIT)
def dt_derivatives(P, b, t_s, x, u, m):
    locked, gear, held, slip_sign, wheel_sign = m
    g = dt_ratio(P, b, gear)
    w_e, w_w = x
    t_e = u[0]
    load = u[1] + wheel_sign * u[4]
    n1 = int(P[b + 5]) + 1
    if locked != 0.0:
        if held != 0.0:
            return (0.0, 0.0)
        gi = int(gear)
        a_w = (g * t_e - P[b + 6 + 2 * n1 + gi] * w_w - load) * P[b + 6 + n1 + gi]
        return (g * a_w, a_w)
    t_cl = slip_sign * dt_capacity(P, b, u) if gear != 0.0 else 0.0
    a_e = (t_e - P[b + 1] * w_e - t_cl) / P[b]
    if held != 0.0:
        return (a_e, 0.0)
    return (a_e, (g * t_cl - P[b + 3] * w_w - load) / P[b + 2])


@njit(**JIT)
def dt_output(P, b, t_s, x, m):
    g = dt_ratio(P, b, m[1])
    return (x[0], g * x[1], x[1], 1.0 if m[0] != 0.0 else 0.0, g)


@njit(**JIT)
def dt_slip_direction(P, b, x, u, gear, held, wheel_sign):
    d = x[0] - dt_ratio(P, b, gear) * x[1]
    if d != 0.0:
        return sign(d)
    return sign(dt_exerted(P, b, x, u, gear, held, wheel_sign))


@njit(**JIT)
def dt_mode(P, b, t_s, x, u, m):
    locked, gear, held, slip_sign, wheel_sign = m
    gi = float(round(u[3]))
    mg = P[b + 5]
    new_gear = 0.0 if gi < 0.0 else (mg if gi > mg else gi)
    if new_gear != gear:
        gear = new_gear
        locked = 0.0
    capacity = dt_capacity(P, b, u)
    if held == 0.0 and x[1] != 0.0:
        wheel_sign = sign(x[1])
    if locked != 0.0:
        if abs(dt_exerted(P, b, x, u, gear, held, wheel_sign)) > capacity:
            locked = 0.0
    elif gear != 0.0 and x[0] == dt_ratio(P, b, gear) * x[1]:
        if abs(dt_exerted(P, b, x, u, gear, held, wheel_sign)) <= capacity:
            locked = 1.0
    if locked != 0.0 or gear == 0.0:
        slip_sign = 0.0
    else:
        slip_sign = dt_slip_direction(P, b, x, u, gear, held, wheel_sign)
    brake_capacity = u[4]
    if held != 0.0:
        if abs(dt_required_brake(P, b, x, u, locked, gear, slip_sign)) > brake_capacity:
            held = 0.0
            wheel_sign = sign(dt_required_brake(P, b, x, u, locked, gear, slip_sign))
    elif x[1] == 0.0:
        t_req = dt_required_brake(P, b, x, u, locked, gear, slip_sign)
        if brake_capacity > 0.0 and abs(t_req) <= brake_capacity:
            held = 1.0
        else:
            wheel_sign = sign(t_req)
    if held != 0.0:
        wheel_sign = 0.0
    if locked != 0.0 and held != 0.0:
        x = (0.0, 0.0)
    elif locked != 0.0:
        x = (dt_ratio(P, b, gear) * x[1], x[1])
    return (locked, gear, held, slip_sign, wheel_sign), x


@njit(**JIT)
def dt_witness(P, b, j, t_s, x, u, m):
    if j == 0:
        return m[3] * (x[0] - dt_ratio(P, b, m[1]) * x[1])
    return m[4] * x[1]


@njit(**JIT)
def dt_active(P, b, j, m):
    if j == 0:
        return m[0] == 0.0 and m[1] != 0.0 and m[3] != 0.0
    return m[2] == 0.0 and m[4] != 0.0


@njit(**CALLED)
def dt_handler(P, b, j, t_s, x, u, m):
    locked, gear, held, slip_sign, wheel_sign = m
    if j == 0:
        x = (dt_ratio(P, b, gear) * x[1], x[1])
        t_ex = dt_exerted(P, b, x, u, gear, held, wheel_sign)
        if abs(t_ex) <= dt_capacity(P, b, u):
            if held != 0.0:
                x = (0.0, 0.0)
            return (1.0, gear, held, 0.0, wheel_sign), x
        return (0.0, gear, held, sign(t_ex), wheel_sign), x
    x = (0.0 if locked != 0.0 else x[0], 0.0)
    t_req = dt_required_brake(P, b, x, u, locked, gear, slip_sign)
    capacity = u[4]
    if capacity > 0.0 and abs(t_req) <= capacity:
        return (locked, gear, 1.0, slip_sign, 0.0), x
    return (locked, gear, 0.0, slip_sign, sign(t_req)), x


# -- transient tyre (TransientSlipTyreBlock); mode m = (k, F_d, has_time, time_s) ----------------
# P: r, sigma, tau, c_low, v_low, c_rest, F_z, B, C, D, E, force limit, has body, m g, m g C_RR
@njit(**JIT)
def inverse_magic_formula(force_n, normal_force_n, b, c, d, e):
    """eco_sim.models.tyre.inverse_magic_formula for |F| < F_z D (the caller checks it)."""
    y = force_n / (normal_force_n * d)
    w = math.tan(math.asin(abs(y)) / c)
    z = 0.0 if e >= 0.0 else w
    for _ in range(100):
        step = ((1.0 - e) * z + e * math.atan(z) - w) / ((1.0 - e) + e / (1.0 + z * z))
        z -= step
        if abs(step) <= 1e-15 * z:
            break
    return math.copysign(z / b, y)


@njit(**CALLED)
def tyre_static_hold(P, b, k, f_d, gradient):
    fz = P[b + 6]
    f = magic_formula(k, fz, P[b + 7], P[b + 8], P[b + 9], P[b + 10]) + f_d
    grav = P[b + 13] * math.sin(gradient)
    if abs(f - grav) <= P[b + 14] or abs(grav) >= P[b + 11]:
        return k, f_d
    return inverse_magic_formula(grav, fz, P[b + 7], P[b + 8], P[b + 9], P[b + 10]), 0.0


@njit(**JIT)
def tyre_advanced(P, b, t_s, u, m):
    if m[2] == 0.0:
        return m[0], m[1]
    dt = t_s - m[3]
    omega = u[0]
    v = u[1]
    slip_speed = P[b] * omega - v
    k = relaxed_slip_ratio(m[0], slip_speed, v, P[b + 1], dt)
    if omega == 0.0:
        c = P[b + 5]
    else:
        c = low_speed_damping_n_s_m(v, P[b + 3], P[b + 4])
    f_d = filtered_damping_force_n(m[1], c * slip_speed, P[b + 2], dt)
    if omega == 0.0 and v == 0.0 and P[b + 12] != 0.0:
        return tyre_static_hold(P, b, k, f_d, u[2])
    return k, f_d


@njit(**JIT)
def tyre_mode(P, b, t_s, u, m):
    k, f_d = tyre_advanced(P, b, t_s, u, m)
    return (k, f_d, 1.0, t_s)


@njit(**JIT)
def tyre_output(P, b, t_s, u, m):
    k, f_d = tyre_advanced(P, b, t_s, u, m)
    f = magic_formula(k, P[b + 6], P[b + 7], P[b + 8], P[b + 9], P[b + 10]) + f_d
    lim = P[b + 11]
    f = lim if f > lim else (-lim if f < -lim else f)
    return (f, P[b] * f, k)


@njit(**JIT)
def tyre_output_fd(P, b, t_s, u, m):
    """tyre_output and the advanced F_d: the mode the next step start stores is then
    (k, F_d, 1, t) of these very values (its update at t with the same inputs and mode)."""
    k, f_d = tyre_advanced(P, b, t_s, u, m)
    f = magic_formula(k, P[b + 6], P[b + 7], P[b + 8], P[b + 9], P[b + 10]) + f_d
    lim = P[b + 11]
    f = lim if f > lim else (-lim if f < -lim else f)
    return (f, P[b] * f, k, f_d)


# P: r, threshold, F_z, B, C, D, E
@njit(**JIT)
def steady_tyre_output(P, b, u):
    k = slip_ratio_steady(u[0], u[1], P[b], P[b + 1])
    f = magic_formula(k, P[b + 2], P[b + 3], P[b + 4], P[b + 5], P[b + 6])
    return (f, P[b] * f, k)


# -- vehicle body (VehicleDynamicsBlock); mode m = (direction,); P: mg, rolling_n, aero, inv_mass --
@njit(**JIT)
def body_derivatives(P, b, t_s, x, u, m):
    mode = m[0]
    if mode == 0.0:
        return (0.0, 0.0)
    v = x[1]
    f = u[0] - P[b] * math.sin(u[1]) - P[b + 2] * v * abs(v) - mode * P[b + 1]
    return (v, f * P[b + 3])


@njit(**JIT)
def body_output(P, b, x):
    return x


@njit(**JIT)
def body_start_mode(P, b, u):
    f = u[0] - P[b] * math.sin(u[1])
    if abs(f) <= P[b + 1]:
        return 0.0
    return 1.0 if f > 0.0 else -1.0


@njit(**JIT)
def body_mode(P, b, t_s, x, u, m):
    if m[0] == 0.0:
        return (body_start_mode(P, b, u),), (x[0], 0.0)
    return m, x


@njit(**JIT)
def body_witness(P, b, j, t_s, x, u, m):
    return m[0] * x[1]


@njit(**JIT)
def body_active(P, b, j, m):
    return m[0] != 0.0


@njit(**JIT)
def body_handler(P, b, j, t_s, x, u, m):
    if u[0] * m[0] < 0.0:
        return (0.0,), (x[0], 0.0)
    return (body_start_mode(P, b, u),), (x[0], 0.0)


# -- fuel integrator; P: 1/density ---------------------------------------------------------------
@njit(**JIT)
def fuel_derivatives(P, b, t_s, x, u, m):
    return (u[0],)


@njit(**JIT)
def fuel_output(P, b, t_s, x, m):
    return (x[0], x[0] * P[b])


# -- road (Road.gradient_and_point); P: n segments, starts (n), lengths (n), gradients (n),
#    vertices 3 (n + 1) ------------------------------------------------------------------------
@njit(**JIT)
def road_output(P, b, u):
    s = u[0]
    n = int(P[b])
    i = bisect_right(P, b + 1, n, s) - 1
    if i < 0:
        i = 0
    f = (s - P[b + 1 + i]) / P[b + 1 + n + i]
    v = b + 1 + 3 * n + 3 * i
    x0, y0, z0 = P[v], P[v + 1], P[v + 2]
    x1, y1, z1 = P[v + 3], P[v + 4], P[v + 5]
    return (P[b + 1 + 2 * n + i], x0 + f * (x1 - x0), y0 + f * (y1 - y0), z0 + f * (z1 - z0))


# -- small function blocks -----------------------------------------------------------------------
@njit(**JIT)
def brake_output(P, b, u):
    return (brake_torque_capacity_nm(u[0], P[b]),)


@njit(**JIT)
def accessory_output(P, b, u):
    if u[2] > 0.5:
        return (u[0] - accessory_torque_nm(u[1], P[b], P[b + 1]),)
    return (u[0] - 0.0,)


@njit(**JIT)
def key_output(P, b, u):
    return (u[0],)


@njit(**JIT)
def crosses(g0, g1, direction):
    """eco_sim.framework.simulator._crosses: direction 1 falling, 2 rising, 3 both."""
    if direction == 2:
        return g0 < 0.0 <= g1
    if direction == 1:
        return g0 > 0.0 >= g1
    return (g0 < 0.0 <= g1) or (g0 > 0.0 >= g1)
