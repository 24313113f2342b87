"""Scripted driver: pedals and gear from a schedule file, as a scenario's ``inputs`` section.

A schedule file (``config/drivers/*_schedule.yaml``, schema :class:`DriverSchedule`) holds the same
``inputs`` a scenario has (:class:`eco_sim.config.scenario.Inputs`: throttle, brake, clutch and gear
schedules of sim time, or a shift rule on engine speed), evaluated at integer nanoseconds with
:func:`eco_sim.config.scenario.schedule_value`, so the scripted node and the headless scenario
driver give the same pedals at the same step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from eco_driver.command import PedalCommand
from eco_sim.config.loader import load
from eco_sim.config.scenario import Inputs, schedule_value, shift_gear


@dataclass(frozen=True)
class DriverSchedule:
    """A scripted drive: inputs over sim time and how long to drive."""

    name: str = field(default="", metadata={"doc": "short title"})
    duration_s: float = field(default=60.0, metadata={"min": 0.0, "min_exclusive": True, "unit": "s",
                                                      "doc": "the driver stops (safe stop) after this"})
    initial_gear: int = field(default=0, metadata={"min": 0, "unit": "-", "doc": "gear at t = 0"})
    top_gear: int = field(default=5, metadata={"min": 1, "unit": "-", "doc": "highest gear of the car"})
    shift_hold_s: float = field(default=1.0, metadata={"min": 0.0, "unit": "s",
                                                       "doc": "no automatic shift within this of the last"})
    inputs: Inputs = field(default_factory=Inputs, metadata={"doc": "schedules as in a scenario"})


def load_schedule(path: str | Path, overrides: Sequence[str] = ()) -> DriverSchedule:
    return load(DriverSchedule, path, overrides)


class ScriptedDriver:
    """Evaluates a :class:`DriverSchedule`; with a shift rule it needs the engine speed."""

    def __init__(self, schedule: DriverSchedule):
        self.schedule = schedule
        self.gear = schedule.initial_gear
        self._last_shift_ns = -int(schedule.shift_hold_s * 1e9)
        self.duration_ns = int(round(schedule.duration_s * 1e9))

    def finished(self, t_ns: int) -> bool:
        return t_ns >= self.duration_ns

    def command(self, t_ns: int, engine_speed_rad_s: float = 0.0) -> PedalCommand:
        i = self.schedule.inputs
        if i.gear is not None:
            self.gear = int(schedule_value(i.gear, t_ns))
        elif i.shift is not None and t_ns - self._last_shift_ns >= int(self.schedule.shift_hold_s * 1e9):
            new = shift_gear(i.shift, self.gear, engine_speed_rad_s, self.schedule.top_gear)
            if new != self.gear:
                self.gear, self._last_shift_ns = new, t_ns
        clutch = None if i.clutch is None else float(schedule_value(i.clutch, t_ns))
        cmd = PedalCommand(throttle=float(schedule_value(i.throttle, t_ns)),
                           brake=float(schedule_value(i.brake, t_ns)), gear=self.gear,
                           clutch=1.0 if clutch is None else clutch, clutch_override=clutch is not None)
        if self.finished(t_ns):
            return cmd.safe_stop()
        return cmd
