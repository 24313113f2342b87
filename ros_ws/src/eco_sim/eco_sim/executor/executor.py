"""The deterministic executor: one sim clock, one core diagram, every component in one process.

It owns the clock — integer nanoseconds, a fixed step; nothing here reads wall time for sim time
(the wall clock only paces the real-time mode and bounds the lockstep wait). It builds one core
diagram from the components' declared topics (:mod:`eco_sim.executor.wiring`) and advances it
with the core :class:`~eco_sim.framework.simulator.Simulator`, so a scenario gives the same
numbers as its headless run, to the last bit. Beside it, an rclpy ``SingleThreadedExecutor`` runs
the DDS callbacks (services, the pedal subscription) **between** steps only.

A run, as pseudocode (``k`` = ``ctx.step``)::

    lockstep: wait (bounded) until a controller is connected: one DDS participant that publishes
        on /driver/pedal_demand and subscribes to /dashboard (or to other state topics, unchanged
        for 1 s), every one of those subscriptions matched
    publish every topic at k = 0
    loop until the duration (if any) is reached:
        while paused and no step budget: serve requests (asleep until one); after 1 s of wall time
            without a publication repeat /clock and /diagnostics, then every 1 s (not digested)
        if lockstep and k is the first step of a control period:
            publish every topic (the state at t_k) unless done at k already
            wait (spinning) for a PedalDemand for step >= k (its step, or with step 0 its stamp
            / h); after timeout_s of wall time count a miss, log what arrived instead and apply
            the policy (hold: keep the last command; brake: throttle 0, brake 1); at max_misses
            end the run with a verdict; a reset during the wait starts the loop again at k = 0
            latch the newest accepted demand
        elif external driver and not lockstep: take new pedal messages (no executor spin), latch
        (a demand for a step after k is rejected as stale: after a reset, one of the old run)
        if the latched demand changed: set the driver block's state, refresh the outputs at t_k,
            publish /driver/pedal_applied
        advance the diagram by as many steps as remain until the next publication, diagnostics,
            pacing or period step (no input can change in between), or by one step for an
            external driver in free run as fast as possible (its demand is read at every step)
        k += 1:  publish every topic if k % publish_every == 0; /diagnostics every diag_every
        real-time: at every pace_every-th step sleep until the wall deadline of t_k / factor,
            on a wait set of the services alone (idle.ServiceWait), spinning the ROS executor
            when a request arrives; a deadline past by less than realtime_lag_tolerance_s is
            caught up (no sleep), by more it counts an overrun (and re-anchors), and requests
            are still looked for every spin_period_s, so services answer at any rate
        as fast as possible: look for a service request when spin_period_s of wall time has
            passed, spin the ROS executor if one waits (callbacks never change a number within
            a step; only when they act is wall-timed); the executor is also spun once every
            IDLE_SPIN_PERIOD_S whatever happens (QoS events, the graph check)
    publish every topic at the last step; wait (bounded) until every reliable subscriber has
        acknowledged everything, so a recorder stopped after the sim has the whole run (Fast DDS
        acknowledges on its heartbeat: 100 ms with env.sh's profile, 3 s by default)

Costs that decide the schedule (measured here, see benchmarks/bench_ros.py): one executor spin
(rclpy gathers a new wait set over the 9 nodes' ~70 services and QoS-event handlers) ≈ 400–900
µs, a look at the services' own wait set ≈ 50 µs of CPU, one topic's publication as CDR bytes
(:mod:`eco_sim.nodes.cdr`) ≈ 2–3 µs (a message object: 5–10 µs), against ≈ 12–30 µs per core
step; so requests are looked for every ``spin_period_s`` of wall time (default 10 ms) when
running as fast as possible and the executor spun only when one waits, topics published every
``publish_period_s`` (default 0.02 s: 50 Hz), and the pedal subscription is polled each step by a
direct take (≈ 2 µs), which keeps the latching rule exact without spinning.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
import time

import rclpy
from eco_msgs.msg import PedalDemand
from eco_msgs.srv import GetSimulationState, ResetSim, RunUntil, SetPaused, SetRate, StepSim
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import serialize_message
from rclpy.task import Future

from eco_sim.executor.canonical import canonical_cdr, type_name
from eco_sim.executor.idle import ServiceWait
from eco_sim.executor.settings import PARAMETERS
from eco_sim.executor.settings import PARAMETERS as SETTINGS_NAMES
from eco_sim.executor.wiring import build_component_diagram
from eco_sim.framework.simulator import Simulator
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.parameters import VehicleParams
from eco_sim.models.road import Road
from eco_sim.nodes.component import publisher_qos, wait_for_acknowledgements
from eco_sim.nodes.driver import DriverOwnership, PedalLatch
from eco_sim.nodes.standard import StandardOutputs, stamp_of

MISS_POLICIES = ("hold", "brake")
EXIT_TOO_MANY_MISSES = 3
"""Exit status of ``sim`` when a lockstep run ended early at ``lockstep_max_misses`` misses."""
PAUSED_REPEAT_PERIOD_S = 1.0
"""While paused, /clock and /diagnostics are repeated (the same messages) after this much wall time
without a publication, and then as often, so a node started during a pause reads the current sim
time and a monitor sees the sim alive [s]."""


class SimulationState(enum.IntEnum):
    """``GetSimulationState.state``: the values of ROS 2 simulation_interfaces/msg/SimulationState."""

    STOPPED = 0     # the run has ended
    PLAYING = 1
    PAUSED = 2
    QUITTING = 3
CONTROLLER_SETTLE_S = 1.0
"""Lockstep start: a controller that does not subscribe to /dashboard is taken as ready once the
set of state topics it subscribes has not changed for this much wall time [s]."""
CONTROLLER_SETTLE_DASHBOARD_S = 0.3
"""... and one that subscribes to /dashboard once they have not changed for this long: discovery
may show a node's subscriptions in any order, the one on /dashboard before the others [s]."""
RUNTIME_PARAMETERS = ("realtime_factor",)
"""Settings a running sim takes on ``ros2 param set`` (as /eco_sim/set_rate does); the others are
read at start and a change is refused with the reason."""
MAX_STEPS_PER_REQUEST = 10_000_000
"""The most steps one /eco_sim/step or run_until request may ask for (a bigger one is refused)."""
SIGNAL_ACK_TIMEOUT_S = 0.8
"""After SIGINT/SIGTERM, the longest end-of-run acknowledgement wait [s]: the last state reaches a
recorder on a loaded machine, and the program still ends within about a second."""
MAX_STEPS_PER_ADVANCE = 1000
"""The most steps advanced between two looks at the stop flag and the wall clock (a tiny step
with a long publication period would otherwise run for minutes without a look)."""
OVERRUNS_KEPT = 1000
"""How many real-time overruns the summary lists with their sim time and lag (the counter counts
them all)."""
OVERRUN_LOG_PERIOD_S = 10.0
"""Real-time overruns are logged at the first one, then at most once per this much wall time."""
START_ACK_TIMEOUT_S = 5.0
"""With ``--wait-for``: after the first publication, the longest wait [s] until every reliable
subscriber has acknowledged it (a reader whose side of the match is not done yet gets the first
messages only when it is; a recorder would see them long after the next steps)."""
GRAPH_SETTLE_S = 1.5
"""Before step 0, how long after its participant was created the sim gives discovery to show
another simulator on the domain (most of it passes while the diagram is built) [s]."""
ANNOUNCE_WAIT_S = 3.0
"""Before step 0, how much longer the sim waits for the announcement of a /clock publisher the
graph shows (another sim's comes with its publishers; a bag player sends none) [s]."""
ANNOUNCE_ACK_TIMEOUT_S = 5.0
"""A sim that refuses to start waits up to this long for the earlier one to receive its
announcement (so that one logs that a second sim tried) [s]."""
GRAPH_CHECK_PERIOD_S = 1.0
"""Wall time between two looks at the ROS graph for another simulator on the domain [s]."""
END_OF_RUN_ACK_TIMEOUT_S = 5.0
"""Wall time the sim waits at the end of a run for its subscribers to acknowledge the last messages [s]."""
IDLE_SPIN_PERIOD_S = 1.0
"""While running, the ROS executor is spun when a service request is waiting
(:class:`~eco_sim.executor.idle.ServiceWait`), and at least this often anyway (QoS events, the
look at the graph) [s]."""


