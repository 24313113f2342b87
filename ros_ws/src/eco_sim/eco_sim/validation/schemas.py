"""Schemas of the validation scenario files (``config/scenarios/validation/*.yaml``).

The full-vehicle tests use the ordinary scenario schema (:class:`eco_sim.config.scenario.Scenario`),
wrapped where a test needs more than one run. The subsystem tests of §8.2 and §8.3 drive one
subsystem with prescribed inputs, so their files name the subsystem's parameters and input
schedules directly. All are read with the project's config loader
(:func:`eco_sim.config.loader.load`): unknown keys, wrong types and out-of-range values are errors
that name file, field and value.

A :class:`Schedule` is a signal over time like a pedal schedule, but with any real value (a torque,
a force, a gradient): breakpoints ``[time_s, value]``, held or linearly interpolated, compared in
integer nanoseconds (:func:`eco_sim.config.scenario.schedule_value`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Optional, Union

from eco_sim.config.loader import InvalidField, load
from eco_sim.config.scenario import Scenario, seconds_to_ns
from eco_sim.models.parameters import (ClutchParams, EngineParams, GearboxParams, RoadParams,
                                       VehicleBodyParams, VehicleParams, WheelParams)

__all__ = ["Schedule", "ClutchTestScenario", "BodyTestScenario", "Sweep", "GearSetTest",
           "FuelEfficiencyTest", "CruiseControl", "ConvergenceStudy", "ConvergenceCase",
           "SCHEMA_OF_FILE", "load_validation_file"]


def _ns(value_s: float, name: str, positive: bool = False) -> int:
    try:
        ns = seconds_to_ns(value_s)
    except ValueError as e:
        raise InvalidField(name, value_s, f"a whole number of nanoseconds ({e})") from None
    if ns < 0 or (positive and ns == 0):
        raise InvalidField(name, value_s, "a time > 0 s" if positive else "a time >= 0 s")
    return ns


@dataclass(frozen=True)
class Schedule:
    """A real-valued input over time: breakpoints ``[time_s, value]``, hold or linear.

    Hold: the value of the last breakpoint at or before t. Linear: straight lines between them.
    Before the first breakpoint the first value holds, after the last the last one. Times are
    >= 0 s, strictly increasing, whole nanoseconds; values are finite.
    """

    points: tuple[tuple[float, float], ...] = field(
        metadata={"unit": "s, SI", "doc": "breakpoints [time_s, value]"})
    interpolation: Literal["hold", "linear"] = field(
        default="hold", metadata={"doc": "hold: step at each breakpoint; linear: ramps"})
    times_ns: tuple[int, ...] = field(init=False, repr=False, compare=False)
    values: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        points = tuple(tuple(p) for p in self.points)
        if not points:
            raise InvalidField("points", [], "at least one breakpoint [time_s, value]")
        times = []
        for i, (t_s, v) in enumerate(points):
            t = _ns(t_s, f"points[{i}][0]")
            if times and t <= times[-1]:
                raise InvalidField(f"points[{i}][0]", t_s, "a time after the previous breakpoint")
            if not math.isfinite(v):
                raise InvalidField(f"points[{i}][1]", v, "a finite value")
            times.append(t)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "times_ns", tuple(times))
        object.__setattr__(self, "values", tuple(float(v) for _, v in points))

    @classmethod
    def constant(cls, value: float) -> "Schedule":
        return cls(points=((0.0, float(value)),))


ScheduleInput = Union[float, Schedule]


def _as_schedule(obj, name: str) -> None:
    value = getattr(obj, name)
    if not isinstance(value, Schedule):
        object.__setattr__(obj, name, Schedule.constant(value))


class _TimeGrid:
    """Mixin: ``duration_s`` and ``step_s`` as exact integer nanoseconds, a whole number of steps."""

    def _grid(self):
        step = _ns(self.step_s, "step_s", positive=True)
        duration = _ns(self.duration_s, "duration_s", positive=True)
        if duration % step:
            raise InvalidField("duration_s", self.duration_s, f"a whole number of {self.step_s!r} s steps")
        object.__setattr__(self, "step_ns", step)
        object.__setattr__(self, "step_count", duration // step)


@dataclass(frozen=True)
class ClutchTestScenario(_TimeGrid):
    """§8.2: clutch and transmission alone, engine torque and clutch pedal prescribed, no wheel load.

    The subsystem is :class:`eco_sim.models.clutch_transmission.ClutchTransmissionBlock` with one
    gear (``gearbox.gear_ratios: [G]``, ``initial_gear: 1``), wheel torque T_w = 0 and no brake.
    """

    engine: EngineParams = field(metadata={"doc": "I_e, b_e and omega_e(0) (the map is not used)"})
    wheel: WheelParams = field(metadata={"doc": "I_w, b_w"})
    clutch: ClutchParams = field(metadata={"doc": "T_cl,max"})
    gearbox: GearboxParams = field(metadata={"doc": "the one gear ratio G, initial_gear 1"})
    initial_wheel_speed_rad_s: float = field(metadata={"unit": "rad/s", "symbol": "omega_w(0)",
                                                       "doc": "wheel speed at t = 0"})
    engine_torque_nm: ScheduleInput = field(metadata={"unit": "N m", "symbol": "T_e",
                                                      "doc": "engine torque over time"})
    clutch_pedal: ScheduleInput = field(metadata={"unit": "-", "symbol": "gamma",
                                                  "doc": "clutch pedal, 0 down (open) .. 1 up"})
    duration_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                        "doc": "simulated time"})
    step_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True, "max": 1.0,
                                    "doc": "step h"})
    name: str = field(default="", metadata={"doc": "short title"})
    description: str = field(default="", metadata={"doc": "what the test shows"})
    output_decimation: int = field(default=1, metadata={"unit": "-", "min": 1,
                                                        "doc": "record every N-th step"})
    step_ns: int = field(init=False, compare=False)
    step_count: int = field(init=False, compare=False)

    def __post_init__(self):
        _as_schedule(self, "engine_torque_nm")
        _as_schedule(self, "clutch_pedal")
        if len(self.gearbox.gear_ratios) != 1 or self.gearbox.initial_gear != 1:
            raise InvalidField("gearbox", self.gearbox.gear_ratios,
                               "one gear ratio with initial_gear: 1 (the subsystem test is in gear)")
        self._grid()


BODY_SWEEP_PARAMETERS = ("mass_kg", "frontal_area_m2", "drag_coefficient",
                         "rolling_resistance_coefficient", "air_density_kg_m3", "gravity_m_s2",
                         "initial_speed_m_s")


@dataclass(frozen=True)
class Sweep:
    """One body parameter run at several values (one trace each)."""

    parameter: Literal["mass_kg", "frontal_area_m2", "drag_coefficient",
                       "rolling_resistance_coefficient", "air_density_kg_m3", "gravity_m_s2",
                       "initial_speed_m_s"] = field(metadata={"doc": "VehicleBodyParams field"})
    values: tuple[float, ...] = field(metadata={"unit": "SI", "doc": "one run per value"})

    def __post_init__(self):
        object.__setattr__(self, "values", tuple(self.values))
        if not self.values:
            raise InvalidField("values", [], "at least one value")


@dataclass(frozen=True)
class BodyTestScenario(_TimeGrid):
    """§8.3: vehicle dynamics alone (eq 10), tyre force and road gradient prescribed over time.

    The subsystem is :class:`eco_sim.models.vehicle_dynamics.VehicleDynamicsBlock`; ``sweep`` runs
    it once per value of one body parameter, the rest as in ``body``.
    """

    body: VehicleBodyParams = field(metadata={"doc": "m, A, C_d, C_RR, rho, g, x(0), xdot(0)"})
    tyre_force_n: ScheduleInput = field(metadata={"unit": "N", "symbol": "F_w",
                                                  "doc": "tyre force over time"})
    gradient_rad: ScheduleInput = field(metadata={"unit": "rad", "symbol": "theta",
                                                  "doc": "road gradient over time"})
    duration_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                        "doc": "simulated time"})
    step_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True, "max": 1.0,
                                    "doc": "step h"})
    sweep: Optional[Sweep] = field(default=None, metadata={"doc": "one run per value; null: one run"})
    name: str = field(default="", metadata={"doc": "short title"})
    description: str = field(default="", metadata={"doc": "what the test shows"})
    output_decimation: int = field(default=1, metadata={"unit": "-", "min": 1,
                                                        "doc": "record every N-th step"})
    step_ns: int = field(init=False, compare=False)
    step_count: int = field(init=False, compare=False)

    def __post_init__(self):
        _as_schedule(self, "tyre_force_n")
        _as_schedule(self, "gradient_rad")
        self._grid()
        for value in self.cases_values():
            self.body_for(value)  # bounds of every swept value, checked on load

    def cases_values(self) -> tuple:
        return self.sweep.values if self.sweep else (None,)

    def body_for(self, value) -> VehicleBodyParams:
        """The body parameters of one run of the sweep (``value`` None: ``body`` itself)."""
        if value is None:
            return self.body
        try:
            return dataclasses.replace(self.body, **{self.sweep.parameter: value})
        except ValueError as e:
            raise InvalidField("sweep.values", value, f"a valid {self.sweep.parameter} ({e})") from None


@dataclass(frozen=True)
class GearSetTest:
    """§8.4 first test: one drive, run once per gear set (Table 2)."""

    drive: Scenario = field(metadata={"doc": "the drive (a scenario file or inline mapping)"})
    gear_sets: dict[str, GearboxParams] = field(metadata={"doc": "label -> gear set (files)"})
    name: str = field(default="", metadata={"doc": "short title"})
    description: str = field(default="", metadata={"doc": "what the test shows"})

    def __post_init__(self):
        if len(self.gear_sets) < 2:
            raise InvalidField("gear_sets", list(self.gear_sets), "at least two gear sets to compare")

    def scenario_for(self, label: str) -> Scenario:
        """The drive with gear set ``label`` fitted (initial gear kept)."""
        d = self.drive
        gearbox = dataclasses.replace(self.gear_sets[label], initial_gear=d.vehicle.gearbox.initial_gear)
        vehicle = dataclasses.replace(d.vehicle, gearbox=gearbox)
        return dataclasses.replace(d, vehicle=vehicle)


@dataclass(frozen=True)
class CruiseControl:
    """The test driver's PI speed control on throttle, around a feed-forward from the maps."""

    proportional_gain_s_m: float = field(metadata={"unit": "s/m", "min": 0.0,
                                                   "doc": "throttle per m/s of speed error"})
    integral_gain_1_m: float = field(metadata={"unit": "1/m", "min": 0.0,
                                               "doc": "throttle per m of integrated speed error"})


