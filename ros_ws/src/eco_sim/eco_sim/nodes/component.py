"""Component nodes: one rclpy Node per subsystem of :data:`eco_sim.description.VEHICLE`.

A :class:`Component` is generated from its :class:`~eco_sim.description.Subsystem` entry and adds
nothing of its own:

* its **ROS parameters**, one per field of the vehicle parameter dataclasses it owns (the entry's
  ``sections``), named by the dotted vehicle path (``engine.inertia_kg_m2``, as ``--set`` and the
  vehicle YAML spell it), with a descriptor: the unit and report symbol in the description, and a
  ``FloatingPointRange`` / ``IntegerRange`` from the field's ``Bounds`` so rclpy
  rejects a value out of range. Strict bounds (a mass > 0) and array items are checked by an
  on-set callback from the same ``Bounds``. Values are read when the diagram is built (at start and
  on ``/eco_sim/reset``);
* its **publishers**, one per topic of the entry; at a publication step :meth:`Component.publish`
  copies the signals the entry names (outputs and report ports of its blocks) into the messages
  (:class:`MessageFiller`). No node computes a quantity: a number a message carries is a port of
  a block.

The deterministic executor (:mod:`eco_sim.executor`) builds the one diagram of all entries
(:mod:`eco_sim.executor.wiring`), runs it, and calls :meth:`Component.publish` with the context.
"""

from __future__ import annotations

import dataclasses
import importlib
import struct
import time
from typing import Any, Callable, Iterable, Mapping

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.duration import Duration
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy

from eco_sim.config.bounds import Bounds


def message_class(msg_type: str) -> type:
    """The Python class of a message type name (``"eco_msgs/msg/EngineState"``)."""
    package, _, name = msg_type.partition("/msg/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


class MessageFiller:
    """Fills one topic's message from the signals, as its description entry maps them.

    ``topic``: an :class:`eco_sim.description.Topic`. A field is set to its signal (``kinds``:
    ``"bool"`` is signal > 0.5, ``"int"`` rounds; a factor converts a unit), an array field to the
    list of its signals; ``constants`` are set once; ``header.stamp`` and ``step`` (where the type
    has them) to the context's time and step.
    """

    def __init__(self, topic, computed: Mapping[str, int] | None = None):
        self.spec = topic
        self.topic = self.name = topic.name
        self.msg_type = message_class(topic.msg_type)
        self.msg = self._template()
        self.has_header = hasattr(self.msg, "header")
        self.has_step = hasattr(self.msg, "step")
        self._fill: list[tuple] = []
        #: Fields the publisher computes itself (``{path: number of values}``, e.g. the joint
        #: positions), passed to :attr:`encode` as ``extra`` in that order.
        self.computed = dict(computed or {})
        #: ``encode(sig, step, sec, nanosec, extra=())`` → the message's CDR bytes
        #: (:mod:`eco_sim.nodes.cdr`), or None: :meth:`fill` the message object instead.
        self.encode = None
        self.encode_problem = ""

    def _template(self):
        msg = self.msg_type()
        for path, value in self.spec.constants.items():
            self._set(path.split("."), value, msg)
        return msg

    def _set(self, path, value, msg=None):
        target = self.msg if msg is None else msg
        for name in path[:-1]:
            target = getattr(target, name)
        setattr(target, path[-1], value)

    def bind(self, signal_index: Callable[[str], int]) -> None:
        fill = []
        for msg_field, ref in self.spec.fields.items():
            refs = self.spec.refs(msg_field)
            path = msg_field.split(".")
            kind = self.spec.kinds.get(msg_field, "float")
            if not _is_array(ref):
                fill.append((path, signal_index(refs[0][0]), refs[0][1], kind, False))
            else:
                fill.append((path, tuple(signal_index(r) for r, _ in refs), 1.0, kind, True))
        self._fill = fill
        self.encode, self.encode_problem = self._compile_encoder()

    def _compile_encoder(self):
        """The CDR encoder of this topic from the same field map as :meth:`fill`, checked against
        the middleware's serialisation of filled messages (:mod:`eco_sim.nodes.cdr`); (None, why)
        where it cannot be used."""
        from rclpy.serialization import deserialize_message, serialize_message

        from eco_sim.nodes import cdr
        dynamic: dict = {}
        names = {}
        for path, idx, scale, kind, array in self._fill:
            key = ".".join(path)
            if array:
                dynamic[key] = tuple(f"sig[{i}]" for i in idx)
            elif kind == "bool":
                dynamic[key] = (f"sig[{idx}] > 0.5",)
            elif kind == "int":
                dynamic[key] = (f"round(sig[{idx}])",)
            elif scale != 1.0:
                names[f"S{len(names)}"] = scale
                dynamic[key] = (f"sig[{idx}] * S{len(names) - 1}",)
            else:
                dynamic[key] = (f"sig[{idx}]",)
        if self.has_header:
            dynamic["header.stamp.sec"] = ("sec",)
            dynamic["header.stamp.nanosec"] = ("nanosec",)
        if self.has_step:
            dynamic["step"] = ("step",)
        j = 0
        for key, n in self.computed.items():
            dynamic[key] = tuple(f"extra[{j + m}]" for m in range(n))
            j += n
        dynamic["__names__"] = names
        try:
            encode = cdr.compile_encoder(self.msg_type, dynamic, self._template())
        except cdr.Unsupported as e:
            return None, str(e)
        # Check: two probe signal vectors (bools both ways, integers in range, no NaN).
        n = 1 + max([i for _, idx, _, _, a in self._fill for i in (idx if a else (idx,))],
                    default=0)
        from builtin_interfaces.msg import Time
        for probe, step, sec, nanosec in (([(i % 23) + 0.375 for i in range(n)], 98765, 12, 345678901),
                                          ([(i * 7 % 5) * 0.25 for i in range(n)], 3, 0, 2500000)):
            extra = [0.125 * (m + 1) for m in range(j)]
            try:
                msg = self.fill(_Probe(probe, step), Time(sec=sec, nanosec=nanosec))
            except (AssertionError, TypeError, ValueError) as e:    # a probe the type refuses
                self.msg = self._template()
                return None, f"the encoder's check failed: {e}"
            k = 0
            for key, m in self.computed.items():
                self._set(key.split("."), extra[k:k + m])
                k += m
            try:
                data = encode(probe, step, sec, nanosec, extra)
                same = cdr.same_bytes(data, serialize_message(msg), encode.padding) and \
                    deserialize_message(data, self.msg_type) == msg
            except (struct.error, TypeError, ValueError) as e:   # a probe the type refuses
                return None, f"the encoder's check failed: {e}"
            if not same:
                return None, "the encoded bytes differ from the middleware's"
        self.msg = self._template()
        return encode, ""

    def fill(self, ctx, stamp):
        msg, sig = self.msg, ctx.signals
        if self.has_header:
            msg.header.stamp = stamp
        if self.has_step:
            msg.step = ctx.step
        for path, idx, scale, kind, array in self._fill:
            if array:
                v = [sig[i] for i in idx]
            else:
                v = sig[idx]
                if kind == "bool":
                    v = v > 0.5
                elif kind == "int":
                    v = int(round(v))
                elif scale != 1.0:
                    v = v * scale
            target = msg
            for name in path[:-1]:
                target = getattr(target, name)
            setattr(target, path[-1], v)
        return msg


class _Probe:
    """A stand-in context for the encoder check: signals and a step."""

    def __init__(self, signals, step):
        self.signals, self.step = signals, step


def _is_array(ref) -> bool:
    return not (isinstance(ref, str) or (len(ref) == 2 and not isinstance(ref[1], str)))


def publisher_qos(depth: int) -> QoSProfile:
    """Reliable, keep-last ``depth``: what every Eco Sim state topic uses."""
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      history=HistoryPolicy.KEEP_LAST)


