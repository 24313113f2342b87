"""The vehicle, described once as data: every subsystem's node, parameters, blocks, wiring, topics.

:data:`VEHICLE` lists the subsystems. Each :class:`Subsystem` gives

* ``node``: its ROS component node (``sim`` runs one per subsystem, :mod:`eco_sim.nodes.component`);
* ``sections``: the vehicle parameter sections it owns (its node's ROS parameters);
* ``blocks``: a factory that receives the :class:`Setup` — the parameters **and the initial
  conditions** — and returns its core blocks;
* ``connections``: ``"block.input" -> "block.output"`` for each input of its blocks;
* ``inserts``: ``"block.input" -> ("mine.input", "mine.output")``: it places itself on a
  connection that another subsystem declared (what fed that input now feeds ``mine.input``, and
  the input reads ``mine.output``), so an add-on such as a load on the crankshaft touches no
  other entry;
* ``topics``: what its node publishes, each message field mapped to an output or report port of
  its blocks (``"block.port"``, or ``("block.port", factor)`` for a unit conversion, or a tuple of
  them for an array field). No adapter computes anything.

Everything else is generated from this table: the headless diagram (:func:`build_diagram`, used
by :func:`eco_sim.models.vehicle.build_vehicle_diagram`, the scenarios, the validation and the
cycle follower), the ROS components and their one diagram (:mod:`eco_sim.executor.wiring`), the
list of topics the CLI waits for and the recorder subscribes to (:func:`published_topics`), and
the topic table of the eco_sim README (:func:`topic_table`, a test keeps it current). So the
headless and ROS runs are one diagram, and their numbers agree to the bit.

Nothing here imports ROS: message types are named (``"eco_msgs/msg/EngineState"``), and the ROS
side imports them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from eco_sim.config.scenario import InitialConditions, resolve_initial
from eco_sim.errors import DiagramError
from eco_sim.framework.diagram import DiagramBuilder
from eco_sim.models import parameters as P
from eco_sim.models.accessory import AccessoryLoadBlock
from eco_sim.models.brake import BrakeBlock
from eco_sim.models.clutch_transmission import ClutchTransmissionBlock
from eco_sim.models.controller import VehicleControllerBlock
from eco_sim.models.dashboard import RAD_S_TO_RPM, DashboardBlock
from eco_sim.models.engine import G_PER_KG, EngineBlock, EngineControlBlock, FuelIntegratorBlock
from eco_sim.models.road import RoadBlock
from eco_sim.models.shift_indicator import ShiftIndicatorBlock
from eco_sim.models.tyre import SteadySlipTyreBlock, TransientSlipTyreBlock
from eco_sim.models.vehicle import (DRIVER_PORTS, AppliedPedalsBlock, InputTimeoutBlock,
                                    ignition_block)
from eco_sim.models.vehicle_dynamics import VehicleDynamicsBlock

DRIVER_BLOCK = "driver"
"""Name of the driver's source block (its outputs: :data:`eco_sim.models.vehicle.DRIVER_PORTS`)."""


@dataclass(frozen=True)
class Setup:
    """What a subsystem's block factory receives.

    ``vehicle``: :class:`~eco_sim.models.parameters.VehicleParams`; ``road``: a
    :class:`~eco_sim.models.road.Road`; ``engine_map``: an
    :class:`~eco_sim.models.engine_map.EngineMap`; ``initial``: the resolved
    :class:`~eco_sim.config.scenario.InitialConditions` (every field set); ``driver``: the driver's
    source block (named ``driver``); ``tyre_model``: ``"transient"`` or ``"steady"``.
    """

    vehicle: Any
    road: Any
    engine_map: Any
    initial: InitialConditions
    driver: Any
    tyre_model: str


