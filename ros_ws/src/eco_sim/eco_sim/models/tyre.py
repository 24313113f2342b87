"""Tyre (§5.4): Magic Formula force (eq 8) from the slip ratio (eq 9), steady or transient.

Pure functions:

* :func:`magic_formula` — eq 8, F_w = F_z D sin(C atan(B k − E (B k − atan(B k)))).
* :func:`slip_ratio_steady` — eq 9, k = (r ω_w − ẋ)/|ẋ|, regularised below ẋ_th.

Blocks:

* :class:`SteadySlipTyreBlock` — the report's model, a function of ω_w and ẋ (direct feedthrough),
  kept for the §8 comparison.
* :class:`TransientSlipTyreBlock` — the default: slip with a relaxation length, semi-implicit.

Why the default is transient, and how it is coupled to the wheel
----------------------------------------------------------------
Blocks exchange signals held over a sub-step h (zero-order hold, §6.4): the drivetrain integrates
the wheel, and the body the car, with the tyre force of the step start. Eq 9 makes the tyre a
viscous damper on the slip velocity s = r ω_w − ẋ with coefficient c = F_z B C D / |ẋ|
(≈ 140 kN/|ẋ| N s/m here). The explicit coupling over one sub-step is stable only for
h·c·(r²/I + 1/m) < 2, with I the inertia at the wheel (I_w = 2 kg m² with the clutch open,
I_w + G² I_e locked): with the clutch open at h = 1 ms that needs |ẋ| > 1.4 m/s, and below
ẋ_th = 1 mm/s the wheel's time constant is ~10 µs. So eq 9 cannot run a stopped or slowly moving
car at a millisecond step.

The transient model replaces the algebraic slip by a state (Pacejka's first-order relaxation):

    σ dk/dt = (r ω_w − ẋ) − |ẋ| k,        |k| ≤ 1                       (relaxation length σ)

At speed its steady state is eq 9 (k = s/|ẋ|), reached with the time constant σ/|ẋ|. At rest it
is the tyre's longitudinal deflection (u = σ k): a spring of stiffness K = F_z B C D / σ
(466 kN/m here), so a braked car on a slope is held by a static tyre force, not a creeping viscous
one. A damper on the slip velocity acts beside the spring near standstill, through a lag τ_d:

    τ_d dF_d/dt = c(ω_w, ẋ) · (r ω_w − ẋ) − F_d
    c = c_rest                                 while the wheel is held (ω_w = 0: brake stiction)
    c = c_low · max(0, 1 − |ẋ|/v_low)           while it turns
    F_w = clamp(F_z · MF(k) + F_d, ±F_z D)

Numerical scheme: semi-implicit, exact over the step. The wheel and the car see F_w held over a
step, as every block input is; if the tyre also advanced its deflection with the slip speed of
the step start (explicit, as its RK4 did before), the wheel on the tyre spring would be coupled
like forward Euler on an undamped oscillator, which grows at any step (with the clutch open
ω_0 = r √(K/I_w) ≈ 97 rad/s: a car at rest drove off by itself from a 0.1 rad/s wheel nudge at
steps of 5 ms and more, and every drive crashed at 1/60 s). So the tyre advances (k, F_d) at each
step start t_n from t_{n−1}, with the slip speed and ẋ *of t_n* held over that interval, by the
exact solution of the two linear equations above (:func:`relaxed_slip_ratio`,
:func:`filtered_damping_force_n`); its output at t_n is that advanced state (direct
feedthrough: the inputs at t_n are the drivetrain's and the body's new states). The spring is then
coupled like semi-implicit (symplectic) Euler, and the coupled step, linearised at rest (where
the slope of eq 8 is largest), is stable while

    h (r²/I_w + 1/m) (h K + 2 c_low) < 4          (the wheel turning freely, clutch open)
    h (1/m) (h K + 2 c_rest) < 4                  (the wheel held by the brake)

:func:`stable_step_limit_s` gives the step where the first of them fails (18.4 ms for the Table 3
car: a 1/60 s game frame runs) and the scenario loader rejects a larger sub-step, naming it. Over
an interval the two equations have no stiffness left to resolve (they are solved exactly), so
the tyre needs no sub-steps of its own. The state is the block's discrete state (its mode,
:class:`TyreState`, with the time of its last update), not a continuous one.

Defaults (σ = 0.3 m, c_low = 1 kN s/m, v_low = 6 m/s, c_rest = 40 kN s/m, τ_d = 4 ms): the
wheel-on-tyre mode with the clutch open is damped at ζ ≈ 0.1 at rest (more from the relaxation
term as the car moves). c_rest damps the car on the tyre spring while the brake holds the wheel
(ζ = c_rest/(2√(K m)) ≈ 0.76: a held car pushed off its balance settles without swinging). Only
the car feels it (the held wheel side does not move): on a turning wheel, c_rest would break the
first bound above at any step over 2.4 ms.

The static hold of a braked car at rest. At a braked stop the tyre is still deflected by the
braking force F_b (u₀ = F_b/K, 6 mm after a 0.6 brake). Given back through the spring, it rolled
the car back once (at 0.43 F_b/√(K m), 0.047 m/s, with c_rest; swinging at up to F_b/√(K m) ≈
0.1 m/s without). But with the wheel held (ω_w = 0) and the body at rest (ẋ = 0) nothing moves on
either side of the tyre: the force it then carries is the static reaction that holds the car,
not the braking force of the instant before. So while both are at rest, a tyre force outside the
body's stiction band (|F_w − m g sin θ| > m g C_RR) settles at once to the static load: k with
F_z MF(k) = m g sin θ (:func:`inverse_magic_formula`) and F_d = 0
(:meth:`TransientSlipTyreBlock.static_hold`; the input ``gradient_rad`` gives θ). The car stays
where it stopped, on the flat and on a hill, and the stored energy u₀ F_b/2 (8 J after the 0.6
brake) is dissipated in the tyre. Once the brake lets the wheel go, the deflection is a spring
again, carrying m g sin θ. Checked in tests/models/test_vehicle.py (no roll back, no drift over
60 s, at every step the loader accepts).

The steady (eq 9) block is for runs at speed: with a feedthrough it is stable while
|ẋ| > h·F_z B C D·(r²/I + 1/m)/2 (1.4 m/s at 1 ms with the clutch open), never near standstill;
the loader's step limit is the transient tyre's.
"""

