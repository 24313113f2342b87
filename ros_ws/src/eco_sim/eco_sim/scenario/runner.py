"""Run a scenario headless: build the vehicle diagram with the scenario's driver, step, record.

:func:`build_simulation` turns a loaded :class:`~eco_sim.config.scenario.Scenario` into a
:class:`~eco_sim.framework.simulator.Simulator` and an initialised context; :func:`run_scenario`
advances it to the end and keeps every signal of every ``output_decimation``-th step (and the first
and last) in a :class:`RunResult`. Nothing here knows about ROS: the ROS executor runs the very
same diagram, which is why both give the same numbers to the last bit.
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from eco_sim.config.scenario import Scenario
from eco_sim.framework.block import SourceBlock
from eco_sim.framework.context import Context, EventRecord
from eco_sim.framework.diagram import DiagramBuilder
from eco_sim.framework.simulator import Simulator
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.road import Road
from eco_sim.models.vehicle import build_vehicle_diagram
from eco_sim.scenario.driver_blocks import ScheduledDriverBlock, ShiftingDriverBlock

DRIVER_BLOCK = "driver"


def scenario_driver(scenario: Scenario) -> SourceBlock:
    """The driver block the scenario's inputs describe (schedules, or schedules + shift rule)."""
    inputs = scenario.inputs
    gear0 = scenario.initial.gear
    if inputs.shift is not None:
        return ShiftingDriverBlock(DRIVER_BLOCK, inputs, inputs.shift,
                                   scenario.vehicle.gearbox.gear_count, gear0,
                                   hold_s=scenario.vehicle.controller.gear_change_time_s)
    return ScheduledDriverBlock(DRIVER_BLOCK, inputs, gear0)


def build_simulation(scenario: Scenario, driver=None, tyre_model: str | None = None,
                     builder: DiagramBuilder | None = None,
                     engine: str = "python") -> tuple[Simulator, Context]:
    """The scenario's vehicle on its road with ``driver`` (default: the scenario's own driver);
    ``engine``: the simulator's (``"python"`` or ``"numba"``, :class:`Simulator`)."""
    vehicle = scenario.vehicle
    engine_map = EngineMap.from_json(vehicle.engine.map_file)
    road = Road.from_params(scenario.road, source="scenario road")
    initial = scenario.initial
    diagram = build_vehicle_diagram(vehicle, road, driver or scenario_driver(scenario),
                                    engine_map, tyre_model=tyre_model, builder=builder,
                                    initial_wheel_speed_rad_s=initial.wheel_speed_rad_s,
                                    initial_clutch_locked=initial.clutch_locked)
    sim = Simulator(diagram, step_ns=scenario.step_ns, substeps=scenario.substeps, engine=engine)
    return sim, sim.create_context()


@dataclass
class RunResult:
    """Every signal at the recorded steps: ``rows[i][j]`` is signal ``signal_names[j]``."""

    signal_names: tuple[str, ...]
    steps: list[int] = field(default_factory=list)
    times_ns: list[int] = field(default_factory=list)
    rows: list[tuple[float, ...]] = field(default_factory=list)
    events: list[EventRecord] = field(default_factory=list)
    engine: str = "python"          # the simulator engine that ran it (Simulator.engine)

    def column(self, signal: str) -> list[float]:
        j = self.signal_names.index(signal)
        return [row[j] for row in self.rows]

    @property
    def times_s(self) -> list[float]:
        return [t * 1e-9 for t in self.times_ns]

    def final(self, signal: str) -> float:
        return self.rows[-1][self.signal_names.index(signal)]

    def record(self, ctx: Context) -> None:
        self.steps.append(ctx.step)
        self.times_ns.append(ctx.time_ns)
        self.rows.append(tuple(ctx.signals))

    def write_csv(self, path: str | Path) -> None:
        """One row per recorded step: step, time_s, then every signal ('block.port') by name.

        Floats are written with ``repr``, the shortest text that reads back to the same double,
        so a CSV compares bit for bit.
        """
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(("step", "time_s") + self.signal_names)
            for step, t_ns, row in zip(self.steps, self.times_ns, self.rows):
                w.writerow((step, repr(t_ns * 1e-9)) + tuple(map(repr, row)))


def run_scenario(scenario: Scenario, *, tyre_model: str | None = None,
                 progress: Callable[[int, int], None] | None = None,
                 chunk_steps: int = 1000, engine: str = "python") -> RunResult:
    """Run ``scenario`` to its end; ``progress(step, total)`` is called every ``chunk_steps``.
    ``engine``: ``"python"`` or ``"numba"`` (the result's ``engine`` says which one ran)."""
    sim, ctx = build_simulation(scenario, tyre_model=tyre_model, engine=engine)
    result = run(sim, ctx, scenario.step_count, scenario.output_decimation, progress, chunk_steps)
    result.engine = sim.engine
    return result


def run(sim: Simulator, ctx: Context, n_steps: int, decimation: int = 1,
        progress: Callable[[int, int], None] | None = None, chunk_steps: int = 1000) -> RunResult:
    result = RunResult(sim.diagram.signal_names)
    result.record(ctx)
    start = ctx.step
    end = start + n_steps
    advance = sim.advance
    while ctx.step < end:
        # straight to the next step that is recorded or reported (one call, not one per step)
        done = ctx.step - start
        stop = min(end - ctx.step, decimation - done % decimation)
        if progress is not None:
            stop = min(stop, chunk_steps - done % chunk_steps)
        advance(ctx, stop)
        if (ctx.step - start) % decimation == 0 or ctx.step == end:
            result.record(ctx)
        if progress is not None and (ctx.step - start) % chunk_steps == 0:
            progress(ctx.step - start, n_steps)
    result.events = list(ctx.events)
    return result
