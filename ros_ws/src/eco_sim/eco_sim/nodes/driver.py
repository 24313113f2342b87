"""Driver node: the pedal demand from outside, validated and latched at step boundaries.

Input topic ``/driver/pedal_demand`` (eco_msgs/PedalDemand): throttle, brake, clutch in 0..1,
``clutch_override``, ``gear`` 0..N, and ``step``, the sim step the demand was issued at (a
controller answering a state message copies that message's step). Output ``/driver/pedal_applied``
(eco_msgs/PedalDemand): the demand the simulator actually used, stamped with the step it applied
from, so a recording holds what the sim used.

Rules for an incoming demand (:class:`PedalLatch`), checked in this order; each kind is counted
in ``/diagnostics`` and logged once:

0. ``not_owner`` — the demand comes from a publisher other than the run's driver
   (:class:`DriverOwnership`): rejected, counted per publishing node.
1. ``non_finite`` — throttle, brake or clutch NaN or ±inf: rejected, the last good demand stays.
2. ``unknown_gear`` — gear < 0 or > the vehicle's gear count: rejected.
3. ``invalid_stamp`` — ``header.stamp`` not a valid time (``sec`` < 0 or ``nanosec`` ≥ 10⁹):
   rejected.
4. ``future`` — ``step`` more than ``window_steps`` (one lockstep control period) ahead of the
   sim's own step, or ``header.stamp`` more than that window ahead of the sim time: rejected. A
   demand is an answer to a state the driver has seen, so it can never be far in the future; one
   claiming to be (``step = 2^64 − 1``) would otherwise make every genuine demand look stale.
5. ``stale`` — ``step`` older than the step of the last accepted demand: rejected, **unless it is
   a stopping demand** (throttle 0 and brake > 0: a brake, a teleop's safe stop), which is always
   accepted (it does not move the newest step back). A demand with ``step`` 0 and a stamp
   answers step stamp / h (a ``use_sim_time`` node stamping ``get_clock().now()``): the executor
   sets its step from the stamp before these rules see it.
6. ``clamped`` — throttle, brake or clutch outside [0, 1]: clamped to [0, 1] and accepted.

Latching: the executor takes the newest accepted demand at each step boundary (before step k
starts) and sets the driver block's state; the driver's outputs at t_k are refreshed, so step k
integrates with it. In lockstep mode demands are latched only at the first step of each control
period (after the wait for control), so a run does not depend on when messages arrive.

The driver block is :class:`~eco_sim.models.vehicle.DriverInputBlock` for an external driver, or
the scenario's own schedule driver (``--scenario`` without an external driver); either way the
block is named ``driver`` and its outputs, as applied (``pedals``,
:class:`~eco_sim.models.vehicle.AppliedPedalsBlock`), feed ``/driver/pedal_applied``.
"""

from __future__ import annotations

import math


from eco_sim.description import DRIVER
from eco_sim.nodes.component import Component

REJECT_KINDS = ("non_finite", "unknown_gear", "invalid_stamp", "future", "stale", "clamped")


def _clamp01(v: float) -> float:
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


class PedalLatch:
    """Validates demands and holds the newest accepted one (pure Python, no ROS).

    ``value`` tuples are the driver block's state: (throttle, brake, gear, clutch_override as
    1.0/0.0, clutch), the order of :data:`eco_sim.models.vehicle.DRIVER_PORTS`.
    """

    def __init__(self, gear_count: int, initial: tuple, log=None, *, sim_step=None,
                 step_ns: int = 1, window_steps: int = 20):
        self.gear_count = int(gear_count)
        self.initial = tuple(initial)
        self.log = log
        #: The sim's own step k now (a callable; None: no future check) and the tolerance.
        self.sim_step = sim_step
        self.step_ns = int(step_ns)
        self.window_steps = int(window_steps)
        self.counts = {k: 0 for k in REJECT_KINDS}
        self._logged = set()
        self.reset()

    def reset(self) -> None:
        self.pending = self.initial
        self.applied = self.initial
        self.newest_step = -1
        self.fresh = False

    def _count(self, kind: str, text: str) -> None:
        self.counts[kind] += 1
        if kind not in self._logged and self.log is not None:
            self._logged.add(kind)
            self.log(f"pedal demand {kind}: {text} (logged once; counted in /diagnostics)")

    def reject_future(self, msg, current_step: int) -> bool:
        """Reject ``msg``, a demand for a step after ``current_step`` but within the window: it
        cannot answer a state the sim published (after a reset, a command of the old run still
        on its way). Counted as ``stale``."""
        self._count("stale", f"step {msg.step} after the current step {current_step} (sent "
                             "before a reset?), rejected")
        return False

    def offer(self, msg) -> bool:
        """Check ``msg`` (a PedalDemand); keep it as the newest if accepted. Returns accepted."""
        t, b, c = msg.throttle, msg.brake, msg.clutch
        if not (math.isfinite(t) and math.isfinite(b) and math.isfinite(c)):
            self._count("non_finite", f"throttle={t!r} brake={b!r} clutch={c!r} rejected, "
                                      "the last good demand stays")
            return False
        if msg.gear < 0 or msg.gear > self.gear_count:
            self._count("unknown_gear", f"gear {msg.gear} rejected (gears 0..{self.gear_count})")
            return False
        stamp = msg.header.stamp
        if stamp.sec < 0 or not 0 <= stamp.nanosec < 1_000_000_000:
            self._count("invalid_stamp", f"header.stamp {stamp.sec} s {stamp.nanosec} ns is not "
                                         "a valid time, rejected")
            return False
        step = msg.step
        if self.sim_step is not None:
            k = self.sim_step()
            limit = k + self.window_steps
            stamp_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
            if step > limit or stamp_ns > limit * self.step_ns:
                self._count("future", f"step {step} (stamp {stamp_ns} ns) is more than "
                                      f"{self.window_steps} steps ahead of the sim's step {k}, "
                                      "rejected")
                return False
        stopping = b > 0.0 and t <= 0.0
        if step < self.newest_step and not stopping:
            self._count("stale", f"step {step} older than the last accepted "
                                 f"{self.newest_step}, rejected")
            return False
        if not (0.0 <= t <= 1.0 and 0.0 <= b <= 1.0 and 0.0 <= c <= 1.0):
            self._count("clamped", f"throttle={t!r} brake={b!r} clutch={c!r} clamped to [0, 1]")
            t, b, c = _clamp01(t), _clamp01(b), _clamp01(c)
        if step > self.newest_step:
            self.newest_step = step
        self.pending = (float(t), float(b), float(msg.gear), 1.0 if msg.clutch_override else 0.0,
                        float(c), 1.0 if getattr(msg, "engine_start", False) else 0.0)
        self.fresh = True
        return True

    def take(self):
        """The newest accepted value if it differs from the applied one (then it is applied)."""
        self.fresh = False
        if self.pending != self.applied:
            self.applied = self.pending
            return self.applied
        return None

    def force(self, value: tuple):
        """Apply ``value`` (a timeout policy); it also becomes the pending value."""
        self.pending = tuple(value)
        return self.take()


