"""Drive-cycle follower node: follows a speed trace through the ROS sim (lockstep-ready).

ROS parameters:

* ``cycle`` (string, default: config/cycles/udds.csv) — speed trace ``time_s,speed_mps``
* ``gains`` (string, default: config/drivers/cycle_follower.yaml) — FollowerGains YAML
* ``vehicle`` (string, default: config/vehicles/eco_academy_table3.yaml) — the car (for
  feed-forward): a vehicle YAML, or a preset name (``report``, ``hatchback``: config/vehicles/<name>.yaml)
* ``exit_at_end`` (bool, default: true) — exit when the drive ends (after a safe stop)
* ``duration_s`` (double, default: 0) — drive this much of the trace [s]; 0 = all of it
* ``progress`` (int, default: 10) — print a progress line every this many percent of the drive;
  0 = none
* ``summary`` (string, default: "") — write the drive's summary as JSON to this file

A cycle, gains or vehicle file that cannot be used, or a parameter value rclpy refuses, ends the
node at once with exit status 2 and one line naming the file (and line), field, value and what was
expected. An integer given for a double (``-p duration_s:=120``) is taken as that number.

Subscribes ``/vehicle/state``, ``/drivetrain/state`` and ``/dashboard``, joins them by ``step``
and, for each step k at sim time t whose state all delivered, publishes the command for the period
starting at k on /driver/pedal_demand (``step`` = k, stamp = t): in lockstep mode that is the
command the sim waits for. A new command is computed once per ``control_period_s`` of sim time (the
last one is repeated at the publications between), so with the sim's lockstep period equal to the
control period (``sim --lockstep --lockstep-period 0.1``) the drive is the headless
:func:`eco_driver.headless.follow_cycle` one.

If the simulator goes away mid-drive — its /vehicle/state publisher leaves the ROS graph (it ended,
was killed or crashed), or nothing has come from it (state topics, /clock, which a paused sim
repeats every second) for :data:`SIM_SILENT_S` of wall time (a sim stopped or frozen; a killed
one whose departure discovery has not shown yet) — the follower says so, sends its safe stop,
prints and writes the summary of what it drove and exits 1 (SIGINT/SIGTERM: exit 0).

At the end it prints the summary: distance, time and fuel from the last ``/dashboard`` (L/100 km,
US mpg) and the trace error (RMS and max |v_ref − v| over the commands), one ``key: value`` per
line after a ``drive summary`` line.
"""

from __future__ import annotations

import json
import math
import sys
import time

import rclpy
from rclpy.exceptions import ParameterException

from eco_driver.command import PedalCommand
from eco_driver.cycle_follower import CycleFollower, DriveCycle, VehicleForFollower, load_gains
from eco_driver.nodes.common import (CLOCK_TOPIC, COMMAND_QOS, DRIVETRAIN_STATE_TOPIC, NS_PER_S,
                                     PEDAL_DEMAND_TOPIC, STATE_QOS, VEHICLE_STATE_TOPIC, StepJoin, fail,
                                     flush_publisher, in_namespace, init_ros, pedal_demand, spin,
                                     stamp_ns)
from eco_driver.nodes.params import config_path, declare
from eco_sim.errors import EcoSimError

DASHBOARD_TOPIC = "/dashboard"
SIM_SILENT_S = 10.0
"""Wall time without any message from the sim after which the follower takes it as gone [s] (a
running sim publishes at its publication rate, a paused one repeats /clock every second)."""


def drive_summary(cycle_name: str, follower: CycleFollower, dashboard) -> dict:
    """The figures of a drive: the follower's trace error and the last dashboard's fuel economy."""
    from eco_sim.fuel_economy import l_per_100km, mpg_us

    err = follower.error
    out = {"cycle": cycle_name, "rms_error_m_s": err.rms_m_s, "max_error_m_s": err.max_abs_m_s,
           "max_error_at_s": err.max_at_s, "commands": err.count}
    if dashboard is not None:
        d = dashboard
        out.update(distance_m=d.distance_m, time_s=d.elapsed_s, fuel_l=d.fuel_used_l,
                   l_per_100km=l_per_100km(d.fuel_used_l, d.distance_m),
                   mpg_us=mpg_us(d.fuel_used_l, d.distance_m), step=int(d.step))
    return out


