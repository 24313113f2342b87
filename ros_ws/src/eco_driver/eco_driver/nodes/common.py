"""What every driver node shares: the pedal-demand topic, the sim clock, a step join, run/teardown.

Topics (the simulator's): a driver publishes ``eco_msgs/PedalDemand`` on
:data:`PEDAL_DEMAND_TOPIC`; the sim latches the newest one at each step boundary. ``header.stamp``
is the sim time the demand applies from and ``step`` the sim step index it is for (in lockstep the
sim waits for ``step`` equal to the control period's first step). Sim time comes from ``/clock``
(rosgraph_msgs/Clock) or the stamp of the state messages; never from the wall.
"""

from __future__ import annotations

import sys
from typing import Callable, Iterable

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy

from eco_driver.command import PedalCommand
from eco_sim.executor import stop_signal
from eco_sim.nodes.component import wait_for_acknowledgements

PEDAL_DEMAND_TOPIC = "/driver/pedal_demand"
PEDAL_APPLIED_TOPIC = "/driver/pedal_applied"
CLOCK_TOPIC = "/clock"
VEHICLE_STATE_TOPIC = "/vehicle/state"
DRIVETRAIN_STATE_TOPIC = "/drivetrain/state"
NS_PER_S = 1_000_000_000


def in_namespace(topic: str) -> str:
    """The name a driver node gives ``topic`` (one of the absolute names above) when it creates a
    publisher or subscription: relative, so it resolves in the node's namespace as ROS nodes'
    names do. Without a namespace it is the same topic; with ``--ros-args -r __ns:=/car1`` the
    node drives the sim started under /car1 (``/car1/driver/pedal_demand``, ``/car1/clock``)."""
    return topic.lstrip("/")

#: Commands: reliable, and a history deep enough that DDS can still repeat a command to a
#: subscriber that fell behind (a recorder on a loaded machine: Fast DDS repairs on its heartbeat,
#: every 100 ms with env.sh's profile, else 3 s, and a lockstep drive sends about 100 commands a wall-clock second).
COMMAND_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
STATE_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


def stamp_ns(stamp) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def set_stamp(stamp, t_ns: int) -> None:
    stamp.sec, stamp.nanosec = divmod(int(t_ns), NS_PER_S)


def pedal_demand(cmd: PedalCommand, step: int, t_ns: int):
    """``eco_msgs/PedalDemand`` for ``cmd``, applying from sim step ``step`` at sim time ``t_ns``."""
    from eco_msgs.msg import PedalDemand

    msg = PedalDemand()
    set_stamp(msg.header.stamp, t_ns)
    msg.step = int(step)
    msg.throttle = float(cmd.throttle)
    msg.brake = float(cmd.brake)
    msg.clutch = float(cmd.clutch)
    msg.clutch_override = bool(cmd.clutch_override)
    msg.gear = int(cmd.gear)
    msg.engine_start = bool(cmd.engine_start)
    return msg


class SimClock:
    """The latest sim time and step a node has seen (from /clock and the stamped state topics)."""

    def __init__(self, node: Node):
        from rosgraph_msgs.msg import Clock

        self.time_ns: int | None = None
        self.step = 0
        self._listeners: list[Callable[[int], None]] = []
        node.create_subscription(Clock, in_namespace(CLOCK_TOPIC), self._on_clock, STATE_QOS)

    def on_time(self, listener: Callable[[int], None]) -> None:
        self._listeners.append(listener)

    def _on_clock(self, msg) -> None:
        self.observe(stamp_ns(msg.clock))

    def observe(self, t_ns: int, step: int | None = None) -> None:
        if self.time_ns is None or t_ns >= self.time_ns or t_ns == 0:
            self.time_ns = t_ns
        if step is not None:
            self.step = int(step)
        for f in self._listeners:
            f(t_ns)

    def now_ns(self) -> int:
        return 0 if self.time_ns is None else self.time_ns


class StepJoin:
    """Calls ``ready(step, {topic: msg})`` once every topic has delivered its message of one step.

    DDS gives no order between topics; joining by the messages' ``step`` field makes a driver's
    decision depend on one consistent sim state, so a lockstep drive is reproducible.
    """

    def __init__(self, topics: Iterable[str], ready: Callable[[int, dict], None], keep: int = 64):
        self.topics = tuple(topics)
        self.ready = ready
        self.keep = keep
        self._pending: dict[int, dict] = {}
        self._last_fired = -1

    def add(self, topic: str, msg) -> None:
        step = int(msg.step)
        if step <= self._last_fired:
            if step < self._last_fired - self.keep:   # the sim was reset: start over
                self._last_fired = -1
                self._pending.clear()
            else:
                return
        slot = self._pending.setdefault(step, {})
        slot[topic] = msg
        if len(slot) == len(self.topics):
            for s in [s for s in self._pending if s <= step]:
                del self._pending[s]
            self._last_fired = step
            self.ready(step, slot)
        elif len(self._pending) > self.keep:
            del self._pending[min(self._pending)]


def init_ros(args=None) -> None:
    """rclpy.init with our own SIGINT/SIGTERM handling: either signal sets the stop flag
    (``eco_sim.executor.stop_signal``) that every loop of the drivers reads, so each node tears
    down in ``finally`` the same way whichever signal came."""
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop_signal.install()


def spin(node: Node, until: Callable[[], bool] | None = None, on_exit: Callable[[], None] | None = None) -> int:
    """Spin ``node`` on one executor until ``until()`` or a signal; ``on_exit`` runs in ``finally``."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not stop_signal.requested() and not (until and until()):
            executor.spin_once(timeout_sec=0.05)
    except KeyboardInterrupt:       # a second signal
        pass
    finally:
        stop_signal.ignore()
        try:
            if on_exit is not None:
                on_exit()
        finally:
            executor.remove_node(node)
            node.destroy_node()
            if rclpy.ok():
                rclpy.shutdown()
    return 0


def flush_publisher(node: Node, publisher, timeout_s: float = 0.5) -> None:
    """Give a just-published message a moment to leave (wait for acknowledgment, bounded: a node
    stopped by a signal ends within a second)."""
    wait_for_acknowledgements([publisher], timeout_s)


def fail(message: str) -> int:
    print(message, file=sys.stderr)
    return 2
