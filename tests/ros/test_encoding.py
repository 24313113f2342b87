"""Every topic is published as CDR bytes from its encoder (eco_sim.nodes.cdr), and those bytes are
the middleware's serialisation of the message filled field by field, in canonical form (zero
padding), at every step of a drive: the same bits a subscriber decodes, the same digest."""

import math
from pathlib import Path

from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message

from eco_sim import description
from eco_sim.config.scenario import load_scenario
from eco_sim.description import JOINTS, Topic
from eco_sim.executor.canonical import canonical_cdr, type_name
from eco_sim.nodes.cdr import ENCAPSULATION, Unsupported, compile_encoder
from eco_sim.nodes.component import MessageFiller
from eco_sim.scenario.runner import build_simulation

REPO = Path(__file__).resolve().parents[2]


def _fillers(diagram):
    out = []
    for s in description.VEHICLE:
        for t in s.topics:
            if t.name in ("/clock", "/diagnostics", "/tf") or not t.available:
                continue
            computed = {"position": len(JOINTS)} if t.name == "/joint_states" else None
            f = MessageFiller(t, computed)
            f.bind(diagram.signal_index)
            out.append(f)
    return out


def _equal_but_nan(a, b) -> bool:
    """Messages equal field by field, a NaN equal to a NaN (the dashboard's at rest)."""
    fa, fb = a.get_fields_and_field_types(), b.get_fields_and_field_types()
    assert fa == fb
    for name in fa:
        x, y = getattr(a, name), getattr(b, name)
        if hasattr(x, "get_fields_and_field_types"):
            if not _equal_but_nan(x, y):
                return False
        elif isinstance(x, float):
            if not (x == y or (math.isnan(x) and math.isnan(y))):
                return False
        elif isinstance(x, (str, bool, int)):
            if x != y:
                return False
        elif list(x) != list(y):        # arrays and sequences
            return False
    return True


def test_every_topic_encodes_to_the_middlewares_canonical_bytes_along_a_drive():
    scenario = load_scenario(REPO / "config" / "scenarios" / "pull_away_flat.yaml")
    sim, ctx = build_simulation(scenario)
    fillers = _fillers(sim.diagram)
    assert fillers, "no topics"
    for f in fillers:
        assert f.encode is not None, f"{f.name}: no encoder ({f.encode_problem})"
    checked = 0
    nan_seen = False
    positions = [0.5, -1.25, 3.0]
    for _ in range(40):                     # 0 .. 39 s of the pull-away: rest, launch, shifts
        sec, nanosec = divmod(ctx.time_ns, 1_000_000_000)
        stamp = Time(sec=sec, nanosec=nanosec)
        for f in fillers:
            extra = positions if f.computed else ()
            data = f.encode(ctx.signals, ctx.step, sec, nanosec, extra)
            msg = f.fill(ctx, stamp)
            if f.computed:
                msg.position = positions
            assert data[:4] == ENCAPSULATION
            assert data == canonical_cdr(serialize_message(msg), type_name(msg)), f.name
            assert _equal_but_nan(deserialize_message(data, f.msg_type), msg), f.name
            nan_seen |= f.name == "/dashboard" and math.isnan(msg.instant_l_100km)
            checked += 1
        sim.advance(ctx, 1_000_000_000 // scenario.step_ns)     # 1 s
    assert checked == 40 * len(fillers)
    assert nan_seen, "the drive never showed a NaN consumption (at rest): test the NaN bits"


def test_a_type_the_fixed_layout_cannot_hold_is_published_as_a_message():
    from diagnostic_msgs.msg import DiagnosticArray
    try:
        compile_encoder(DiagnosticArray, {}, DiagnosticArray())
    except Unsupported as e:
        assert "status" in str(e)
    else:
        raise AssertionError("a sequence of messages was laid out")
    f = MessageFiller(Topic("/probe", "diagnostic_msgs/msg/DiagnosticArray"))
    f.bind(lambda name: 0)
    assert f.encode is None and "status" in f.encode_problem