class OtherSimulatorError(RuntimeError):
    """Another simulator (a publisher of /clock) is on this ROS domain."""


class Digest:
    """The publish hook: SHA-256 of every published message's CDR bytes, in order, per topic
    and over all topics (with the topic name), plus the signal rows at publication steps.

    The bytes are made canonical first (:mod:`eco_sim.executor.canonical`: zero padding), since
    the middleware leaves padding uninitialised."""

    def __init__(self, keep_messages: bool = False):
        self.total = hashlib.sha256()
        self.topics: dict[str, list] = {}
        self.keep = keep_messages
        self.messages: dict[str, list[str]] = {}
        self.rows: dict[int, list[float]] = {}

    def __call__(self, topic: str, msg) -> None:
        # bytes: what an encoder published, canonical already (zero padding, checked at bind)
        data = msg if isinstance(msg, bytes) else canonical_cdr(serialize_message(msg),
                                                                type_name(msg))
        entry = self.topics.get(topic)
        if entry is None:
            entry = self.topics[topic] = [0, hashlib.sha256()]
        entry[0] += 1
        entry[1].update(data)
        self.total.update(topic.encode() + b"\0" + data)
        if self.keep:
            self.messages.setdefault(topic, []).append(hashlib.sha256(data).hexdigest())

    def result(self) -> dict:
        return {"sha256": self.total.hexdigest(),
                "topics": {t: {"count": n, "sha256": h.hexdigest()}
                           for t, (n, h) in sorted(self.topics.items())},
                "messages": self.messages}


def _node_label(info) -> str:
    """``/ns/name`` of an endpoint's node, or "a node not yet named by discovery"."""
    if info.node_name.startswith("_NODE_"):
        return "(a node not named by discovery yet)"
    return f"{info.node_namespace.rstrip('/')}/{info.node_name}"


def pace_action(now_ns: int, deadline_ns: int, tolerance_ns: int) -> str:
    """Real time, at a publication step whose wall deadline is ``deadline_ns``: ``"sleep"`` until
    it; ``"catch up"`` when it is past by at most ``tolerance_ns`` (the machine was busy a moment:
    the next steps run without a sleep and are on time again); ``"overrun"`` when it is past by
    more (counted; the pacing re-anchors at now, so the run falls behind the wall clock)."""
    if now_ns <= deadline_ns:
        return "sleep"
    return "catch up" if now_ns - deadline_ns <= tolerance_ns else "overrun"


