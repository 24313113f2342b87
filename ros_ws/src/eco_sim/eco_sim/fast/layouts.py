"""How each block of the vehicle appears in the compiled kernel: its parameters in the float array
``P``, its mode as a tuple of floats, and the kernel functions (:mod:`eco_sim.fast.functions`)
that compute its outputs, derivatives, mode updates and witnesses.

:data:`SPECS` maps a block class to its :class:`Spec`. A diagram with a block whose class is not
in it (or whose configuration the kernel does not cover) cannot be compiled:
:func:`spec_of` raises :class:`Unsupported` with the reason, and the simulator then runs the
reference Python path and says so.

Parameters go in ``P`` at run time (one compiled kernel serves every vehicle, road and schedule
of the same diagram shape); a block's parameters start at its offset ``b``.
"""

from __future__ import annotations

from dataclasses import dataclass

from eco_sim.config.scenario import GearSchedule, PedalSchedule
from eco_sim.models.clutch_transmission import ClutchTransmissionBlock, DrivetrainMode
from eco_sim.models.controller import VehicleControllerBlock
from eco_sim.models.accessory import AccessoryLoadBlock
from eco_sim.models.brake import BrakeBlock
from eco_sim.models.dashboard import DashboardBlock
from eco_sim.models.engine import (RESTART_FUEL_WINDOW_NS, EngineBlock, EngineControlBlock,
                                   EngineMode, FuelIntegratorBlock)
from eco_sim.models.road import RoadBlock
from eco_sim.models.shift_indicator import ShiftIndicatorBlock, UPDATE_PERIOD_NS
from eco_sim.models.tyre import SteadySlipTyreBlock, TransientSlipTyreBlock, TyreState
from eco_sim.models.vehicle import (AppliedPedalsBlock, DriverInputBlock, IgnitionKeyBlock,
                                    InputTimeoutBlock, KeyBlock)
from eco_sim.models.vehicle_dynamics import VehicleDynamicsBlock
from eco_sim.scenario.driver_blocks import ScheduledDriverBlock, ShiftingDriverBlock


class Unsupported(Exception):
    """A block the kernel cannot run (the reason is the message)."""


@dataclass(frozen=True)
class Spec:
    """One block class in the kernel.

    ``output``: the kernel function of its outputs, called as ``f(P, b, <args>)`` with ``args``
    among ``t`` (float seconds), ``x`` (the state tuple), ``u`` (the input tuple), ``m`` (the
    mode tuple), ``q`` (a source's state tuple) in the order ``output_args`` gives.
    ``mode``: the mode update at a step start (``(P, b, t, u, m) -> m`` when ``mode_returns_x``
    is False, else ``(P, b, t, x, u, m) -> (m, x)``). ``derivatives``: ``(P, b, t, x, u, m) -> ẋ``.
    ``witness``/``active``/``handler``: ``(P, b, j, t, x, u, m) -> g``, ``(P, b, j, m) -> bool``,
    ``(P, b, j, t, x, u, m) -> (m, x)`` for the block's witnesses, in their order.
    """

    output: str | None = None
    output_args: tuple[str, ...] = ()
    mode: str | None = None
    mode_args: tuple[str, ...] = ()
    mode_returns_x: bool = False
    derivatives: str | None = None
    witness: str | None = None
    active: str | None = None
    handler: str | None = None
    n_mode: int = 0
    source_state: int = 0      # floats of a source's state (its outputs read them)
    output_with_mode: str | None = None
    """A feedthrough block whose mode update at t is its output's computation at t (the
    transient tyre advances (k, F_d) in both): this function returns the outputs and the rest of
    the mode, so the step start reuses what the outputs just computed, with the same inputs,
    mode and time, instead of computing it again (the same values)."""


def _f(v) -> float:
    return float(v)


