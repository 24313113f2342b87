"""Teleop nodes over real DDS: joy teleop (mapping, dead zone, deadman, watchdog on sim time) and
keyboard teleop through a real pseudo-terminal (keys in, PedalDemand out, zero command on exit)."""

import importlib.util
import os
import pty
import signal
import subprocess
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node

_spec = importlib.util.spec_from_file_location("driver_rosproc", Path(__file__).with_name("rosproc.py"))
rosproc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rosproc)


@pytest.fixture(scope="module")
def ros():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("teleop_test", context=ctx)
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    yield node, ex
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def _listener(node):
    from eco_msgs.msg import PedalDemand
    got = []
    sub = node.create_subscription(PedalDemand, "/driver/pedal_demand", got.append, 100)
    return got, sub


def _clock(node):
    from rosgraph_msgs.msg import Clock
    pub = node.create_publisher(Clock, "/clock", 10)

    def at(t_ns):
        m = Clock()
        m.clock.sec, m.clock.nanosec = divmod(t_ns, 10**9)
        pub.publish(m)
    return pub, at


def test_joy_teleop_mapping_deadman_and_watchdog(ros):
    from sensor_msgs.msg import Joy
    node, ex = ros
    got, sub = _listener(node)
    clock_pub, clock_at = _clock(node)
    joy = node.create_publisher(Joy, "/joy", 10)
    proc = rosproc.start("eco-joy", "--ros-args", "-p", "profile:=config/drivers/gamepad.yaml")
    try:
        rosproc.wait_for(lambda: joy.get_subscription_count() > 0 and clock_pub.get_subscription_count() > 0
                         and len(got) > 0, 30, "joy teleop to start", spin=lambda: ex.spin_once(timeout_sec=0.05))
        assert (got[-1].throttle, got[-1].brake) == (0.0, 1.0)      # no Joy yet: safe stop

        def send(axes, buttons, t_ns, expect, what):
            """Publish one Joy message; wait (bounded) until the newest demand satisfies ``expect``."""
            clock_at(t_ns)
            joy.publish(Joy(axes=list(axes), buttons=list(buttons)))
            rosproc.wait_for(lambda: got and expect(got[-1]), 10, what,
                             spin=lambda: ex.spin_once(timeout_sec=0.05))

        axes = [0.0] * 8
        axes[5], axes[2] = -0.2, 1.0             # RT pulled to 0.6 of its travel, LT at rest
        buttons = [0] * 11
        buttons[4] = 1                           # deadman held
        send(axes, buttons, 1_000_000_000,
             lambda c: c.throttle == pytest.approx((0.6 - 0.05) / 0.95) and c.brake == 0.0, "RT at 0.6")
        axes[5] = 0.92                           # 0.04 of travel: inside the dead zone
        send(axes, buttons, 1_100_000_000, lambda c: c.throttle == 0.0, "dead zone -> 0")
        axes[5] = -1.0
        buttons[4] = 0                           # deadman released, RT floored
        send(axes, buttons, 1_200_000_000, lambda c: c.throttle == 0.0 and c.header.stamp.nanosec == 200_000_000,
             "deadman released -> throttle 0")
        time.sleep(0.2)
        ex.spin_once(timeout_sec=0.05)
        assert got[-1].throttle == 0.0
        buttons[4] = 1
        send(axes, buttons, 1_300_000_000, lambda c: c.throttle == 1.0, "deadman held -> full throttle")
        # watchdog: sim time runs on without Joy messages -> throttle 0, full brake
        clock_at(1_300_000_000 + 600_000_000)
        got.clear()
        rosproc.wait_for(lambda: got and got[-1].brake == 1.0 and got[-1].throttle == 0.0, 10,
                         "the watchdog command", spin=lambda: ex.spin_once(timeout_sec=0.05))
    finally:
        code, _, err = rosproc.stop(proc, signal.SIGTERM)
    assert code == 0, err
    node.destroy_subscription(sub)


def test_a_teleop_in_a_namespace_drives_the_sim_of_that_namespace(ros):
    """Its topics are relative, as ROS nodes' are: ``-r __ns:=/car1`` moves them to /car1 (the
    topics of a sim started under /car1), not only its node."""
    from eco_msgs.msg import PedalDemand
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Joy
    node, ex = ros
    got = []
    node.create_subscription(PedalDemand, "/car1/driver/pedal_demand", got.append, 100)
    joy = node.create_publisher(Joy, "/car1/joy", 10)
    clock = node.create_publisher(Clock, "/car1/clock", 10)
    proc = rosproc.start("eco-joy", "--ros-args", "-r", "__ns:=/car1",
                         "-p", "profile:=config/drivers/gamepad.yaml")
    try:
        rosproc.wait_for(lambda: joy.get_subscription_count() > 0 and clock.get_subscription_count() > 0
                         and got, 30, "the joy teleop under /car1", spin=lambda: ex.spin_once(timeout_sec=0.05))
        assert (got[-1].throttle, got[-1].brake) == (0.0, 1.0)       # no Joy yet: the safe stop
        names = {t for t, _ in node.get_topic_names_and_types()}
        assert "/car1/driver/pedal_demand" in names
    finally:
        code, _, err = rosproc.stop(proc, signal.SIGTERM)
    assert code == 0, err


def test_keyboard_teleop_through_a_pty(ros):
    node, ex = ros
    got, sub = _listener(node)
    master, slave = pty.openpty()
    proc = subprocess.Popen(rosproc.script("eco-keyboard"), env=rosproc.env(), cwd=rosproc.ROOT,
                            stdin=slave, stdout=slave, stderr=subprocess.PIPE, text=False)
    os.close(slave)
    out = bytearray()

    def read_out():
        import select
        while select.select([master], [], [], 0)[0]:
            try:
                out.extend(os.read(master, 4096))
            except OSError:
                return

    def spin():
        ex.spin_once(timeout_sec=0.02)
        read_out()

    try:
        rosproc.wait_for(lambda: b"no key-up events" in out and got, 30, "the help text and a first command",
                         spin=spin)
        os.write(master, b"e")                   # gear 1
        rosproc.wait_for(lambda: got and got[-1].gear == 1, 10, "gear 1", spin=spin)
        t_end = time.monotonic() + 1.5
        while time.monotonic() < t_end:          # hold w: auto-repeat every 30 ms
            os.write(master, b"w")
            for _ in range(3):
                spin()
                time.sleep(0.01)
        peak = got[-1].throttle
        assert 0.4 < peak <= 0.8                 # 0.5/s for ~1.5 s
        rosproc.wait_for(lambda: got and got[-1].throttle == 0.0, 10, "throttle to fall back", spin=spin)
        os.write(master, b"\x03")                # Ctrl-C as a key (raw terminal)
        rosproc.wait_for(lambda: proc.poll() is not None, 20, "keyboard teleop to exit", spin=spin)
        for _ in range(10):
            spin()
        assert proc.returncode == 0, proc.stderr.read()
        assert (got[-1].throttle, got[-1].brake, got[-1].gear) == (0.0, 1.0, 1)   # zero command on exit
        assert b"sent zero throttle, full brake" in out
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=10)
        os.close(master)
        node.destroy_subscription(sub)
