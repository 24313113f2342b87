"""Integrity of recordings: `eco-bag verify` says `identical` only for the whole run, undamaged.

One real drive (scripted driver, the ROS sim paced in real time, 10 s) is recorded by five
recorders over DDS: one for the whole run; one stopped with SIGINT mid-drive; one killed with
SIGKILL mid-drive; one stopped while the sim is paused mid-drive, and one that takes over from it
(`--resume-sim`).
Then every verdict is checked on the real bags and on copies damaged byte by byte: truncated, a
bit flipped in a chunk, in a chunk index, in the MCAP metadata record, metadata.yaml missing or
with a wrong count, a spoofed applied demand, a step recorded twice. Each must give its own verdict
(exit 1, the first line says why); the killed recorder's bag must be repairable, and what the kill
lost bounded.
"""

import importlib.util
import shutil
import signal
import struct
import subprocess
import threading
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.node import Node

_spec = importlib.util.spec_from_file_location("driver_rosproc", Path(__file__).with_name("rosproc.py"))
rosproc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rosproc)

SCENARIO = "config/scenarios/pull_away_flat.yaml"
DURATION_S = 10.0
STOP_AT_S = 3.0             # sim time at which a recorder is stopped (Ctrl-C) while the sim runs
KILL_AT_S = 4.0             # sim time at which a recorder is killed
PAUSE_AT_S = 5.0            # sim time at which the sim is paused and a recorder hands over
GATE = "/road/state"
"""A sim topic the recorders leave out: the sim holds its step 0 until this test subscribes it
(`--wait-for`), once every recorder has matched the sim, so that each recorder has step 0 (the
sim's own wait is for one subscriber of each topic, and three recorders match one by one)."""


@pytest.fixture(scope="module")
def ros():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("integrity_test", context=ctx)
    from rclpy.executors import SingleThreadedExecutor
    node.executor_ = SingleThreadedExecutor(context=ctx)
    node.executor_.add_node(node)
    yield node
    node.destroy_node()
    rclpy.shutdown(context=ctx)


def _call(ros, client, request, timeout=20):
    fut = client.call_async(request)
    ros.executor_.spin_until_future_complete(fut, timeout_sec=timeout)
    assert fut.result() is not None, f"no answer from {client.srv_name}"
    return fut.result()


class Recorder:
    """An eco-record process whose stderr is read as it comes (to wait for a line)."""

    def __init__(self, bag, *extra):
        self.lines = []
        self.proc = rosproc.start("eco-record", "-o", str(bag), "--scenario", SCENARIO, "-x", "^/joy$",
                                  "-x", f"^{GATE}$",
                                  "--driver", "scripted config/drivers/pull_away_schedule.yaml", *extra)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stderr:
            self.lines.append(line)

    def wait_line(self, text, timeout=60):
        rosproc.wait_for(lambda: any(text in x for x in self.lines) or self.proc.poll() is not None,
                         timeout, f"eco-record to print {text!r}")
        assert any(text in x for x in self.lines), "".join(self.lines)

    def stop(self, sig=signal.SIGINT, timeout=30):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise
        finally:
            self._reader.join(timeout=10)
        return self.proc.returncode, "".join(self.lines)


