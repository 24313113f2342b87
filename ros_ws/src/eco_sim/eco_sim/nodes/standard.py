"""Standard outputs of the simulator node: /clock, /odom, /joint_states, /dashboard, /diagnostics.

/odom, /joint_states and /dashboard are filled from the signals of the one core diagram at a
publication step, as :data:`eco_sim.description.SIM` maps them (the road's pitch quaternion, the
drivetrain's gearbox torque, the dashboard block's figures are report ports); header stamps are
the sim time (``step × step_ns`` exactly; these standard types have no step field, the step is the
stamp divided by the step, and /diagnostics also lists it).

``/odom`` (nav_msgs/Odometry, frame ``odom`` → ``base_link``): ``pose.position.x`` = x, the arc
length along the road; ``position.z`` = the road's elevation at x; orientation = the pitch of the
road (REP 103: uphill is a negative rotation about y); ``twist.linear.x`` = ẋ.

Covariances of ``/odom`` are small fixed values, not zeros (some consumers reject a zero
covariance): the sim's state is exact, so :data:`eco_sim.description.ODOM_VARIANCE` (1e-9 m²,
rad², m²/s², rad²/s²) on the diagonal of pose and twist. Where ``tf2_msgs`` is installed (a
system ROS), the same pose goes out on ``/tf`` as odom → base_link
(:mod:`eco_sim.nodes.tf_output`).

``/joint_states`` (sensor_msgs/JointState): joints ``engine`` (ω_e, effort T_e), ``gearbox_output``
(the wheel side of the overall ratio G, which the model lumps with the final drive, so it turns at
ω_w; effort G·T_cl, the torque the gearbox delivers) and ``wheel`` (ω_w, effort T_w = r F_w, the
tyre's load torque). Positions [rad] integrate the published velocities with the trapezoidal rule
between publications (an approximation at the publication rate; exact when the speed is constant
or varies linearly between them), from 0 at the start or a reset.

``/dashboard`` (eco_msgs/Dashboard): see its message definition; instantaneous consumption is
NaN below 0.1 m/s, the average is NaN below 1 m travelled; with no fuel flow the economy in mpg is
+inf. mpg is US mpg.

``/diagnostics`` (diagnostic_msgs/DiagnosticArray): one status ``eco_sim: inputs and timing`` with
the counters of rejected pedal demands per kind, real-time overruns and lockstep misses.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock

from eco_sim.description import JOINTS, ODOM_VARIANCE, SIM  # noqa: F401 (ODOM_VARIANCE: its home before)
from eco_sim.nodes.component import MessageFiller


def stamp_of(time_ns: int) -> Time:
    return Time(sec=time_ns // 1_000_000_000, nanosec=time_ns % 1_000_000_000)


class JointPositions:
    """Joint angles [rad]: the published velocities integrated with the trapezoidal rule between
    publications, from 0 at the start or a reset."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self.positions = [0.0] * len(JOINTS)
        self.last_velocity = None
        self.last_time_ns = None

    def update(self, time_ns: int, velocity: list) -> list:
        if self.last_velocity is not None:
            dt = (time_ns - self.last_time_ns) * 1e-9
            self.positions = [p + 0.5 * (a + b) * dt
                              for p, a, b in zip(self.positions, self.last_velocity, velocity)]
        self.last_velocity, self.last_time_ns = velocity, time_ns
        return self.positions