def initial_conditions(vehicle, wheel_speed_rad_s: float | None = None,
                       clutch_locked: bool = False) -> InitialConditions:
    """The initial state of ``vehicle``'s ``initial_*`` parameters (speed, position, gear, engine
    speed), with a wheel speed (default: rolling without slip, ẋ(0)/r) and clutch lock, resolved
    as a scenario's ``initial:`` is (a locked clutch sets the engine speed to G ω_w)."""
    return resolve_initial(InitialConditions(wheel_speed_rad_s=wheel_speed_rad_s,
                                             clutch_locked=clutch_locked), vehicle)[0]


@dataclass(frozen=True)
class Topic:
    """One topic: its name, message type and how each field is filled (module docstring)."""

    name: str
    msg_type: str
    fields: Mapping[str, Any] = field(default_factory=dict)
    kinds: Mapping[str, str] = field(default_factory=dict)    # "bool" (> 0.5) or "int" (rounded)
    constants: Mapping[str, Any] = field(default_factory=dict)
    content: str = ""
    rate: str = "publish period"
    requires: str = ""      # a Python package the topic needs (published only where it imports)

    @property
    def available(self) -> bool:
        import importlib.util
        return not self.requires or importlib.util.find_spec(self.requires) is not None

    def refs(self, msg_field: str) -> list[tuple[str, float]]:
        """The ``(block.port, factor)`` behind ``msg_field`` (several for an array field)."""
        ref = self.fields[msg_field]
        if isinstance(ref, str):
            return [(ref, 1.0)]
        if len(ref) == 2 and isinstance(ref[0], str) and not isinstance(ref[1], str):
            return [(ref[0], float(ref[1]))]
        return [(r, 1.0) for r in ref]


@dataclass(frozen=True)
class Subsystem:
    """One subsystem of the vehicle (module docstring)."""

    node: str
    doc: str
    sections: Mapping[str, type]
    blocks: Callable[[Setup], Sequence]
    connections: Mapping[str, str] = field(default_factory=dict)
    inserts: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    topics: tuple[Topic, ...] = ()
    subscribes: tuple[Topic, ...] = ()


def _tyre(s: Setup):
    cls = {"transient": TransientSlipTyreBlock, "steady": SteadySlipTyreBlock}.get(s.tyre_model)
    if cls is None:
        raise ValueError(f"tyre model must be 'transient' or 'steady', got {s.tyre_model!r}")
    return cls("tyre", s.vehicle.tyre, s.vehicle.tyre_normal_force_n, body=s.vehicle.body)


def _driver_blocks(s: Setup):
    # the key: the driver's own (its engine_start port, connected by name) or one that stays off
    return [s.driver, ignition_block(s.driver), AppliedPedalsBlock("pedals")]


def _drivetrain(s: Setup):
    v = s.vehicle
    return [ClutchTransmissionBlock("drivetrain", v.engine, v.wheel, v.clutch, v.gearbox,
                                    s.initial.wheel_speed_rad_s,
                                    initial_locked=s.initial.clutch_locked)]


DRIVER = Subsystem(
    node="driver", doc="the driver's commands (an external driver's, latched, or the scenario's)",
    sections={},
    blocks=_driver_blocks,
    connections={f"pedals.{p}": f"driver.{p}" for p in DRIVER_PORTS},
    topics=(Topic("/driver/pedal_applied", "eco_msgs/msg/PedalDemand", {
        "throttle": "pedals.throttle", "brake": "pedals.brake", "gear": "driver.gear",
        "clutch_override": "driver.clutch_override", "clutch": "pedals.clutch",
        "engine_start": "ignition.start_request"},
        kinds={"gear": "int", "clutch_override": "bool", "engine_start": "bool"},
        content="the pedals the sim applied, `step` = the step they applied from",
        rate="publish period, and at each change of the latched demand"),),
    subscribes=(Topic("/driver/pedal_demand", "eco_msgs/msg/PedalDemand",
                      content="the pedal demand of an external driver"),))

