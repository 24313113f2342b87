"""``eco-record``: record topics to a rosbag2/MCAP bag on the sim clock, in a deterministic order.

    eco-record -o bags/my_drive [TOPIC ...] [-a] [-e REGEX] [-x REGEX] [--compression zstd|lz4|none]
               [--scenario FILE [--set K=V ...]] [--driver TEXT] [--step-s S] [--lag-s S] [--lag-wall-s S]
               [--duration S]

Topic selection: the TOPICs given, or all (``-a``, the default with no TOPIC), filtered by
``--include``/``-e`` and ``--exclude``/``-x`` regular expressions (Python ``re.search``);
``/rosout``, ``/parameter_events`` and ``/eco_sim/presence`` (the sims' announcements of
themselves on the domain) only when named. New topics are picked up as they appear.
Subscriptions are raw (serialized bytes as received) and reliable; transient-local if the
publishers are, and always for /eco_sim/config. See :mod:`eco_driver.bag.recording` for the order
and time rules.

Configuration: the sim publishes its own on /eco_sim/config (scenario files and overrides, params
file, executor settings, versions, git revision, sha256: :mod:`eco_sim.executor.run_config`); the
recorder records it, and writes its own notes on /eco_record/config (:mod:`eco_driver.bag.run_config`:
``--driver`` text, the recorder's settings, and ``--scenario``/``--set`` when given, which a bag of
a sim that does not publish its configuration needs for verify). ``eco-bag info`` and ``verify``
use /eco_sim/config when the bag has it, the recorder's notes otherwise (and for the driver text).

Ctrl-C or SIGTERM: the signal only sets a flag; the main loop then takes the messages already
queued for it (while they keep coming, at most ``DRAIN_S``), writes what is buffered,
finishes the MCAP file and writes metadata.yaml, and exits 0. A bag that exists already or a
folder that is not writable is an error before anything is subscribed (exit 2).

One source: a bag holds one run of one sim. A second publisher of a sim topic (:data:`SIM_TOPICS`)
— seen in the graph, or given away by a message (:class:`~eco_driver.bag.recording.SourceGuard`:
a publication sequence number that does not grow, a step that goes back) — stops the recording
with exit status 1 and says which topic and publishers; what was recorded before stays in the bag.

What a kill loses: SIGKILL (or a power cut) leaves no summary; the file holds every chunk written,
and a chunk is written once it is 1 s old (:class:`~eco_driver.bag.writer.BagWriter`), so a kill
loses what was buffered for ordering (``--lag-wall-s``, and ``--lag-s`` of sim time) plus at most
1 s: about 2 s of wall time with the defaults. ``eco-bag repair BAG`` makes such a bag whole again.

The bag's end is noted in it (MCAP metadata record ``eco_record.end``: why the recorder stopped,
the first and last step recorded, whether the sim was still publishing), so ``eco-bag info`` and
``verify`` can say whether the bag holds the run's end. ``--resume-sim`` takes over a paused sim
without a gap: once the sim's publishers have matched this recorder, it resumes the sim
(``/eco_sim/set_paused``), so the bag starts exactly where a recorder stopped at the pause ended.
"""

from __future__ import annotations

import argparse
import re
import signal
import sys
import time
from pathlib import Path

import yaml

from eco_driver.bag import END_RECORD, BagError
from eco_driver.bag.cdr import stamp_and_step
from eco_driver.bag.recording import INPUT_TOPICS, SourceGuard, StepOrderedRecorder, TwoSources
from eco_driver.bag.run_config import CONFIG_TOPIC, SIM_CONFIG_TOPIC, dump, run_config
from eco_driver.bag.writer import COMPRESSIONS, BagWriter, check_new_bag_path
from eco_driver.nodes.params import repo_root
from eco_sim.description import published_topics, round_topics, subscribed_topics

DEFAULT_EXCLUDED = ("/rosout", "/parameter_events", "/eco_sim/presence")
DRAIN_S = 2.0
"""On a stop, the longest the recorder goes on taking messages already queued for it [s]."""
SPIN_PERIOD_S = 0.1
"""While recording, the ROS executor is spun this often for the node's services [s] (the messages
are taken directly)."""