class DriverNode(Component):
    """The driver's input adapter: the ``driver`` subsystem's node (its block, whose pedals
    /driver/pedal_applied carries as applied), and the subscription the latch is fed from."""

    def __init__(self, driver_block, **kw):
        super().__init__(DRIVER, {}, **kw)
        self.driver_block = driver_block
        self.subscription = None

    def create_polled_subscription(self, msg_type, topic: str, qos):
        """The demand subscription: its messages are only ever taken directly by the executor
        (with their publisher's GID), so it is kept out of the ROS executor's wait set, and
        destroyed with the node (:meth:`destroy_node`) as every other entity is: left alive, it
        would keep this node and its DDS participant, with a reader of the topic, in the process
        (an in-process replay by ``eco-bag verify`` that a teleop on the domain then matches)."""
        sub = self.create_subscription(msg_type, topic, lambda msg: None, qos)
        self._subscriptions.remove(sub)
        self.subscription = sub
        return sub

    def destroy_node(self):
        sub, self.subscription = self.subscription, None
        if sub is not None:
            sub.destroy()
        super().destroy_node()


def node_matches(fqn: str, wanted: str) -> bool:
    """``wanted`` (the ``driver_node`` parameter: a node name, or a fully qualified one starting
    with ``/``) names the node ``fqn`` (``/namespace/name``)."""
    if wanted.startswith("/"):
        return fqn == wanted
    return fqn.rsplit("/", 1)[-1] == wanted


class DriverOwnership:
    """Who may drive: the owner rule for /driver/pedal_demand (pure Python, no ROS).

    A publisher is known by its GID (the globally unique id of the DDS writer, which rclpy's
    message info carries) and shown by its node's fully qualified name.

    * ``driver_node`` empty (the default): the **first publisher of the run** whose demand arrives
      drives; demands from any other publisher are rejected while it is on the ROS graph. When it
      has left the graph (its node ended or was killed), the next publisher to send takes over —
      so a restarted teleop can drive again without restarting the sim.
    * ``driver_node`` set (a node name, or ``/namespace/name``): only publishers of that node
      drive (a restarted one too); every other is rejected.

    ``publishers(refresh)``: {gid: node name} of the current publishers on the topic (``refresh``:
    ask the graph rather than a cached answer; a publisher the graph cannot name yet has the name
    "": a named driver is rejected until it can). Rejections are counted per node name in
    :attr:`rejected` (names, not GIDs, so the counters of two identical runs are identical).
    """

    def __init__(self, driver_node: str = "", log=None, warn=None):
        self.driver_node = driver_node.strip()
        self.log = log
        self.warn = warn or log
        self.owner: bytes | None = None
        self.owner_name = ""
        self.rejected: dict[str, int] = {}

    def allows(self, gid: bytes, publishers) -> bool:
        if gid == self.owner:
            if not self.owner_name:         # the graph had no name for it yet
                self.owner_name = publishers(True).get(gid, "")
            return True
        names = publishers(False)
        if gid not in names:
            names = publishers(True)
        name = names.get(gid, "")
        if self.driver_node:
            if name and node_matches(name, self.driver_node):
                self._take(gid, name)
                return True
        else:
            if self.owner is not None and self.owner not in publishers(True):
                if self.warn is not None:
                    self.warn(f"driver {self.owner_name or '(unnamed)'} has left the ROS graph; "
                              f"{name or '(unknown node)'} drives now")
                self.owner = None
            if self.owner is None:
                self._take(gid, name)
                return True
        shown = name or "(unknown node)"
        self.rejected[shown] = self.rejected.get(shown, 0) + 1
        if self.rejected[shown] == 1 and self.warn is not None:
            self.warn(f"pedal demand not_owner: {shown} may not drive (the driver is "
                     f"{self.owner_name or self.driver_node or '(none yet)'}); rejected "
                     "(logged once per node; counted in /diagnostics)")
        return False

    def _take(self, gid: bytes, name: str) -> None:
        self.owner, self.owner_name = gid, name
        if self.log is not None:
            self.log(f"driver: {name or '(unknown node)'} drives")

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())