def _schedule(s, out: list) -> int:
    """Append a schedule ([n, linear, times_ns, values]) to ``out``; its offset."""
    at = len(out)
    if isinstance(s, PedalSchedule):
        linear = 1.0 if s.interpolation == "linear" else 0.0
    elif isinstance(s, GearSchedule):
        linear = 0.0
    else:
        raise Unsupported(f"schedule {s!r}")
    times, values = list(s.times_ns), list(s.values)
    out += [float(len(times)), linear] + [float(t) for t in times] + [float(v) for v in values]
    return at


def _pedals(pedals, out: list, at: int) -> None:
    out[at] = float(_schedule(pedals.throttle, out))
    out[at + 1] = float(_schedule(pedals.brake, out))
    out[at + 2] = -1.0 if pedals.clutch is None else float(_schedule(pedals.clutch, out))


def _engine_map(m, out: list) -> None:
    for axis in (m.speed, m.throttle):
        out += [float(axis.n), 1.0 if axis.even else 0.0, float(axis.inv_step)] + list(axis.values)
    for row in m.torque_nm:
        out += list(row)
    for row in m.fuel_g_s:
        out += list(row)


# -- parameter packers: (block, out) appends the block's parameters at len(out) ------------------
def _scheduled_driver(b: ScheduledDriverBlock, out: list) -> None:
    at = len(out)
    out += [0.0, 0.0, 0.0, 0.0, b.initial_gear]
    _pedals(b.pedals, out, at)
    out[at + 3] = -1.0 if b.gear is None else float(_schedule(b.gear, out))


def _shifting_driver(b: ShiftingDriverBlock, out: list) -> None:
    s = b.strategy
    high = s.max_gear or b.top_gear
    if high > b.top_gear:
        high = b.top_gear
    at = len(out)
    out += [0.0, 0.0, 0.0, float(b.hold_ns), float(s.min_gear), float(high), s.up_rad_s,
            s.down_rad_s]
    _pedals(b.pedals, out, at)


def _controller(b: VehicleControllerBlock, out: list) -> None:
    p = b.params
    out += [p.pull_away_min_throttle, p.launch_clutch_start, p.launch_threshold_speed_rad_s,
            p.gear_change_time_s]


def _ecu(b: EngineControlBlock, out: list) -> None:
    out += [float(b.inert), float(b.cutoff), b.cut_rad_s, b.resume_rad_s, float(b.idle_control),
            b.stall_rad_s, float(b.stop_start), b.start_rad_s, float(b.crank_max_ns),
            b.restart_kg_s]


def _engine(b: EngineBlock, out: list) -> None:
    out += [float(b.featured), float(b.brake_map), float(b.idle_control), b.idle_rad_s, b.inv_idle,
            b.idle_gain, b.idle_max, 0.0, b.fade_rad_s, b.starter_nm, float(b.idle_feedforward)]
    _engine_map(b.engine_map, out)


def _shift_indicator(b: ShiftIndicatorBlock, out: list) -> None:
    p = b.engine_params
    acc = b.accessory_torque_of
    if acc is None:
        has, acc_w, fade = 0.0, 0.0, 0.0
    else:
        owner = getattr(acc, "__self__", None)
        if not isinstance(owner, EngineBlock) or acc.__func__ is not EngineBlock.accessory_torque_nm:
            raise Unsupported(f"block '{b.name}': accessory torque function {acc!r} (only "
                              "EngineBlock.accessory_torque_nm is compiled)")
        a = owner.accessory
        if a is None:
            has, acc_w, fade = 0.0, 0.0, 1.0
        else:
            has, acc_w, fade = 1.0, float(a.power_w), float(a.full_power_speed_rad_s)
    out += [p.shift_min_speed_rad_s, p.shift_max_speed_rad_s, float(p.map_torque != "brake"),
            p.viscous_friction_nm_s_rad, has, acc_w, fade, float(len(b.ratios))] + list(b.ratios)
    _engine_map(b.engine_map, out)


