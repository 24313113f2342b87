"""Engine subsystem (§5.2, fig 6): map look-up and cumulative fuel.

Engine inertia and friction live in the clutch and transmission block (eqs 3a, 5), as in the
report's figure 4.
"""

from __future__ import annotations

from eco_sim.framework.block import DynamicBlock, FunctionBlock
from eco_sim.models.engine_map import EngineMap

G_PER_KG = 1000.0


class EngineMapBlock(FunctionBlock):
    """Engine torque and fuel flow from the static maps (§5.2, fig 5, 6).

    ===================  ======  ===================================================
    port                 unit    meaning
    ===================  ======  ===================================================
    in  engine_speed_rad_s rad/s crankshaft speed ω_e
    in  throttle           -     throttle pedal α (clamped to the map's grid, 0..1)
    out engine_torque_nm   N m   T_e = map_T(ω_e, α), bilinear, clamped
    out fuel_rate_kg_s     kg/s  ḟ = map_f(ω_e, α) / 1000 (the map is in g/s)
    ===================  ======  ===================================================
    """

    input_ports = ("engine_speed_rad_s", "throttle")
    output_ports = ("engine_torque_nm", "fuel_rate_kg_s")

    def __init__(self, name: str, engine_map: EngineMap):
        super().__init__(name)
        self.engine_map = engine_map

    def output(self, u):
        torque, fuel_g_s = self.engine_map.lookup(u[0], u[1])
        return (torque, fuel_g_s / G_PER_KG)


class FuelIntegratorBlock(DynamicBlock):
    """Cumulative fuel f = ∫ ḟ dt (§5.2, fig 6).

    ===================  ======  ============================================
    port                 unit    meaning
    ===================  ======  ============================================
    in  fuel_rate_kg_s     kg/s  fuel flow ḟ
    out fuel_used_kg       kg    cumulative fuel f (state)
    out fuel_used_l        L     f / ρ_f, with ρ_f the fuel density in kg/L
    ===================  ======  ============================================

    State: ``fuel_used_kg`` (kg). ḟ = u (eq 1 with A = 0, B = 1).
    """

    input_ports = ("fuel_rate_kg_s",)
    output_ports = ("fuel_used_kg", "fuel_used_l")
    state_names = ("fuel_used_kg",)
    derivatives_from_input_only = True      # ḟ = u: one evaluation serves all four RK4 stages

    def __init__(self, name: str, fuel_density_kg_l: float, initial_fuel_kg: float = 0.0):
        super().__init__(name)
        if not fuel_density_kg_l > 0.0:
            raise ValueError(f"{name}: fuel density must be > 0 kg/L, got {fuel_density_kg_l!r}")
        self.inv_density_l_kg = 1.0 / fuel_density_kg_l
        self.initial_fuel_kg = float(initial_fuel_kg)

    def initial_state(self):
        return (self.initial_fuel_kg,)

    def derivatives(self, t_s, x, u, mode):
        return (u[0],)

    def output(self, t_s, x, u, mode):
        return (x[0], x[0] * self.inv_density_l_kg)