CONTROLLER = Subsystem(
    node="controller", doc="vehicle controller (§5.6: launch clutch, neutral, gear-change blend)",
    sections={"controller": P.ControllerParams},
    blocks=lambda s: [VehicleControllerBlock("controller", s.vehicle.controller, s.initial.gear)],
    connections={"controller.throttle_demand": "driver.throttle_demand",
                 "controller.clutch_override": "driver.clutch_override",
                 "controller.clutch_demand": "driver.clutch_demand",
                 "controller.gear": "driver.gear",
                 "controller.clutch_plate_speed_rad_s": "drivetrain.clutch_plate_speed_rad_s",
                 "controller.engine_running": "ecu.engine_running"},
    topics=(Topic("/controller/state", "eco_msgs/msg/ControllerState", {
        "throttle_demand": "controller.clamped_throttle_demand",
        "throttle": "controller.throttle", "clutch_pedal": "controller.clutch_pedal",
        "blend": "controller.blend", "launch_active": "controller.launch_active",
        "gear": "driver.gear"}, kinds={"launch_active": "bool", "gear": "int"},
        content="α_in, α, γ, blend λ, launch active, gear"),))

def _engine_blocks(s: Setup):
    v = s.vehicle
    engine = EngineBlock("engine", s.engine_map, v.engine, v.accessory)
    return [EngineControlBlock("ecu", v.engine), engine,
            ShiftIndicatorBlock("shift_indicator", s.engine_map, v.engine, v.gearbox.gear_ratios,
                                engine.accessory_torque_nm if v.accessory.power_w else None),
            FuelIntegratorBlock("fuel", v.engine.fuel_density_kg_l)]


ENGINE = Subsystem(
    node="engine", doc="engine control (fuel cut-off, idle, stall, stop-start), maps, shift "
                        "advice and fuel integrator (§5.2)",
    sections={"engine": P.EngineParams},
    blocks=_engine_blocks,
    connections={"engine.engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
                 "engine.throttle": "controller.throttle",
                 "engine.engine_state": "ecu.engine_state",
                 "engine.fuel_cut_active": "ecu.fuel_cut_active",
                 "engine.restart_fuel_rate_kg_s": "ecu.restart_fuel_rate_kg_s",
                 "ecu.engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
                 "ecu.throttle": "controller.throttle",
                 "ecu.gear_ratio": "drivetrain.gear_ratio",
                 "ecu.clutch_pedal": "controller.clutch_pedal",
                 "ecu.brake_pedal": "driver.brake_pedal",
                 "ecu.vehicle_speed_m_s": "body.speed_m_s",
                 "ecu.clutch_override": "driver.clutch_override",
                 "ecu.clutch_demand": "driver.clutch_demand",
                 "ecu.start_request": "ignition.start_request",
                 "shift_indicator.wheel_speed_rad_s": "drivetrain.wheel_speed_rad_s",
                 "shift_indicator.engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
                 "shift_indicator.gear_ratio": "drivetrain.gear_ratio",
                 "fuel.fuel_rate_kg_s": "engine.fuel_rate_kg_s"},
    topics=(Topic("/engine/state", "eco_msgs/msg/EngineState", {
        "engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
        "throttle": "controller.throttle", "engine_torque_nm": "accessory.crankshaft_torque_nm",
        "fuel_rate_g_s": ("engine.fuel_rate_kg_s", G_PER_KG),
        "fuel_used_kg": "fuel.fuel_used_kg", "fuel_used_l": "fuel.fuel_used_l",
        "engine_state": "ecu.engine_state", "engine_running": "ecu.engine_running",
        "fuel_cut_active": "ecu.fuel_cut_active",
        "idle_control_active": "engine.idle_control_active",
        "throttle_effective": "engine.throttle_effective",
        "accessory_torque_nm": "accessory.accessory_torque_nm",
        "recommended_gear": "shift_indicator.recommended_gear"},
        kinds={"engine_state": "int", "engine_running": "bool", "fuel_cut_active": "bool",
               "idle_control_active": "bool", "recommended_gear": "int"},
        content="ω_e, throttle α at the map, T_e, fuel rate [g/s], fuel used [kg, L], engine state "
                "(running, stalled, stop-start), fuel cut-off, idle control, effective throttle, "
                "accessory torque, recommended gear"),))

