"""Drive the core simulation headless (no ROS) with a driver written for the nodes.

:func:`follow_cycle` runs the scenario's vehicle on its road with a
:class:`~eco_sim.models.vehicle.DriverInputBlock` whose pedals the cycle follower sets once per
control period, as the follower node does through the ROS sim in lockstep: the new pedals show in
the outputs at t_k before step k (``Simulator.refresh_outputs``, as the executor's latch does).
With the sim's lockstep period equal to the follower's control period both apply the same pedals
at the same steps; the ROS drive's fuel and distance agree with this one to about 0.1 % (not to
the bit: tests/driver/test_main_drive.py states the bound). It is what the
tests and ``make run``-style summaries use when they need the follower's numbers fast.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

from eco_driver.command import PedalCommand
from eco_driver.cycle_follower import (CycleFollower, DriveCycle, FollowerGains, TraceError,
                                       VehicleForFollower)
from eco_sim.config.scenario import Scenario, load_scenario
from eco_sim.fuel_economy import l_per_100km, mpg_us
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.vehicle import DriverInputBlock
from eco_sim.scenario.runner import build_simulation

DRIVER = "driver"


def driver_state(cmd: PedalCommand) -> tuple:
    """A command as the DriverInputBlock's state (throttle, brake, gear, clutch_override, clutch,
    engine_start)."""
    return (float(cmd.throttle), float(cmd.brake), float(cmd.gear),
            1.0 if cmd.clutch_override else 0.0, float(cmd.clutch),
            1.0 if cmd.engine_start else 0.0)


@dataclass
class FollowResult:
    cycle: str
    duration_s: float
    distance_m: float
    fuel_l: float
    trace_error: TraceError
    commands: list            # (step, PedalCommand) per control period

    @property
    def l_per_100km(self) -> float:
        return l_per_100km(self.fuel_l, self.distance_m)

    @property
    def mpg(self) -> float:
        return mpg_us(self.fuel_l, self.distance_m)


def follow_cycle(scenario: Scenario, cycle: DriveCycle, gains: FollowerGains = FollowerGains(),
                 progress: Optional[Callable[[float, float], None]] = None,
                 engine: str = "python") -> FollowResult:
    """Follow ``cycle`` for its whole duration with the scenario's vehicle, road and step
    (``engine``: the simulator's, ``"python"`` or ``"numba"``)."""
    sim, ctx = build_simulation(scenario, driver=DriverInputBlock(DRIVER, gear=scenario.initial.gear),
                                engine=engine)
    engine_map = EngineMap.from_json(scenario.vehicle.engine.map_file)
    follower = CycleFollower(cycle, VehicleForFollower.from_params(scenario.vehicle), engine_map,
                             gains, initial_gear=scenario.initial.gear)
    step_ns = scenario.step_ns
    period_steps = max(1, round(gains.control_period_s * 1e9 / step_ns))
    n_steps = int(round(cycle.duration_s * 1e9)) // step_ns
    i_speed = sim.diagram.signal_index("body.speed_m_s")
    i_engine = sim.diagram.signal_index("drivetrain.engine_speed_rad_s")
    commands = []
    while ctx.step < n_steps:
        cmd = follower.command(ctx.time_ns, ctx.signals[i_speed], ctx.signals[i_engine])
        commands.append((ctx.step, cmd))
        ctx.set_source_state(DRIVER, driver_state(cmd))
        sim.refresh_outputs(ctx)        # step k integrates with the new pedals, as the executor does
        sim.advance(ctx, min(period_steps, n_steps - ctx.step))
        if progress is not None:
            progress(ctx.time_ns * 1e-9, cycle.duration_s)
    return FollowResult(cycle.name, ctx.time_ns * 1e-9, ctx.get("body.position_m"),
                        ctx.get("fuel.fuel_used_l"), follower.error, commands)


def cycle_scenario(base: str | Path, cycle: DriveCycle, step_s: float = 0.01,
                   overrides: Sequence[str] = ()) -> Scenario:
    """``base`` scenario (vehicle, road, initial state) with its duration set to the cycle's."""
    return load_scenario(base, [f"duration_s={cycle.duration_s!r}", f"step_s={step_s!r}", *overrides])