def _drivetrain(b: ClutchTransmissionBlock, out: list) -> None:
    out += [b.i_e, b.b_e, b.i_w, b.b_w, b.clutch_peak_nm, float(b.max_gear)]
    out += list(b.ratios) + list(b._inv_i_eff) + list(b._locked_damping)


def _tyre(b: TransientSlipTyreBlock, out: list) -> None:
    p = b.tyre
    out += [b._r, b._sigma, b._tau, b._c_low, b._v_low, b._c_rest, b.normal_force_n,
            p.magic_formula_b, p.magic_formula_c, p.magic_formula_d, p.magic_formula_e,
            b.force_limit_n]
    if b.body is None:
        out += [0.0, 0.0, 0.0]
    else:
        out += [1.0, b._mg, b._rolling_n]


def _steady_tyre(b: SteadySlipTyreBlock, out: list) -> None:
    p = b.tyre
    out += [p.radius_m, p.slip_threshold_m_s, b.normal_force_n, p.magic_formula_b,
            p.magic_formula_c, p.magic_formula_d, p.magic_formula_e]


def _body(b: VehicleDynamicsBlock, out: list) -> None:
    out += [b.mg, b.rolling_n, b.aero_n_s2_m2, b.inv_mass]


def _road(b: RoadBlock, out: list) -> None:
    r = b.road
    n = len(r.segment_lengths_m)
    out += [float(n)] + list(r._starts) + list(r.segment_lengths_m) + list(r.segment_gradients_rad)
    for v in r.vertices:
        out += list(v)


PACKERS = {
    ScheduledDriverBlock: _scheduled_driver, ShiftingDriverBlock: _shifting_driver,
    VehicleControllerBlock: _controller, EngineControlBlock: _ecu, EngineBlock: _engine,
    ShiftIndicatorBlock: _shift_indicator, ClutchTransmissionBlock: _drivetrain,
    TransientSlipTyreBlock: _tyre, SteadySlipTyreBlock: _steady_tyre, VehicleDynamicsBlock: _body,
    RoadBlock: _road,
    FuelIntegratorBlock: lambda b, out: out.append(b.inv_density_l_kg),
    BrakeBlock: lambda b, out: out.append(b.peak_torque_nm),
    AccessoryLoadBlock: lambda b, out: out.extend([b.power_w, b.full_power_speed_rad_s]),
}

SPECS: dict[type, Spec] = {
    ScheduledDriverBlock: Spec(output="scheduled_driver_output", output_args=("t",)),
    DriverInputBlock: Spec(source_state=6),
    IgnitionKeyBlock: Spec(source_state=1),
    InputTimeoutBlock: Spec(source_state=2),    # (active, count), set by the ROS sim's executor
    KeyBlock: Spec(output="key_output", output_args=("u",)),
    AppliedPedalsBlock: Spec(),                 # a display: report ports only
    DashboardBlock: Spec(),
    ShiftingDriverBlock: Spec(output="shifting_driver_output", output_args=("t", "m"),
                              mode="shifting_driver_mode_u", n_mode=2),
    VehicleControllerBlock: Spec(output="controller_output", output_args=("t", "u", "m"),
                                 mode="controller_mode", n_mode=3),
    EngineControlBlock: Spec(output="ecu_output", output_args=("t", "m"), mode="ecu_mode",
                             n_mode=3),
    EngineBlock: Spec(output="engine_output", output_args=("u",)),
    ShiftIndicatorBlock: Spec(output="shift_indicator_output", output_args=("m",),
                              mode="shift_indicator_mode", n_mode=2),
    FuelIntegratorBlock: Spec(output="fuel_output", output_args=("t", "x", "m"),
                              derivatives="fuel_derivatives"),
    ClutchTransmissionBlock: Spec(output="dt_output", output_args=("t", "x", "m"), mode="dt_mode",
                                  mode_returns_x=True, derivatives="dt_derivatives",
                                  witness="dt_witness", active="dt_active", handler="dt_handler",
                                  n_mode=5),
    TransientSlipTyreBlock: Spec(output="tyre_output", output_args=("t", "u", "m"),
                                 mode="tyre_mode", n_mode=4, output_with_mode="tyre_output_fd"),
    SteadySlipTyreBlock: Spec(output="steady_tyre_output", output_args=("u",)),
    VehicleDynamicsBlock: Spec(output="body_output", output_args=("x",), mode="body_mode",
                               mode_returns_x=True, derivatives="body_derivatives",
                               witness="body_witness", active="body_active",
                               handler="body_handler", n_mode=1),
    RoadBlock: Spec(output="road_output", output_args=("u",)),
    BrakeBlock: Spec(output="brake_output", output_args=("u",)),
    AccessoryLoadBlock: Spec(output="accessory_output", output_args=("u",)),
}