DRIVETRAIN = Subsystem(
    node="drivetrain", doc="clutch, gearbox, the two inertias and the wheel brake (§5.3)",
    sections={"clutch": P.ClutchParams, "gearbox": P.GearboxParams, "wheel": P.WheelParams},
    blocks=_drivetrain,
    connections={"drivetrain.engine_torque_nm": "engine.engine_torque_nm",
                 "drivetrain.wheel_torque_nm": "tyre.tyre_torque_nm",
                 "drivetrain.clutch_pedal": "controller.clutch_pedal",
                 "drivetrain.gear": "driver.gear",
                 "drivetrain.brake_torque_capacity_nm": "brake.brake_torque_capacity_nm"},
    topics=(Topic("/drivetrain/state", "eco_msgs/msg/DrivetrainState", {
        "clutch_locked": "drivetrain.clutch_locked", "clutch_pedal": "controller.clutch_pedal",
        "gear": "drivetrain.gear", "gear_ratio": "drivetrain.gear_ratio",
        "engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
        "clutch_plate_speed_rad_s": "drivetrain.clutch_plate_speed_rad_s",
        "wheel_speed_rad_s": "drivetrain.wheel_speed_rad_s",
        "clutch_torque_nm": "drivetrain.clutch_torque_nm",
        "exerted_torque_nm": "drivetrain.exerted_torque_nm"},
        kinds={"clutch_locked": "bool", "gear": "int"},
        content="clutch locked, clutch pedal γ, gear and ratio, ω_e, clutch-plate and wheel "
                "speeds, clutch torque T_cl, exerted torque T_ex (eq 7)"),))

WHEEL = Subsystem(
    node="wheel", doc="tyre (Magic Formula) and brake pedal to torque (§5.4)",
    sections={"tyre": P.TyreParams, "brake": P.BrakeParams},
    blocks=lambda s: [_tyre(s), BrakeBlock("brake", s.vehicle.brake.peak_torque_nm)],
    connections={"tyre.wheel_speed_rad_s": "drivetrain.wheel_speed_rad_s",
                 "tyre.vehicle_speed_m_s": "body.speed_m_s",
                 "tyre.gradient_rad": "road.gradient_rad",
                 "brake.brake_pedal": "driver.brake_pedal"},
    topics=(Topic("/wheel/state", "eco_msgs/msg/WheelState", {
        "wheel_speed_rad_s": "drivetrain.wheel_speed_rad_s",
        "vehicle_speed_m_s": "body.speed_m_s", "slip_ratio": "tyre.slip_ratio",
        "tyre_force_n": "tyre.tyre_force_n", "tyre_torque_nm": "tyre.tyre_torque_nm",
        "brake_torque_nm": "brake.brake_torque_capacity_nm",
        "wheel_torque_nm": "tyre.tyre_torque_nm"},
        content="wheel and vehicle speed, slip ratio, tyre force and torque, brake torque, "
                "wheel torque"),))

VEHICLE_BODY = Subsystem(
    node="vehicle", doc="the body's 1-D dynamics (§5.5, eq 10)",
    sections={"body": P.VehicleBodyParams},
    blocks=lambda s: [VehicleDynamicsBlock("body", s.vehicle.body)],
    connections={"body.tyre_force_n": "tyre.tyre_force_n", "body.gradient_rad": "road.gradient_rad"},
    topics=(Topic("/vehicle/state", "eco_msgs/msg/VehicleState", {
        "position_m": "body.position_m", "speed_m_s": "body.speed_m_s",
        "acceleration_m_s2": "body.acceleration_m_s2", "gravity_force_n": "body.gravity_force_n",
        "aero_force_n": "body.aero_force_n", "rolling_force_n": "body.rolling_force_n"},
        content="position along the road, speed, acceleration, the forces of eq 10"),))