class DeterministicExecutor:
    """Runs the components' diagram on a fixed sim clock (module docstring for the loop).

    ``components``: the component nodes (engine, drivetrain, wheel, vehicle, controller, road and
    the driver); ``node``: the simulator's own node (services, standard topics); ``settings``: a
    :class:`~eco_sim.executor.settings.SimSettings`; ``base_dir``: where relative ``path``
    parameters are resolved (the params file's folder); ``external``: the driver block is a
    :class:`~eco_sim.models.vehicle.DriverInputBlock` fed from /driver/pedal_demand; ``initial``:
    the scenario's :class:`~eco_sim.config.scenario.InitialConditions` (its wheel speed and
    clutch lock apply at the start and at every reset; None: rolling without slip, clutch open);
    ``announce``: say on /eco_sim/presence that a sim runs here (:mod:`eco_sim.executor.presence`;
    False for a replay, which is no simulator of the domain).
    """

    def __init__(self, node, components, driver, settings, *, base_dir=None, external=True,
                 digest: Digest | None = None, topic_prefix: str = "", initial=None,
                 announce: bool = True):
        self._created = time.monotonic()
        self.node = node
        from eco_sim.executor.presence import Presence
        # First of all, so discovery has the whole build to carry it to the other sims.
        self.presence = (Presence(node, topic_prefix, on_other=self._on_other_simulator)
                         if announce else None)
        self._clock_topic = topic_prefix + "/clock"
        self.components = list(components)
        self.driver = driver
        self.settings = settings
        self.base_dir = base_dir
        self.external = external
        self.digest = digest
        self.initial = initial          # the scenario's InitialConditions (wheel speed, clutch lock)
        self.log = node.get_logger()
        self.ros = SingleThreadedExecutor(context=node.context)
        for n in [node] + self.components:
            self.ros.add_node(n)
        self.standard = StandardOutputs(node, publisher_qos(settings.qos_depth), topic_prefix)
        self.counters = {"rejected_non_finite": 0, "rejected_unknown_gear": 0,
                         "rejected_stale": 0, "clamped_out_of_range": 0,
                         "realtime_overruns": 0, "lockstep_misses": 0,
                         "unacknowledged_publications": 0,
                         "rejected_invalid_stamp": 0, "rejected_future": 0,
                         "rejected_not_owner": 0, "input_timeouts": 0,
                         "other_clock_publishers": 0, "other_simulators": 0}
        #: The real-time overruns as (sim time [ns], how far behind the wall deadline was [ns]),
        #: the first OVERRUNS_KEPT of them: when a sim fell behind, for the summary and benches.
        self.overruns: list[tuple[int, int]] = []
        self._overrun_logged_at = -math.inf
        #: Who may drive (the owner rule of /driver/pedal_demand).
        self.ownership = DriverOwnership(getattr(settings, "driver_node", ""),
                                         log=self.log.info, warn=self.log.warning)
        self._pub_names: dict[bytes, str] = {}
        self._pub_names_at = -math.inf
        self.stop_requested = False     # set by a signal handler: the run ends cleanly
        self._ack_first_publication = False     # set by wait_for_subscribers
        #: End the run at the first publication whose body.position_m is at least this [m]
        #: (``sim --stop-at-position``: a game level's finish line); None: no such end.
        self.stop_at_position_m: float | None = None
        self._next_graph_check = 0.0
        self._last_input_ns: int | None = None
        self._input_timed_out = False
        self._ack_pubs = list(self.publishers().values())
        self.paused = settings.start_paused
        self.rate_factor = settings.realtime_factor
        self.budget = 0
        self.budget_future: Future | None = None
        self.finished = False
        self.verdict = ""               # why a run ended early ("" otherwise)
        self._last_spin = time.monotonic()
        self._last_look = self._last_spin     # the last look for a waiting service request
        self._service_wait = None             # during run(): the services' wait set
        self._answer_pending = False          # a step/run_until request to answer at a spin
        self._control_wait = None             # lockstep run(): services and the demands
        self._arrivals = []             # (step, accepted) of the demands offered this period
        self._controller_seen = {}      # participant -> (wall time, state topics it subscribes)
        self._beat = self._last_spin    # wall time of the last publication (paused repeats)
        self._published_step = -1
        self._anchor = None
        self.latch = None
        self._sub_handle = None
        self.run_config = None          # set by the CLI: what it published on /eco_sim/config
        self.config_publisher = None
        self.build()
        if external:
            from eco_sim.executor.take_with_gid import GidTaker
            # Demands are only ever taken by _poll_pedal, with their publisher's GID (the owner
            # rule): the subscription is kept out of the ROS executor's wait set.
            sub = driver.create_polled_subscription(PedalDemand,
                                                    topic_prefix + "/driver/pedal_demand",
                                                    publisher_qos(settings.qos_depth))
            self._sub_handle = sub.handle
            self._sub = sub
            self._taker = GidTaker(sub, PedalDemand)
        # Reentrant: a step or run_until request stays in progress (its callback awaits the end
        # of its steps) while the others — set_paused(false) ending it, set_rate — are served;
        # in the node's default mutually exclusive group they would wait for it.
        group = ReentrantCallbackGroup()
        node.create_service(SetPaused, "~/set_paused", self._srv_set_paused, callback_group=group)
        node.create_service(StepSim, "~/step", self._srv_step, callback_group=group)
        node.create_service(RunUntil, "~/run_until", self._srv_run_until, callback_group=group)
        node.create_service(ResetSim, "~/reset", self._srv_reset, callback_group=group)
        node.create_service(SetRate, "~/set_rate", self._srv_set_rate, callback_group=group)
        node.create_service(GetSimulationState, "~/get_state", self._srv_get_state, callback_group=group)
        self._expose_settings()

    # -- build -----------------------------------------------------------------------------
    def vehicle_params(self) -> tuple[VehicleParams, object]:
        sections = {}
        for c in self.components:
            sections.update(c.section_params(self.base_dir))
        road = sections.pop("road")
        return VehicleParams(**sections), road

    def build(self) -> None:
        """(Re)build the diagram from the components' current parameters; context at step 0."""
        vehicle, road_params = self.vehicle_params()
        self.vehicle = vehicle
        engine_map = EngineMap.from_json(vehicle.engine.map_file)
        road = Road.from_params(road_params, source="road node parameters")
        self.diagram, resolve = build_component_diagram(self.components, vehicle, road, engine_map,
                                                        self.initial)
        self.road = road
        self._position_i = self.diagram.signal_names.index("body.position_m")
        self.road_end_passed_ns: int | None = None   # when the car first passed the road's end
        s = self.settings
        self.sim = Simulator(self.diagram, step_ns=s.step_ns, substeps=s.substeps)
        self.ctx = self.sim.create_context()
        for c in self.components:
            c.bind(resolve)
        self.standard.bind(self.diagram, vehicle)
        gear_count = vehicle.gearbox.gear_count
        initial = tuple(self.ctx.state_of("driver")) if self.external else None
        if self.latch is None:
            self.latch = PedalLatch(gear_count, initial or (0.0,) * 5, log=self.log.warning,
                                    sim_step=lambda: self.ctx.step, step_ns=s.step_ns,
                                    window_steps=s.lockstep_period_steps)
        else:
            self.latch.gear_count = gear_count
            self.latch.initial = initial or (0.0,) * 5
            self.latch.reset()
        self._published_step = -1
        self._anchor = None
        self.standard.reset_positions()
        self.generation = getattr(self, "generation", -1) + 1   # one per build: a reset ends a wait

    # -- inputs ----------------------------------------------------------------------------
    def _offer(self, msg) -> bool:
        """Offer ``msg`` to the latch as the demand for step :meth:`demand_step` (its ``step``,
        or its stamp / h when only the stamp is set). A demand for a step after the current one
        but within the lockstep window cannot answer a state the sim has published (after a
        reset: one sent in the old run) and is counted as ``stale``; one beyond the window is the
        latch's ``future``. Returns whether it was accepted."""
        k = self.demand_step(msg)
        if k != msg.step:
            msg.step = k
        if self.ctx.step < k <= self.ctx.step + self.settings.lockstep_period_steps:
            accepted = self.latch.reject_future(msg, self.ctx.step)
        else:
            accepted = self.latch.offer(msg)
        if len(self._arrivals) < 1000:
            self._arrivals.append((k, accepted))
        return accepted

    def demand_step(self, msg) -> int:
        """The step a PedalDemand answers: ``step`` if set, else its stamp divided by the step
        (a ``use_sim_time`` node that stamps ``get_clock().now()`` and leaves ``step`` 0)."""
        if msg.step:
            return int(msg.step)
        st = msg.header.stamp
        ns = st.sec * 1_000_000_000 + st.nanosec
        return ns // self.settings.step_ns if ns > 0 else 0

    def _publisher_names(self, refresh: bool) -> dict:
        """{GID: node name} of the publishers on /driver/pedal_demand; ``refresh``: ask the graph
        (at most every 50 ms of wall time, so a flood of demands costs no graph query each). A
        publisher whose node the graph cannot name yet has the name ""."""
        now = time.monotonic()
        if refresh and now - self._pub_names_at >= 0.05:
            self._pub_names = {
                bytes(i.endpoint_gid[:16]):
                    "" if "_UNKNOWN_" in i.node_name
                    else i.node_namespace.rstrip("/") + "/" + i.node_name
                for i in self.driver.get_publishers_info_by_topic("/driver/pedal_demand")}
            self._pub_names_at = now
        return self._pub_names

    def _poll_pedal(self) -> None:
        take = self._taker.take
        ownership = self.ownership
        while True:
            got = take()
            if got is None:
                return
            msg, gid = got
            if not ownership.allows(gid, self._publisher_names):
                continue
            if self._offer(msg):
                self._last_input_ns = self.ctx.time_ns
                if self._input_timed_out:
                    self._show_input_timeout(False)

    def _check_input_timeout(self) -> None:
        """Free run: no accepted demand from the driver for input_timeout_s of sim time → zero
        throttle and input_timeout_brake (gear kept), until the driver sends again."""
        timeout_ns = self.settings.input_timeout_ns
        if (not timeout_ns or self._last_input_ns is None or self._input_timed_out
                or self.ctx.time_ns - self._last_input_ns < timeout_ns):
            return
        self.counters["input_timeouts"] += 1
        self._show_input_timeout(True)
        if self.counters["input_timeouts"] == 1:
            self.log.warning(f"no pedal demand from the driver for {timeout_ns * 1e-9:g} s of sim "
                             f"time at step {self.ctx.step}: throttle 0, brake "
                             f"{self.settings.input_timeout_brake:g} (input_timeout_s; logged "
                             "once; counted and shown in /diagnostics)")
        latch = self.latch
        self._apply(latch.force((0.0, self.settings.input_timeout_brake, latch.applied[2],
                                 0.0, 0.0)))

    def _show_input_timeout(self, on: bool) -> None:
        """While on: /diagnostics says ``input_timeout: braking`` (and /dashboard shows the
        applied zero throttle and brake), at once, not only at the next diagnostics period."""
        changed = on != self._input_timed_out
        self._input_timed_out = on
        if changed:
            self.set_input_timeout(on, self.counters["input_timeouts"])
            self.publish_diagnostics()

    def set_input_timeout(self, active: bool, count: int) -> None:
        """The input timeout's state as /dashboard shows it (the ``input_timeout`` block), from
        the current step on; a replay sets it from the recorded /dashboard (it is the sim's
        record of an input, as /driver/pedal_applied is)."""
        value = (1.0 if active else 0.0, float(count))
        if tuple(self.ctx.state_of("input_timeout")) != value:
            self.ctx.set_source_state("input_timeout", value)
            self.sim.refresh_outputs(self.ctx)

    def _check_graph(self) -> None:
        """Another publisher of /clock on this domain is another simulator (or a bag player):
        both would mix their runs. Counted in /diagnostics and logged as an error."""
        others = self.node.count_publishers(self._clock_topic) - 1
        if others > self.counters["other_clock_publishers"]:
            self.counters["other_clock_publishers"] = others
            names = sorted({i.node_namespace.rstrip("/") + "/" + i.node_name
                            for i in self.node.get_publishers_info_by_topic(self._clock_topic)})
            self.log.error(
                f"ANOTHER SIMULATOR on ROS_DOMAIN_ID {self.node.context.get_domain_id()}: "
                f"{others} other publisher(s) of /clock "
                f"(nodes {', '.join(names)}); their messages mix with this run's. Give each "
                "simulator a ROS_DOMAIN_ID of its own (counted in /diagnostics)")

    def _check_road_end(self) -> None:
        """The car has passed the road's last vertex (the road goes on straight, along its last
        segment: :mod:`eco_sim.models.road`): logged once, and /diagnostics says where and how
        far beyond, as ``eco-sim run``'s ``road end`` line does."""
        if self.ctx.signals[self._position_i] <= self.road.length_m:
            return
        self.road_end_passed_ns = self.ctx.time_ns
        self.log.warning(
            f"road end: the road is {self.road.length_m:.1f} m long; the car passed its end at "
            f"t = {self.ctx.time_ns * 1e-9:.3f} s (step {self.ctx.step}) and drives on straight "
            "along its last segment, with its gradient (logged once; /diagnostics: road_end)")
        self.publish_diagnostics()

    def road_info(self) -> dict:
        """/diagnostics entries on the road's end: ``road_end`` (``not reached``, or when the car
        passed it) and ``beyond_road_end_m`` (how far past it the car is now)."""
        if self.road_end_passed_ns is None:
            return {"road_end": "not reached"}
        x = self.ctx.signals[self._position_i]
        return {"road_end": f"passed at t = {self.road_end_passed_ns * 1e-9:.3f} s",
                "beyond_road_end_m": f"{self.road.beyond_end_m(x):.1f}"}

    def _on_other_simulator(self, other) -> None:
        """Another sim announced itself on this domain (see :mod:`eco_sim.executor.presence`):
        counted in /diagnostics and logged as an error, saying which of the two gives way."""
        self.counters["other_simulators"] += 1
        me = self.presence.me
        later = self.presence.started_after_me(other)
        gap_s = abs(other.started_unix_ns - me.started_unix_ns) * 1e-9
        what = ("it started later and refuses to run if it saw this one before its step 0; if "
                "not, both runs mix" if later else
                "it started first; this run mixes with it")
        self.log.error(
            f"ANOTHER SIMULATOR on ROS_DOMAIN_ID {self.node.context.get_domain_id()}: {other.node} "
            f"(pid {other.pid}, run {other.run_id[:8]}) started {gap_s:.1f} s "
            f"{'after' if later else 'before'} this one: {what}. Give each simulator a "
            "ROS_DOMAIN_ID of its own (counted in /diagnostics)")

    def _apply(self, value) -> None:
        if value is None:
            return
        ctx = self.ctx
        ctx.set_source_state("driver", value)
        # The new source state shows in the outputs at t_k (function blocks recomputed), so that
        # step k integrates with it.
        self.sim.refresh_outputs(ctx)
        self.driver.publish(ctx, stamp_of(ctx.time_ns), self.digest)

    def _sync_counters(self) -> None:
        c = self.latch.counts
        self.counters["rejected_non_finite"] = c["non_finite"]
        self.counters["rejected_unknown_gear"] = c["unknown_gear"]
        self.counters["rejected_stale"] = c["stale"]
        self.counters["clamped_out_of_range"] = c["clamped"]
        self.counters["rejected_invalid_stamp"] = c["invalid_stamp"]
        self.counters["rejected_future"] = c["future"]
        self.counters["rejected_not_owner"] = self.ownership.rejected_total

    # -- replay (eco-bag verify): drive the diagram step by step from outside ----------------
    @property
    def step(self) -> int:
        """The current step index k (the state is the one at t_k = k·h)."""
        return self.ctx.step

    @property
    def time_ns(self) -> int:
        """The current sim time t_k [ns]."""
        return self.ctx.time_ns

    def apply_driver_state(self, value) -> None:
        """Use ``value`` — the driver block's state (throttle, brake, gear, clutch_override as
        1.0/0.0, clutch), as a recorded /driver/pedal_applied gives it — from the current step on:
        the outputs at t_k are refreshed (step k integrates with it) and /driver/pedal_applied is
        published, exactly as when the run loop latches a demand. The latch's rules (range,
        stale, gear) are not applied: a replay sets what the sim applied."""
        value = tuple(float(v) for v in value)
        self.latch.applied = self.latch.pending = value
        self._apply(value)

    def publish_state(self) -> None:
        """Publish every topic at the current step, even if it was published at this step
        already (a replay compares each recorded publication with a fresh one)."""
        self._published_step = -1
        self.publish_all()

    def advance(self, steps: int = 1) -> None:
        """Advance the diagram by ``steps`` steps: no publication, waiting or ROS spinning (the
        joint-state positions are integrated at the next publication, as in a run)."""
        if steps < 0:
            raise ValueError(f"advance({steps}): expected steps >= 0")
        if steps:
            self.sim.advance(self.ctx, int(steps))

    # -- publication -----------------------------------------------------------------------
    def publish_all(self) -> None:
        ctx = self.ctx
        if self._published_step == ctx.step:
            return
        self._published_step = ctx.step
        self._beat = time.monotonic()
        stamp = stamp_of(ctx.time_ns)
        hook = self.digest
        for c in self.components:
            c.publish(ctx, stamp, hook)
        self.standard.publish(ctx, stamp, hook)
        rows = getattr(hook, "rows", None)     # a Digest keeps the signal rows; a plain hook not
        if rows is not None:
            rows[ctx.step] = list(ctx.signals)

    def publish_diagnostics(self, paused_repeat: bool = False) -> None:
        """/diagnostics now: the counters, who drives, the road's end. ``paused_repeat``: a paused
        sim's repeat (mode ``paused``; not digested: how many there are depends on the wall
        clock)."""
        self._sync_counters()
        self.standard.publish_diagnostics(self.ctx, stamp_of(self.ctx.time_ns), self.counters,
                                          "paused" if paused_repeat else self.mode_name(),
                                          None if paused_repeat else self.digest,
                                          verdict=self.verdict,
                                          extra={**self.driver_info(), **self.road_info()},
                                          warnings=["past the road's end"]
                                          if self.road_end_passed_ns is not None else ())

    def driver_info(self) -> dict:
        """/diagnostics entries on who drives: ``driver`` (the owner's node, once one has sent)
        and ``rejected_not_owner <node>`` for each node whose demands were rejected."""
        if not self.external:
            return {}
        own = self.ownership
        out = {"driver": own.owner_name or ("(none yet)" if own.owner is None else "(unknown)")}
        if self.settings.input_timeout_ns and not self.settings.lockstep:
            out["input_timeout"] = "braking" if self._input_timed_out else "no"
        if own.driver_node:
            out["driver_node"] = own.driver_node
        out.update({f"rejected_not_owner {name}": str(n) for name, n in sorted(own.rejected.items())})
        return out

    def mode_name(self) -> str:
        if self.settings.lockstep:
            return "lockstep"
        if self.paused:
            return "paused"
        return f"realtime x{self.rate_factor:g}" if self.rate_factor > 0 else "as fast as possible"

    # -- services (run between steps; step/run_until answer when the steps are done) --------
    def _done_budget(self, message="done") -> None:
        fut, self.budget_future = self.budget_future, None
        self.budget = 0
        if fut is not None and not fut.done():
            fut.set_result(message)
            self._answer_pending = True     # spun until the request's task has answered

    def _fill(self, response, success=True, message=""):
        response.success = success
        response.message = message
        response.step = self.ctx.step
        if hasattr(response, "stamp"):
            response.stamp = stamp_of(self.ctx.time_ns)
        return response

    def _srv_set_paused(self, request, response):
        self.paused = bool(request.paused)
        if not self.paused:
            self._done_budget("resumed")
            self._anchor = None
        return self._fill(response, True, "paused" if self.paused else "running")

    async def _run_budget(self, steps: int, response, what: str):
        if self.budget_future is not None:
            return self._fill(response, False, "a step or run_until request is running already")
        if self.finished:
            return self._fill(response, False, "the run has ended")
        if steps <= 0:
            return self._fill(response, True, "nothing to do")
        if steps > MAX_STEPS_PER_REQUEST:
            return self._fill(response, False, f"{steps} steps: at most {MAX_STEPS_PER_REQUEST} "
                                               "per request")
        self.paused = True
        self.budget = steps
        self.budget_future = fut = Future()
        message = await fut
        self._answer_pending = False
        return self._fill(response, True, f"{what}: {message}")

    async def _srv_step(self, request, response):
        return await self._run_budget(int(request.steps), response, f"stepped {request.steps}")

    async def _srv_run_until(self, request, response):
        target = request.sim_time.sec * 1_000_000_000 + request.sim_time.nanosec
        now = self.ctx.time_ns
        if target <= now:
            return self._fill(response, False, f"sim time {target} ns is not after the current "
                                               f"{now} ns")
        step_ns = self.settings.step_ns
        steps = -(-(target - now) // step_ns)   # to the first step at or after the target
        return await self._run_budget(steps, response, f"ran to {target} ns")

    def reset_counters(self) -> None:
        """A reset starts a new run: every /diagnostics counter starts from 0 again."""
        for k in self.counters:
            self.counters[k] = 0
        for k in self.latch.counts:
            self.latch.counts[k] = 0
        self.ownership.rejected.clear()
        self.overruns.clear()
        self._last_input_ns = None
        self._input_timed_out = False

    def _srv_reset(self, request, response):
        try:
            self.build()
        except Exception as e:   # a bad parameter set since the start: keep running, say why
            return self._fill(response, False, f"reset failed: {e}")
        self._forget_old_run()
        self._done_budget("reset")
        self.reset_counters()
        self.publish_all()
        self.publish_diagnostics()
        return self._fill(response, True, "reset to step 0")

    def _forget_old_run(self) -> None:
        """After a reset nothing of the old run stays: the demands still queued are dropped, the
        latch (reset by build) forgets its newest step, and every counter and logged-once
        message starts again (a demand of the old run arriving later is for a step after the
        current one: rejected as stale)."""
        if self._sub_handle is not None:
            while self._sub_handle.take_message(PedalDemand, False) is not None:
                pass
        self.latch.counts = {k: 0 for k in self.latch.counts}
        self.latch._logged = set()
        self.counters = {k: 0 for k in self.counters}
        self._arrivals = []
        self.verdict = ""

    def _srv_set_rate(self, request, response):
        r = request.rate_factor
        top = PARAMETERS["realtime_factor"][4]
        if not (math.isfinite(r) and 0.0 <= r <= top):
            return self._fill(response, False, f"rate_factor {r!r}: expected a value in 0..{top:g} "
                                               "(0 = as fast as possible)")
        self._set_rate(float(r))
        return self._fill(response, True, f"rate factor {r:g}")

    def _set_rate(self, factor: float, *, from_parameter: bool = False) -> None:
        self.rate_factor = factor
        self._anchor = None
        if not from_parameter:      # keep the parameter reading what is in force
            from rclpy.parameter import Parameter
            self._setting_rate = True
            try:
                self.node.set_parameters([Parameter("realtime_factor", value=factor)])
            finally:
                self._setting_rate = False

    def state_code(self) -> SimulationState:
        if not rclpy.ok(context=self.node.context):
            return SimulationState.QUITTING
        if self.finished:
            return SimulationState.STOPPED
        if self.paused and self.budget == 0:
            return SimulationState.PAUSED
        return SimulationState.PLAYING

    def _srv_get_state(self, request, response):
        ctx, s = self.ctx, self.settings
        response.success = True
        state = self.state_code()
        response.state = int(state)
        response.mode = ("stopped" if self.finished else
                         "paused" if state == SimulationState.PAUSED else self.mode_name())
        response.step = ctx.step
        response.stamp = stamp_of(ctx.time_ns)
        response.step_ns = s.step_ns
        response.rate_factor = self.rate_factor
        response.lockstep = s.lockstep
        response.lockstep_period_steps = s.lockstep_period_steps
        response.lockstep_misses = self.counters["lockstep_misses"]
        response.verdict = self.verdict
        names = {0: "stopped", 1: "running", 2: "paused", 3: "quitting"}
        response.message = (f"{names[int(state)]} at step {ctx.step} "
                            f"(t = {ctx.time_ns * 1e-9:.6g} s), {response.mode}"
                            + (f": {self.verdict}" if self.verdict else ""))
        return response

    def _expose_settings(self) -> None:
        """The parameters read what is in force (a command-line option wins over the params
        file: ``--realtime`` shows in ``realtime_factor``); afterwards ``realtime_factor`` is
        taken at run time, every other setting change is refused with the reason."""
        from rclpy.parameter import Parameter
        s = self.settings
        values = {"realtime_factor": float(s.realtime_factor), "lockstep": bool(s.lockstep),
                  "lockstep_period_s": s.lockstep_period_steps * s.step_ns * 1e-9,
                  "lockstep_timeout_s": float(s.lockstep_timeout_s),
                  "lockstep_max_misses": int(s.lockstep_max_misses),
                  "lockstep_miss_policy": str(s.lockstep_miss_policy),
                  "start_paused": bool(s.start_paused),
                  "duration_s": (s.duration_ns or 0) * 1e-9}
        node = self.node
        node.set_parameters([Parameter(n, value=v) for n, v in values.items()
                             if node.has_parameter(n) and node.get_parameter(n).value != v])
        self._setting_rate = False
        node.add_on_set_parameters_callback(self._on_set_setting)

    def _on_set_setting(self, params):
        for p in params:
            if p.name in RUNTIME_PARAMETERS:
                if not self._setting_rate:
                    self._set_rate(float(p.value), from_parameter=True)
            elif p.name in SETTINGS_NAMES:
                return SetParametersResult(
                    successful=False, reason=f"{p.name} is read at start; restart the sim to "
                    "change it (the rate: realtime_factor or /eco_sim/set_rate)")
        return SetParametersResult(successful=True)

    # -- the loop --------------------------------------------------------------------------
    def spin(self, timeout_s: float = 0.0) -> None:
        now = time.monotonic()
        if now >= self._next_graph_check:
            self._next_graph_check = now + GRAPH_CHECK_PERIOD_S
            self._check_graph()
        self.ros.spin_once(timeout_sec=timeout_s)
        self._last_spin = time.monotonic()

    def _spin_if_due(self) -> None:
        """Serve waiting requests if spin_period_s of wall time has passed since the last look:
        services are answered at any rate, also when the sim cannot keep up."""
        if time.monotonic() - self._last_look >= self.settings.spin_period_s:
            self._serve(0.0)

    def _serve(self, timeout_s: float, waiter=None) -> None:
        """Wait up to ``timeout_s`` of wall time (0: only look) for a service request, asleep
        (:class:`~eco_sim.executor.idle.ServiceWait`); spin the ROS executor once if one is
        waiting, a finished step request is to be answered, or IDLE_SPIN_PERIOD_S has passed
        since the last spin. Outside a run: spin."""
        waiter = waiter or self._service_wait
        if waiter is None:
            self.spin(timeout_s)
            return
        ready = self._answer_pending or waiter.wait(timeout_s)
        self._last_look = now = time.monotonic()
        if ready or now - self._last_spin >= IDLE_SPIN_PERIOD_S:
            self.spin(0.0)

    def _count_overrun(self, time_ns: int, behind_ns: int) -> None:
        """A pacing deadline past by more than realtime_lag_tolerance_s: counted, kept (the first
        OVERRUNS_KEPT) and logged at most once per OVERRUN_LOG_PERIOD_S of wall time."""
        self.counters["realtime_overruns"] += 1
        if len(self.overruns) < OVERRUNS_KEPT:
            self.overruns.append((time_ns, behind_ns))
        now = time.monotonic()
        if now - self._overrun_logged_at >= OVERRUN_LOG_PERIOD_S:
            self._overrun_logged_at = now
            self.log.warning(
                f"real time: {behind_ns * 1e-6:.0f} ms behind the wall clock at t = "
                f"{time_ns * 1e-9:.3f} s ({self.counters['realtime_overruns']} overrun(s) so far; "
                f"the machine is too busy for rate {self.rate_factor:g}; logged at most every "
                f"{OVERRUN_LOG_PERIOD_S:g} s, counted in /diagnostics)")

    def _pace(self) -> None:
        """Real time: spin callbacks until the wall deadline of the current sim time."""
        ctx = self.ctx
        now = time.monotonic_ns()
        if self._anchor is None:
            self._anchor = (now, ctx.time_ns, self.rate_factor)
            return
        wall0, sim0, factor = self._anchor
        deadline = wall0 + int((ctx.time_ns - sim0) / factor)
        action = pace_action(now, deadline, self.settings.realtime_lag_tolerance_ns)
        if action != "sleep":
            if action == "overrun":     # the pacing starts again from now
                self._count_overrun(ctx.time_ns, now - deadline)
                self._anchor = (now, ctx.time_ns, factor)
            self._spin_if_due()     # an unreachable rate must not starve the services
            return
        while now < deadline and not self.stop_requested:
            self._serve(min((deadline - now) * 1e-9, 0.05))
            if self._anchor is None or self.paused:   # a service changed the pacing
                return
            now = time.monotonic_ns()

    def _wait_for_control(self) -> None:
        """Lockstep: wait for a demand for this period's first step k (``step`` >= k, or only a
        stamp >= t_k), or time out: a miss (the policy applies; at lockstep_max_misses the run
        ends with a verdict)."""
        k = self.ctx.step
        s = self.settings
        deadline = time.monotonic() + s.lockstep_timeout_s
        latch = self.latch
        generation = self.generation
        while latch.newest_step < k:
            self._poll_pedal()
            if latch.newest_step >= k or self.stop_requested:
                break
            left = deadline - time.monotonic()
            if left <= 0.0:
                self._miss(k)
                return
            # asleep until a demand or a request arrives (a spin would not wake on a demand:
            # the subscription is polled, not in the ROS executor's wait set)
            self._serve(min(left, 0.01), self._control_wait)
            if self.generation != generation:
                return      # reset meanwhile: the loop starts again at step 0
        self._arrivals = []
        self._apply(latch.take())

    def _miss(self, k: int) -> None:
        s, latch = self.settings, self.latch
        self.counters["lockstep_misses"] += 1
        misses = self.counters["lockstep_misses"]
        arrived = self.arrivals_text()
        self._arrivals = []
        limit = f" of {s.lockstep_max_misses}" if s.lockstep_max_misses else ""
        self.log.warning(f"lockstep: no command for step {k} (t = {k * s.step_ns * 1e-9:.6g} s) "
                         f"within {s.lockstep_timeout_s:g} s; {arrived}; policy "
                         f"'{s.lockstep_miss_policy}' (miss {misses}{limit})")
        if s.lockstep_miss_policy == "brake":
            gear = latch.applied[2]
            self._apply(latch.force((0.0, 1.0, gear, 0.0, 0.0)))
        if s.lockstep_max_misses and misses >= s.lockstep_max_misses:
            self.verdict = (f"ended at step {k} (t = {k * s.step_ns * 1e-9:.6g} s): "
                            f"{misses} lockstep misses (lockstep_max_misses "
                            f"{s.lockstep_max_misses}); last command accepted for step "
                            f"{latch.newest_step}; {arrived}")
            self.log.error(f"lockstep: run {self.verdict}")

    def arrivals_text(self) -> str:
        """What arrived on /driver/pedal_demand since the last accepted period, in words."""
        if not self._arrivals:
            return "nothing arrived instead"
        steps = sorted({k for k, _ in self._arrivals})
        rejected = sum(1 for _, ok in self._arrivals if not ok)
        span = f"step {steps[0]}" if len(steps) == 1 else f"steps {steps[0]}..{steps[-1]}"
        return (f"arrived instead: {len(self._arrivals)} command(s) for {span}"
                + (f", {rejected} rejected" if rejected else ""))

    def controller_nodes(self) -> list[str]:
        """The lockstep controllers ready for step 0: processes (DDS participants: the GUID prefix
        of their endpoints) that publish on /driver/pedal_demand and subscribe to state topics,
        every one of those subscriptions matched by the sim's publisher, the set of them unchanged
        for CONTROLLER_SETTLE_DASHBOARD_S if it holds /dashboard (the documented topic), else for
        CONTROLLER_SETTLE_S (a node that reads only /clock or other topics): discovery may show
        a node's subscriptions in any order. Named by their node where discovery has told it."""
        node, sub = self.node, self._sub
        pubs = node.get_publishers_info_by_topic(sub.topic_name)
        if not pubs or sub.get_publisher_count() < len(pubs):
            return []       # a command publisher not matched by the sim's subscription yet
        prefix = {bytes(i.endpoint_gid[:12]): i for i in pubs}
        topics: dict[bytes, set] = {}
        unmatched = set()
        dashboard = self.standard.pubs["/dashboard"].topic_name
        for pub in self.publishers().values():
            readers = node.get_subscriptions_info_by_topic(pub.topic_name)
            for i in readers:
                key = bytes(i.endpoint_gid[:12])
                if key in prefix:
                    topics.setdefault(key, set()).add(pub.topic_name)
                    if pub.get_subscription_count() < len(readers):
                        unmatched.add(key)
        now = time.monotonic()
        ready = []
        for key, seen in topics.items():
            first, before = self._controller_seen.get(key, (now, None))
            if seen != before:
                first = now
            self._controller_seen[key] = (first, seen)
            if key in unmatched:
                continue
            settle = CONTROLLER_SETTLE_DASHBOARD_S if dashboard in seen else CONTROLLER_SETTLE_S
            if now - first >= settle:
                ready.append(_node_label(prefix[key]))
        return sorted(set(ready))

    def _wait_for_controller(self) -> None:
        """Lockstep start: wait (up to lockstep_startup_timeout_s) until a controller — one node
        that publishes on /driver/pedal_demand and subscribes to a state topic — is matched, so
        it sees the state of step 0 (the topics are volatile: a message sent before a
        subscriber matched never reaches it). A recorder's subscription does not count."""
        deadline = time.monotonic() + self.settings.lockstep_startup_timeout_s
        while time.monotonic() < deadline and rclpy.ok(context=self.node.context):
            found = self.controller_nodes()
            if found:
                self.log.info(f"lockstep: controller {', '.join(found)} connected")
                return
            if self.stop_requested:
                return
            self.spin(0.05)
        self.log.warning("lockstep: no controller connected (one node publishing on "
                         "/driver/pedal_demand and subscribing to a state topic such as "
                         "/dashboard) within "
                         f"{self.settings.lockstep_startup_timeout_s:g} s; starting anyway")

    def _paused_heartbeat(self) -> None:
        """While paused: after PAUSED_REPEAT_PERIOD_S of wall time without a publication, repeat
        /clock (a late ``use_sim_time`` node reads the current time, not 0) and /diagnostics (mode
        paused, the counters now), and again at that period. Not digested: their number depends
        on the wall clock, and a repeated /clock equals the one before it."""
        now = time.monotonic()
        if now - self._beat >= PAUSED_REPEAT_PERIOD_S:
            self._beat = now
            std = self.standard
            std.pubs["/clock"].publish(std.clock)
            self.publish_diagnostics(paused_repeat=True)

    def publishers(self) -> dict:
        """{topic: rclpy publisher} of every topic the sim publishes."""
        pubs = dict(self.standard.pubs)
        for c in self.components:
            pubs.update({o.topic: p for o, p in zip(c.outputs, c.output_publishers)})
        return pubs

    def wait_for_acknowledgements(self, timeout_s: float) -> bool:
        """Wait (wall time, bounded) until every reliable subscriber has acknowledged every
        message published so far: at the end of a run, so that messages DDS still has to repeat
        to a subscriber that fell behind (a recorder on a loaded machine) are not lost with the
        sim's publishers. A timeout is counted in ``unacknowledged_publications``."""
        pub = wait_for_acknowledgements(self._ack_pubs, timeout_s)
        if pub is None:
            return True
        self.counters["unacknowledged_publications"] += 1
        if self.counters["unacknowledged_publications"] == 1:
            self.log.warning(f"a subscriber of {pub.topic_name} did not acknowledge within "
                             f"{timeout_s:g} s (logged once; counted in /diagnostics)")
        return False

    def wait_for_subscribers(self, topics, timeout_s: float = 10.0) -> bool:
        """Before the run: wait (spinning, bounded) until each of ``topics`` has a subscriber, so
        a separate process sees the run from step 0. Returns whether all were there in time."""
        pubs = self.publishers()
        unknown = [t for t in topics if t not in pubs]
        if unknown:
            raise ValueError(f"--wait-for {', '.join(unknown)}: not a published topic "
                             f"({', '.join(sorted(pubs))})")
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not self.stop_requested:
            if all(pubs[t].get_subscription_count() > 0 for t in topics):
                self._ack_first_publication = True
                return True
            self.spin(0.05)
        self.log.warning(f"no subscriber on {', '.join(topics)} within {timeout_s:g} s; "
                         "starting anyway")
        return False

    def refuse_if_other_simulator(self) -> None:
        """Before a run: raise :class:`OtherSimulatorError` if a simulator that started before
        this one is on the ROS domain (its announcement, :mod:`eco_sim.executor.presence`), or a
        publisher of /clock that announces nothing (a bag player). Discovery is given until
        GRAPH_SETTLE_S after the executor was created, and a /clock publisher the graph shows up
        to ANNOUNCE_WAIT_S more to announce itself. A sim that started later is let run here
        (it gives way itself) and logged as an error."""
        presence = self.presence
        if presence is None:
            return
        deadline = self._created + GRAPH_SETTLE_S
        extended = False
        while not self.stop_requested and not presence.earlier():
            time.sleep(0.05)
            presence.poll()                 # services are answered from step 0 on, not here
            if time.monotonic() < deadline:
                continue
            if self._unannounced_clock_publishers() > 0 and not extended:
                deadline, extended = time.monotonic() + ANNOUNCE_WAIT_S, True
                continue
            break
        earlier = presence.earlier()
        unannounced = self._unannounced_clock_publishers()
        if earlier or unannounced > 0:
            names = sorted({i.node_namespace.rstrip("/") + "/" + i.node_name
                            for i in self.node.get_publishers_info_by_topic(self._clock_topic)})
            presence.make_known(ANNOUNCE_ACK_TIMEOUT_S)
            raise OtherSimulatorError(
                f"another simulator is running on ROS_DOMAIN_ID "
                f"{self.node.context.get_domain_id()}: "
                + (f"{len(earlier)} started before this one, " if earlier else "")
                + f"{max(unannounced, 0) + len(earlier)} other publisher(s) of /clock "
                f"(nodes {', '.join(names)}); two runs on one domain would "
                "mix their messages. Stop it, or give this one a ROS_DOMAIN_ID of its own")

    def _unannounced_clock_publishers(self) -> int:
        """Publishers of /clock other than this sim's that no announcement accounts for."""
        return self.node.count_publishers(self._clock_topic) - 1 - len(self.presence.others)

    def run(self, duration_ns: int | None) -> None:
        """Run to ``duration_ns`` of sim time (None: until shut down)."""
        s = self.settings
        end_step = None if duration_ns is None else duration_ns // s.step_ns
        if s.lockstep:
            self._wait_for_controller()
        self.publish_all()
        self.publish_diagnostics()
        if self._ack_first_publication:     # --wait-for: the subscribers have step 0 first
            self.wait_for_acknowledgements(START_ACK_TIMEOUT_S)
        pub_every, diag_every = s.publish_every, s.diagnostics_every
        spin_wall_s = s.spin_period_s
        self._beat = time.monotonic()
        period = s.lockstep_period_steps
        advance = self.sim.advance
        self._service_wait = ServiceWait(self.ros.get_nodes(), self.node.context)
        if s.lockstep and self.external:    # the lockstep wait wakes on a demand too
            self._control_wait = ServiceWait(self.ros.get_nodes(), self.node.context, [self._sub])
        while rclpy.ok(context=self.node.context) and not self.stop_requested:
            ctx = self.ctx
            k = ctx.step
            if end_step is not None and k >= end_step:
                break
            if self.paused and self.budget == 0:
                self._serve(0.05)
                self._paused_heartbeat()
                continue
            if s.lockstep and k % period == 0:
                generation = self.generation
                self.publish_all()
                self._wait_for_control()
                if self.verdict:
                    break
                if self.generation != generation or self.paused and self.budget == 0:
                    continue    # reset or paused during the wait: start the period again
            elif self.external and not s.lockstep:
                self._poll_pedal()
                if self.latch.fresh:
                    self._apply(self.latch.take())
                self._check_input_timeout()
            # How many steps can run without anything to do between them. A demand is read at
            # every step only by an external driver in free run as fast as possible; in lockstep
            # it is read at period starts, and in real time the steps up to the next
            # publication run at once after the pacing sleep, so a demand that arrived during
            # the sleep is applied at the same step either way.
            n = 1
            if not self.external or s.lockstep or self.rate_factor > 0.0:
                n = pub_every - k % pub_every
                n = min(n, diag_every - k % diag_every)
                if s.lockstep:
                    n = min(n, period - k % period)
                if end_step is not None:
                    n = min(n, end_step - k)
                if self.budget:
                    n = min(n, self.budget)
                n = min(n, MAX_STEPS_PER_ADVANCE)
            advance(self.ctx, n)
            k = self.ctx.step
            if self.road_end_passed_ns is None:
                self._check_road_end()
            if self.budget:
                self.budget -= n
                if self.budget <= 0:
                    self.publish_all()      # the state a stepping user asked for
                    self._done_budget("done")
            if k % pub_every == 0:
                self.publish_all()
                if self.stop_at_position_m is not None and self._at_stop_position():
                    break       # an orderly end: the state published last is the one there
            if k % diag_every == 0:
                self.publish_diagnostics()
            if self.rate_factor > 0.0 and not self.paused:
                if k % pub_every == 0:
                    self._pace()
            elif time.monotonic() - self._last_look >= spin_wall_s:
                self._serve(0.0)
        for waiter in (self._service_wait, self._control_wait):
            if waiter is not None:
                waiter.close()
        self._service_wait = self._control_wait = None
        self.finished = True
        self.publish_all()
        if self.ctx.step % diag_every:
            self.publish_diagnostics()
        self._done_budget("end of run")
        self.wait_for_acknowledgements(SIGNAL_ACK_TIMEOUT_S if self.stop_requested
                                       else END_OF_RUN_ACK_TIMEOUT_S)
        for _ in range(3):
            self.spin(0.0)

    def _at_stop_position(self) -> bool:
        x = self.ctx.signals[self.diagram.signal_index("body.position_m")]
        if x < self.stop_at_position_m:
            return False
        self.log.info(f"position {x:.2f} m at t = {self.ctx.time_ns / 1e9:.3f} s: at or past the "
                      f"stop position {self.stop_at_position_m:g} m; ending the run")
        return True

    def summary(self) -> dict:
        """Final state: step, time, every signal (repr), counters and the digest if any."""
        ctx = self.ctx
        out = {"step": ctx.step, "time_ns": ctx.time_ns, "counters": dict(self.counters),
               "verdict": self.verdict, "road_end": self.road_info(),
               "realtime_overruns": [{"time_s": t * 1e-9, "behind_s": b * 1e-9}
                                     for t, b in self.overruns],
               "signals": {n: repr(v) for n, v in zip(self.diagram.signal_names, ctx.signals)}}
        if self.digest is not None:
            out["digest"] = self.digest.result()
            names = self.diagram.signal_names
            order = sorted(range(len(names)), key=lambda i: names[i])
            h = hashlib.sha256()
            for step in sorted(self.digest.rows):
                row = self.digest.rows[step]
                h.update(repr((step, [row[i] for i in order])).encode())
            out["rows_sha256"] = h.hexdigest()
            out["row_steps"] = sorted(self.digest.rows)
        return out

    def write_summary(self, path: str) -> None:
        with open(path, "w") as f:
            json.dump(self.summary(), f, indent=1, sort_keys=True)
