"""Scripted driver node: pedals from a schedule YAML, one command per sim state it sees.

ROS parameters:

* ``schedule`` (string, default: config/drivers/pull_away_schedule.yaml) — DriverSchedule YAML
* ``exit_at_end`` (bool, default: true) — exit after the schedule's duration (sending a safe stop)

For every ``/drivetrain/state`` (step k, stamp t) it publishes the schedule's command at t with
``step`` = k on /driver/pedal_demand, so in lockstep mode the sim gets the command for each control
period it waits for. The engine speed of the same step feeds the schedule's shift rule.
"""

from __future__ import annotations

import sys

from eco_driver.nodes.common import (COMMAND_QOS, DRIVETRAIN_STATE_TOPIC, PEDAL_DEMAND_TOPIC, STATE_QOS,
                                     flush_publisher, in_namespace, init_ros, pedal_demand, spin, stamp_ns)
from eco_driver.nodes.params import config_path, declare
from eco_driver.scripted import ScriptedDriver, load_schedule


def main(args=None) -> int:
    from eco_msgs.msg import DrivetrainState, PedalDemand
    from rclpy.node import Node

    init_ros(args)
    node = Node("eco_scripted_driver")
    path = declare(node, "schedule", "config/drivers/pull_away_schedule.yaml",
                   "driver schedule YAML (eco_driver.scripted.DriverSchedule)")
    exit_at_end = declare(node, "exit_at_end", True, "exit after the schedule's duration")
    driver = ScriptedDriver(load_schedule(config_path(path)))
    pub = node.create_publisher(PedalDemand, in_namespace(PEDAL_DEMAND_TOPIC), COMMAND_QOS)
    state = {"done": False, "step": 0, "t": 0}

    def on_state(msg):
        t = stamp_ns(msg.header.stamp)
        cmd = driver.command(t, msg.engine_speed_rad_s)
        pub.publish(pedal_demand(cmd, msg.step, t))
        state.update(step=msg.step, t=t)
        if exit_at_end and driver.finished(t):
            state["done"] = True

    node.create_subscription(DrivetrainState, in_namespace(DRIVETRAIN_STATE_TOPIC), on_state, STATE_QOS)
    node.get_logger().info(f"scripted driver: '{driver.schedule.name}' from {path}")

    def on_exit():
        pub.publish(pedal_demand(driver.command(driver.duration_ns), state["step"], state["t"]))
        flush_publisher(node, pub)

    return spin(node, until=lambda: state["done"], on_exit=on_exit)


if __name__ == "__main__":
    sys.exit(main())