ROAD = Subsystem(
    node="road", doc="the piecewise-linear road (§5.7)",
    sections={"road": P.RoadParams},
    blocks=lambda s: [RoadBlock("road", s.road)],
    connections={"road.position_m": "body.position_m"},
    topics=(Topic("/road/state", "eco_msgs/msg/RoadState", {
        "position_m": "body.position_m", "gradient_rad": "road.gradient_rad",
        "point.x": "road.road_x_m", "point.y": "road.road_y_m", "point.z": "road.road_z_m"},
        content="position, gradient, the 3-D point"),))

ACCESSORY = Subsystem(
    node="accessory", doc="accessory load: a constant power taken from the crankshaft",
    sections={"accessory": P.AccessoryParams},
    blocks=lambda s: [AccessoryLoadBlock("accessory", s.vehicle.accessory)],
    connections={"accessory.engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
                 "accessory.engine_running": "ecu.engine_running",
                 # the shift indicator reads the power that reaches the drivetrain
                 "shift_indicator.engine_torque_nm": "accessory.crankshaft_torque_nm"},
    inserts={"drivetrain.engine_torque_nm": ("accessory.engine_torque_nm",
                                             "accessory.crankshaft_torque_nm")})

JOINTS = ("engine", "gearbox_output", "wheel")
ODOM_VARIANCE = 1e-9
"""Variance on the diagonals of /odom's pose and twist covariances: the state is exact."""
_DIAGONAL = [ODOM_VARIANCE if i % 7 == 0 else 0.0 for i in range(36)]

SIM = Subsystem(
    node="eco_sim", doc="the simulator's own node: clock, odometry, joints, dashboard, diagnostics",
    sections={},
    blocks=lambda s: [DashboardBlock("dashboard", s.vehicle.engine.fuel_density_kg_l,
                                     s.vehicle.body.initial_position_m),
                      InputTimeoutBlock("input_timeout")],
    connections={"dashboard.speed_m_s": "body.speed_m_s",
                 "dashboard.throttle_demand": "driver.throttle_demand",
                 "dashboard.brake_pedal": "driver.brake_pedal",
                 "dashboard.clutch_pedal": "controller.clutch_pedal",
                 "dashboard.fuel_rate_kg_s": "engine.fuel_rate_kg_s",
                 "dashboard.fuel_used_l": "fuel.fuel_used_l",
                 "dashboard.position_m": "body.position_m"},
    topics=(
        Topic("/clock", "rosgraph_msgs/msg/Clock", content="sim time (for `use_sim_time` nodes)"),
        Topic("/odom", "nav_msgs/msg/Odometry", {
            "pose.pose.position.x": "body.position_m", "pose.pose.position.z": "road.road_z_m",
            "pose.pose.orientation.y": "road.orientation_y",
            "pose.pose.orientation.w": "road.orientation_w",
            "twist.twist.linear.x": "body.speed_m_s"},
            constants={"header.frame_id": "odom", "child_frame_id": "base_link",
                       "pose.covariance": _DIAGONAL, "twist.covariance": _DIAGONAL},
            content="x = arc length, z = elevation, pitch of the road (REP 103), ẋ; covariances 1e-9 "
                    "on the diagonals (the state is exact; not zeros, which some consumers "
                    "reject)"),
        Topic("/tf", "tf2_msgs/msg/TFMessage", requires="tf2_msgs",
              content="odom → base_link, the pose of `/odom`",
              rate="publish period, only where `tf2_msgs` is installed (a system ROS)"),
        Topic("/joint_states", "sensor_msgs/msg/JointState", {
            "velocity": ("drivetrain.engine_speed_rad_s", "drivetrain.wheel_speed_rad_s",
                         "drivetrain.wheel_speed_rad_s"),
            "effort": ("accessory.crankshaft_torque_nm", "drivetrain.gearbox_torque_nm",
                       "tyre.tyre_torque_nm")},
            constants={"name": list(JOINTS)},
            content="joints `engine`, `gearbox_output`, `wheel`: velocity, effort; position "
                    "integrated (trapezoidal) between publications"),
        Topic("/dashboard", "eco_msgs/msg/Dashboard", {
            "speed_m_s": "body.speed_m_s", "speed_km_h": ("body.speed_m_s", 3.6),
            "engine_speed_rpm": ("drivetrain.engine_speed_rad_s", RAD_S_TO_RPM),
            "gear": "drivetrain.gear", "throttle": "dashboard.throttle",
            "brake": "dashboard.brake", "clutch": "dashboard.clutch",
            "fuel_rate_l_h": "dashboard.fuel_rate_l_h",
            "instant_l_100km": "dashboard.instant_l_100km",
            "instant_mpg": "dashboard.instant_mpg", "fuel_used_l": "fuel.fuel_used_l",
            "distance_m": "dashboard.distance_m", "average_l_100km": "dashboard.average_l_100km",
            "average_mpg": "dashboard.average_mpg", "elapsed_s": "dashboard.elapsed_s",
            "engine_state": "ecu.engine_state", "fuel_cut_active": "ecu.fuel_cut_active",
            "recommended_gear": "shift_indicator.recommended_gear",
            "idle_control_active": "engine.idle_control_active",
            "accessory_torque_nm": "accessory.accessory_torque_nm",
            "input_timeout_active": "input_timeout.active",
            "input_timeouts": "input_timeout.count"},
            kinds={"gear": "int", "engine_state": "int", "fuel_cut_active": "bool",
                   "recommended_gear": "int", "idle_control_active": "bool",
                   "input_timeout_active": "bool", "input_timeouts": "int"},
            content="speed, rpm, gear, pedals, fuel rate, instantaneous and average L/100 km and "
                    "US mpg, fuel used, distance, elapsed, engine state, fuel cut-off, "
                    "recommended gear, idle control, accessory torque, the free run's input "
                    "timeout (active, count)"),
        Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
              content="status `eco_sim: inputs and timing`: step, sim time, mode, counters of "
                      "rejected demands per kind, real-time overruns, lockstep misses, "
                      "unacknowledged publications (a reliable subscriber, e.g. a recorder, that "
                      "did not keep up; WARN when any is non-zero), the road's end (`road_end`, "
                      "`beyond_road_end_m`; WARN once the car has passed it)",
              rate="`diagnostics_period_s` (1 s)"),
    ))