from __future__ import annotations

import math
from math import atan, exp, expm1, sin
from typing import NamedTuple

from eco_sim.framework.block import DynamicBlock, FunctionBlock


def magic_formula(slip_ratio: float, normal_force_n: float, b: float, c: float, d: float,
                  e: float) -> float:
    """Eq 8: F_w = F_z D sin(C atan(B k − E (B k − atan(B k)))), N."""
    bk = b * slip_ratio
    return normal_force_n * d * sin(c * atan(bk - e * (bk - atan(bk))))


def inverse_magic_formula(force_n: float, normal_force_n: float, b: float, c: float, d: float,
                          e: float) -> float:
    """The slip k on the rising branch of eq 8 whose force is ``force_n`` (|F| < F_z D):
    with φ = asin(F/(F_z D))/C, z = B k solves (1 − E) z + E atan z = tan φ, a strictly
    increasing function of z for E ≤ 1, odd and concave for z > 0 (E > 0), so Newton's method
    from z = 0 climbs to the root monotonically (convex, E < 0: from the far side, also monotone
    after one step). Raises ValueError for |F| ≥ F_z D (no slip carries it)."""
    y = force_n / (normal_force_n * d)
    if not -1.0 < y < 1.0:
        raise ValueError(f"no slip carries {force_n} N: the tyre's limit is {normal_force_n * d} N")
    w = math.tan(math.asin(abs(y)) / c)
    z = 0.0 if e >= 0.0 else w
    for _ in range(100):
        step = ((1.0 - e) * z + e * atan(z) - w) / ((1.0 - e) + e / (1.0 + z * z))
        z -= step
        if abs(step) <= 1e-15 * z:
            break
    return math.copysign(z / b, y)


def magic_formula_slope(normal_force_n: float, b: float, c: float, d: float) -> float:
    """dF_w/dk at k = 0: the longitudinal slip stiffness F_z B C D, N."""
    return normal_force_n * b * c * d


def slip_ratio_steady(wheel_speed_rad_s: float, vehicle_speed_m_s: float, radius_m: float,
                      threshold_m_s: float) -> float:
    """Eq 9: k = (r ω − ẋ)/|ẋ| for |ẋ| > ẋ_th, else 2 (r ω − ẋ)/(ẋ_th + ẋ²/ẋ_th)."""
    slip_speed = radius_m * wheel_speed_rad_s - vehicle_speed_m_s
    v = abs(vehicle_speed_m_s)
    if v > threshold_m_s:
        return slip_speed / v
    return 2.0 * slip_speed / (threshold_m_s + vehicle_speed_m_s * vehicle_speed_m_s / threshold_m_s)


