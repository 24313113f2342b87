"""Vehicle node: the body's 1-D dynamics (§5.5, eq 10) as one component.

Block ``body`` (:class:`~eco_sim.models.vehicle_dynamics.VehicleDynamicsBlock`). Parameters
``body.*`` (VehicleBodyParams).

========================  =================================
in  body.tyre_force_n       /wheel/state tyre_force_n
in  body.gradient_rad       /road/state gradient_rad
out /vehicle/state          eco_msgs/VehicleState
========================  =================================

``acceleration_m_s2`` is ẍ of eq 10 at the published state (0 at rest); the forces are eq 10's
terms, + opposing forward motion; at rest the rolling force is the static friction that balances
F_w − F_grav (its magnitude is below m g C_RR, or the car would move).
"""

from eco_msgs.msg import VehicleState

from eco_sim.models.parameters import VehicleBodyParams
from eco_sim.models.vehicle_dynamics import AT_REST, VehicleDynamicsBlock
from eco_sim.nodes.component import Component, TopicOutput


class VehicleNode(Component):
    sections = {"body": VehicleBodyParams}
    inputs = {"body.tyre_force_n": ("/wheel/state", "tyre_force_n"),
              "body.gradient_rad": ("/road/state", "gradient_rad")}
    outputs = (TopicOutput("/vehicle/state", VehicleState, {
        "position_m": "body.position_m",
        "speed_m_s": "body.speed_m_s",
    }),)

    def __init__(self, defaults, **kw):
        super().__init__("vehicle", defaults, **kw)
        self._block = None

    def blocks(self, vehicle, road, engine_map):
        self._block = VehicleDynamicsBlock("body", vehicle.body)
        return [self._block]

    def bind_extra(self, resolve):
        self._f = resolve("body.tyre_force_n")
        self._theta = resolve("body.gradient_rad")
        self._v = resolve("body.speed_m_s")
        self._index = None

    def fill_extra(self, index, msg, ctx):
        import math
        b = self._block
        if self._index is None:
            self._index = ctx.diagram.block_index("body")
        sig = ctx.signals
        f_w, theta, v = sig[self._f], sig[self._theta], sig[self._v]
        mode = ctx.modes[self._index]
        grav = b.mg * math.sin(theta)
        aero = b.aero_n_s2_m2 * v * abs(v)
        if mode == AT_REST:
            rolling = f_w - grav
            accel = 0.0
        else:
            rolling = mode * b.rolling_n
            accel = (f_w - grav - aero - rolling) * b.inv_mass
        msg.gravity_force_n = grav
        msg.aero_force_n = aero
        msg.rolling_force_n = rolling
        msg.acceleration_m_s2 = accel
