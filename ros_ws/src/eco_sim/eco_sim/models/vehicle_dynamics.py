"""Vehicle dynamics (§5.5, eqs 10, 11): a point mass along the road, with grade, aero and rolling.

    m ẍ = F_w − F_grav − F_aero − F_RR                                   (eq 10)
    F_grav = m g sin θ,   F_aero = ½ ρ A C_d ẋ |ẋ|,   F_RR = sign(ẋ) m g C_RR

Rolling resistance is Coulomb friction **with stiction**: the original evaluated sign(0) = +1 at
rest, so a stopped car chattered. Here the block has a mode, the direction of motion d ∈ {+1, −1}
or 0 for "at rest":

* moving (d = ±1): F_RR = d·m g C_RR, a smooth right-hand side for RK4. A witness watches d·ẋ;
  when it falls through zero the crossing is located within the step and the handler puts ẋ = 0
  and decides: at rest if |F_w − F_grav| ≤ m g C_RR (static friction holds), otherwise moving in
  the direction of F_w − F_grav (the car reverses without stopping, e.g. rolling back on a hill).
  Except when the tyre force was braking the car (F_w opposed the motion that ended): the force
  held over the step is then the braking force of the step start, not the force that holds the
  stopped car, which the tyre gives only once both sides of it are at rest (its static hold,
  :meth:`eco_sim.models.tyre.TransientSlipTyreBlock.static_hold`); so the car is put at rest, and
  whether it moves off is decided at the next step start, with the forces of that instant.
* at rest (d = 0): ẍ = ẋ = 0 while |F_w − F_grav| ≤ m g C_RR; checked at each step start
  (:meth:`update_mode`), which starts motion in the direction of the net force once it exceeds the
  static limit. So a car stops at zero without reversing, and stays at rest under a balanced load.

Rolling resistance uses the report's m g C_RR (no cos θ factor), as eq 10 states it.
"""

from __future__ import annotations

import math
from math import sin

from eco_sim.framework.block import DynamicBlock, Witness

AT_REST = 0


def aero_force_n(speed_m_s: float, air_density_kg_m3: float, frontal_area_m2: float,
                 drag_coefficient: float) -> float:
    """F_aero = sign(ẋ) ½ ρ A C_d ẋ² (eq 10)."""
    return 0.5 * air_density_kg_m3 * frontal_area_m2 * drag_coefficient * speed_m_s * abs(speed_m_s)


def gravity_force_n(gradient_rad: float, mass_kg: float, gravity_m_s2: float) -> float:
    """F_grav = m g sin θ (eq 10)."""
    return mass_kg * gravity_m_s2 * math.sin(gradient_rad)


def terminal_speed_m_s(force_n: float, air_density_kg_m3: float, frontal_area_m2: float,
                       drag_coefficient: float) -> float:
    """Eq 24: ẋ = √(2 F_w / (ρ A C_d)) on a flat road without rolling resistance."""
    return math.sqrt(2.0 * force_n / (air_density_kg_m3 * frontal_area_m2 * drag_coefficient))


class VehicleDynamicsBlock(DynamicBlock):
    """Longitudinal point mass on the road curve (§5.5, eq 10, 11).

    ==================  =====  ========================================================
    port                unit   meaning
    ==================  =====  ========================================================
    in  tyre_force_n      N    F_w, tangential force of the driven tyres on the road
    in  gradient_rad      rad  θ, road gradient at the vehicle (positive uphill)
    out position_m        m    x, arc length along the road (state)
    out speed_m_s         m/s  ẋ (state)
    rep acceleration_m_s2 m/s² ẍ of eq 10 (0 at rest)
    rep gravity_force_n   N    F_grav = m g sin θ, + opposing forward motion
    rep aero_force_n      N    F_aero, + opposing forward motion
    rep rolling_force_n   N    F_RR moving; at rest the static friction F_w − F_grav that holds
    ==================  =====  ========================================================

    States: ``position_m`` (m), ``speed_m_s`` (m/s). Mode: direction of motion +1 / −1, or 0 at rest
    (see the module docstring for the stiction logic). No direct feedthrough (D = 0 in eq 11).
    """

    input_ports = ("tyre_force_n", "gradient_rad")
    output_ports = ("position_m", "speed_m_s")
    state_names = ("position_m", "speed_m_s")
    report_ports = ("acceleration_m_s2", "gravity_force_n", "aero_force_n", "rolling_force_n")

    def __init__(self, name: str, body):
        """``body``: :class:`~eco_sim.models.parameters.VehicleBodyParams`."""
        super().__init__(name)
        self.body = body
        self.mass_kg = body.mass_kg
        self.inv_mass = 1.0 / body.mass_kg
        self.mg = body.mass_kg * body.gravity_m_s2
        self.rolling_n = self.mg * body.rolling_resistance_coefficient
        self.aero_n_s2_m2 = 0.5 * body.air_density_kg_m3 * body.frontal_area_m2 * body.drag_coefficient
        self.witnesses = (Witness("stop", self._moving_speed, self._on_stop, "falling",
                                  lambda mode: mode != AT_REST),)

    def initial_state(self):
        return (self.body.initial_position_m, self.body.initial_speed_m_s)

    def initial_mode(self):
        v = self.body.initial_speed_m_s
        return 1 if v > 0.0 else (-1 if v < 0.0 else AT_REST)

    def driving_force_n(self, u) -> float:
        """F_w − F_grav: the net force apart from the resistances that oppose motion."""
        return u[0] - self.mg * math.sin(u[1])

    def derivatives(self, t_s, x, u, mode):
        if mode == AT_REST:
            return (0.0, 0.0)
        v = x[1]
        f = u[0] - self.mg * sin(u[1]) - self.aero_n_s2_m2 * v * abs(v) - mode * self.rolling_n
        return (v, f * self.inv_mass)

    def output(self, t_s, x, u, mode):
        return x

    def report(self, t_s, x, u, mode):
        """Eq 10's terms at the state and inputs of ``t_s``: (ẍ, F_grav, F_aero, F_RR)."""
        f_w, v = u[0], x[1]
        grav = self.mg * math.sin(u[1])
        aero = self.aero_n_s2_m2 * v * abs(v)
        if mode == AT_REST:
            return (0.0, grav, aero, f_w - grav)
        rolling = mode * self.rolling_n
        return ((f_w - grav - aero - rolling) * self.inv_mass, grav, aero, rolling)

    def _start_mode(self, u):
        f = self.driving_force_n(u)
        if abs(f) <= self.rolling_n:
            return AT_REST
        return 1 if f > 0.0 else -1

    def update_mode(self, t_s, x, u, mode):
        if mode == AT_REST:
            new = self._start_mode(u)
            return new, (x[0], 0.0)
        return mode, x

    def _moving_speed(self, t_s, x, u, mode):
        return mode * x[1]

    def _on_stop(self, t_s, x, u, mode):
        if u[0] * mode < 0.0:       # the tyre was braking the car: decided at the next step start
            return AT_REST, (x[0], 0.0)
        return self._start_mode(u), (x[0], 0.0)
