"""Waiting for wall time without spinning: a wait set of the sim's services alone.

Between steps the sim has nothing to do but answer its services (its own, and every node's
parameter services): the pedal subscription is polled by a direct take at a step, not by a
callback. rclpy's executor gathers every entity of every node into a new wait set at each spin —
about 60 services and the publishers' QoS-event handlers, 0.5 ms of CPU — and when the middleware
wakes it for something it then finds nothing to take for, it gathers them again and waits anew.
A sim paced at real time that spun the executor until its next deadline was woken that way about
550 times a second while a driver sent its demands (40 a second), and kept half a core busy.

:class:`ServiceWait` holds one wait set of the services' handles, built once. :meth:`wait` sleeps
in ``rcl_wait`` until a request is there or the timeout passes (a spurious wake-up costs a few
microseconds, not a rebuild), and says whether a request is there; the executor then spins the
ROS executor once to serve it. Nothing here changes a number of the run: callbacks only ever run
between steps, whenever they run.
"""

from __future__ import annotations

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy


class ServiceWait:
    """A wait set of the services of ``nodes`` (rclpy nodes) in ``context`` (and of the
    ``subscriptions`` given: rclpy subscriptions, for a node that takes their messages itself)."""

    def __init__(self, nodes, context, subscriptions=()):
        self._handles = [srv.handle for node in nodes for srv in node.services]
        self._subs = [sub.handle for sub in subscriptions]
        self._wait_set = _rclpy.WaitSet(len(self._subs), 0, 0, 0, len(self._handles), 0,
                                        context.handle)

    def wait(self, timeout_s: float) -> bool:
        """Sleep until a request has arrived for one of the services (or a message for one of
        the subscriptions) or ``timeout_s`` of wall time has passed (0: only look); whether a
        request is waiting."""
        ws = self._wait_set
        ws.clear_entities()
        for h in self._handles:
            ws.add_service(h)
        for h in self._subs:
            ws.add_subscription(h)
        ws.wait(max(0, int(timeout_s * 1e9)))
        return bool(ws.get_ready_entities("service"))

    def close(self) -> None:
        if self._wait_set is not None:
            self._wait_set.destroy_when_not_in_use()
            self._wait_set = None