class SteadySlipTyreBlock(FunctionBlock):
    """The report's tyre: eq 9 slip, eq 8 force (§5.4, fig 10), as a function block.

    ===================  =====  =====================================================
    port                 unit   meaning
    ===================  =====  =====================================================
    in  wheel_speed_rad_s rad/s ω_w
    in  vehicle_speed_m_s m/s   ẋ
    out tyre_force_n      N     F_w (eq 8) on the vehicle
    out tyre_torque_nm    N m   T_tyre = r F_w, the load on the drivetrain
    out slip_ratio        -     k (eq 9)
    ===================  =====  =====================================================

    Stiff near standstill (see the module docstring); use it at speed or at a fine step.
    """

    input_ports = ("wheel_speed_rad_s", "vehicle_speed_m_s")
    output_ports = ("tyre_force_n", "tyre_torque_nm", "slip_ratio")

    def __init__(self, name: str, tyre, normal_force_n: float, body=None):
        """``tyre``: :class:`~eco_sim.models.parameters.TyreParams`; ``normal_force_n``: F_z;
        ``body``: given in the vehicle diagram, which wires the transient tyre's ``gradient_rad``
        input to either model (this one does not use it)."""
        super().__init__(name)
        self.tyre = tyre
        self.normal_force_n = float(normal_force_n)
        if body is not None:
            self.input_ports = SteadySlipTyreBlock.input_ports + ("gradient_rad",)

    def output(self, u):
        p = self.tyre
        k = slip_ratio_steady(u[0], u[1], p.radius_m, p.slip_threshold_m_s)
        f = magic_formula(k, self.normal_force_n, p.magic_formula_b, p.magic_formula_c,
                          p.magic_formula_d, p.magic_formula_e)
        return (f, p.radius_m * f, k)


SLIP_LIMIT = 1.0
"""Cap on the transient slip (deflection) state: beyond it the tyre slides."""


def transient_slip_derivative(slip_ratio: float, wheel_speed_rad_s: float, vehicle_speed_m_s: float,
                              radius_m: float, relaxation_length_m: float) -> float:
    """dk/dt = ((r ω − ẋ) − |ẋ| k)/σ, held at the cap |k| ≤ 1 when it would grow beyond it."""
    dk = (radius_m * wheel_speed_rad_s - vehicle_speed_m_s
          - abs(vehicle_speed_m_s) * slip_ratio) / relaxation_length_m
    if (slip_ratio >= SLIP_LIMIT and dk > 0.0) or (slip_ratio <= -SLIP_LIMIT and dk < 0.0):
        return 0.0
    return dk


def relaxed_slip_ratio(slip_ratio: float, slip_speed_m_s: float, vehicle_speed_m_s: float,
                       relaxation_length_m: float, dt_s: float) -> float:
    """k after ``dt_s`` of σ dk/dt = s − |ẋ| k with s and ẋ held, exactly:

        k(dt) = k₀ e^(−a) + (s dt/σ) (1 − e^(−a))/a,   a = |ẋ| dt/σ   (k₀ + s dt/σ at a = 0)

    capped at |k| ≤ 1 (the solution is monotone, so the cap taken at the end is the capped ODE's).
    """
    a = abs(vehicle_speed_m_s) * dt_s / relaxation_length_m
    ramp = slip_speed_m_s * dt_s / relaxation_length_m
    if a > 1e-9:
        k = slip_ratio * exp(-a) - ramp * expm1(-a) / a
    else:       # (1 − e^(−a))/a = 1 − a/2 + …: below 1e-9 the first term is exact in doubles
        k = slip_ratio + ramp
    return SLIP_LIMIT if k > SLIP_LIMIT else (-SLIP_LIMIT if k < -SLIP_LIMIT else k)


def low_speed_damping_n_s_m(vehicle_speed_m_s: float, damping_n_s_m: float, fade_m_s: float) -> float:
    """c_low · max(0, 1 − |ẋ|/v_low): the damping on slip velocity, fading out with speed."""
    share = 1.0 - abs(vehicle_speed_m_s) / fade_m_s
    return damping_n_s_m * share if share > 0.0 else 0.0


