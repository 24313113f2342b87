"""Engine node: the engine maps and the fuel integrator (§5.2) as one component.

Blocks ``engine`` (:class:`~eco_sim.models.engine.EngineMapBlock`) and ``fuel``
(:class:`~eco_sim.models.engine.FuelIntegratorBlock`). Parameters ``engine.*``
(:class:`~eco_sim.models.parameters.EngineParams`; inertia and friction are used by the drivetrain
block, which integrates the crankshaft, eq 3a).

=========================  ======================================  ===========================
in  engine.engine_speed_rad_s  /drivetrain/state engine_speed_rad_s  ω_e [rad/s]
in  engine.throttle            /controller/state throttle            α [-]
out /engine/state              eco_msgs/EngineState                  T_e, fuel rate, fuel used
=========================  ======================================  ===========================
"""

from eco_msgs.msg import EngineState

from eco_sim.models.engine import EngineMapBlock, FuelIntegratorBlock
from eco_sim.models.parameters import EngineParams
from eco_sim.nodes.component import Component, TopicOutput


class EngineNode(Component):
    sections = {"engine": EngineParams}
    inputs = {"engine.engine_speed_rad_s": ("/drivetrain/state", "engine_speed_rad_s"),
              "engine.throttle": ("/controller/state", "throttle")}
    internal = {"fuel.fuel_rate_kg_s": "engine.fuel_rate_kg_s"}
    outputs = (TopicOutput("/engine/state", EngineState, {
        "engine_speed_rad_s": "engine.engine_speed_rad_s",
        "throttle": "engine.throttle",
        "engine_torque_nm": "engine.engine_torque_nm",
        "fuel_rate_g_s": ("engine.fuel_rate_kg_s", 1000.0),
        "fuel_used_kg": "fuel.fuel_used_kg",
        "fuel_used_l": "fuel.fuel_used_l",
    }),)

    def __init__(self, defaults, **kw):
        super().__init__("engine", defaults, **kw)

    def blocks(self, vehicle, road, engine_map):
        return [EngineMapBlock("engine", engine_map),
                FuelIntegratorBlock("fuel", vehicle.engine.fuel_density_kg_l)]