def wait_for_acknowledgements(publishers: Iterable, timeout_s: float):
    """Wait, at most ``timeout_s`` of wall time in all, until every reliable subscriber of each
    publisher has acknowledged everything it was sent. DDS repeats a message a subscriber missed
    only while its publisher exists, so a process waits here before its publishers go. Returns the
    first publisher that was not acknowledged in time, or None (all acknowledged, or nothing left
    to wait for: the context is gone or the RMW cannot tell)."""
    deadline = time.monotonic() + timeout_s
    for pub in publishers:
        left_ns = int(max(0.0, deadline - time.monotonic()) * 1e9)
        try:
            if not pub.wait_for_all_acked(Duration(nanoseconds=left_ns)):
                return pub
        except _rclpy.RCLError:
            return None
    return None


def _ros_value(value):
    if isinstance(value, tuple):
        return [float(v) for v in value]
    return value


def parameter_descriptor(section: str, f: dataclasses.Field, value) -> ParameterDescriptor:
    """Descriptor of the ROS parameter for dataclass field ``f`` (STYLE 10); the range is the
    field's :class:`~eco_sim.config.bounds.Bounds` (strict ends are left to the on-set check)."""
    meta = f.metadata
    unit = meta.get("unit", "-")
    bounds = Bounds.of(meta)
    desc = f"{meta.get('doc', f.name)} [{unit}]"
    if meta.get("symbol") not in (None, "-"):
        desc += f" (report symbol {meta['symbol']})"
    if bounds is not None:
        desc += "; " + bounds.text()
    d = ParameterDescriptor(name=f"{section}.{f.name}", description=desc)
    if unit in ("path", "choice"):
        d.additional_constraints = ("a file path, relative to the params file's folder"
                                    if unit == "path" else "a choice; see the description")
        return d
    if bounds is None or isinstance(value, bool):
        return d
    if isinstance(value, int):
        lo, hi = bounds.closed_range(integer=True)
        d.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=1)]
    elif isinstance(value, float):
        lo, hi = bounds.closed_range()
        d.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]
    return d


