"""Scenario schema: which vehicle on which road, from which state, for how long, with which inputs.

A scenario file (``config/scenarios/*.yaml``) looks like this; every key is checked on load::

    name: pull-away on the flat             # free text
    vehicle: ../vehicles/eco_academy_table3.yaml   # file reference (or an inline mapping)
    road: ../roads/flat.yaml
    vehicle_overrides:                      # optional: dotted path in the vehicle -> value
      engine.inertia_kg_m2: 1.0             # applied before any --set on the command line
    initial:                                # optional; a missing key keeps the vehicle's value
      speed_m_s: 0.0                        # xdot(0), vehicle speed
      position_m: 0.0                       # x(0), arc length along the road
      gear: 0                               # i_G(0), 0 = neutral
      engine_speed_rad_s: 200.0             # omega_e(0)
      clutch_locked: false                  # start with the clutch locked (needs a gear)
      wheel_speed_rad_s: null               # omega_w(0); null = rolling without slip, xdot/r
    duration_s: 60.0                        # simulated time; a whole number of steps
    step_s: 0.001                           # output/control step h; a whole number of ns
    substeps: 1                             # RK4 sub-steps per step (step_ns divisible by it)
    output_decimation: 10                   # write every 10th step
    inputs:
      throttle: {interpolation: linear, points: [[0, 0.0], [2, 1.0]]}   # alpha_in, 0..1
      brake: 0.0                            # beta, 0..1; a number is a constant schedule
      clutch: null                          # gamma override 0..1; null = the vehicle controller
      gear: {points: [[0, 1], [10, 2]]}     # gear index, held between breakpoints
      # or, instead of gear:  shift: {up_rpm: 3000, down_rpm: 1500, min_gear: 1, max_gear: 5}

Time in a run is integer nanoseconds: ``step_s``, ``duration_s`` and every breakpoint time are
converted exactly (from their decimal value) with :func:`seconds_to_ns`, and a value that is not a
whole number of nanoseconds is rejected. :func:`schedule_value` evaluates a schedule at an integer
time, comparing in nanoseconds, so a breakpoint is hit exactly and nothing drifts.

Initial conditions have one value after loading: ``Scenario.initial`` holds every field resolved,
and the vehicle's own ``initial_*`` parameters (engine, gearbox, body) are set to the same values.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from bisect import bisect_right
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path
from typing import Any, Literal, Optional, Sequence, Union

from eco_sim.config.bounds import Bounds
from eco_sim.config.loader import InvalidField, load
from eco_sim.models.parameters import RoadParams, VehicleParams
from eco_sim.models.tyre import stable_step_limit_s

__all__ = [
    "Scenario",
    "InitialConditions",
    "Inputs",
    "PedalSchedule",
    "GearSchedule",
    "ShiftStrategy",
    "load_scenario",
    "seconds_to_ns",
    "schedule_value",
    "shift_gear",
    "RPM_TO_RAD_S",
]

NS_PER_S = 1_000_000_000
RPM_TO_RAD_S = 2.0 * math.pi / 60.0
"""One revolution per minute in rad/s."""


def seconds_to_ns(value_s: float) -> int:
    """Exact integer nanoseconds of a time in seconds, from its shortest decimal form.

    ``0.001`` gives 1_000_000 exactly (not ``int(0.001 * 1e9)``, which float rounding may spoil).
    Raises ``ValueError`` if the value is not finite or not a whole number of nanoseconds.
    """
    if isinstance(value_s, bool) or not isinstance(value_s, (int, float)) or not math.isfinite(value_s):
        raise ValueError(f"a finite time in seconds, got {value_s!r}")
    ns = Decimal(repr(value_s)) * NS_PER_S if isinstance(value_s, float) else Decimal(value_s) * NS_PER_S
    if ns != ns.to_integral_value():
        raise ValueError(f"{value_s!r} s is not a whole number of nanoseconds")
    return int(ns)


def _time_ns(value_s: float, field_name: str, must_be_positive: bool = False) -> int:
    try:
        ns = seconds_to_ns(value_s)
    except ValueError as e:
        raise InvalidField(field_name, value_s, f"a whole number of nanoseconds ({e})") from None
    if must_be_positive and ns <= 0:
        raise InvalidField(field_name, value_s, "a time > 0 s of at least 1 ns")
    return ns


_PEDAL_RANGE = (0.0, 1.0)


@dataclass(frozen=True)
class PedalSchedule:
    """A pedal position over time: breakpoints ``[time_s, value]`` with hold or linear interpolation.

    ``hold``: the value of the last breakpoint at or before t. ``linear``: straight lines between
    breakpoints. Before the first breakpoint the first value holds; after the last, the last value.
    Times are ≥ 0, strictly increasing and whole nanoseconds; values lie in [0, 1].
    """

    points: tuple[tuple[float, float], ...] = field(
        metadata={"unit": "s, -", "doc": "breakpoints [time_s, value]; value 0..1"})
    interpolation: Literal["hold", "linear"] = field(
        default="hold", metadata={"doc": "hold: step at each breakpoint; linear: ramps between them"})
    times_ns: tuple[int, ...] = field(init=False, repr=False, compare=False)
    values: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "points", tuple(tuple(p) for p in self.points))
        times, values = _check_points(self.points, _PEDAL_RANGE, integer_values=False)
        object.__setattr__(self, "times_ns", times)
        object.__setattr__(self, "values", values)

    @classmethod
    def constant(cls, value: float) -> "PedalSchedule":
        return cls(points=((0.0, float(value)),))


@dataclass(frozen=True)
class GearSchedule:
    """A gear index over time: breakpoints ``[time_s, gear]``, held from each breakpoint on.

    Gear 0 is neutral; the largest index is checked against the vehicle's gear count on load.
    """

    points: tuple[tuple[float, int], ...] = field(
        metadata={"unit": "s, -", "doc": "breakpoints [time_s, gear index]; 0 = neutral"})
    times_ns: tuple[int, ...] = field(init=False, repr=False, compare=False)
    values: tuple[int, ...] = field(init=False, repr=False, compare=False)

    interpolation = "hold"

    def __post_init__(self):
        object.__setattr__(self, "points", tuple(tuple(p) for p in self.points))
        times, values = _check_points(self.points, (0, None), integer_values=True)
        object.__setattr__(self, "times_ns", times)
        object.__setattr__(self, "values", values)

    @classmethod
    def constant(cls, gear: int) -> "GearSchedule":
        return cls(points=((0.0, int(gear)),))


def _check_points(points, value_range, integer_values: bool):
    if not points:
        raise InvalidField("points", list(points), "at least one breakpoint [time_s, value]")
    lo, hi = value_range
    times: list[int] = []
    values = []
    for i, (t_s, v) in enumerate(points):
        t_ns = _time_ns(t_s, f"points[{i}][0]")
        if t_ns < 0:
            raise InvalidField(f"points[{i}][0]", t_s, "a time >= 0 s")
        if times and t_ns <= times[-1]:
            raise InvalidField(f"points[{i}][0]", t_s,
                               f"a time after the previous breakpoint's {points[i - 1][0]!r} s "
                               f"(breakpoint times strictly increasing)")
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            what = "a gear index" if integer_values else "a pedal position"
            rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
            raise InvalidField(f"points[{i}][1]", v, f"{what} {rng}")
        times.append(t_ns)
        values.append(int(v) if integer_values else float(v))
    return tuple(times), tuple(values)


def schedule_value(schedule: PedalSchedule | GearSchedule, time_ns: int) -> float | int:
    """Value of ``schedule`` at integer time ``time_ns`` (pure, deterministic).

    Compares breakpoints in nanoseconds: at a breakpoint time the value is exactly that
    breakpoint's value. ``hold`` returns the value of the last breakpoint at or before the time;
    ``linear`` interpolates ``v0 + (v1 - v0) * (t - t0) / (t1 - t0)`` with the offsets as integers.
    Before the first breakpoint the first value applies; after the last, the last value.
    """
    times = schedule.times_ns
    values = schedule.values
    i = bisect_right(times, time_ns) - 1
    if i < 0:
        return values[0]
    if i >= len(times) - 1 or schedule.interpolation == "hold":
        return values[i]
    t0 = times[i]
    v0 = values[i]
    return v0 + (values[i + 1] - v0) * ((time_ns - t0) / (times[i + 1] - t0))


@dataclass(frozen=True)
class ShiftStrategy:
    """A simple automatic shift rule: up at ``up_rpm``, down at ``down_rpm``, one gear at a time.

    ``down_rpm`` must stay below the engine speed just after an up-shift at ``up_rpm``
    (``up_rpm · G_{n+1}/G_n`` for every pair of gears used), or the rule would hunt; checked on load
    against the vehicle's gear ratios.
    """

    up_rpm: float = field(metadata={"unit": "rev/min", "symbol": "omega_up", "min": 0.0,
                                    "min_exclusive": True,
                                    "doc": "engine speed at or above which the next gear is taken"})
    down_rpm: float = field(metadata={"unit": "rev/min", "symbol": "omega_down", "min": 0.0,
                                      "doc": "engine speed at or below which the gear below is taken"})
    min_gear: int = field(default=1, metadata={"unit": "-", "min": 1,
                                               "doc": "lowest gear the rule selects (pull-away gear)"})
    max_gear: Optional[int] = field(default=None, metadata={"unit": "-", "min": 1,
                                                            "doc": "highest gear; null = top gear"})

    def __post_init__(self):
        if self.down_rpm >= self.up_rpm:
            raise InvalidField("down_rpm", self.down_rpm, f"less than up_rpm ({self.up_rpm} rev/min)")
        if self.max_gear is not None and self.max_gear < self.min_gear:
            raise InvalidField("max_gear", self.max_gear, f">= min_gear ({self.min_gear})")

    @functools.cached_property      # read at every step start of a shifting drive
    def up_rad_s(self) -> float:
        return self.up_rpm * RPM_TO_RAD_S

    @functools.cached_property
    def down_rad_s(self) -> float:
        return self.down_rpm * RPM_TO_RAD_S


def shift_gear(strategy: ShiftStrategy, gear: int, engine_speed_rad_s: float, top_gear: int) -> int:
    """Gear the shift rule asks for, given the current gear and engine speed (pure).

    In neutral (0) it asks for ``min_gear``; at or above ``up_rpm`` for one gear up, at or below
    ``down_rpm`` for one gear down, never outside [min_gear, max_gear or top_gear].
    """
    high = strategy.max_gear or top_gear
    if high > top_gear:
        high = top_gear
    if gear == 0:
        return strategy.min_gear
    if engine_speed_rad_s >= strategy.up_rad_s and gear < high:
        return gear + 1
    if engine_speed_rad_s <= strategy.down_rad_s and gear > strategy.min_gear:
        return gear - 1
    return gear


PedalInput = Union[float, PedalSchedule]


@dataclass(frozen=True)
class Inputs:
    """The driver's inputs over time. A plain number is a constant schedule.

    After loading, ``throttle`` and ``brake`` are :class:`PedalSchedule`, ``clutch`` a
    :class:`PedalSchedule` or None (the vehicle controller's launch clutch, §5.6), ``gear`` a
    :class:`GearSchedule` or None, ``shift`` a :class:`ShiftStrategy` or None. ``gear`` and ``shift``
    exclude each other; with neither the car stays in its initial gear.
    """

    throttle: PedalInput = field(default=0.0, metadata={"symbol": "alpha_in", "unit": "-",
                                                        "doc": "throttle demand 0..1"})
    brake: PedalInput = field(default=0.0, metadata={"symbol": "beta", "unit": "-",
                                                     "doc": "brake pedal 0..1"})
    clutch: Optional[PedalInput] = field(default=None, metadata={
        "symbol": "gamma", "unit": "-",
        "doc": "clutch pedal override 0..1 (1 = fully up); null = vehicle controller"})
    gear: Optional[Union[int, GearSchedule]] = field(default=None, metadata={
        "symbol": "i_G", "unit": "-", "doc": "gear index schedule; 0 = neutral"})
    shift: Optional[ShiftStrategy] = field(default=None, metadata={
        "doc": "automatic shift rule instead of a gear schedule"})

    def __post_init__(self):
        for name in ("throttle", "brake", "clutch"):
            value = getattr(self, name)
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                if not 0.0 <= value <= 1.0:
                    raise InvalidField(name, value, "a pedal position in [0, 1]")
                object.__setattr__(self, name, PedalSchedule.constant(value))
        if isinstance(self.gear, int) and not isinstance(self.gear, bool):
            if self.gear < 0:
                raise InvalidField("gear", self.gear, "a gear index >= 0")
            object.__setattr__(self, "gear", GearSchedule.constant(self.gear))
        if self.gear is not None and self.shift is not None:
            raise InvalidField("shift", "both 'gear' and 'shift'",
                               "either a gear schedule or a shift strategy, not both")


@dataclass(frozen=True)
class InitialConditions:
    """State at t = 0. A key left out keeps the vehicle file's ``initial_*`` value."""

    speed_m_s: Optional[float] = field(default=None, metadata={
        "unit": "m/s", "symbol": "xdot(0)", "doc": "vehicle speed"})
    position_m: Optional[float] = field(default=None, metadata={
        "unit": "m", "symbol": "x(0)", "doc": "arc length along the road"})
    gear: Optional[int] = field(default=None, metadata={
        "unit": "-", "symbol": "i_G(0)", "min": 0, "doc": "gear index, 0 = neutral"})
    engine_speed_rad_s: Optional[float] = field(default=None, metadata={
        "unit": "rad/s", "symbol": "omega_e(0)", "min": 0.0,
        "doc": "engine speed; with a locked clutch it follows from the wheel speed"})
    clutch_locked: bool = field(default=False, metadata={
        "doc": "start with the clutch locked (engine and wheel rigidly coupled, eqs 5-6)"})
    wheel_speed_rad_s: Optional[float] = field(default=None, metadata={
        "unit": "rad/s", "symbol": "omega_w(0)",
        "doc": "wheel speed; null = rolling without slip, xdot(0)/r"})


MIN_STEP_S = 1e-5
"""Smallest step a scenario may give, s: ten times finer than the convergence study's reference
(1e-4 s); below it a run takes days and gains nothing."""
MAX_STEP_COUNT = 10 ** 8
"""Most steps one run may take: at the 5 ms default step 5.8 days of sim time, some tens of
minutes of wall time headless."""


@dataclass(frozen=True)
class Scenario:
    """One run: vehicle, road, initial state, time grid and inputs (see the module docstring)."""

    vehicle: VehicleParams = field(metadata={"doc": "vehicle file (or inline mapping)"})
    road: RoadParams = field(metadata={"doc": "road file (or inline mapping)"})
    duration_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                        "doc": "simulated time, a whole number of steps"})
    step_s: float = field(metadata={"unit": "s", "symbol": "h", "bounds": Bounds(MIN_STEP_S, 1.0),
                                    "doc": "step (whole nanoseconds)"})
    name: str = field(default="", metadata={"doc": "short title"})
    description: str = field(default="", metadata={"doc": "what the scenario shows"})
    substeps: int = field(default=1, metadata={"unit": "-", "min": 1,
                                               "doc": "RK4 sub-steps per step"})
    output_decimation: int = field(default=1, metadata={"unit": "-", "min": 1,
                                                        "doc": "write every N-th step"})
    initial: InitialConditions = field(default_factory=InitialConditions,
                                       metadata={"doc": "state at t = 0"})
    inputs: Inputs = field(default_factory=Inputs, metadata={"doc": "driver inputs over time"})
    vehicle_overrides: dict[str, Any] = field(
        default_factory=dict, metadata={"overrides_of": "vehicle",
                                        "doc": "dotted vehicle parameter path -> value"})
    step_ns: int = field(init=False, compare=False)
    duration_ns: int = field(init=False, compare=False)
    step_count: int = field(init=False, compare=False)

    def __post_init__(self):
        step_ns = _time_ns(self.step_s, "step_s", must_be_positive=True)
        duration_ns = _time_ns(self.duration_s, "duration_s", must_be_positive=True)
        if duration_ns % step_ns:
            raise InvalidField("duration_s", self.duration_s,
                               f"a whole number of steps of {self.step_s!r} s")
        if step_ns % self.substeps:
            raise InvalidField("substeps", self.substeps,
                               f"a divisor of the step, {step_ns} ns, so that sub-steps are whole ns")
        if duration_ns // step_ns > MAX_STEP_COUNT:
            raise InvalidField("duration_s", self.duration_s,
                               f"at most {MAX_STEP_COUNT:.0e} steps of {self.step_s!r} s "
                               f"(this is {duration_ns // step_ns:.3g}): a longer step or a "
                               f"shorter run")
        object.__setattr__(self, "step_ns", step_ns)
        object.__setattr__(self, "duration_ns", duration_ns)
        object.__setattr__(self, "step_count", duration_ns // step_ns)
        self._check_gears()
        initial, vehicle = _resolve_initial(self.initial, self.vehicle)
        object.__setattr__(self, "initial", initial)
        object.__setattr__(self, "vehicle", vehicle)
        self._check_step_limit()

    def _check_step_limit(self):
        """The transient tyre's coupling is stable up to a sub-step fixed by the vehicle
        (:func:`eco_sim.models.tyre.stable_step_limit_s`); a larger one is rejected here."""
        v = self.vehicle
        if v.tyre.model != "transient":
            return
        limit_s = stable_step_limit_s(v.tyre, v.tyre_normal_force_n, v.wheel.inertia_kg_m2,
                                      v.body.mass_kg)
        if self.step_ns * 1e-9 / self.substeps > limit_s:
            raise InvalidField("step_s", self.step_s,
                               f"a sub-step (step_s / substeps = {self.step_s!r} / {self.substeps}) "
                               f"of at most {limit_s * 1e3:.2f} ms, the stable limit of this "
                               "vehicle's tyre (eco_sim.models.tyre.stable_step_limit_s); "
                               "a smaller step or more substeps")

    def _check_gears(self):
        ratios = self.vehicle.gearbox.gear_ratios
        top = len(ratios)
        gear = self.inputs.gear
        if gear is not None:
            for i, g in enumerate(gear.values):
                if g > top:
                    raise InvalidField(f"inputs.gear.points[{i}][1]", g,
                                       f"a gear index 0..{top} (the vehicle has {top} gears)")
        if self.initial.gear is not None and self.initial.gear > top:
            raise InvalidField("initial.gear", self.initial.gear,
                               f"a gear index 0..{top} (the vehicle has {top} gears)")
        shift = self.inputs.shift
        if shift is not None:
            high = shift.max_gear if shift.max_gear is not None else top
            if high > top:
                raise InvalidField("inputs.shift.max_gear", shift.max_gear,
                                   f"a gear 1..{top} (the vehicle has {top} gears)")
            if shift.min_gear > top:
                raise InvalidField("inputs.shift.min_gear", shift.min_gear, f"a gear 1..{top}")
            for n in range(shift.min_gear, high):
                after_rpm = shift.up_rpm * ratios[n] / ratios[n - 1]
                if shift.down_rpm >= after_rpm:
                    raise InvalidField(
                        "inputs.shift.down_rpm", shift.down_rpm,
                        f"less than {after_rpm:.0f} rev/min, the engine speed just after an "
                        f"up-shift {n}->{n + 1} at {shift.up_rpm:g} rev/min, or the rule would hunt")

    def input_at(self, time_ns: int) -> tuple[float, float, float | None, int | None]:
        """Scheduled (throttle, brake, clutch or None, gear or None) at ``time_ns``."""
        i = self.inputs
        return (schedule_value(i.throttle, time_ns), schedule_value(i.brake, time_ns),
                None if i.clutch is None else schedule_value(i.clutch, time_ns),
                None if i.gear is None else schedule_value(i.gear, time_ns))


def _resolve_initial(initial: InitialConditions, vehicle: VehicleParams):
    """Fill the initial state from the vehicle where the scenario leaves it out; make both agree."""
    speed = initial.speed_m_s if initial.speed_m_s is not None else vehicle.body.initial_speed_m_s
    position = initial.position_m if initial.position_m is not None else vehicle.body.initial_position_m
    gear = initial.gear if initial.gear is not None else vehicle.gearbox.initial_gear
    radius = vehicle.tyre.radius_m
    wheel = initial.wheel_speed_rad_s if initial.wheel_speed_rad_s is not None else speed / radius
    engine = initial.engine_speed_rad_s
    if initial.clutch_locked:
        if gear == 0:
            raise InvalidField("initial.clutch_locked", True,
                               "false in neutral (gear 0): a locked clutch needs a gear")
        locked_speed = vehicle.gearbox.gear_ratios[gear - 1] * wheel
        if engine is not None and not math.isclose(engine, locked_speed, rel_tol=1e-9, abs_tol=1e-9):
            raise InvalidField("initial.engine_speed_rad_s", engine,
                               f"G*omega_w = {locked_speed!r} rad/s with the clutch locked in gear "
                               f"{gear}, or no value")
        engine = locked_speed
    elif engine is None:
        engine = vehicle.engine.initial_speed_rad_s
    if engine < 0.0:
        raise InvalidField("initial.engine_speed_rad_s", engine, "a speed >= 0 rad/s")
    resolved = InitialConditions(speed_m_s=speed, position_m=position, gear=gear,
                                 engine_speed_rad_s=engine, clutch_locked=initial.clutch_locked,
                                 wheel_speed_rad_s=wheel)
    vehicle = dataclasses.replace(
        vehicle,
        engine=dataclasses.replace(vehicle.engine, initial_speed_rad_s=engine),
        gearbox=dataclasses.replace(vehicle.gearbox, initial_gear=gear),
        body=dataclasses.replace(vehicle.body, initial_speed_m_s=speed, initial_position_m=position))
    return resolved, vehicle


resolve_initial = _resolve_initial
"""``(initial, vehicle)``: the initial state filled from the vehicle and the vehicle made to agree."""


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> Scenario:
    """Load and validate a scenario file with its vehicle and road (``--set`` ``overrides`` last)."""
    return load(Scenario, path, overrides)