"""The simulator node's topics. /clock and /diagnostics carry the executor's time and counters
(no block fields); the others are filled from the blocks like every component's."""

VEHICLE: tuple[Subsystem, ...] = (DRIVER, CONTROLLER, ENGINE, DRIVETRAIN, WHEEL, VEHICLE_BODY,
                                  ROAD, ACCESSORY, SIM)
"""Every subsystem, in the order their blocks enter the diagram."""


def subsystem(node: str, subsystems: Sequence[Subsystem] = VEHICLE) -> Subsystem:
    for s in subsystems:
        if s.node == node:
            return s
    raise KeyError(f"no subsystem with node '{node}' (nodes: "
                   f"{', '.join(s.node for s in subsystems)})")


def components(subsystems: Sequence[Subsystem] = VEHICLE) -> tuple[Subsystem, ...]:
    """The subsystems that run as component nodes (all but the driver and the sim's own node,
    which the executor creates itself)."""
    return tuple(s for s in subsystems if s.node not in ("driver", "eco_sim"))


def wiring(subsystems: Sequence[Subsystem]) -> dict[str, str]:
    """Every connection ``"block.input" -> "block.output"``, inserts applied in table order."""
    conn: dict[str, str] = {}
    for s in subsystems:
        for dst, src in s.connections.items():
            if dst in conn:
                raise DiagramError(f"subsystem '{s.node}': input '{dst}' is connected already "
                                   f"(to '{conn[dst]}'); to place a block on that connection "
                                   "use 'inserts'")
            conn[dst] = src
    for s in subsystems:
        for dst, (into, out) in s.inserts.items():
            if dst not in conn:
                raise DiagramError(f"subsystem '{s.node}': inserts itself on input '{dst}', "
                                   "which no subsystem connects")
            conn[into], conn[dst] = conn[dst], out
    return conn


