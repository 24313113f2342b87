"""The full vehicle model (§5.1, fig 4): every subsystem block wired into one diagram.

The subsystems, their blocks and connections are described once, as data, in
:mod:`eco_sim.description` (the ROS components are generated from the same table);
:func:`build_vehicle_diagram` builds that table's diagram for a set of parameters. Signal flow
(block.port → block.port), D = 0 everywhere except the function blocks and the controller::

    driver (source)  throttle_demand, brake_pedal, gear, clutch_override, clutch_demand,
                     (engine_start: the key, for drivers that have one)
    ignition         ← driver.engine_start (or a key that stays off) → start_request
    controller       ← driver.*, drivetrain.clutch_plate_speed_rad_s, ecu.engine_running
                     → throttle, clutch_pedal, blend
    ecu              ← drivetrain.engine_speed_rad_s, controller.throttle, drivetrain.gear_ratio,
                       controller.clutch_pedal, driver.brake_pedal, body.speed_m_s,
                       driver.clutch_override, driver.clutch_demand, ignition.start_request
                     → engine_state, engine_running, fuel_cut_active, restart_fuel_rate_kg_s
    engine           ← drivetrain.engine_speed_rad_s, controller.throttle, ecu.engine_state,
                       ecu.fuel_cut_active, ecu.restart_fuel_rate_kg_s
                     → engine_torque_nm, fuel_rate_kg_s, throttle_effective, ...
    shift_indicator  ← drivetrain.wheel_speed_rad_s, engine.engine_torque_nm, engine speed, gear
                     → recommended_gear
    fuel             ← engine.fuel_rate_kg_s → fuel_used_kg, fuel_used_l
    brake            ← driver.brake_pedal → brake_torque_capacity_nm
    drivetrain       ← engine.engine_torque_nm, tyre.tyre_torque_nm (as wheel_torque_nm),
                       controller.clutch_pedal, driver.gear, brake.brake_torque_capacity_nm
                     → engine_speed_rad_s, clutch_plate_speed_rad_s, wheel_speed_rad_s,
                       clutch_locked, gear_ratio
    tyre             ← drivetrain.wheel_speed_rad_s, body.speed_m_s (as vehicle_speed_m_s)
                     → tyre_force_n, tyre_torque_nm, slip_ratio
    body             ← tyre.tyre_force_n, road.gradient_rad → position_m, speed_m_s
    road             ← body.position_m → gradient_rad, road_x_m, road_y_m, road_z_m

and the displays, which only read (report ports, :mod:`eco_sim.framework.block`): ``pedals``
(the pedals as applied, clamped) and ``dashboard``. Every dependency is a declared port (the
original tyre did not declare vehicle speed).
"""

from __future__ import annotations

from eco_sim.framework.block import FunctionBlock, SourceBlock
from eco_sim.framework.diagram import DiagramBuilder
from eco_sim.models.road import Road

DRIVER_PORTS = ("throttle_demand", "brake_pedal", "gear", "clutch_override", "clutch_demand")
START_PORT = "engine_start"
"""Optional driver port: > 0.5 cranks a stalled engine (the key). Without it the key stays off."""


class IgnitionKeyBlock(SourceBlock):
    """The start request of a driver that has no key (a constant 0: never crank).

    ====================  ====  ==================================
    out start_request       -   0.0
    ====================  ====  ==================================
    """

    output_ports = ("start_request",)

    def initial_state(self):
        return (0.0,)

    def output(self, t_s, x):
        return tuple(x)


class KeyBlock(FunctionBlock):
    """The key of a driver that has one: its ``engine_start`` port as the start request.

    ====================  ====  ==================================
    in  engine_start        -   1.0: the key is turned
    out start_request       -   the same value
    ====================  ====  ==================================
    """

    input_ports = (START_PORT,)
    output_ports = ("start_request",)

    def output(self, u):
        return (u[0],)


def ignition_block(driver_block, name: str = "ignition"):
    """The ``ignition`` block for ``driver_block``: its key if it has one, else a key that stays
    off (a scenario's schedule)."""
    return KeyBlock(name) if START_PORT in driver_block.output_ports else IgnitionKeyBlock(name)