def format_summary(s: dict) -> str:
    lines = [f"drive summary ({s['cycle']}):"]
    if "distance_m" in s:
        lines += [f"  distance:       {s['distance_m'] / 1000:.3f} km",
                  f"  time:           {s['time_s']:.1f} s (sim)",
                  f"  fuel:           {s['fuel_l']:.3f} L",
                  f"  consumption:    {s['l_per_100km']:.2f} L/100 km",
                  f"  economy:        {s['mpg_us']:.1f} mpg (US)"]
    lines += [f"  trace error:    RMS {s['rms_error_m_s']:.3f} m/s, max {s['max_error_m_s']:.3f} m/s "
              f"at t = {s['max_error_at_s']:.1f} s ({s['commands']} commands)"]
    return "\n".join(lines)


def main(args=None) -> int:
    from rclpy.node import Node

    init_ros(args)
    node = Node("eco_cycle_follower")
    try:
        return _run(node)
    except ParameterException as e:
        # a -p value rclpy refuses (a string for a number, a value out of range)
        node.destroy_node()
        rclpy.try_shutdown()
        return fail(f"eco-cycle-follower: {e}")


def _run(node) -> int:
    from eco_msgs.msg import Dashboard, DrivetrainState, PedalDemand, VehicleState

    from eco_sim.config.loader import load
    from eco_sim.models.engine_map import EngineMap
    from eco_sim.models.parameters import VehicleParams

    cycle_file = declare(node, "cycle", "config/cycles/udds.csv", "drive cycle CSV (time_s,speed_mps)")
    gains_file = declare(node, "gains", "config/drivers/cycle_follower.yaml", "follower gains YAML")
    vehicle_file = declare(node, "vehicle", "config/vehicles/eco_academy_table3.yaml",
                           "vehicle YAML or preset name (config/vehicles/<name>.yaml)")
    if not vehicle_file.endswith((".yaml", ".yml")):
        vehicle_file = f"config/vehicles/{vehicle_file}.yaml"
    exit_at_end = declare(node, "exit_at_end", True, "exit when the drive ends")
    duration_s = declare(node, "duration_s", 0.0, "drive this much of the trace [s]; 0 = all",
                         low=0.0, high=1e6)
    progress_pct = declare(node, "progress", 10, "progress line every N % of the drive; 0 = none",
                           low=0, high=100)
    summary_file = declare(node, "summary", "", "write the drive summary as JSON to this file")
    try:
        cycle = DriveCycle.from_csv(config_path(cycle_file))
        gains = load_gains(config_path(gains_file))
        vehicle = load(VehicleParams, config_path(vehicle_file))
        engine_map = EngineMap.from_json(vehicle.engine.map_file)
    except EcoSimError as e:
        node.destroy_node()
        rclpy.try_shutdown()
        return fail(f"eco-cycle-follower: {e}")
    follower = CycleFollower(cycle, VehicleForFollower.from_params(vehicle), engine_map, gains,
                             initial_gear=vehicle.gearbox.initial_gear)
    pub = node.create_publisher(PedalDemand, in_namespace(PEDAL_DEMAND_TOPIC), COMMAND_QOS)
    period_ns = int(round(gains.control_period_s * NS_PER_S))
    drive_s = min(duration_s, cycle.duration_s) if duration_s > 0.0 else cycle.duration_s
    end_ns = int(round(drive_s * NS_PER_S))
    state = {"done": False, "next_ns": None, "step": 0, "t": 0, "cmd": None, "dash": None,
             "next_pct": progress_pct, "seen": False, "gone": False, "next_look": 0.0,
             "heard": time.monotonic()}

    def heard(*_):
        state["heard"] = time.monotonic()

    def ready(step, msgs):
        vs, ds = msgs[VEHICLE_STATE_TOPIC], msgs[DRIVETRAIN_STATE_TOPIC]
        state["seen"] = True
        state["dash"] = msgs[DASHBOARD_TOPIC]
        t = stamp_ns(vs.header.stamp)
        if state["next_ns"] is None or t >= state["next_ns"] or t < state["next_ns"] - period_ns:
            state["cmd"] = follower.command(t, vs.speed_m_s, ds.engine_speed_rad_s)
            state["next_ns"] = t + period_ns
        pub.publish(pedal_demand(state["cmd"], step, t))
        state.update(step=step, t=t)
        if progress_pct and end_ns and t * 100 >= state["next_pct"] * end_ns:
            d = state["dash"]
            err = follower.error
            print(f"cycle follower {cycle.name}: {100 * t // end_ns:3d} %  t = {t / NS_PER_S:7.1f} s  "
                  f"v = {vs.speed_m_s * 3.6:5.1f} km/h (trace {cycle.speed_at(t / NS_PER_S) * 3.6:5.1f})  "
                  f"{d.distance_m / 1000:6.2f} km  {d.fuel_used_l:.3f} L  RMS error {err.rms_m_s:.3f} m/s",
                  flush=True)
            while state["next_pct"] * end_ns <= t * 100:
                state["next_pct"] += progress_pct
        if t >= end_ns:
            state["done"] = True

    topics = (VEHICLE_STATE_TOPIC, DRIVETRAIN_STATE_TOPIC, DASHBOARD_TOPIC)
    join = StepJoin(topics, ready)
    for topic, msg_type in zip(topics, (VehicleState, DrivetrainState, Dashboard)):
        node.create_subscription(msg_type, in_namespace(topic), lambda m, t=topic: (heard(), join.add(t, m)),
                                 STATE_QOS)
    from rosgraph_msgs.msg import Clock
    node.create_subscription(Clock, in_namespace(CLOCK_TOPIC), heard, STATE_QOS)
    node.get_logger().info(f"cycle follower: {cycle.name}, {drive_s:.0f} s of {cycle.duration_s:.0f} s, "
                           f"{cycle.distance_m() / 1000:.2f} km in all")

    def on_exit():
        cmd = (state["cmd"] or PedalCommand()).safe_stop()
        pub.publish(pedal_demand(cmd, state["step"], state["t"]))
        flush_publisher(node, pub)
        summary = drive_summary(cycle.name, follower, state["dash"])
        print(f"cycle follower {cycle.name}: {follower.error.summary()}", flush=True)
        print(format_summary(summary), flush=True)
        if summary_file:
            with open(summary_file, "w") as f:
                json.dump({k: (v if not isinstance(v, float) or math.isfinite(v) else None)
                           for k, v in summary.items()}, f, indent=1, sort_keys=True)

    def sim_gone() -> bool:
        """The sim that was driving has left the graph or gone silent (looked at twice a
        second)."""
        now = time.monotonic()
        if not state["seen"] or now < state["next_look"]:
            return False
        state["next_look"] = now + 0.5
        why = None
        if node.count_publishers(VEHICLE_STATE_TOPIC) == 0:
            why = f"no publisher of {VEHICLE_STATE_TOPIC}"
        elif now - state["heard"] > SIM_SILENT_S:
            why = f"nothing from it for {SIM_SILENT_S:g} s of wall time"
        if why is None:
            return False
        state["gone"] = True
        print(f"cycle follower {cycle.name}: the simulator has gone ({why}) at "
              f"t = {state['t'] / NS_PER_S:.1f} s of {drive_s:.0f} s; stopping", file=sys.stderr,
              flush=True)
        return True

    code = spin(node, until=lambda: (exit_at_end and state["done"]) or sim_gone(),
                on_exit=on_exit)
    return 1 if state["gone"] else code


if __name__ == "__main__":
    sys.exit(main())
