"""The cycle follower (:class:`eco_driver.cycle_follower.CycleFollower`) on flat floats, for the
batch kernel: its ``command`` statement by statement, in the same order of operations, so that a
compiled batch row is the reference's to the bit (``tests/fast``).

``F`` holds the gains, what the follower knows of the car, the trace and the engine map
(:func:`pack_follower`); ``FS`` its state: gear, integral, last shift, last time, saturation and
the trace error's sums.
"""

from __future__ import annotations

import math

from numba import njit

from eco_sim.fast.functions import JIT, bisect_right, map_lookup

RPM_TO_RAD_S = 2.0 * math.pi / 60.0
NS_PER_S = 1_000_000_000

# F header: kp, ki, integral limit, preview, feedforward, up_rpm, down_rpm, min shift interval
# (ns), stop speed, hold brake, mass, rho, C_d, A, C_RR, g, r, I_e, I_w, b_e, b_w, brake peak,
# n gears, offset of the ratios, offset of the trace, offset of the map
_H = 26
# FS: gear, integral, has_last_shift, last_shift_ns, has_last_t, last_t_ns, saturated,
#     count, sum_sq, max_abs, max_at
FS_SIZE = 11


def pack_follower(gains, vehicle, cycle, engine_map, initial_gear: int) -> tuple[list, list]:
    """(F, FS) for :func:`command`: ``gains`` FollowerGains, ``vehicle`` VehicleForFollower,
    ``cycle`` DriveCycle, ``engine_map`` EngineMap."""
    from eco_sim.fast.layouts import _engine_map
    g, v = gains, vehicle
    F = [g.kp_per_s, g.ki_per_s2, g.integral_limit_m, g.preview_s, float(bool(g.feedforward)),
         g.up_rpm, g.down_rpm, float(int(g.min_shift_interval_s * NS_PER_S)), g.stop_speed_m_s,
         g.hold_brake, v.mass_kg, v.air_density_kg_m3, v.drag_coefficient, v.frontal_area_m2,
         v.rolling_resistance_coefficient, v.gravity_m_s2, v.wheel_radius_m,
         v.engine_inertia_kg_m2, v.wheel_inertia_kg_m2, v.engine_viscous_nm_s_rad,
         v.wheel_viscous_nm_s_rad, v.brake_peak_torque_nm, float(len(v.gear_ratios)), 0.0, 0.0, 0.0]
    F[23] = float(len(F))
    F += [float(r) for r in v.gear_ratios]
    F[24] = float(len(F))
    F += [float(len(cycle.times_s))] + list(cycle.times_s) + list(cycle.speeds_m_s)
    F[25] = float(len(F))
    _engine_map(engine_map, F)
    FS = [float(initial_gear), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    return F, FS


@njit(**JIT)
def clamp(value, low, high):
    return low if value <= low else (high if value >= high else value)


@njit(**JIT)
def speed_at(F, c, t_s):
    n = int(F[c])
    ts = c + 1
    vs = c + 1 + n
    if t_s <= F[ts]:
        return F[vs]
    if t_s >= F[ts + n - 1]:
        return F[vs + n - 1]
    i = min(max(bisect_right(F, ts, n, t_s) - 1, 0), n - 2)
    t0, t1 = F[ts + i], F[ts + i + 1]
    v0, v1 = F[vs + i], F[vs + i + 1]
    return v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)


@njit(**JIT)
def acceleration_at(F, c, t_s):
    n = int(F[c])
    ts = c + 1
    vs = c + 1 + n
    if t_s < F[ts] or t_s >= F[ts + n - 1]:
        return 0.0
    i = min(max(bisect_right(F, ts, n, t_s) - 1, 0), n - 2)
    return (F[vs + i + 1] - F[vs + i]) / (F[ts + i + 1] - F[ts + i])


