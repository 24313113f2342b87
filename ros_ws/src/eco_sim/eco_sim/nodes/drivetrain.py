"""Drivetrain node: clutch, gearbox and the two inertias (§5.3) as one component.

Block ``drivetrain`` (:class:`~eco_sim.models.clutch_transmission.ClutchTransmissionBlock`; the
Coulomb brake friction with stiction acts inside it, its capacity comes from the wheel node).
Parameters ``clutch.*``, ``gearbox.*``, ``wheel.*`` (Clutch-, Gearbox-, WheelParams).

===================================  =======================================
in  drivetrain.engine_torque_nm        /engine/state engine_torque_nm
in  drivetrain.wheel_torque_nm         /wheel/state wheel_torque_nm
in  drivetrain.clutch_pedal            /controller/state clutch_pedal
in  drivetrain.gear                    /driver/pedal_applied gear
in  drivetrain.brake_torque_capacity_nm  /wheel/state brake_torque_nm
out /drivetrain/state                  eco_msgs/DrivetrainState
===================================  =======================================

``clutch_torque_nm`` is T_cl: T_ex (eq 7) when locked, γ T_cl,max sign(ω_e − ω_t) slipping, 0 in
neutral; ``exerted_torque_nm`` is T_ex of eq 7 (what a locked clutch transmits), in any mode.
"""

from eco_msgs.msg import DrivetrainState

from eco_sim.models.clutch_transmission import ClutchTransmissionBlock
from eco_sim.models.parameters import ClutchParams, GearboxParams, WheelParams
from eco_sim.nodes.component import Component, TopicOutput


class DrivetrainNode(Component):
    sections = {"clutch": ClutchParams, "gearbox": GearboxParams, "wheel": WheelParams}
    inputs = {"drivetrain.engine_torque_nm": ("/engine/state", "engine_torque_nm"),
              "drivetrain.wheel_torque_nm": ("/wheel/state", "wheel_torque_nm"),
              "drivetrain.clutch_pedal": ("/controller/state", "clutch_pedal"),
              "drivetrain.gear": ("/driver/pedal_applied", "gear"),
              "drivetrain.brake_torque_capacity_nm": ("/wheel/state", "brake_torque_nm")}
    outputs = (TopicOutput("/drivetrain/state", DrivetrainState, {
        "clutch_locked": "drivetrain.clutch_locked",
        "clutch_pedal": "drivetrain.clutch_pedal",
        "gear_ratio": "drivetrain.gear_ratio",
        "engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
        "clutch_plate_speed_rad_s": "drivetrain.clutch_plate_speed_rad_s",
        "wheel_speed_rad_s": "drivetrain.wheel_speed_rad_s",
    }, kinds={"clutch_locked": "bool"}),)

    def __init__(self, defaults, **kw):
        super().__init__("drivetrain", defaults, **kw)
        self._block = None

    def blocks(self, vehicle, road, engine_map):
        r = vehicle.tyre.radius_m
        self._block = ClutchTransmissionBlock("drivetrain", vehicle.engine, vehicle.wheel,
                                              vehicle.clutch, vehicle.gearbox,
                                              vehicle.body.initial_speed_m_s / r)
        return [self._block]

    def bind_extra(self, resolve):
        self._u = [resolve(f"drivetrain.{p}") for p in ClutchTransmissionBlock.input_ports]
        self._x = [resolve("drivetrain.engine_speed_rad_s"), resolve("drivetrain.wheel_speed_rad_s")]
        self._index = None

    def fill_extra(self, index, msg, ctx):
        b = self._block
        if self._index is None:
            self._index = ctx.diagram.block_index("drivetrain")
        sig = ctx.signals
        u = tuple(sig[i] for i in self._u)
        x = (sig[self._x[0]], sig[self._x[1]])
        mode = ctx.modes[self._index]
        locked, gear, held, slip_sign, wheel_sign = mode
        msg.gear = int(gear)
        t_ex = b.exerted_torque_nm(x, u, gear, held, wheel_sign) if gear else 0.0
        msg.exerted_torque_nm = float(t_ex)
        if not gear:
            msg.clutch_torque_nm = 0.0
        elif locked:
            msg.clutch_torque_nm = float(t_ex)
        else:
            msg.clutch_torque_nm = float(slip_sign * b.clutch_capacity_nm(u))