class StandardOutputs:
    """Publishers and fillers of the simulator node's topics (:data:`eco_sim.description.SIM`)."""

    def __init__(self, node, qos, topic_prefix: str = ""):
        # /joint_states' positions are integrated here, not a signal: the encoder's ``extra``
        computed = {"/joint_states": {"position": len(JOINTS)}}
        self.fillers = {t.name: MessageFiller(t, computed.get(t.name)) for t in SIM.topics
                        if t.name not in ("/clock", "/diagnostics", "/tf")}
        types = {"/clock": Clock, "/diagnostics": DiagnosticArray}
        types.update({name: f.msg_type for name, f in self.fillers.items()})
        # /clock is latched (transient local): a late subscriber asking for it gets the time.
        latched = QoSProfile(depth=qos.depth, history=qos.history, reliability=qos.reliability,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pubs = {t.name: node.create_publisher(types[t.name], topic_prefix + t.name,
                                                   latched if t.name == "/clock" else qos)
                     for t in SIM.topics if t.name in types}
        from eco_sim.nodes.tf_output import TfOutput, tf_message_type
        tf_type = tf_message_type()
        self.tf = TfOutput(node, qos, tf_type) if tf_type is not None else None
        self.clock = Clock()
        self.diag = DiagnosticArray()
        self.joints = JointPositions()
        self.log = node.get_logger()
        from eco_sim.nodes import cdr
        self._clock_encode = cdr.compile_encoder(
            Clock, {"clock.sec": ("sec",), "clock.nanosec": ("nanosec",)}, Clock())
        self._velocity = ()

    def bind(self, diagram, vehicle=None):
        for f in self.fillers.values():
            f.bind(diagram.signal_index)
            if f.encode is None:
                self.log.info(f"{f.name}: published as a message object, not as encoded bytes "
                              f"({f.encode_problem}); the same bits, slower")
        joints = self.fillers.get("/joint_states")
        if joints is not None:   # the signals of the joint velocities, for the positions
            self._velocity = next((idx for path, idx, *_ in joints._fill if path == ["velocity"]), ())
        self.reset_positions()

    def reset_positions(self):
        self.joints.reset()

    def publish(self, ctx, stamp, hook=None):
        """Publish /clock and the filled topics at the context's time: their CDR bytes
        (:mod:`eco_sim.nodes.cdr`), or the message where a topic has no encoder (and /odom where
        /tf is published from it). ``hook(topic, data)`` receives what was published."""
        sig, step, sec, nanosec = ctx.signals, ctx.step, stamp.sec, stamp.nanosec
        self.clock.clock = stamp        # the paused heartbeat repeats it
        self._out("/clock", self._clock_encode(sig, step, sec, nanosec), hook)
        for name, filler in self.fillers.items():
            encode = filler.encode
            if name == "/joint_states":
                positions = self.joints.update(ctx.time_ns, [sig[i] for i in self._velocity])
                if encode is not None:
                    self._out(name, encode(sig, step, sec, nanosec, positions), hook)
                else:
                    msg = filler.fill(ctx, stamp)
                    msg.position = positions
                    self._out(name, msg, hook)
            elif encode is not None and not (name == "/odom" and self.tf is not None):
                self._out(name, encode(sig, step, sec, nanosec), hook)
            else:
                msg = filler.fill(ctx, stamp)
                self._out(name, msg, hook)
                if name == "/odom" and self.tf is not None:
                    self.tf.publish(msg, hook)

    def publish_diagnostics(self, ctx, stamp, counters: dict, mode: str, hook=None, verdict="",
                            extra: dict | None = None, warnings=()):
        st = DiagnosticStatus()
        bad = {k: v for k, v in counters.items() if v}
        st.level = DiagnosticStatus.WARN if bad or warnings else DiagnosticStatus.OK
        if verdict:     # the run ended early (lockstep_max_misses)
            st.level = DiagnosticStatus.ERROR
            bad["verdict"] = verdict
        st.name = "eco_sim: inputs and timing"
        st.hardware_id = "eco_sim"
        st.message = ("ok" if not (bad or warnings) else
                      ", ".join([f"{k}={v}" for k, v in sorted(bad.items())] + list(warnings)))
        st.values = [KeyValue(key="step", value=str(ctx.step)),
                     KeyValue(key="sim_time_ns", value=str(ctx.time_ns)),
                     KeyValue(key="mode", value=mode)]
        if verdict:
            st.values.append(KeyValue(key="verdict", value=verdict))
        st.values += [KeyValue(key=k, value=str(v)) for k, v in counters.items()]
        if extra:       # who drives, rejections per publisher (executor.driver_info)
            st.values += [KeyValue(key=k, value=str(v)) for k, v in extra.items()]
        self.diag.header.stamp = stamp
        self.diag.status = [st]
        self._out("/diagnostics", self.diag, hook)

    def _out(self, topic, msg, hook):
        self.pubs[topic].publish(msg)
        if hook is not None:
            hook(topic, msg)