#: The Eco Sim topics: every topic the simulator publishes or subscribes to (from its description,
#: :data:`eco_sim.description.VEHICLE`), the joystick and the sim's configuration. The recorder
#: subscribes to the selected ones at once, before any publisher exists, so a sim started after
#: the recorder is recorded from its first message; other topics are picked up by discovery.
KNOWN_TOPICS = {
    **published_topics(),
    **subscribed_topics(),
    "/joy": "sensor_msgs/msg/Joy",
    SIM_CONFIG_TOPIC: "std_msgs/msg/String",
}

#: The topics only the sim publishes: a second publisher of one of them is a second source
#: (/diagnostics is ROS's common topic: other nodes may publish theirs on it).
SIM_TOPICS = {t for t in KNOWN_TOPICS if t not in INPUT_TOPICS and t != "/diagnostics"}

#: Published once, transient local (the sim's run configuration): always subscribed transient
#: local, so the copy the sim published before the recorder matched is delivered too.
LATCHED_TOPICS = {SIM_CONFIG_TOPIC}

#: ``offered_qos_profiles`` of a transient-local topic in metadata.yaml (rosbag2's layout), so
#: ``ros2 bag play`` and ``rosbags`` re-offer it latched.
_INFINITE = {"sec": 9223372036, "nsec": 854775807}
TRANSIENT_LOCAL_QOS = yaml.safe_dump([{
    "history": "keep_last", "depth": 1, "reliability": "reliable", "durability": "transient_local",
    "deadline": _INFINITE, "lifespan": _INFINITE, "liveliness": "automatic",
    "liveliness_lease_duration": _INFINITE, "avoid_ros_namespace_conventions": False}],
    sort_keys=False)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="eco-record", description=__doc__.split("\n\n")[0])
    p.add_argument("topics", nargs="*", help="topics to record (default: all)")
    p.add_argument("-o", "--output", required=True, help="bag folder to create (must not exist)")
    p.add_argument("-a", "--all", action="store_true", help="record every topic (the default without TOPIC)")
    p.add_argument("-e", "--include", action="append", default=[], metavar="REGEX",
                   help="record only topics matching REGEX (repeatable)")
    p.add_argument("-x", "--exclude", action="append", default=[], metavar="REGEX",
                   help="do not record topics matching REGEX (repeatable)")
    p.add_argument("--compression", choices=sorted(COMPRESSIONS), default="zstd", help="MCAP chunk compression")
    p.add_argument("--chunk-size", type=int, default=1 << 20, help="MCAP chunk size [bytes]")
    p.add_argument("--scenario", type=Path, help="scenario file of the run (embedded in the bag for verify)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="scenario override given to the sim (recorded with the scenario)")
    p.add_argument("--driver", default="", help="who drives (free text recorded in the bag)")
    p.add_argument("--step-s", type=float, help="sim step [s] (default: the scenario's, or learnt from stamps)")
    p.add_argument("--lag-s", type=float, default=0.5,
                   help="sim time a step stays buffered for late messages before it is written [s]")
    p.add_argument("--lag-wall-s", type=float, default=1.0,
                   help="wall time a step stays buffered at least, for messages DDS repeats (Fast DDS "
                        "repeats on its heartbeat, every 3 s by default, 100 ms with env.sh's profile) [s]")
    p.add_argument("--duration", type=float, help="stop after this much sim time [s]")
    p.add_argument("--discovery-period", type=float, default=0.2, help="topic discovery period [s, wall]")
    p.add_argument("--flush-s", type=float, default=1.0,
                   help="write the open MCAP chunk out once it is this old [s, wall]: what a kill -9 "
                        "can lose beyond the ordering lag")
    p.add_argument("--resume-sim", action="store_true",
                   help="take over a paused sim: once its publishers have matched this recorder, "
                        "resume it (/eco_sim/set_paused), so the bag starts where the pause began")
    return p.parse_args(argv)


def _selected(topic: str, args) -> bool:
    if args.topics and topic not in args.topics:
        return False
    if not args.topics and topic in DEFAULT_EXCLUDED:
        return False
    if args.include and not any(re.search(r, topic) for r in args.include):
        return False
    if any(re.search(r, topic) for r in args.exclude):
        return False
    return True


def main(argv=None) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from rclpy.signals import SignalHandlerOptions
    from rclpy.utilities import remove_ros_args
    from std_msgs.msg import String

    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(remove_ros_args(["eco-record", *argv])[1:])
    for r in args.include + args.exclude:
        try:
            re.compile(r)
        except re.error as e:
            print(f"eco-record: bad regular expression {r!r}: {e}", file=sys.stderr)
            return 2
    try:
        check_new_bag_path(args.output)
        step_ns = None
        if args.step_s is not None:
            step_ns = int(round(args.step_s * 1e9))
        elif args.scenario is not None:
            from eco_sim.config.scenario import load_scenario
            step_ns = load_scenario(args.scenario, args.overrides).step_ns
        cfg = run_config(repo_root(), args.scenario, args.driver, step_ns,
                         recorder={"topics": args.topics, "include": args.include, "exclude": args.exclude,
                                   "compression": args.compression, "lag_s": args.lag_s,
                                   "lag_wall_s": args.lag_wall_s},
                         overrides=args.overrides)
        cfg_text, cfg_hash = dump(cfg)
        writer = BagWriter(args.output, args.compression, args.chunk_size,
                           custom_data={"eco_sim.config_sha256": cfg_hash,
                                        "eco_sim.git_revision": cfg["git"]["revision"],
                                        "eco_sim.driver": args.driver,
                                        "eco_sim.step_ns": step_ns},
                           flush_interval_s=args.flush_s)
    except (BagError, ValueError, OSError) as e:
        print(f"eco-record: {e}", file=sys.stderr)
        return 2

    stop = {"signal": None}

    def _request_stop(signum, frame):
        stop["signal"] = signal.Signals(signum).name

    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _request_stop)
    signal.signal(signal.SIGTERM, _request_stop)
    lag_steps = int(args.lag_s * 1e9 // step_ns) if step_ns else 2000
    rec = StepOrderedRecorder(writer, step_ns=step_ns, lag_steps=max(1, lag_steps),
                              lag_wall_s=args.lag_wall_s,
                              expected_topics=[t for t in round_topics() if _selected(t, args)])
    guard = SourceGuard({t for t in SIM_TOPICS if _selected(t, args)})
    steps = {"first": None, "last": None}
    two_sources = []

    def on_message(topic, data, info):
        layout = rec._layouts[topic]
        t_ns, step = stamp_and_step(data, layout)
        try:
            if guard.check(topic, (info or {}).get("publication_sequence_number"),
                           step if step is not None else (t_ns if layout != "none" else None), data):
                return                                 # the same message delivered twice
        except TwoSources as e:
            if not two_sources:
                two_sources.append(str(e))
                stop["signal"] = "two sources"
            return
        if two_sources:
            return
        rec.add(topic, data)
        if topic == SIM_CONFIG_TOPIC:
            print(f"eco-record: the sim's configuration arrived ({len(data)} bytes)", file=sys.stderr,
                  flush=True)
        if layout != "none" and topic in SIM_TOPICS:
            k = step if step is not None else rec._step_of_time(t_ns)
            steps["first"] = k if steps["first"] is None else min(steps["first"], k)
            steps["last"] = k if steps["last"] is None else max(steps["last"], k)
    node = Node("eco_recorder")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    subs = {}
    status = 0
    sim_publishing = None
    try:
        writer.add_metadata("eco_sim.config", {"yaml": cfg_text, "sha256": cfg_hash})
        rec.add_topic(CONFIG_TOPIC, "std_msgs/msg/String")
        rec.add(CONFIG_TOPIC, serialize_message(String(data=cfg_text)))

        def discover(initial=False):
            found = node.get_topic_names_and_types()
            if initial:
                found = list(found) + [(t, [ty]) for t, ty in KNOWN_TOPICS.items()]
            for topic, types in found:
                if topic in subs or topic == CONFIG_TOPIC or not _selected(topic, args):
                    continue
                type_name = types[0]
                if topic in KNOWN_TOPICS and type_name != KNOWN_TOPICS[topic]:
                    node.get_logger().warning(f"{topic} has type {type_name}, not the documented "
                                              f"{KNOWN_TOPICS[topic]}; recording it as {type_name}")
                infos = node.get_publishers_info_by_topic(topic)
                latched = topic in LATCHED_TOPICS or any(
                    i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
                qos = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
                try:
                    msg_type = _import_type(type_name)
                    rec.add_topic(topic, type_name, TRANSIENT_LOCAL_QOS if latched else "")
                except (BagError, ImportError, AttributeError) as e:
                    node.get_logger().warning(f"not recording {topic}: {e}")
                    subs[topic] = None
                    continue
                subs[topic] = node.create_subscription(
                    msg_type, topic, lambda data, info, t=topic: on_message(t, data, info), qos, raw=True)
                node.get_logger().info(f"recording {topic} [{type_name}]")

        def check_publishers():
            """Two publishers of a sim topic in the graph: a second source (before it publishes)."""
            for topic in guard.guarded:
                if subs.get(topic) is None:
                    continue
                infos = node.get_publishers_info_by_topic(topic)
                if len(infos) > 1 and not two_sources:
                    who = ", ".join(f"{(i.node_namespace.rstrip('/') + '/' + i.node_name)} "
                                    f"(gid {bytes(i.endpoint_gid[:16]).hex()})" for i in infos)
                    two_sources.append(f"{topic} has {len(infos)} publishers: {who}; only one sim "
                                       f"may publish it (another sim on this domain, a replay, or "
                                       f"a node publishing on a sim topic)")
                    stop["signal"] = "two sources"

        discover(initial=True)
        next_discovery = time.monotonic() + args.discovery_period
        if args.resume_sim:
            resume_paused_sim(node, executor, subs, stop, steps)
        last_received, idle_since = rec.received, time.monotonic()
        warned_missing = False
        end_ns = None if args.duration is None else int(args.duration * 1e9)
        print(f"eco-record: recording to {args.output} (config sha256 {cfg_hash[:12]})", file=sys.stderr, flush=True)
        # The messages are taken here, every one waiting, after a wait on the subscriptions
        # alone (a wait set built once per set of topics); the ROS executor is spun for the
        # node's services every SPIN_PERIOD_S. Spinning the executor for each message rebuilt
        # its wait set each time (about 0.2 ms of CPU, 130 times a second behind a sim at 1x).
        from eco_sim.executor.idle import ServiceWait
        waiter, waiting_on, next_spin = None, None, 0.0
        while stop["signal"] is None and rclpy.ok():
            live = [(t, sub) for t, sub in subs.items() if sub is not None]
            if waiting_on != len(live):
                if waiter is not None:
                    waiter.close()
                waiter, waiting_on = ServiceWait((), node.context, [sub for _, sub in live]), len(live)
            waiter.wait(0.05)
            taking = live
            while taking:       # one message a topic per pass, as the executor takes them
                more = []
                for topic, sub in taking:
                    got = sub.handle.take_message(sub.msg_type, True)
                    if got is not None:
                        on_message(topic, got[0], got[1])
                        more.append((topic, sub))
                taking = more
            now = time.monotonic()
            if now >= next_spin:
                executor.spin_once(timeout_sec=0.0)
                next_spin = now + SPIN_PERIOD_S
            if now >= next_discovery:
                discover()
                check_publishers()
                next_discovery = now + args.discovery_period
            writer.tick(now)
            if rec.gave_up_waiting and not warned_missing:
                warned_missing = True
                print(f"eco-record: nothing on {', '.join(sorted(rec.missing_topics))} within "
                      f"{rec.match_wait_s:g} s of the first message; writing the steps without "
                      "waiting for it", file=sys.stderr, flush=True)
            if rec.received != last_received:
                last_received, idle_since = rec.received, now
            elif now - idle_since > 1.0 and rec.pending():
                rec.flush(rec.max_step - 1)          # sim paused: write all but the newest step
            if end_ns is not None and rec.clock_ns >= end_ns:
                stop["signal"] = "duration"
                break
        if waiter is not None:
            waiter.close()
        sim_publishing = sim_still_there(node, executor, rec, subs, idle_since)
        # Stopped: first take what DDS has delivered but no callback has taken yet (a recorder
        # stopped right after the sim ended still has the sim's last messages queued).
        deadline = time.monotonic() + DRAIN_S
        while rclpy.ok() and not two_sources and time.monotonic() < deadline:
            before = rec.received
            executor.spin_once(timeout_sec=0.05)
            if rec.received == before:
                break
    except OSError as e:
        print(f"eco-record: writing {args.output} failed: {e}; stopping", file=sys.stderr)
        status = 1
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            rec.flush()
            if two_sources:
                print(f"eco-record: two sources: {two_sources[0]}; stopping (a bag holds one run "
                      f"of one sim; what was recorded before is kept)", file=sys.stderr, flush=True)
                status = 1
            end_reason = stop["signal"] or "ROS shut down"
            note = {"reason": end_reason, "first_step": steps["first"], "last_step": steps["last"],
                    "sim_publishing_at_stop": sim_publishing,
                    "late_messages": rec.late_messages, "messages": writer.message_count}
            if two_sources:
                note["two_sources"] = two_sources[0]
            if steps.get("resumed_at_step") is not None:
                note["resumed_sim_at_step"] = steps["resumed_at_step"]
            writer.add_metadata(END_RECORD, {k: "" if v is None else v for k, v in note.items()})
            writer.close()
        except OSError as e:
            print(f"eco-record: closing {args.output} failed: {e}", file=sys.stderr)
            status = 1
        executor.remove_node(node)
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
        why = f" on {stop['signal']}" if stop["signal"] in ("SIGINT", "SIGTERM") else (
            f" ({stop['signal']})" if stop["signal"] else "")
        late = f", {rec.late_messages} arrived late" if rec.late_messages else ""
        if guard.duplicates:
            late += f", {guard.duplicates} delivered twice (dropped)"
        print(f"eco-record: stopped{why}; {writer.message_count} messages on {len(writer.topics)} topics "
              f"in {args.output}{late}", file=sys.stderr, flush=True)
    return status


def sim_still_there(node, executor, rec, subs, idle_since: float, settle_s: float = 3.0):
    """Whether the sim was still there when the recorder stopped (None: /clock not recorded).

    Messages still coming: yes. None for a moment (a paused sim, or one that has just exited):
    the graph decides, given up to ``settle_s`` to drop the publishers of a sim that has gone (a
    clean exit announces itself, but a loaded machine takes a while to process that)."""
    if not subs.get("/clock"):
        return None
    if node.count_publishers("/clock") == 0:
        return False
    if time.monotonic() - idle_since < 0.5:
        return True
    deadline = time.monotonic() + settle_s
    while time.monotonic() < deadline:
        before = rec.received
        executor.spin_once(timeout_sec=0.05)
        if rec.received != before:
            return True
        if node.count_publishers("/clock") == 0:
            return False
    return True


def resume_paused_sim(node, executor, subs, stop, steps, timeout_s: float = 20.0) -> None:
    """Once this recorder's subscription of every sim topic has matched a publisher, call
    /eco_sim/set_paused(false): the paused sim goes on, and this bag has every message from there
    (after a discovery margin of 0.5 s, since the publisher's side matches a moment later). After
    ``timeout_s`` it resumes anyway, naming the topics no publisher matched."""
    from eco_msgs.srv import SetPaused

    client = node.create_client(SetPaused, "/eco_sim/set_paused")
    ours = {t: s for t, s in subs.items() if s is not None and t in SIM_TOPICS}
    deadline = time.monotonic() + timeout_s
    unmatched = sorted(ours)
    while stop["signal"] is None and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        unmatched = [t for t, s in sorted(ours.items()) if s.get_publisher_count() == 0]
        if client.service_is_ready() and not unmatched:
            break
    if stop["signal"] is not None:
        return
    if not client.service_is_ready():
        print(f"eco-record: --resume-sim: no sim offers /eco_sim/set_paused within {timeout_s:g} s; "
              "recording without resuming", file=sys.stderr, flush=True)
        return
    if unmatched:
        print(f"eco-record: --resume-sim: no publisher of {', '.join(unmatched)} within "
              f"{timeout_s:g} s; resuming the sim anyway", file=sys.stderr, flush=True)
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    future = client.call_async(SetPaused.Request(paused=False))
    end = time.monotonic() + 10.0
    while not future.done() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    r = future.result() if future.done() else None
    if r is None or not r.success:
        print("eco-record: --resume-sim: the sim did not resume", file=sys.stderr, flush=True)
        return
    steps["resumed_at_step"] = int(r.step)
    print(f"eco-record: resumed the sim at step {r.step}", file=sys.stderr, flush=True)


def _import_type(type_name: str):
    import importlib

    pkg, sub, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), name)


if __name__ == "__main__":
    sys.exit(main())