def filtered_damping_force_n(damping_force_n: float, target_n: float, filter_time_s: float,
                             dt_s: float) -> float:
    """F_d after ``dt_s`` of τ_d dF_d/dt = F_target − F_d with F_target held, exactly:
    F_d(dt) = F_target + (F_d0 − F_target) e^(−dt/τ_d)."""
    decay = exp(-dt_s / filter_time_s)
    return damping_force_n * decay + target_n * (1.0 - decay)


def stable_step_limit_s(tyre, normal_force_n: float, wheel_inertia_kg_m2: float,
                        mass_kg: float) -> float:
    """The largest (sub-)step at which the semi-implicit tyre coupling is stable (module
    docstring): the smaller root h of h (r²/I_w + 1/m) (h K + 2 c_low) = 4 (wheel free, the
    lightest wheel side: clutch open) and of h (1/m) (h K + 2 c_rest) = 4 (wheel held), with
    K = F_z B C D / σ. ``tyre``: :class:`~eco_sim.models.parameters.TyreParams`."""
    stiffness = magic_formula_slope(normal_force_n, tyre.magic_formula_b, tyre.magic_formula_c,
                                    tyre.magic_formula_d) / tyre.relaxation_length_m

    def root(compliance, damping):     # h with compliance h (h K + 2 c) = 4
        b = 2.0 * damping
        return (-b + math.sqrt(b * b + 16.0 * stiffness / compliance)) / (2.0 * stiffness)

    free = root(tyre.radius_m ** 2 / wheel_inertia_kg_m2 + 1.0 / mass_kg,
                tyre.low_speed_damping_n_s_m)
    held = root(1.0 / mass_kg, tyre.standstill_damping_n_s_m)
    return min(free, held)


class TyreState(NamedTuple):
    """Discrete state of :class:`TransientSlipTyreBlock`, advanced at every step start."""

    slip_ratio: float           # k, the transient slip (deflection u = σ k), |k| ≤ 1
    damping_force_n: float      # F_d, N
    time_s: float | None        # time it was last advanced to (None before the first step)