@dataclass(frozen=True)
class FuelEfficiencyTest(_TimeGrid):
    """§8.4 second test: steady speeds in each gear, fuel efficiency eta = xdot rho_f / f_dot (eq 25).

    Each (gear, speed) point whose engine speed lies inside ``engine_speed_range_rpm`` starts at
    that speed with the clutch locked and is held there by :class:`CruiseControl` for
    ``duration_s``; eta is averaged over the last ``measure_s``.
    """

    vehicle: VehicleParams = field(metadata={"doc": "Table 5 vehicle with the Table 4 gears"})
    road: RoadParams = field(metadata={"doc": "a level road"})
    speeds_m_s: tuple[float, ...] = field(metadata={"unit": "m/s", "min": 0.0, "min_exclusive": True,
                                                    "doc": "steady vehicle speeds"})
    gears: tuple[int, ...] = field(metadata={"unit": "-", "min": 1, "doc": "gear indices tried"})
    engine_speed_range_rpm: tuple[float, float] = field(
        metadata={"unit": "rev/min", "min": 0.0, "doc": "engine speeds a point may use [low, high]"})
    cruise: CruiseControl = field(metadata={"doc": "speed control gains"})
    duration_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                        "doc": "simulated time per point"})
    measure_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                       "doc": "averaging window at the end of each run"})
    step_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True, "max": 1.0,
                                    "doc": "step h"})
    name: str = field(default="", metadata={"doc": "short title"})
    description: str = field(default="", metadata={"doc": "what the test shows"})
    output_decimation: int = field(default=1, metadata={"unit": "-", "min": 1,
                                                        "doc": "record every N-th step"})
    step_ns: int = field(init=False, compare=False)
    step_count: int = field(init=False, compare=False)

    def __post_init__(self):
        self._grid()
        top = self.vehicle.gearbox.gear_count
        for i, g in enumerate(self.gears):
            if g > top:
                raise InvalidField(f"gears[{i}]", g, f"a gear 1..{top}")
        lo, hi = self.engine_speed_range_rpm
        if not lo < hi:
            raise InvalidField("engine_speed_range_rpm", [lo, hi], "[low, high] with low < high")
        if self.measure_s > self.duration_s:
            raise InvalidField("measure_s", self.measure_s, f"<= duration_s ({self.duration_s} s)")


