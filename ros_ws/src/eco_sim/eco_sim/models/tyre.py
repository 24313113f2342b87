"""Tyre (§5.4): Magic Formula force (eq 8) from the slip ratio (eq 9), steady or transient.

Pure functions:

* :func:`magic_formula` — eq 8, F_w = F_z D sin(C atan(B k − E (B k − atan(B k)))).
* :func:`slip_ratio_steady` — eq 9, k = (r ω_w − ẋ)/|ẋ|, regularised below ẋ_th.

Blocks:

* :class:`SteadySlipTyreBlock` — the report's model, a function of ω_w and ẋ (direct feedthrough),
  kept for the §8 comparison.
* :class:`TransientSlipTyreBlock` — the default: slip with a relaxation length, no feedthrough.

Why the default is transient, and what was done near standstill
--------------------------------------------------------------
Blocks exchange signals held over a sub-step h (zero-order hold, §6.4): the drivetrain integrates
the wheel with the tyre torque of the step start. Eq 9 makes the tyre a viscous damper on the slip
velocity s = r ω_w − ẋ with coefficient c = F_z B C D / |ẋ| (≈ 140 kN/|ẋ| N s/m here). The explicit
coupling over one sub-step is stable only for h·c·(r²/I + 1/m) < 2, with I the inertia at the wheel
(I_w = 2 kg m² with the clutch open, I_w + G² I_e locked): with the clutch open at h = 1 ms that
needs |ẋ| > 1.4 m/s, and below ẋ_th = 1 mm/s the wheel's time constant is ~10 µs. So eq 9 cannot
run a stopped or slowly moving car at a millisecond step.

The transient model replaces the algebraic slip by a state (Pacejka's first-order relaxation):

    σ dk/dt = (r ω_w − ẋ) − |ẋ| k,        |k| ≤ 1                       (relaxation length σ)

At speed its steady state is eq 9 (k = s/|ẋ|), reached with the time constant σ/|ẋ|. At rest it
is the tyre's longitudinal deflection (u = σ k): a spring of stiffness F_z B C D / σ, so a braked
car on a slope is held by a static tyre force, not a creeping viscous one. A spring alone rings
(the wheel on the tyre at ~100 rad/s with the clutch open, undamped, and the explicit coupling
makes undamped modes grow), so a low-speed damper acts on the slip velocity, fading linearly to
zero at v_low:

    τ_d dF_d/dt = c_low · max(0, 1 − |ẋ|/v_low) · (r ω_w − ẋ) − F_d
    F_w = clamp(F_z · MF(k) + F_d, ±F_z D)

F_d is a state (the slip velocity reaches it through a lag τ_d = 4 ms), so the block has no
direct feedthrough and the diagram stays free of algebraic loops; τ_d ≥ h/2.78 keeps the block's
own RK4 stable up to an 11 ms sub-step. The total force is clamped to the friction limit, and the
deflection is capped at |k| ≤ 1 (the tyre slides beyond it), so a wheel spinning at rest does not
wind up an unbounded deflection.

With the defaults (σ = 0.3 m, c_low = 4 kN s/m, v_low = 6 m/s) the wheel-on-tyre mode with the
clutch open is damped at ζ ≈ 0.4 and the coupling factor h·c_low·(r²/I_w + 1/m) is ≈ 0.08 at a
1 ms sub-step. Checked in tests/models/test_vehicle.py: a braked car on a 10 % slope settles within
a few millimetres and then stays exactly still at 1, 5 and 10 ms; braking to rest is free of
chatter at 1 and 5 ms; at a 10 ms *sub-step* the open-clutch wheel on the tyre is beyond the
explicit-coupling limit (it chatters), so 10 ms output steps need sub-steps of 5 ms or less
(``Simulator(..., substeps=...)``); pull-aways with shifts agree with the 1 ms run within 0.2 % up
to 10 ms. The steady (eq 9) block is for runs at speed: with a feedthrough it is stable while
|ẋ| > h·F_z B C D·(r²/I + 1/m)/2 (1.4 m/s at 1 ms with the clutch open), never near standstill.
"""