class TransientSlipTyreBlock(DynamicBlock):
    """Transient-slip tyre with low-speed damping (the default; module docstring for why).

    ===================  =====  =====================================================
    port                 unit   meaning
    ===================  =====  =====================================================
    in  wheel_speed_rad_s rad/s ω_w
    in  vehicle_speed_m_s m/s   ẋ
    in  gradient_rad      rad   θ (with ``body`` only: the static hold at rest)
    out tyre_force_n      N     F_w = clamp(F_z MF(k) + F_d, ±F_z D)
    out tyre_torque_nm    N m   r F_w, the load on the drivetrain
    out slip_ratio        -     k, the transient slip
    ===================  =====  =====================================================

    Discrete state (the mode, :class:`TyreState`): ``slip_ratio`` k (-), ``damping_force_n`` F_d
    (N) and the time they were last advanced to; no continuous state. Direct feedthrough: the
    output at t is the state advanced to t with the slip speed of t (:meth:`advanced`), the very
    update that the step starting at t then stores (:meth:`update_mode`), so the output and the
    stored state agree bit for bit.
    """

    input_ports = ("wheel_speed_rad_s", "vehicle_speed_m_s")
    output_ports = ("tyre_force_n", "tyre_torque_nm", "slip_ratio")
    state_names = ()
    direct_feedthrough = True

    def __init__(self, name: str, tyre, normal_force_n: float, initial_slip_ratio: float = 0.0,
                 body=None):
        """``tyre``: :class:`~eco_sim.models.parameters.TyreParams`; ``normal_force_n``: F_z;
        ``body``: :class:`~eco_sim.models.parameters.VehicleBodyParams` for the static hold of a
        braked car at rest (:meth:`static_hold`; adds the input ``gradient_rad``), or None."""
        super().__init__(name)
        self.tyre = tyre
        self.normal_force_n = float(normal_force_n)
        self.force_limit_n = self.normal_force_n * tyre.magic_formula_d
        self.initial_slip_ratio = float(initial_slip_ratio)
        self._r = tyre.radius_m
        self._sigma = tyre.relaxation_length_m
        self._tau = tyre.damping_filter_time_s
        self._c_low = tyre.low_speed_damping_n_s_m
        self._v_low = tyre.low_speed_damping_fade_m_s
        self._c_rest = tyre.standstill_damping_n_s_m
        # eq 8's factors for :meth:`force_output` (F_z D once: the product eq 8 forms first)
        self._b = tyre.magic_formula_b
        self._c = tyre.magic_formula_c
        self._e = tyre.magic_formula_e
        self._fz_d = self.normal_force_n * tyre.magic_formula_d
        self.body = body
        if body is not None:
            self.input_ports = TransientSlipTyreBlock.input_ports + ("gradient_rad",)
            self._mg = body.mass_kg * body.gravity_m_s2
            self._rolling_n = self._mg * body.rolling_resistance_coefficient

    def initial_state(self):
        return ()

    def initial_mode(self):
        return TyreState(self.initial_slip_ratio, 0.0, None)

    def static_hold(self, slip_ratio: float, damping_force_n: float, gradient_rad: float):
        """(k, F_d) of a braked car at rest: wheel held (ω_w = 0) and body at rest (ẋ = 0).

        If F_w = F_z MF(k) + F_d is within the body's stiction band, |F_w − m g sin θ| ≤ m g C_RR,
        nothing changes. Otherwise (at a braked stop, where the deflection still carries the
        braking force) the deflection settles to the static load: k with F_z MF(k) = m g sin θ,
        F_d = 0, so the body is held where it stopped instead of being driven back by the stored
        deflection (module docstring). A load beyond the friction limit is not held."""
        p = self.tyre
        fz = self.normal_force_n
        f = magic_formula(slip_ratio, fz, p.magic_formula_b, p.magic_formula_c,
                          p.magic_formula_d, p.magic_formula_e) + damping_force_n
        grav = self._mg * sin(gradient_rad)
        if abs(f - grav) <= self._rolling_n or abs(grav) >= self.force_limit_n:
            return slip_ratio, damping_force_n
        return inverse_magic_formula(grav, fz, p.magic_formula_b, p.magic_formula_c,
                                     p.magic_formula_d, p.magic_formula_e), 0.0

    def derivatives(self, t_s, x, u, mode):
        return ()

    def damping_n_s_m(self, wheel_speed_rad_s: float, vehicle_speed_m_s: float) -> float:
        """c: c_rest with the wheel held (ω_w = 0), else c_low · max(0, 1 − |ẋ|/v_low)."""
        if wheel_speed_rad_s == 0.0:
            return self._c_rest
        return low_speed_damping_n_s_m(vehicle_speed_m_s, self._c_low, self._v_low)

    def advanced(self, t_s, u, mode):
        """(k, F_d) of ``mode`` advanced to ``t_s`` with the slip speed and ẋ of ``u`` held."""
        if mode.time_s is None:
            return mode.slip_ratio, mode.damping_force_n
        dt = t_s - mode.time_s
        omega = u[0]
        v = u[1]
        slip_speed = self._r * omega - v
        k = relaxed_slip_ratio(mode.slip_ratio, slip_speed, v, self._sigma, dt)
        c = self.damping_n_s_m(omega, v)
        f_d = filtered_damping_force_n(mode.damping_force_n, c * slip_speed, self._tau, dt)
        if omega == 0.0 and v == 0.0 and self.body is not None:    # braked car at rest
            return self.static_hold(k, f_d, u[2])
        return k, f_d

    def update_mode(self, t_s, x, u, mode):
        k, f_d = self.advanced(t_s, u, mode)
        return TyreState(k, f_d, t_s), x

    def output(self, t_s, x, u, mode):
        """F_w = clamp(F_z MF(k) + F_d, ±F_z D), r F_w and k, of the state advanced to ``t_s``."""
        if u is None:       # initialisation (§6.3), no inputs yet: the initial state
            return self.force_output(mode.slip_ratio, mode.damping_force_n)
        k, f_d = self.advanced(t_s, u, mode)
        return self.force_output(k, f_d)

    def force_output(self, k, f_d):
        """(F_w, r F_w, k) of the state (k, F_d): F_w = clamp(F_z MF(k) + F_d, ±F_z D), eq 8
        written out (:func:`magic_formula`, the same operations)."""
        bk = self._b * k
        f = self._fz_d * sin(self._c * atan(bk - self._e * (bk - atan(bk)))) + f_d
        lim = self.force_limit_n
        f = lim if f > lim else (-lim if f < -lim else f)
        return (f, self._r * f, k)
