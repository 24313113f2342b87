"""Accessory load (alternator, air conditioning, pumps): a constant power taken from the crankshaft.

While the engine runs, the accessories take the power P from the crankshaft, as the torque

    T_acc = P / ω_e                  for ω_e ≥ ω_acc
    T_acc = (P / ω_acc) (ω_e / ω_acc)  for 0 < ω_e < ω_acc   (fading to 0 at standstill)
    T_acc = 0                        for ω_e ≤ 0, and while the engine does not run

so the drivetrain receives T_e − T_acc (eq 3a, 5 with the engine torque net of the load). Below
ω_acc (50 rad/s by default, under any idle speed) the torque falls linearly instead of growing
without bound as ω_e → 0. While the engine is stalled, cranking or stopped by stop-start
(``engine_running`` = 0) the control unit has the loads off (the battery carries them). With
P = 0 (the default) T_acc is exactly 0 and the engine torque passes unchanged, to the bit.

This is the vehicle's one accessory load: the engine's idle controller (its feed-forward opening
holds idle speed with this load, :class:`eco_sim.models.engine.EngineBlock`) and the gear-shift
indicator (:mod:`eco_sim.models.shift_indicator`) account for it through
:func:`accessory_torque_nm` with the same parameters.
"""

from __future__ import annotations

from eco_sim.framework.block import FunctionBlock


def accessory_torque_nm(engine_speed_rad_s: float, power_w: float,
                        full_power_speed_rad_s: float) -> float:
    """T_acc of the module docstring with the engine running, N m."""
    if engine_speed_rad_s <= 0.0 or power_w == 0.0:
        return 0.0
    if engine_speed_rad_s < full_power_speed_rad_s:
        return power_w / full_power_speed_rad_s * (engine_speed_rad_s / full_power_speed_rad_s)
    return power_w / engine_speed_rad_s


class AccessoryLoadBlock(FunctionBlock):
    """The accessory load on the crankshaft, placed between engine map and drivetrain.

    =======================  =====  ===================================================
    port                     unit   meaning
    =======================  =====  ===================================================
    in  engine_torque_nm      N m   T_e from the engine
    in  engine_speed_rad_s   rad/s  ω_e
    in  engine_running         -    1.0 while the engine runs (the control unit's)
    out crankshaft_torque_nm  N m   T_e − T_acc, what drives the drivetrain
    rep accessory_torque_nm   N m   T_acc
    rep accessory_power_w      W    T_acc ω_e, the power the accessories take
    =======================  =====  ===================================================
    """

    input_ports = ("engine_torque_nm", "engine_speed_rad_s", "engine_running")
    output_ports = ("crankshaft_torque_nm",)
    report_ports = ("accessory_torque_nm", "accessory_power_w")

    def __init__(self, name: str, accessory):
        """``accessory``: :class:`~eco_sim.models.parameters.AccessoryParams`."""
        super().__init__(name)
        self.power_w = float(accessory.power_w)
        self.full_power_speed_rad_s = float(accessory.full_power_speed_rad_s)

    def output(self, u):
        if u[2] > 0.5:
            return (u[0] - accessory_torque_nm(u[1], self.power_w, self.full_power_speed_rad_s),)
        return (u[0] - 0.0,)

    def report(self, t_s, x, u, mode):
        t_acc = accessory_torque_nm(u[1], self.power_w, self.full_power_speed_rad_s) \
            if u[2] > 0.5 else 0.0
        return (t_acc, t_acc * u[1])
