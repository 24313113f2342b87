"""Drive-cycle follower node: follows a speed trace through the ROS sim (lockstep-ready).

ROS parameters:

* ``cycle`` (string, default: config/cycles/udds.csv) — speed trace ``time_s,speed_mps``
* ``gains`` (string, default: config/drivers/cycle_follower.yaml) — FollowerGains YAML
* ``vehicle`` (string, default: config/vehicles/eco_academy_table3.yaml) — the car (for feed-forward)
* ``exit_at_end`` (bool, default: true) — exit when the trace ends (after a safe stop)

Subscribes ``/vehicle/state`` and ``/drivetrain/state``, joins them by ``step`` and, for each
step k at sim time t whose state both delivered, publishes the command for the period starting
at k on /driver/pedal_demand (``step`` = k, stamp = t): in lockstep mode that is the command the
sim waits for. Commands are issued once per ``control_period_s`` of sim time. At the end it logs
and prints the trace error (RMS and max |v_ref − v|).
"""

from __future__ import annotations

import sys

from eco_driver.command import PedalCommand
from eco_driver.cycle_follower import CycleFollower, DriveCycle, VehicleForFollower, load_gains
from eco_driver.nodes.common import (COMMAND_QOS, DRIVETRAIN_STATE_TOPIC, NS_PER_S, PEDAL_DEMAND_TOPIC,
                                     STATE_QOS, VEHICLE_STATE_TOPIC, StepJoin, flush_publisher, init_ros,
                                     pedal_demand, spin, stamp_ns)
from eco_driver.nodes.params import config_path, declare


def main(args=None) -> int:
    from eco_msgs.msg import DrivetrainState, PedalDemand, VehicleState
    from rclpy.node import Node

    from eco_sim.config.loader import load
    from eco_sim.models.engine_map import EngineMap
    from eco_sim.models.parameters import VehicleParams

    init_ros(args)
    node = Node("eco_cycle_follower")
    cycle_file = declare(node, "cycle", "config/cycles/udds.csv", "drive cycle CSV (time_s,speed_mps)")
    gains_file = declare(node, "gains", "config/drivers/cycle_follower.yaml", "follower gains YAML")
    vehicle_file = declare(node, "vehicle", "config/vehicles/eco_academy_table3.yaml", "vehicle YAML")
    exit_at_end = declare(node, "exit_at_end", True, "exit when the trace ends")
    cycle = DriveCycle.from_csv(config_path(cycle_file))
    gains = load_gains(config_path(gains_file))
    vehicle = load(VehicleParams, config_path(vehicle_file))
    follower = CycleFollower(cycle, VehicleForFollower.from_params(vehicle),
                             EngineMap.from_json(vehicle.engine.map_file), gains,
                             initial_gear=vehicle.gearbox.initial_gear)
    pub = node.create_publisher(PedalDemand, PEDAL_DEMAND_TOPIC, COMMAND_QOS)
    period_ns = int(round(gains.control_period_s * NS_PER_S))
    end_ns = int(round(cycle.duration_s * NS_PER_S))
    state = {"done": False, "next_ns": None, "step": 0, "t": 0, "cmd": None}

    def ready(step, msgs):
        vs, ds = msgs[VEHICLE_STATE_TOPIC], msgs[DRIVETRAIN_STATE_TOPIC]
        t = stamp_ns(vs.header.stamp)
        if state["next_ns"] is None or t >= state["next_ns"] or t < state["next_ns"] - period_ns:
            state["cmd"] = follower.command(t, vs.speed_m_s, ds.engine_speed_rad_s)
            state["next_ns"] = t + period_ns
        pub.publish(pedal_demand(state["cmd"], step, t))
        state.update(step=step, t=t)
        if t >= end_ns:
            state["done"] = True

    join = StepJoin((VEHICLE_STATE_TOPIC, DRIVETRAIN_STATE_TOPIC), ready)
    node.create_subscription(VehicleState, VEHICLE_STATE_TOPIC, lambda m: join.add(VEHICLE_STATE_TOPIC, m), STATE_QOS)
    node.create_subscription(DrivetrainState, DRIVETRAIN_STATE_TOPIC,
                             lambda m: join.add(DRIVETRAIN_STATE_TOPIC, m), STATE_QOS)
    node.get_logger().info(f"cycle follower: {cycle.name}, {cycle.duration_s:.0f} s, {cycle.distance_m() / 1000:.2f} km")

    def on_exit():
        cmd = (state["cmd"] or PedalCommand()).safe_stop()
        pub.publish(pedal_demand(cmd, state["step"], state["t"]))
        flush_publisher(node, pub)
        print(f"cycle follower {cycle.name}: {follower.error.summary()}", flush=True)

    return spin(node, until=lambda: exit_at_end and state["done"], on_exit=on_exit)


if __name__ == "__main__":
    sys.exit(main())
