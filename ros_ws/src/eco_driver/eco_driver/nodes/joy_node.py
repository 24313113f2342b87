"""Joystick node without ROS's ``joy`` package: a game controller through SDL2 → ``sensor_msgs/Joy`` on /joy.

The same parameters and conventions as ``ros2 run joy joy_node`` (:mod:`eco_driver.joy_device`), so
``eco-joy`` and its gamepad and G29 profiles work unchanged::

    eco-joy-node --ros-args -p device_id:=0 -p deadzone:=0.05 &
    eco-joy --ros-args -p profile:=config/drivers/gamepad.yaml

ROS parameters: ``device_id`` (int, default 0), ``device_name`` (string, default "": open by exact
SDL name instead), ``deadzone`` (double, default 0.05) [-], ``autorepeat_rate`` (double, default
20.0) [Hz], ``coalesce_interval_ms`` (int, default 1) [ms], ``sticky_buttons`` (bool, default false).
Publishes ``joy`` (``sensor_msgs/Joy``, frame ``joy``, stamped with the node's clock: the sim time
with ``use_sim_time``). Without a matching device it says what SDL sees and exits 2; when the
device is unplugged it says so and exits 1. SIGINT and SIGTERM end it with exit 0.
"""

from __future__ import annotations

import sys
import time

from eco_driver.joy_device import JoyParams, NoJoystick, SdlJoystick
from eco_driver.nodes.common import init_ros
from eco_driver.nodes.params import declare
from eco_sim.executor import stop_signal


def read_params(node) -> JoyParams:
    d = JoyParams()
    return JoyParams(
        device_id=declare(node, "device_id", d.device_id, "SDL device index to open", low=0, high=255),
        device_name=declare(node, "device_name", d.device_name,
                            "open the device with this exact SDL name instead of device_id"),
        deadzone=declare(node, "deadzone", d.deadzone, "axis dead zone, share of full travel [-]",
                         low=0.0, high=1.0),
        autorepeat_rate=declare(node, "autorepeat_rate", d.autorepeat_rate,
                                "repeat the last state at this rate, 0 = only on events [Hz]",
                                low=0.0, high=1000.0),
        coalesce_interval_ms=declare(node, "coalesce_interval_ms", d.coalesce_interval_ms,
                                     "axis changes within this interval go out in one message [ms]",
                                     low=0, high=10000),
        sticky_buttons=declare(node, "sticky_buttons", d.sticky_buttons, "a press toggles the button"),
    )


class JoyNode:
    """The node and its device; :meth:`run_once` polls the device and publishes when due."""

    def __init__(self, node_name: str = "eco_joy_node", device: SdlJoystick | None = None, *,
                 context=None, parameter_overrides=None):
        from rclpy.node import Node
        from rclpy.qos import QoSProfile
        from sensor_msgs.msg import Joy

        self.node = Node(node_name, context=context, parameter_overrides=parameter_overrides)
        self.params = read_params(self.node)
        self.device = device or SdlJoystick(self.params)
        self.state = self.device.open()           # NoJoystick when there is none
        self.msg = Joy()
        self.msg.header.frame_id = "joy"
        self.pub = self.node.create_publisher(Joy, "joy", QoSProfile(depth=10))
        self.published = 0
        self.node.get_logger().info(
            f"opened joystick {self.device.name!r}: {self.state.num_axes} axes, "
            f"{len(self.state.buttons)} buttons, deadzone {self.params.deadzone}")

    def run_once(self) -> bool:
        """Wait for events (bounded by the repeat and coalesce timers); False once the device is gone."""
        event_due, gone = self.device.poll(self.state, self.state.wait_s(time.monotonic_ns()))
        if gone:
            return False
        if self.state.due(time.monotonic_ns(), event_due):
            self.publish()
        return True

    def publish(self) -> None:
        m = self.msg
        m.header.stamp = self.node.get_clock().now().to_msg()
        m.axes = list(self.state.axes)
        m.buttons = list(self.state.buttons)
        self.pub.publish(m)
        self.published += 1

    def close(self) -> None:
        self.device.close()
        self.node.destroy_node()


def main(args=None) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    init_ros(args)
    try:
        try:
            joy = JoyNode()
        except NoJoystick as e:
            print(f"eco-joy-node: {e}", file=sys.stderr)
            return 2
        executor = SingleThreadedExecutor()
        executor.add_node(joy.node)
        status = 0
        try:
            while rclpy.ok() and not stop_signal.requested():
                if not joy.run_once():
                    joy.node.get_logger().error(f"joystick {joy.device.name!r} was disconnected")
                    status = 1
                    break
                executor.spin_once(timeout_sec=0.0)
        finally:
            stop_signal.ignore()
            executor.remove_node(joy.node)
            joy.close()
        return status
    except KeyboardInterrupt:       # a second signal
        return 0
    finally:
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