@dataclass(frozen=True)
class ConvergenceCase:
    """One drive of the step-size study: a scenario file, cut to ``duration_s``."""

    scenario: Path = field(metadata={"unit": "path", "doc": "scenario file (Scenario schema)"})
    duration_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                        "doc": "part of the drive that is compared"})


@dataclass(frozen=True)
class ConvergenceStudy:
    """Step-size convergence: each case at every step, against a much finer reference step."""

    cases: dict[str, ConvergenceCase] = field(metadata={"doc": "label -> drive"})
    steps_s: tuple[float, ...] = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                                 "doc": "steps compared, ascending"})
    reference_step_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                              "doc": "the reference (much finer) step"})
    sample_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                      "doc": "comparison grid; a multiple of every step"})
    default_step_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                            "doc": "the step whose error bounds are asserted"})
    bounds: dict[str, float] = field(metadata={"unit": "SI", "min": 0.0,
                                               "doc": "quantity -> max error at the default step"})
    name: str = field(default="", metadata={"doc": "short title"})
    description: str = field(default="", metadata={"doc": "what the study shows"})

    def __post_init__(self):
        steps = tuple(self.steps_s)
        object.__setattr__(self, "steps_s", steps)
        if list(steps) != sorted(set(steps)) or len(steps) < 2:
            raise InvalidField("steps_s", list(steps), "two or more steps, strictly ascending")
        sample = _ns(self.sample_s, "sample_s", positive=True)
        ref = _ns(self.reference_step_s, "reference_step_s", positive=True)
        for i, h in enumerate(steps + (self.reference_step_s,)):
            ns = _ns(h, f"steps_s[{i}]", positive=True)
            if sample % ns:
                raise InvalidField("sample_s", self.sample_s, f"a multiple of every step ({h!r} s)")
        if ref * 5 > _ns(steps[0], "steps_s[0]"):
            raise InvalidField("reference_step_s", self.reference_step_s,
                               f"at most a fifth of the smallest step ({steps[0]!r} s)")
        if self.default_step_s not in steps:
            raise InvalidField("default_step_s", self.default_step_s, f"one of steps_s {list(steps)}")
        unknown = set(self.bounds) - set(QUANTITIES)
        if unknown:
            raise InvalidField("bounds", sorted(unknown), f"keys among {list(QUANTITIES)}")