@pytest.fixture(scope="module")
def drive(ros, tmp_path_factory):
    from eco_msgs.srv import SetPaused
    from rosgraph_msgs.msg import Clock

    root = tmp_path_factory.mktemp("integrity")
    bags = {name: root / name for name in ("full", "stopped", "killed", "before_pause", "after_pause")}
    clock = {"ns": 0}
    ros.create_subscription(Clock, "/clock", lambda m: clock.update(
        ns=m.clock.sec * 10**9 + m.clock.nanosec), 100)
    procs = {name: Recorder(bags[name]) for name in ("full", "stopped", "killed", "before_pause")}
    drv = sim = None
    out = {"bags": bags}
    try:
        # every recorder subscribed before the sim starts: the sim then matches them all at once
        for p in procs.values():
            p.wait_line("eco-record: recording to")
        drv = rosproc.start("eco-scripted-driver", "--ros-args", "-p", "exit_at_end:=false")
        sim = rosproc.start("sim", "--config", "config/ros/eco_sim.yaml", "--scenario", SCENARIO,
                            "--external-driver", "--duration", str(DURATION_S), "--paused",
                            "--realtime", "1", "--wait-for", GATE)
        client = ros.create_client(SetPaused, "/eco_sim/set_paused")
        assert client.wait_for_service(timeout_sec=30), "the sim's set_paused service"
        for p in procs.values():           # the sim's (transient-local) configuration reached each
            p.wait_line("eco-record: the sim's configuration")
        rosproc.wait_subscribed(ros, "/drivetrain/state", "eco_scripted_driver")
        time.sleep(1.0)                    # the sim's other writers match the recorders as well
        from eco_msgs.msg import RoadState
        ros.create_subscription(RoadState, GATE, lambda m: None, 10)      # releases step 0
        time.sleep(1.0)
        assert _call(ros, client, SetPaused.Request(paused=False)).success
        def spin():                        # take every queued /clock: the newest sim time
            for _ in range(200):
                ros.executor_.spin_once(timeout_sec=0.0)
        rosproc.wait_for(lambda: clock["ns"] >= STOP_AT_S * 1e9, 60, "the stop time", spin=spin)
        code, err = procs.pop("stopped").stop()
        assert code == 0, err
        rosproc.wait_for(lambda: clock["ns"] >= KILL_AT_S * 1e9, 60, "the kill time", spin=spin)
        out["killed_at_ns"] = clock["ns"]
        procs.pop("killed").stop(signal.SIGKILL)
        rosproc.wait_for(lambda: clock["ns"] >= PAUSE_AT_S * 1e9, 60, "the pause time", spin=spin)
        paused = _call(ros, client, SetPaused.Request(paused=True))
        assert paused.success
        out["paused_at_step"] = paused.step
        code, err = procs.pop("before_pause").stop()
        assert code == 0, err
        procs["after_pause"] = Recorder(bags["after_pause"], "--resume-sim")
        sim.wait(timeout=180)
        assert sim.returncode == 0, sim.stderr.read()
        time.sleep(1.5)                          # the recorders' lag window
    finally:
        for p in (sim, drv):
            if p is not None and p.poll() is None:
                rosproc.stop(p)
        for name, p in procs.items():
            code, err = p.stop()
            out[f"{name}_stderr"] = err
            assert code == 0, f"{name}: {err}"
    return out


def _verify(*bags):
    r = rosproc.run("eco-bag", "verify", *map(str, bags), timeout=180)
    return r.returncode, r.stdout.splitlines()[0] if r.stdout else "", r.stdout + r.stderr


def _copy(bag, tmp_path, name):
    dst = tmp_path / name
    shutil.copytree(bag, dst)
    (dst / f"{bag.name}_0.mcap").rename(dst / f"{name}_0.mcap")
    meta = (dst / "metadata.yaml").read_text().replace(f"{bag.name}_0.mcap", f"{name}_0.mcap")
    (dst / "metadata.yaml").write_text(meta)
    return dst, dst / f"{name}_0.mcap"


def _records(data: bytes):
    """(offset, opcode, length) of every top-level MCAP record."""
    pos, out = 8, []
    while pos + 9 <= len(data) - 8:
        op, n = data[pos], struct.unpack_from("<Q", data, pos + 1)[0]
        out.append((pos, op, n))
        pos += 9 + n
    return out


def _flip(path, offset):
    data = bytearray(path.read_bytes())
    data[offset] ^= 0x10
    path.write_bytes(bytes(data))


def test_the_whole_run_is_identical(drive):
    code, first, out = _verify(drive["bags"]["full"])
    assert code == 0, out
    assert first.startswith("identical: ") and f"over steps 0..{_end_step()}" in first, out


def _end_step():
    from eco_sim.config.scenario import load_scenario
    return int(DURATION_S * 1e9) // load_scenario(rosproc.ROOT / SCENARIO).step_ns


@pytest.mark.parametrize("damage", ["truncated to 50 %", "bit flip in a chunk", "bit flip in a chunk index",
                                    "bit flip in the metadata record", "metadata.yaml missing",
                                    "wrong message count"])