def check_field_value(f: dataclasses.Field, value) -> str | None:
    """Why ``value`` violates the :class:`Bounds` of ``f`` (strict bounds, array items), or None."""
    meta = f.metadata
    if meta.get("unit") in ("path", "choice", None):
        return None
    why = (Bounds.of(meta) or Bounds()).violation(
        list(value) if isinstance(value, (list, tuple)) else value, meta["unit"])
    if why is None:
        return None
    if why.startswith("["):
        return f"{f.name}{why.replace(': ', ': expected ', 1)}"
    return f"{f.name} = {value!r}: expected {why}"


class Component(Node):
    """The node of one :class:`~eco_sim.description.Subsystem` (module docstring).

    ``defaults``: section → the dataclass instance whose values are the parameters' defaults
    (normally given by the params YAML or the scenario as overrides).
    """

    def __init__(self, subsystem, defaults: Mapping[str, Any], *,
                 parameter_overrides: list[Parameter] | None = None, qos_depth: int = 1000,
                 context=None, namespace: str | None = None, topic_prefix: str = ""):
        # ``namespace``: the node's (the sim puts its nodes in <ns>/eco_sim); ``topic_prefix``:
        # put before every absolute topic name (<ns>, so two sims share a domain).
        super().__init__(subsystem.node, parameter_overrides=parameter_overrides, context=context,
                         namespace=namespace)
        self.subsystem = subsystem
        self.sections = dict(subsystem.sections)
        self._fields = {}
        for section, cls in self.sections.items():
            for f in dataclasses.fields(cls):
                if f.init and "unit" in f.metadata:
                    self._fields[f"{section}.{f.name}"] = f
        self.add_on_set_parameters_callback(self._check_parameters)
        for section, cls in self.sections.items():
            instance = defaults[section]
            for f in dataclasses.fields(cls):
                if f.init and "unit" in f.metadata:
                    value = _ros_value(getattr(instance, f.name))
                    self.declare_parameter(f"{section}.{f.name}", value,
                                           parameter_descriptor(section, f, value))
        qos = publisher_qos(qos_depth)
        self.outputs = tuple(MessageFiller(t) for t in subsystem.topics)
        self.output_publishers = [self.create_publisher(o.msg_type, topic_prefix + o.name, qos)
                                  for o in self.outputs]

    # -- parameters ------------------------------------------------------------------------
    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            f = self._fields.get(p.name)
            if f is None:
                continue
            reason = check_field_value(f, p.value)
            if reason is not None:
                return SetParametersResult(successful=False, reason=f"{p.name}: {reason}")
        return SetParametersResult(successful=True)

    def section_params(self, base_dir=None) -> dict[str, Any]:
        """The current parameter values as dataclass instances, section by section.

        A ``path`` parameter (``engine.map_file``) relative to ``base_dir`` is made absolute.
        """
        import os
        out = {}
        for section, cls in self.sections.items():
            kwargs = {}
            for f in dataclasses.fields(cls):
                if not (f.init and "unit" in f.metadata):
                    continue
                value = self.get_parameter(f"{section}.{f.name}").value
                if isinstance(value, (list, tuple)) or type(value).__name__ == "array":
                    value = tuple(float(v) for v in value)
                if f.metadata["unit"] == "path" and base_dir is not None \
                        and not os.path.isabs(value):
                    value = os.path.normpath(os.path.join(base_dir, value))
                kwargs[f.name] = value
            out[section] = cls(**kwargs)
        return out

    # -- publication -----------------------------------------------------------------------
    def bind(self, signal_index: Callable[[str], int]) -> None:
        """Resolve every published field to a signal index (``signal_index('block.port')``)."""
        for o in self.outputs:
            o.bind(signal_index)
            if o.encode is None:
                self.get_logger().info(f"{o.name}: published as a message object, not as encoded "
                                       f"bytes ({o.encode_problem}); the same bits, slower")

    def publish(self, ctx, stamp, hook=None) -> None:
        """Publish every topic from ``ctx.signals`` at the context's time and step: its CDR bytes
        (:attr:`MessageFiller.encode`), or the filled message where there is no encoder.
        ``hook(topic, data)`` receives what was published (bytes or the message)."""
        sig, step, sec, nanosec = ctx.signals, ctx.step, stamp.sec, stamp.nanosec
        for o, pub in zip(self.outputs, self.output_publishers):
            encode = o.encode
            data = encode(sig, step, sec, nanosec) if encode is not None else o.fill(ctx, stamp)
            pub.publish(data)
            if hook is not None:
                hook(o.name, data)