def build_diagram(setup: Setup, subsystems: Sequence[Subsystem] = VEHICLE,
                  builder: DiagramBuilder | None = None):
    """The diagram of ``subsystems`` for ``setup`` (a ``builder`` may hold more blocks already).

    Inputs that no entry connects (a driver block's extra inputs, e.g. a shift rule's engine
    speed) are connected by name to the one output of that name (``DiagramBuilder.auto_connect``).
    Returns ``(diagram, {block name: subsystem})``.
    """
    if setup.driver.name != DRIVER_BLOCK:
        raise ValueError(f"the driver block must be named '{DRIVER_BLOCK}', got "
                         f"'{setup.driver.name}'")
    # blocks enter in table order whatever order the caller lists the entries in (the ROS
    # components come in node order): the same signal indices and event order as the headless run
    table = {id(s): i for i, s in enumerate(VEHICLE)}
    subsystems = sorted(subsystems, key=lambda s: table.get(id(s), len(table)))
    _check_topics(subsystems)
    b = builder or DiagramBuilder()
    owner = {}
    for s in subsystems:
        for blk in s.blocks(setup):
            b.add(blk)
            owner[blk.name] = s
    for dst, src in wiring(subsystems).items():
        b.connect(src, dst)
    b.auto_connect()
    diagram = b.build()
    for s in subsystems:
        for t in s.topics:
            for f in t.fields:
                for ref, _ in t.refs(f):
                    block = ref.partition(".")[0]
                    if block in owner and ref not in diagram.signal_names:
                        raise DiagramError(f"topic '{t.name}' field '{f}': '{ref}' is not an "
                                           f"output or report port of block '{block}'")
    return diagram, owner


def _check_topics(subsystems) -> None:
    writers: dict[str, str] = {}
    for s in subsystems:
        for t in s.topics:
            if t.name in writers:
                raise DiagramError(f"topic '{t.name}' has two writers: node '{writers[t.name]}' "
                                   f"and node '{s.node}' (one topic, one writer)")
            writers[t.name] = s.node


def published_topics(subsystems: Sequence[Subsystem] = VEHICLE) -> dict[str, str]:
    """{topic: message type} of every topic the simulator publishes here, in table order (a
    topic that needs a package that is not installed, /tf without tf2_msgs, is left out)."""
    return {t.name: t.msg_type for s in subsystems for t in s.topics if t.available}


def round_topics(subsystems: Sequence[Subsystem] = VEHICLE) -> tuple[str, ...]:
    """The topics the simulator publishes at every publication (``rate`` "publish period")."""
    return tuple(t.name for s in subsystems for t in s.topics
                 if t.available and t.rate.startswith("publish period"))


def subscribed_topics(subsystems: Sequence[Subsystem] = VEHICLE) -> dict[str, str]:
    """{topic: message type} of every topic the simulator subscribes to."""
    return {t.name: t.msg_type for s in subsystems for t in s.subscribes}


def topic_table(subsystems: Sequence[Subsystem] = VEHICLE) -> str:
    """The README's table of nodes and topics (Markdown)."""
    rows = ["| node | topic | type | rate | content |", "|---|---|---|---|---|"]
    order = [s for s in subsystems if s.node not in ("driver", "eco_sim")] + \
        [s for s in subsystems if s.node == "driver"] + \
        [s for s in subsystems if s.node == "eco_sim"]
    for s in order:
        for t in s.topics:
            rows.append(f"| `{s.node}` | `{t.name}` | `{t.msg_type}` | {t.rate} | {t.content} |")
    return "\n".join(rows) + "\n"


def section_types(subsystems: Sequence[Subsystem] = VEHICLE) -> dict[str, type]:
    """{parameter section: dataclass} over ``subsystems``."""
    out: dict[str, type] = {}
    for s in subsystems:
        out.update(s.sections)
    return out


def vehicle_sections() -> tuple[str, ...]:
    """The VehicleParams fields (every section but the road)."""
    return tuple(f.name for f in dataclasses.fields(P.VehicleParams))