QUANTITIES = {
    "speed_m_s": "body.speed_m_s",
    "position_m": "body.position_m",
    "engine_speed_rad_s": "drivetrain.engine_speed_rad_s",
    "fuel_used_kg": "fuel.fuel_used_kg",
}
"""Quantities of the convergence study: name -> recorded signal."""


SCHEMA_OF_FILE = {
    "clutch_transmission.yaml": ClutchTestScenario,
    "body_inertia.yaml": BodyTestScenario,
    "body_aero.yaml": BodyTestScenario,
    "body_rolling.yaml": BodyTestScenario,
    "body_gravity.yaml": BodyTestScenario,
    "gear_sets.yaml": GearSetTest,
    "fuel_efficiency.yaml": FuelEfficiencyTest,
    "convergence.yaml": ConvergenceStudy,
    "pull_away_convergence.yaml": Scenario,
    "mixed_600s.yaml": Scenario,
}
"""Each file of ``config/scenarios/validation/`` and the schema it is read with."""


def load_validation_file(path, overrides=()):
    """Load a validation file with the schema :data:`SCHEMA_OF_FILE` names for it."""
    path = Path(path)
    try:
        schema = SCHEMA_OF_FILE[path.name]
    except KeyError:
        raise ValueError(f"{path}: not a validation file (known: {', '.join(SCHEMA_OF_FILE)})") from None
    return load(schema, path, overrides)
