"""Brake (§5.4): pedal to brake torque capacity at the wheel.

The report sums a Coulomb brake torque sign(ω_w)·β·T_brake,max with the tyre torque. Here the brake
block only gives the capacity β·T_brake,max; the friction itself, with stiction at ω_w = 0, acts in
the clutch and transmission block, because holding a wheel at rest needs that block's own torque
balance (the torque the brake must react is known only there). See
:mod:`eco_sim.models.clutch_transmission`.
"""

from __future__ import annotations

from eco_sim.framework.block import FunctionBlock


def brake_torque_capacity_nm(brake_pedal: float, peak_torque_nm: float) -> float:
    """β·T_brake,max with β clamped to [0, 1] (0 = released, 1 = fully down)."""
    if brake_pedal <= 0.0:
        return 0.0
    if brake_pedal >= 1.0:
        return peak_torque_nm
    return brake_pedal * peak_torque_nm


class BrakeBlock(FunctionBlock):
    """Brake torque capacity (§5.4).

    ==============================  ====  =====================================
    port                            unit  meaning
    ==============================  ====  =====================================
    in  brake_pedal                   -   β, 0 released .. 1 fully down (clamped)
    out brake_torque_capacity_nm     N m  β·T_brake,max at the wheel
    ==============================  ====  =====================================
    """

    input_ports = ("brake_pedal",)
    output_ports = ("brake_torque_capacity_nm",)

    def __init__(self, name: str, peak_torque_nm: float):
        super().__init__(name)
        if not peak_torque_nm >= 0.0:
            raise ValueError(f"{name}: peak brake torque must be >= 0 N m, got {peak_torque_nm!r}")
        self.peak_torque_nm = float(peak_torque_nm)

    def output(self, u):
        return (brake_torque_capacity_nm(u[0], self.peak_torque_nm),)
