"""Joystick teleop node: ``sensor_msgs/Joy`` on /joy → ``eco_msgs/PedalDemand`` on /driver/pedal_demand.

ROS parameters:

* ``profile`` (string, default: config/drivers/gamepad.yaml) — joystick profile (JoyProfile schema)
* ``publish_rate_hz`` (double, default: 20.0) [Hz] — rate of the periodic command (watchdog check)

A command is published on each Joy message and at ``publish_rate_hz``. Watchdog: no Joy message for
the profile's ``watchdog_timeout_s`` of sim time (from /clock) → throttle 0, brake. On exit (Ctrl-C,
SIGTERM) the node sends zero throttle, full brake.
"""

from __future__ import annotations

import sys

from eco_driver.command import Watchdog
from eco_driver.joy_mapping import JoyMapper, JoyMappingError, load_profile
from eco_driver.nodes.common import (COMMAND_QOS, NS_PER_S, PEDAL_DEMAND_TOPIC, SimClock, flush_publisher,
                                     in_namespace, init_ros, pedal_demand, spin)
from eco_driver.nodes.params import config_path, declare


def make_node():
    from eco_msgs.msg import PedalDemand
    from rclpy.node import Node
    from sensor_msgs.msg import Joy

    class JoyTeleop(Node):
        def __init__(self):
            super().__init__("eco_joy_teleop")
            profile_file = declare(self, "profile", "config/drivers/gamepad.yaml",
                                   "joystick profile YAML (eco_driver.joy_mapping.JoyProfile)")
            rate = declare(self, "publish_rate_hz", 20.0, "periodic command rate [Hz]", low=0.1, high=1000.0)
            self.profile = load_profile(config_path(profile_file))
            self.mapper = JoyMapper(self.profile)
            self.watchdog = Watchdog(int(self.profile.watchdog_timeout_s * NS_PER_S), self.profile.watchdog_brake)
            self.clock = SimClock(self)
            self.clock.on_time(self.watchdog.start)
            self.command = None  # no Joy message yet: safe stop
            self.pub = self.create_publisher(PedalDemand, in_namespace(PEDAL_DEMAND_TOPIC), COMMAND_QOS)
            self.create_subscription(Joy, "joy", self.on_joy, COMMAND_QOS)
            self.create_timer(1.0 / rate, self.publish)
            self._error_logged = False
            self.get_logger().info(f"joy teleop: profile '{self.profile.name}' from {profile_file}")

        def on_joy(self, msg):
            try:
                self.command = self.mapper.update(msg.axes, msg.buttons)
            except JoyMappingError as e:
                if not self._error_logged:
                    self.get_logger().error(str(e))
                    self._error_logged = True
                self.command = None
                return
            self.watchdog.feed(self.clock.now_ns())
            self.publish()

        def publish(self):
            from eco_driver.command import PedalCommand

            t = self.clock.now_ns()
            cmd = self.command or PedalCommand(gear=self.mapper.gear).safe_stop()
            cmd = self.watchdog.apply(cmd, t)
            self.pub.publish(pedal_demand(cmd, self.clock.step, t))

        def safe_stop(self):
            from eco_driver.command import PedalCommand

            cmd = PedalCommand(gear=self.mapper.gear).safe_stop()
            self.pub.publish(pedal_demand(cmd, self.clock.step, self.clock.now_ns()))
            flush_publisher(self, self.pub)

    return JoyTeleop()


def main(args=None) -> int:
    init_ros(args)
    node = make_node()
    return spin(node, on_exit=node.safe_stop)


if __name__ == "__main__":
    sys.exit(main())