class DriverInputBlock(SourceBlock):
    """The driver's commands, set from outside the solver and held (an input block, §6.2.2).

    ====================  ====  ====================================================
    port                  unit  meaning
    ====================  ====  ====================================================
    out throttle_demand     -   α_in, 0..1
    out brake_pedal         -   β, 0..1
    out gear                -   gear index (0 = neutral)
    out clutch_override     -   1.0: clutch_demand replaces the launch controller
    out clutch_demand       -   γ demanded by the driver, 0 down .. 1 up
    out engine_start        -   1.0: the key is turned (the starter cranks a stalled engine)
    ====================  ====  ====================================================

    State: a tuple of the values in port order, set with ``ctx.set_source_state``; a state of the
    first five (no key) leaves the key off.
    """

    output_ports = DRIVER_PORTS + (START_PORT,)

    def __init__(self, name: str, throttle_demand=0.0, brake_pedal=0.0, gear=0, clutch_override=0.0,
                 clutch_demand=0.0):
        super().__init__(name)
        self._initial = (float(throttle_demand), float(brake_pedal), float(gear),
                         float(clutch_override), float(clutch_demand), 0.0)

    def initial_state(self):
        return self._initial

    def output(self, t_s, x):
        if len(x) == 5:
            return tuple(x) + (0.0,)
        return tuple(x)


class InputTimeoutBlock(SourceBlock):
    """The input timeout of a free run with an external driver: set by the ROS sim's executor
    (no demand from the driver for ``input_timeout_s`` of sim time: throttle 0, brake applied),
    held; a run without that timeout (a scenario's driver, a lockstep run) keeps it at 0.

    ====================  ====  ====================================================
    port                  unit  meaning
    ====================  ====  ====================================================
    out active              -   1.0 while the timeout's brake holds the car
    out count               -   timeouts since the start or the last reset
    ====================  ====  ====================================================

    State: ``(active, count)``, set with ``ctx.set_source_state``.
    """

    output_ports = ("active", "count")

    def initial_state(self):
        return (0.0, 0.0)

    def output(self, t_s, x):
        return tuple(x)


def clamp_pedal(v: float) -> float:
    """A pedal position clamped to [0, 1] (a value inside is kept as it is, −0.0 included)."""
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


class AppliedPedalsBlock(FunctionBlock):
    """The driver's pedals as the vehicle applies them: clamped to 0..1 (a display).

    ====================  ====  ====================================================
    port                  unit  meaning
    ====================  ====  ====================================================
    in  throttle_demand     -   α_in as commanded
    in  brake_pedal         -   β as commanded
    in  gear                -   gear index (not used)
    in  clutch_override     -   (not used)
    in  clutch_demand       -   γ demanded
    rep throttle            -   α_in clamped to 0..1
    rep brake               -   β clamped to 0..1
    rep clutch              -   γ demanded, clamped to 0..1
    ====================  ====  ====================================================
    """

    input_ports = DRIVER_PORTS
    output_ports = ()
    report_ports = ("throttle", "brake", "clutch")

    def report(self, t_s, x, u, mode):
        return (clamp_pedal(u[0]), clamp_pedal(u[1]), clamp_pedal(u[4]))


def build_vehicle_diagram(params, road: Road, driver_source_block: SourceBlock, engine_map,
                          tyre_model: str | None = None, builder: DiagramBuilder | None = None,
                          initial_wheel_speed_rad_s: float | None = None,
                          initial_clutch_locked: bool = False):
    """Wire figure 4 from :data:`eco_sim.description.VEHICLE`. Returns the built
    :class:`~eco_sim.framework.diagram.Diagram`.

    ``params``: :class:`~eco_sim.models.parameters.VehicleParams` (its ``initial_*`` values are the
    initial state); ``driver_source_block``: a source named ``driver`` with the ports of
    :data:`DRIVER_PORTS` (e.g. :class:`DriverInputBlock`); ``engine_map``: an
    :class:`~eco_sim.models.engine_map.EngineMap`; ``tyre_model``: "transient" or "steady"
    (default: ``params.tyre.model``). Pass a ``builder`` to add sinks or more blocks before it is
    built; then the diagram is built here all the same. ``initial_wheel_speed_rad_s`` (default:
    rolling without slip, ẋ(0)/r) and ``initial_clutch_locked`` set the drivetrain's start.
    """
    from eco_sim.description import Setup, build_diagram, initial_conditions
    missing = [p for p in DRIVER_PORTS if p not in driver_source_block.output_ports]
    if missing:
        raise ValueError(f"driver block '{driver_source_block.name}' lacks output port(s): "
                         + ", ".join(missing))
    initial = initial_conditions(params, initial_wheel_speed_rad_s, initial_clutch_locked)
    setup = Setup(params, road, engine_map, initial, driver_source_block,
                  tyre_model or params.tyre.model)
    return build_diagram(setup, builder=builder)[0]
