"""A human-style keyboard drive through a real pseudo-terminal, recorded, then verified.

The sim runs paced at real time (``--realtime``) with an external driver, the recorder records
every topic, and ``eco-keyboard`` runs in a pty, as in a terminal. The test types like a person:
a first press, the terminal's auto-repeat delay, then repeats with jitter (throttle held), a gear
up, the brake held, release, and quits with Ctrl-D. The keyboard's zero-throttle full-brake
command on exit must be in the bag, as sent and as applied. Then ``eco-bag verify`` must print
"identical": the sim recorded the demand it applied at each step (/driver/pedal_applied), so a
drive whose inputs came from wall-clock key timing replays bit for bit. An altered copy of the
bag must make verify name the first differing step, topic and field.
"""

import importlib.util
import math
import os
import pty
import random
import select
import signal
import subprocess
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node

_spec = importlib.util.spec_from_file_location("driver_rosproc", Path(__file__).with_name("rosproc.py"))
rosproc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rosproc)

# pull_away_flat's vehicle, road, initial state and step; with --external-driver its schedules
# are not used: the pedals come from /driver/pedal_demand only.
SCENARIO = "config/scenarios/pull_away_flat.yaml"
SIM_BOUND_S = 60.0          # the sim's --duration: a bound only, the test stops it with SIGINT
THROTTLE_KEY, BRAKE_KEY, GEAR_UP_KEY, QUIT_KEY = b"w", b"s", b"e", b"\x04"   # Ctrl-D


@pytest.fixture(scope="module")
def ros():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("keyboard_drive_test", context=ctx)
    from rclpy.executors import SingleThreadedExecutor
    node.executor_ = SingleThreadedExecutor(context=ctx)
    node.executor_.add_node(node)
    yield node
    node.destroy_node()
    rclpy.shutdown(context=ctx)


class Terminal:
    """eco-keyboard on a pseudo-terminal: keys written to the master side, its screen read back."""

    def __init__(self, spin):
        master, slave = pty.openpty()
        self.master = master
        self.proc = subprocess.Popen(rosproc.script("eco-keyboard"), env=rosproc.env(), cwd=rosproc.ROOT,
                                     stdin=slave, stdout=slave, stderr=subprocess.PIPE)
        os.close(slave)
        self.screen = bytearray()
        self._spin = spin

    def read(self):
        while select.select([self.master], [], [], 0)[0]:
            try:
                chunk = os.read(self.master, 4096)
            except OSError:                      # the slave side closed (process gone)
                return
            if not chunk:
                return
            self.screen.extend(chunk)

    def pump(self, seconds: float):
        """Spin the test node and read the screen for ``seconds`` of wall time."""
        end = time.monotonic() + seconds
        while True:
            self._spin()
            self.read()
            left = end - time.monotonic()
            if left <= 0:
                return
            time.sleep(min(left, 0.005))

    def tap(self, key: bytes, then_s: float):
        os.write(self.master, key)
        self.pump(then_s)

    def hold(self, key: bytes, seconds: float, rng: random.Random):
        """A key held down as a terminal sends it: one press, the auto-repeat delay (~0.5 s), then
        repeats every ~33 ms with jitter, for ``seconds`` in all."""
        end = time.monotonic() + seconds
        self.tap(key, 0.45 + 0.1 * rng.random())
        while time.monotonic() < end:
            self.tap(key, 0.022 + 0.025 * rng.random())

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)
        os.close(self.master)


@pytest.fixture(scope="module")
def keyboard_drive(ros, tmp_path_factory):
    """Record a keyboard drive; returns (bag folder, demands and applied pedals seen live)."""
    from eco_msgs.msg import PedalDemand
    from eco_msgs.srv import SetPaused

    live_applied, live_demand = [], []
    ros.create_subscription(PedalDemand, "/driver/pedal_applied", live_applied.append, 1000)
    ros.create_subscription(PedalDemand, "/driver/pedal_demand", live_demand.append, 1000)

    def spin():
        ros.executor_.spin_once(timeout_sec=0.0)

    bag = tmp_path_factory.mktemp("keyboard") / "keyboard_drive"
    rec = rosproc.start("eco-record", "-o", str(bag), "--scenario", SCENARIO, "-x", "^/joy$",
                        "--driver", "keyboard config/drivers/keyboard.yaml")
    sim = rosproc.start("sim", "--config", "config/ros/eco_sim.yaml", "--scenario", SCENARIO,
                        "--external-driver", "--realtime", "--duration", str(SIM_BOUND_S), "--paused",
                        *rosproc.wait_for_recorder_args())
    term = Terminal(spin)
    rng = random.Random(20240605)
    try:
        rosproc.wait_for(lambda: b"no key-up events" in term.screen, 30, "the keyboard's help text",
                         spin=lambda: term.pump(0.0))
        client = ros.create_client(SetPaused, "/eco_sim/set_paused")
        assert client.wait_for_service(timeout_sec=30), "the sim's set_paused service"
        for topic in ("/dashboard", "/driver/pedal_applied", "/driver/pedal_demand", "/vehicle/state"):
            rosproc.wait_subscribed(ros, topic, "eco_recorder")
        rosproc.wait_for(lambda: any(i.node_name == "eco_keyboard_teleop"
                                     for i in ros.get_publishers_info_by_topic("/driver/pedal_demand")),
                         20, "the keyboard's publisher")
        term.pump(0.8)                            # let every reader and writer match
        fut = client.call_async(SetPaused.Request(paused=False))
        ros.executor_.spin_until_future_complete(fut, timeout_sec=10)
        assert fut.result() is not None and fut.result().success

        # The drive: a person at the keyboard (sim time runs at wall time).
        term.pump(0.6 + 0.3 * rng.random())       # looks at the screen
        term.tap(GEAR_UP_KEY, 0.4 + 0.3 * rng.random())           # first gear
        term.hold(THROTTLE_KEY, 3.0, rng)                          # pulls away
        term.pump(0.5 + 0.4 * rng.random())       # lets go: throttle falls back
        term.tap(GEAR_UP_KEY, 0.3 + 0.2 * rng.random())           # second gear
        term.hold(THROTTLE_KEY, 1.6, rng)
        term.pump(0.9 + 0.3 * rng.random())
        term.hold(BRAKE_KEY, 0.7, rng)                             # brakes (0.7 s at 1/s: not full)
        term.pump(1.0 + 0.5 * rng.random())       # releases; brake falls back
        term.tap(QUIT_KEY, 0.0)                   # quits: zero throttle, full brake on exit
        rosproc.wait_for(lambda: term.proc.poll() is not None, 20, "eco-keyboard to exit",
                         spin=lambda: term.pump(0.0))
        rosproc.wait_for(lambda: live_applied and (live_applied[-1].throttle, live_applied[-1].brake) == (0.0, 1.0),
                         10, "the sim to apply the exit command", spin=lambda: term.pump(0.0))
        term.pump(0.5)                            # the sim runs on a moment, braking
        code, _, err = rosproc.stop(sim)          # Ctrl-C, as a person stops it
        assert code == 0, err[-3000:]
        time.sleep(1.0)                           # the last messages reach the recorder
        keyboard_err = term.proc.stderr.read().decode(errors="replace")
        assert term.proc.returncode == 0, keyboard_err[-3000:]
    finally:
        for p in (sim,):
            if p.poll() is None:
                rosproc.stop(p)
        term.close()
        code, _, err = rosproc.stop(rec)
    assert code == 0, err[-3000:]
    return bag, bytes(term.screen), live_demand, live_applied