from __future__ import annotations

import math

from eco_sim.framework.block import DynamicBlock, FunctionBlock


def magic_formula(slip_ratio: float, normal_force_n: float, b: float, c: float, d: float,
                  e: float) -> float:
    """Eq 8: F_w = F_z D sin(C atan(B k − E (B k − atan(B k)))), N."""
    bk = b * slip_ratio
    return normal_force_n * d * math.sin(c * math.atan(bk - e * (bk - math.atan(bk))))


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

    def __init__(self, name: str, tyre, normal_force_n: float):
        """``tyre``: :class:`~eco_sim.models.parameters.TyreParams`; ``normal_force_n``: F_z."""
        super().__init__(name)
        self.tyre = tyre
        self.normal_force_n = float(normal_force_n)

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


def low_speed_damping_n_s_m(vehicle_speed_m_s: float, damping_n_s_m: float, fade_m_s: float) -> float:
    """c_low · max(0, 1 − |ẋ|/v_low): the damping on slip velocity, fading out with speed."""
    share = 1.0 - abs(vehicle_speed_m_s) / fade_m_s
    return damping_n_s_m * share if share > 0.0 else 0.0


class TransientSlipTyreBlock(DynamicBlock):
    """Transient-slip tyre with low-speed damping (the default; module docstring for why).

    ===================  =====  =====================================================
    port                 unit   meaning
    ===================  =====  =====================================================
    in  wheel_speed_rad_s rad/s ω_w
    in  vehicle_speed_m_s m/s   ẋ
    out tyre_force_n      N     F_w = clamp(F_z MF(k) + F_d, ±F_z D)
    out tyre_torque_nm    N m   r F_w, the load on the drivetrain
    out slip_ratio        -     k, the transient slip state
    ===================  =====  =====================================================

    States: ``slip_ratio`` k (-), ``damping_force_n`` F_d (N). No direct feedthrough.
    """

    input_ports = ("wheel_speed_rad_s", "vehicle_speed_m_s")
    output_ports = ("tyre_force_n", "tyre_torque_nm", "slip_ratio")
    state_names = ("slip_ratio", "damping_force_n")

    def __init__(self, name: str, tyre, normal_force_n: float, initial_slip_ratio: float = 0.0):
        super().__init__(name)
        self.tyre = tyre
        self.normal_force_n = float(normal_force_n)
        self.force_limit_n = self.normal_force_n * tyre.magic_formula_d
        self.initial_slip_ratio = float(initial_slip_ratio)
        self._r = tyre.radius_m
        self._sigma = tyre.relaxation_length_m
        self._inv_tau = 1.0 / tyre.damping_filter_time_s
        self._c_low = tyre.low_speed_damping_n_s_m
        self._v_low = tyre.low_speed_damping_fade_m_s

    def initial_state(self):
        return (self.initial_slip_ratio, 0.0)

    def derivatives(self, t_s, x, u, mode):
        k, f_d = x
        omega, v = u
        slip_speed = self._r * omega - v
        dk = (slip_speed - abs(v) * k) / self._sigma
        if (k >= SLIP_LIMIT and dk > 0.0) or (k <= -SLIP_LIMIT and dk < 0.0):
            dk = 0.0
        share = 1.0 - abs(v) / self._v_low
        c = self._c_low * share if share > 0.0 else 0.0
        return (dk, (c * slip_speed - f_d) * self._inv_tau)

    def output(self, t_s, x, u, mode):
        """F_w = clamp(F_z MF(k) + F_d, ±F_z D); the torque r F_w; the slip k."""
        p = self.tyre
        f = magic_formula(x[0], self.normal_force_n, p.magic_formula_b, p.magic_formula_c,
                          p.magic_formula_d, p.magic_formula_e) + x[1]
        lim = self.force_limit_n
        f = lim if f > lim else (-lim if f < -lim else f)
        return (f, self._r * f, x[0])