def spec_of(block) -> Spec:
    """The block's :class:`Spec`, or :class:`Unsupported` naming the block and why."""
    spec = SPECS.get(type(block))
    if spec is None:
        raise Unsupported(f"block '{block.name}' ({type(block).__module__}."
                          f"{type(block).__qualname__}) has no compiled form")
    if type(block) is TransientSlipTyreBlock and block.body is None:
        raise Unsupported(f"block '{block.name}': a transient tyre without the body's parameters "
                          "(no gradient input for its static hold) has no compiled form")
    return spec


def pack_params(block, out: list) -> None:
    packer = PACKERS.get(type(block))
    if packer is not None:
        packer(block, out)


# -- modes <-> float tuples ----------------------------------------------------------------------
def pack_mode(block, mode) -> tuple:
    t = type(block)
    if t is ClutchTransmissionBlock:
        return (float(mode[0]), float(mode[1]), float(mode[2]), float(mode[3]), float(mode[4]))
    if t is TransientSlipTyreBlock:
        return ((mode.slip_ratio, mode.damping_force_n, 0.0, 0.0) if mode.time_s is None else
                (mode.slip_ratio, mode.damping_force_n, 1.0, mode.time_s))
    if t is VehicleControllerBlock:
        return (float(mode[0]), 0.0, 0.0) if mode[1] is None else (float(mode[0]), 1.0, mode[1])
    if t is EngineControlBlock:
        return (float(mode[0]), float(mode[1]), float(mode[2]))
    if t is VehicleDynamicsBlock:
        return (float(mode),)
    if t in (ShiftIndicatorBlock, ShiftingDriverBlock):
        return (float(mode[0]), float(mode[1]))
    return ()


def unpack_mode(block, v):
    t = type(block)
    if t is ClutchTransmissionBlock:
        return DrivetrainMode(v[0] != 0.0, int(v[1]), v[2] != 0.0, v[3], v[4])
    if t is TransientSlipTyreBlock:
        return TyreState(v[0], v[1], v[3] if v[2] != 0.0 else None)
    if t is VehicleControllerBlock:
        return (int(v[0]), v[2] if v[1] != 0.0 else None)
    if t is EngineControlBlock:
        return EngineMode(v[0], v[1] != 0.0, int(v[2]))
    if t is VehicleDynamicsBlock:
        return int(v[0])
    if t in (ShiftIndicatorBlock, ShiftingDriverBlock):
        return (int(v[0]), int(v[1]))
    return None


def pack_source(block, state) -> tuple:
    """A source's state as the floats its kernel output reads."""
    if type(block) is DriverInputBlock:
        s = tuple(float(v) for v in state)
        return s + (0.0,) if len(s) == 5 else s
    if type(block) is IgnitionKeyBlock:
        return (float(state[0]),)
    if type(block) is InputTimeoutBlock:
        return (float(state[0]), float(state[1]))
    return ()


assert RESTART_FUEL_WINDOW_NS == 1_000_000_000 and UPDATE_PERIOD_NS == 100_000_000