def _decoded(bag, topic):
    from eco_driver.bag.reader import decoder, read_bag

    c = read_bag(bag)
    decode = decoder(c)
    return [(step, decode(topic, data)) for _, _, step, data in c.by_topic(topic)]


def test_the_keyboard_drive_is_recorded_with_its_exit_command(keyboard_drive):
    bag, screen, live_demand, live_applied = keyboard_drive
    assert b"sent zero throttle, full brake" in screen
    demands = [m for _, m in _decoded(bag, "/driver/pedal_demand")]
    applied = [(s, m) for s, m in _decoded(bag, "/driver/pedal_applied")]
    assert len(demands) > 100                               # ~20 Hz for ~12 s
    # none lost during the drive: the bag ends with the very demands the test saw last
    key = lambda m: (m.header.stamp.sec, m.header.stamp.nanosec, m.throttle, m.brake, m.gear)  # noqa: E731
    assert [key(m) for m in demands[-100:]] == [key(m) for m in live_demand[-100:]]
    # the drive did what the keys said: throttle ramped while held, two gears, brake not full
    assert max(m.throttle for m in demands) > 0.8           # 0.5/s held for ~2.5 s after the delay
    assert max(m.gear for m in demands) == 2
    assert 0.3 < max(m.brake for m in demands[:-1]) < 1.0
    # the exit command: zero throttle, full brake, gear kept — sent, recorded, and applied
    assert (demands[-1].throttle, demands[-1].brake, demands[-1].gear) == (0.0, 1.0, 2)
    last_step, last = applied[-1]
    assert (last.throttle, last.brake, last.gear) == (0.0, 1.0, 2)
    changes = [s for (s, m), (_, prev) in zip(applied[1:], applied) if (m.throttle, m.brake, m.gear) !=
               (prev.throttle, prev.brake, prev.gear)]
    assert len(changes) > 50                                # the sim latched many distinct demands
    dash = [m for _, m in _decoded(bag, "/dashboard")]
    assert max(m.speed_km_h for m in dash) > 5.0


def test_verify_says_identical_for_the_keyboard_drive(keyboard_drive):
    bag = keyboard_drive[0]
    r = rosproc.run("eco-bag", "verify", str(bag), timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("identical:"), r.stdout


def test_verify_names_the_first_difference_in_an_altered_keyboard_bag(keyboard_drive, tmp_path):
    from eco_driver.bag.reader import read_bag
    from eco_driver.bag.writer import BagWriter
    from eco_msgs.msg import EngineState
    from rclpy.serialization import deserialize_message, serialize_message

    bag = keyboard_drive[0]
    applied = _decoded(bag, "/driver/pedal_applied")
    # alter the engine state a little after the throttle first went down (a step of the drive)
    first_throttle = next(s for s, m in applied if m.throttle > 0.0)
    c = read_bag(bag)
    altered = tmp_path / "altered"
    w = BagWriter(altered)
    for topic, type_name in c.topics.items():
        w.add_topic(topic, type_name)
    done = None
    for topic, log_ns, step, data in c.messages:
        if topic == "/engine/state" and done is None and step > first_throttle + 500:
            m = deserialize_message(data, EngineState)
            m.fuel_rate_g_s = math.nextafter(m.fuel_rate_g_s, math.inf)   # one unit in the last place
            data, done = serialize_message(m), step
        w.write(topic, data, log_ns, step)
    w.close()
    assert done is not None
    r = rosproc.run("eco-bag", "verify", str(altered), timeout=120)
    assert r.returncode == 1, r.stdout + r.stderr
    assert f"differs at step {done} " in r.stdout, r.stdout
    assert "topic /engine/state, field fuel_rate_g_s" in r.stdout, r.stdout