def test_a_damaged_bag_is_never_identical(drive, tmp_path, damage):
    bag, mcap = _copy(drive["bags"]["full"], tmp_path, "damaged")
    data = mcap.read_bytes()
    records = _records(data)
    if damage == "truncated to 50 %":
        mcap.write_bytes(data[: len(data) // 2])
        why = "truncated or corrupt after"
    elif damage == "bit flip in a chunk":
        chunks = [(o, n) for o, op, n in records if op == 0x06]
        o, n = chunks[len(chunks) // 2]
        _flip(mcap, o + 9 + n - 100)              # in the compressed messages
        why = "corrupt after"
    elif damage == "bit flip in a chunk index":
        o, _, _ = next(r for r in records if r[1] == 0x08)
        _flip(mcap, o + 9 + 2)                    # message_start_time: readable, but altered
        why = "summary section CRC mismatch"
    elif damage == "bit flip in the metadata record":
        o, _, n = next(r for r in records if r[1] == 0x0C)
        _flip(mcap, o + 9 + n // 2)               # in the recorded configuration's text
        why = "data section CRC"
    elif damage == "metadata.yaml missing":
        (bag / "metadata.yaml").unlink()
        why = "metadata.yaml: missing"
    else:
        meta = yaml.safe_load((bag / "metadata.yaml").read_text())
        meta["rosbag2_bagfile_information"]["message_count"] += 7
        (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))
        why = "metadata.yaml says"
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith("damaged: ") and why in first, out


def test_a_recorder_killed_mid_drive_loses_little_and_repair_makes_a_readable_bag(drive):
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader

    bag = drive["bags"]["killed"]
    mcap = bag / "killed_0.mcap"
    with pytest.raises(Exception):              # no summary: the indexed readers refuse it
        with open(mcap, "rb") as f:
            list(make_reader(f).iter_messages())
    code, first, out = _verify(bag)
    assert code == 1 and first.startswith("damaged: ") and (
        "not closed: it ends after" in first or "truncated or corrupt" in first), out

    r = rosproc.run("eco-record", "-o", str(bag))       # recording again into it: says what to do
    assert r.returncode == 2 and "`eco-bag repair` rewrites it" in r.stderr, r.stderr
    r = rosproc.run("eco-bag", "repair", str(bag))
    assert r.returncode == 0 and "repaired:" in r.stdout, r.stdout + r.stderr
    assert (bag / "killed_0.mcap.damaged").is_file()          # the original is kept
    with open(mcap, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        n = sum(1 for _ in reader.iter_messages())
    assert summary.statistics.message_count == n
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    with Reader(bag) as rb:
        assert sum(c.msgcount for c in rb.connections) == n == meta["message_count"]
        last_ns = max(t for c, t, _ in rb.messages() if c.topic == "/dashboard")
    # What the kill lost: the recorder's ordering lag (1 s wall) and the open chunk (at most 1 s
    # old): about 2 s at real time, 4 s allowed for a loaded machine (before: 6 s of wall time).
    lost_s = (drive["killed_at_ns"] - last_ns) * 1e-9
    print(f"the kill lost {lost_s:.2f} s of the drive")
    assert lost_s < 4.0, f"the kill lost {lost_s:.2f} s of the drive"
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith("stopped early: ") and "the recorder was killed" in first, out
    r = rosproc.run("eco-bag", "repair", str(bag))
    assert r.returncode == 0 and "nothing to repair" in r.stdout


@pytest.mark.parametrize("name", ["stopped", "before_pause"])
def test_a_recorder_stopped_mid_drive_says_so(drive, name):
    """Stopped while the sim runs (the last step's messages in flight) or while it is paused."""
    bag = drive["bags"][name]
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith("stopped early: identical over steps 0..") and \
        f"the run went on to step {_end_step()}" in first, out
    info = rosproc.run("eco-bag", "info", str(bag)).stdout
    assert "starts:    step 0, the start of the run" in info, info
    assert f"before the run's end at step {_end_step()}" in info and "recorder stopped (SIGINT)" in info, info


def test_a_bag_started_mid_drive_says_so_and_info_shows_its_span(drive):
    bag = drive["bags"]["after_pause"]
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith("starts mid-run: the recording begins at step "), out
    info = rosproc.run("eco-bag", "info", str(bag)).stdout
    line = next(x for x in info.splitlines() if x.startswith("sim time:"))
    assert not line.startswith("sim time:  0.000"), info          # the span of the sim's messages
    assert "after the run's start" in info and "the end of the run" in info, info


def test_a_late_recorder_s_latched_messages_from_step_0_are_not_the_start(drive, tmp_path):
    """A recorder that joins mid-run first receives what the sim latched: /clock's history and the
    last applied demand, stamped with the step it was applied at (0 when the driver has not
    changed its pedals since the start). The recording still starts at the step of the sim's
    first state message there (before: "inputs inconsistent", re-simulated from step 0)."""
    joined = 1200
    kept = {"latched": False}

    def late(topic, step, data):
        if topic in ("/eco_record/config", "/eco_sim/config", "/clock"):
            return [data]
        if topic == "/driver/pedal_applied" and step == 0 and not kept["latched"]:
            kept["latched"] = True
            return [data]
        return [data] if step >= joined else []

    bag = _rewrite(drive["bags"]["full"], tmp_path / "late", late)
    assert kept["latched"]
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith(f"starts mid-run: the recording begins at step {joined} "), out


def test_a_recorder_takes_over_from_a_paused_sim_without_a_gap(drive):
    """The recorder stopped at the pause and the one that resumed the sim hold the whole run."""
    assert "resumed the sim at step" in drive["after_pause_stderr"]
    code, first, out = _verify(drive["bags"]["before_pause"], drive["bags"]["after_pause"])
    assert code == 0, out
    assert first.startswith("identical: ") and f"over steps 0..{_end_step()}" in first, out


def _rewrite(src, dst, change):
    """A copy of bag ``src`` written message by message, ``change(topic, step, data)`` returning
    the list of (data) to write in its place."""
    from eco_driver.bag.reader import read_bag
    from eco_driver.bag.writer import BagWriter

    c = read_bag(src)
    w = BagWriter(dst)
    for topic, type_name in c.topics.items():
        w.add_topic(topic, type_name)
    for topic, log_ns, step, data in c.messages:
        for d in change(topic, step, data):
            w.write(topic, d, log_ns, step)
    w.close()
    return dst


def test_a_spoofed_applied_demand_is_named_not_blamed_on_the_physics(drive, tmp_path):
    from eco_msgs.msg import PedalDemand
    from rclpy.serialization import deserialize_message, serialize_message

    done = []

    def spoof(topic, step, data):
        if topic == "/driver/pedal_applied" and not done and step > 1000:
            m = deserialize_message(data, PedalDemand)
            m.throttle = 1.0 if m.throttle < 0.5 else 0.0
            m.step = step + 3
            done.append(step)
            return [data, serialize_message(m)]     # a second publisher's message after the sim's
        return [data]

    bag = _rewrite(drive["bags"]["full"], tmp_path / "spoofed", spoof)
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith("inputs inconsistent: ") or first.startswith("two sources: "), out
    assert "re-simulated" not in first, out


def test_a_step_recorded_twice_on_a_sim_topic_is_two_sources(drive, tmp_path):
    done = []

    def twice(topic, step, data):
        if topic == "/dashboard" and not done and step > 1000:
            done.append(step)
            return [data, data]
        return [data]

    bag = _rewrite(drive["bags"]["full"], tmp_path / "twice", twice)
    code, first, out = _verify(bag)
    assert code == 1, out
    assert first.startswith(f"two sources: 2 messages on /dashboard at step {done[0]}"), out


def test_verify_has_a_python_api_with_a_structured_verdict(drive):
    from eco_driver.bag.verify import verify_bags

    v = verify_bags([drive["bags"]["full"]])
    assert v.ok and v.status == "identical"
    assert v.first_step == 0 and v.compared_through == v.run_end_step == _end_step()
    assert v.compared == v.recorded_outputs > 0 and v.missing == 0 and not v.problems
    d = v.to_dict()
    assert d["ok"] is True and d["status"] == "identical"
    v = verify_bags([drive["bags"]["before_pause"]])
    assert not v.ok and v.status == "stopped_early" and v.compared_through < v.run_end_step


def test_info_shows_what_diagnostics_holds(drive):
    info = rosproc.run("eco-bag", "info", str(drive["bags"]["full"])).stdout
    assert "diagnostics: (the last, step" in info, info
    assert "eco_sim: inputs and timing" in info and "rejected_stale" in info, info