@njit(**JIT)
def throttle_for_torque(F, e, w, torque_nm):
    if map_lookup(F, e, w, 0.0)[0] >= torque_nm:
        return 0.0
    if map_lookup(F, e, w, 1.0)[0] <= torque_nm:
        return 1.0
    lo, hi = 0.0, 1.0
    for _ in range(24):
        mid = 0.5 * (lo + hi)
        if map_lookup(F, e, w, mid)[0] < torque_nm:
            lo = mid
        else:
            hi = mid
    return hi


@njit(**JIT)
def can_shift(F, FS, t_ns):
    return FS[2] == 0.0 or t_ns - FS[3] >= F[7]


@njit(**JIT)
def shift(FS, gear, t_ns):
    if gear != FS[0]:
        FS[0] = gear
        FS[2] = 1.0
        FS[3] = t_ns


@njit(cache=True, nogil=True, error_model="python")
def command(F, FS, t_ns, speed, engine_speed):
    """CycleFollower.command: (throttle, brake, gear); updates FS."""
    t_s = t_ns / NS_PER_S
    dt_s = 0.0 if FS[4] == 0.0 else (t_ns - FS[5]) / NS_PER_S
    FS[4] = 1.0
    FS[5] = t_ns
    c = int(F[24])
    r0 = int(F[23])
    e = int(F[25])
    v_ref = speed_at(F, c, t_s)
    err = v_ref - speed
    FS[7] += 1.0
    FS[8] += err * err
    if abs(err) > FS[9]:
        FS[9] = abs(err)
        FS[10] = t_s
    top = F[22]
    v_ahead = speed_at(F, c, t_s + F[3])
    if v_ahead <= 0.0 and v_ref <= 0.0 and speed < F[8]:
        FS[1] = 0.0
        if FS[0] != 1.0:
            shift(FS, 1.0, t_ns)
        return 0.0, F[9], FS[0]
    if FS[0] == 0.0:
        shift(FS, 1.0, t_ns)
    if FS[6] == 0.0:
        FS[1] = clamp(FS[1] + err * dt_s, -F[2], F[2])
    accel = F[0] * err + F[1] * FS[1]
    if F[4] != 0.0:
        accel += acceleration_at(F, c, t_s + F[3])
    r = F[16]
    ratio_now = F[r0 + int(FS[0]) - 1]
    locked_speed = ratio_now * speed / r
    if can_shift(F, FS, t_ns):
        if locked_speed >= F[5] * RPM_TO_RAD_S and FS[0] < top:
            shift(FS, FS[0] + 1.0, t_ns)
        elif locked_speed <= F[6] * RPM_TO_RAD_S and FS[0] > 1.0:
            shift(FS, FS[0] - 1.0, t_ns)
    gear = FS[0]
    ratio = F[r0 + int(gear) - 1]
    wheel_speed = speed / r
    omega_e = max(engine_speed, ratio * wheel_speed) if gear != 0.0 else engine_speed
    m_eff = F[10] + (F[18] + ratio * ratio * F[17]) / (r ** 2.0)
    if F[4] != 0.0:
        aero = 0.5 * F[11] * F[12] * F[13] * speed * abs(speed)
        roll = F[14] * F[10] * F[15] if speed > 0.05 else 0.0
        load = aero + roll
    else:
        load = 0.0
    force_n = m_eff * accel + load
    torque_e = force_n * r / ratio + F[19] * omega_e + F[20] * wheel_speed / ratio
    throttle = throttle_for_torque(F, e, omega_e, torque_e)
    brake = 0.0
    if throttle <= 0.0:
        closed_nm = map_lookup(F, e, omega_e, 0.0)[0] - F[19] * omega_e
        closed_force_n = closed_nm * ratio / r
        brake = clamp((closed_force_n - force_n) * r / F[21], 0.0, 1.0)
    if throttle >= 1.0 and FS[0] > 1.0 and can_shift(F, FS, t_ns):
        lower = F[r0 + int(FS[0]) - 2] * wheel_speed
        if lower < F[5] * RPM_TO_RAD_S * 0.95:
            shift(FS, FS[0] - 1.0, t_ns)
    FS[6] = 1.0 if (throttle >= 1.0 or brake >= 1.0) else 0.0
    return throttle, brake, FS[0]
