"""Wheel node: tyre (Magic Formula, §5.4) and brake pedal-to-torque (§5.4) as one component.

Blocks ``tyre`` (:class:`~eco_sim.models.tyre.TransientSlipTyreBlock`, or the steady eq 9 block
when ``tyre.model`` is ``steady``) and ``brake`` (:class:`~eco_sim.models.brake.BrakeBlock`).
Parameters ``tyre.*``, ``brake.*``.

===========================  ======================================
in  tyre.wheel_speed_rad_s     /drivetrain/state wheel_speed_rad_s
in  tyre.vehicle_speed_m_s     /vehicle/state speed_m_s
in  brake.brake_pedal          /driver/pedal_applied brake
out /wheel/state               eco_msgs/WheelState
===========================  ======================================

``brake_torque_nm`` is the brake capacity β T_brake,max: the Coulomb brake applies it against the
rotation while the wheel turns; at rest it holds up to it (the drivetrain reacts the rest).
``wheel_torque_nm`` is T_w = r F_w, the tyre's load on the drivetrain.
"""

from eco_msgs.msg import WheelState

from eco_sim.models.brake import BrakeBlock
from eco_sim.models.parameters import BrakeParams, TyreParams
from eco_sim.models.tyre import SteadySlipTyreBlock, TransientSlipTyreBlock
from eco_sim.nodes.component import Component, TopicOutput


class WheelNode(Component):
    sections = {"tyre": TyreParams, "brake": BrakeParams}
    inputs = {"tyre.wheel_speed_rad_s": ("/drivetrain/state", "wheel_speed_rad_s"),
              "tyre.vehicle_speed_m_s": ("/vehicle/state", "speed_m_s"),
              "brake.brake_pedal": ("/driver/pedal_applied", "brake")}
    outputs = (TopicOutput("/wheel/state", WheelState, {
        "wheel_speed_rad_s": "tyre.wheel_speed_rad_s",
        "vehicle_speed_m_s": "tyre.vehicle_speed_m_s",
        "slip_ratio": "tyre.slip_ratio",
        "tyre_force_n": "tyre.tyre_force_n",
        "tyre_torque_nm": "tyre.tyre_torque_nm",
        "brake_torque_nm": "brake.brake_torque_capacity_nm",
        "wheel_torque_nm": "tyre.tyre_torque_nm",
    }),)

    def __init__(self, defaults, **kw):
        super().__init__("wheel", defaults, **kw)

    def blocks(self, vehicle, road, engine_map):
        model = vehicle.tyre.model
        cls = SteadySlipTyreBlock if model == "steady" else TransientSlipTyreBlock
        return [cls("tyre", vehicle.tyre, vehicle.tyre_normal_force_n),
                BrakeBlock("brake", vehicle.brake.peak_torque_nm)]
