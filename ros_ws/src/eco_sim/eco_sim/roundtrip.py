"""DDS round trip of ``eco_msgs/PedalDemand``: the workspace's smoke run (``make run``).

Two nodes in two processes, so every message really crosses DDS (Fast DDS, serialised CDR):

- ``eco_roundtrip_echo`` (a child process started by this one) subscribes to
  ``/eco_roundtrip/pedal_demand``, prints each message it saw, and publishes it unchanged on
  ``/eco_roundtrip/pedal_echo``;
- ``eco_roundtrip_talker`` (this process) waits until both topics are matched, publishes a few
  pedal demands with distinct values, and checks that each comes back field for field.

Exit status 0 when every message came back equal, 1 otherwise (with the reason on stderr).
All waits are bounded by ``--timeout`` wall-clock seconds; wall time is used only for those
timeouts (the stamps are a synthetic sim clock: step k at k · 10 ms).

Console scripts: ``eco-sim-roundtrip`` and, for ``ros2 run eco_sim roundtrip``, ``roundtrip``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from typing import Callable, Optional, Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from eco_msgs.msg import PedalDemand

DEMAND_TOPIC = "/eco_roundtrip/pedal_demand"
ECHO_TOPIC = "/eco_roundtrip/pedal_echo"
STEP_PERIOD_NS = 10_000_000  # synthetic sim clock of the round trip: one step = 10 ms

QOS = QoSProfile(
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,  # an echo sent before matching is not lost
    history=HistoryPolicy.KEEP_LAST,
    depth=16,
)

FIELDS = ("step", "throttle", "brake", "clutch", "clutch_override", "gear")


def make_demand(index: int) -> PedalDemand:
    """Return the ``index``-th demand of the round trip (distinct, non-default values)."""
    msg = PedalDemand()
    step = index + 1
    stamp_ns = step * STEP_PERIOD_NS
    msg.header.stamp.sec = stamp_ns // 1_000_000_000
    msg.header.stamp.nanosec = stamp_ns % 1_000_000_000
    msg.header.frame_id = "roundtrip"
    msg.step = step
    msg.throttle = round(0.25 * (index % 4 + 1), 2)
    msg.brake = round(0.1 * (index % 3), 2)
    msg.clutch = round(1.0 - 0.2 * (index % 5), 2)
    msg.clutch_override = index % 2 == 1
    msg.gear = index % 6
    return msg


def describe(msg: PedalDemand) -> str:
    """One line with every field of a pedal demand."""
    stamp_s = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    return (
        f"PedalDemand step={msg.step} stamp={stamp_s:.3f}s throttle={msg.throttle:.2f} "
        f"brake={msg.brake:.2f} clutch={msg.clutch:.2f} "
        f"clutch_override={msg.clutch_override} gear={msg.gear}"
    )


def spin_until(
    executor: SingleThreadedExecutor, done: Callable[[], bool], timeout_s: float
) -> bool:
    """Spin ``executor`` until ``done()`` is true or ``timeout_s`` wall seconds pass."""
    deadline = time.monotonic() + timeout_s
    while not done():
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return False
        executor.spin_once(timeout_sec=min(0.05, remaining))
    return True


def run_echo(count: int, timeout_s: float) -> int:
    """Echo ``count`` pedal demands back, printing each; 0 on success."""
    rclpy.init(args=None)
    node: Optional[Node] = None
    executor = SingleThreadedExecutor()
    try:
        node = Node("eco_roundtrip_echo")
        echo_pub = node.create_publisher(PedalDemand, ECHO_TOPIC, QOS)
        seen = []

        def on_demand(msg: PedalDemand) -> None:
            seen.append(msg)
            print(f"echo: received {describe(msg)}", flush=True)
            echo_pub.publish(msg)

        node.create_subscription(PedalDemand, DEMAND_TOPIC, on_demand, QOS)
        executor.add_node(node)
        if not spin_until(executor, lambda: len(seen) >= count, timeout_s):
            print(
                f"echo: error: received {len(seen)} of {count} pedal demands "
                f"within {timeout_s:.0f} s",
                file=sys.stderr,
            )
            return 1
        # Reliable QoS: do not leave before the talker has acknowledged the last echo.
        if not echo_pub.wait_for_all_acked(Duration(seconds=timeout_s)):
            print("echo: error: the talker did not acknowledge every echo", file=sys.stderr)
            return 1
        return 0
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def run_talker(count: int, timeout_s: float) -> int:
    """Start the echo process, send ``count`` demands, check each echo; 0 on success."""
    echo_cmd = [
        sys.executable, "-m", "eco_sim.roundtrip", "--role", "echo",
        "--count", str(count), "--timeout", str(timeout_s),
    ]
    print(
        f"roundtrip: ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')} "
        f"RMW_IMPLEMENTATION={os.environ.get('RMW_IMPLEMENTATION', '(default)')} "
        f"ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '(default)')}",
        flush=True,
    )
    echo_proc = subprocess.Popen(echo_cmd, stdin=subprocess.DEVNULL)
    rclpy.init(args=None)
    node: Optional[Node] = None
    executor = SingleThreadedExecutor()
    try:
        node = Node("eco_roundtrip_talker")
        pub = node.create_publisher(PedalDemand, DEMAND_TOPIC, QOS)
        echoes = []
        node.create_subscription(PedalDemand, ECHO_TOPIC, echoes.append, QOS)
        executor.add_node(node)

        matched = spin_until(
            executor,
            lambda: pub.get_subscription_count() > 0 and node.count_publishers(ECHO_TOPIC) > 0,
            timeout_s,
        )
        if not matched:
            print(
                f"roundtrip: error: the echo node was not discovered within {timeout_s:.0f} s "
                f"(is DDS discovery blocked? ROS_DOMAIN_ID and discovery range must match)",
                file=sys.stderr,
            )
            return 1

        failures = 0
        for index in range(count):
            sent = make_demand(index)
            before = len(echoes)
            t0 = time.monotonic()
            pub.publish(sent)
            print(f"talker: sent     {describe(sent)}", flush=True)
            if not spin_until(executor, lambda: len(echoes) > before, timeout_s):
                print(
                    f"roundtrip: error: no echo of step {sent.step} within {timeout_s:.0f} s",
                    file=sys.stderr,
                )
                return 1
            rtt_ms = (time.monotonic() - t0) * 1e3
            got = echoes[before]
            diff = [f for f in FIELDS if getattr(got, f) != getattr(sent, f)]
            if got.header != sent.header:
                diff.append("header")
            if diff:
                failures += 1
                print(
                    f"roundtrip: error: echo of step {sent.step} differs in {', '.join(diff)}",
                    file=sys.stderr,
                )
            else:
                print(f"talker: echoed   step={got.step} identical, round trip {rtt_ms:.1f} ms",
                      flush=True)

        try:
            echo_rc = echo_proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            echo_rc = None
        if echo_rc != 0:
            print(f"roundtrip: error: echo process ended with status {echo_rc}", file=sys.stderr)
            return 1
        if failures:
            return 1
        print(f"roundtrip: OK, {count} eco_msgs/PedalDemand messages crossed DDS and came back "
              f"unchanged", flush=True)
        return 0
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        if echo_proc.poll() is None:
            echo_proc.terminate()
            try:
                echo_proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                echo_proc.kill()
                echo_proc.wait()


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Console script entry point (``eco-sim-roundtrip``, ``ros2 run eco_sim roundtrip``)."""
    parser = argparse.ArgumentParser(
        prog="eco-sim-roundtrip",
        description="Publish eco_msgs/PedalDemand over DDS to an echo node in a second process "
                    "and check that each message comes back unchanged.",
    )
    parser.add_argument("--count", type=int, default=3, help="messages to send (default: 3)")
    parser.add_argument("--timeout", type=float, default=20.0,
                        help="bound on each wait, wall-clock seconds (default: 20)")
    parser.add_argument("--role", choices=("talker", "echo"), default="talker",
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.count < 1:
        parser.error(f"--count must be at least 1, got {args.count}")
    if args.timeout <= 0:
        parser.error(f"--timeout must be positive, got {args.timeout}")
    if args.role == "echo":
        return run_echo(args.count, args.timeout)
    return run_talker(args.count, args.timeout)


if __name__ == "__main__":
    sys.exit(main())
