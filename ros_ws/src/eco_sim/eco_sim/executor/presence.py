"""One simulator per domain: every sim announces itself, and of two the one that started later
gives way.

Each sim publishes one message on ``/eco_sim/presence`` (std_msgs/String, JSON: ``run_id``,
``started_unix_ns``, ``pid``, ``node``; reliable, transient local, depth 1, so a sim that starts
later receives it as soon as discovery matches the two) and subscribes to the others'. The order
of two runs is (``started_unix_ns``, ``run_id``): the wall clock of one machine, the id breaking a
tie, so of two sims exactly one is the earlier whichever sees the other first. (Wall time orders
the processes only; it never enters the simulation.)

Why not the ROS graph alone: a publisher of ``/clock`` says that another sim exists, not which one
was first. Seen by both during their start, it made both refuse, or the first one refuse and the
second run; under load discovery shows one sim the other seconds before the reverse.
"""

from __future__ import annotations

import json
import os
import time
import uuid
from dataclasses import dataclass
from typing import Callable

PRESENCE_TOPIC = "/eco_sim/presence"


@dataclass(frozen=True)
class Announcement:
    """What one sim says of itself."""

    run_id: str
    started_unix_ns: int
    pid: int
    node: str

    @property
    def order(self) -> tuple[int, str]:
        return (self.started_unix_ns, self.run_id)

    def to_json(self) -> str:
        return json.dumps({"run_id": self.run_id, "started_unix_ns": self.started_unix_ns,
                           "pid": self.pid, "node": self.node}, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "Announcement | None":
        """The announcement in ``text``; None for anything else (never raises)."""
        try:
            d = json.loads(text)
            return cls(str(d["run_id"]), int(d["started_unix_ns"]), int(d["pid"]), str(d["node"]))
        except (ValueError, TypeError, KeyError):
            return None


class Presence:
    """This sim's announcement and the other sims' on the domain (in the namespace of
    ``topic_prefix``). ``on_other(announcement)`` is called once for each other run heard, from
    the ROS executor's spin."""

    def __init__(self, node, topic_prefix: str = "",
                 on_other: Callable[[Announcement], None] | None = None, run_id: str | None = None):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from std_msgs.msg import String

        self.me = Announcement(run_id or uuid.uuid4().hex, time.time_ns(), os.getpid(),
                               node.get_fully_qualified_name())
        self.others: dict[str, Announcement] = {}
        self.on_other = on_other
        qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
        # depth 10 on the reader: several sims may be there already
        sub_qos = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.publisher = node.create_publisher(String, topic_prefix + PRESENCE_TOPIC, qos)
        self._sub = node.create_subscription(String, topic_prefix + PRESENCE_TOPIC,
                                             self._on_message, sub_qos)
        self.publisher.publish(String(data=self.me.to_json()))

    def _on_message(self, msg) -> None:
        a = Announcement.from_json(msg.data)
        if a is None or a.run_id == self.me.run_id or a.run_id in self.others:
            return
        self.others[a.run_id] = a
        if self.on_other is not None:
            self.on_other(a)

    def poll(self) -> None:
        """Take the announcements that have arrived, without the ROS executor (before its step 0
        the sim spins nothing else: a service request then waits for the run)."""
        while True:
            with self._sub.handle:
                taken = self._sub.handle.take_message(self._sub.msg_type, False)
            if taken is None:
                return
            self._on_message(taken[0])

    def earlier(self) -> list[Announcement]:
        """The other sims that started before this one (this one gives way to them)."""
        return sorted((a for a in self.others.values() if a.order < self.me.order),
                      key=lambda a: a.order)

    def started_after_me(self, a: Announcement) -> bool:
        return a.order > self.me.order

    def make_known(self, timeout_s: float) -> None:
        """Before a refusing sim exits: wait (bounded) until the sims it heard of have matched and
        acknowledged its announcement, so the earlier one can say that a second one tried."""
        from eco_sim.nodes.component import wait_for_acknowledgements

        deadline = time.monotonic() + timeout_s
        while (self.publisher.get_subscription_count() < len(self.others) + 1
               and time.monotonic() < deadline):     # + 1: this sim's own reader
            time.sleep(0.02)
        wait_for_acknowledgements([self.publisher], max(0.0, deadline - time.monotonic()))
