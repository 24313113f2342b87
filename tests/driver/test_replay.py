"""A scripted drive through the real ROS sim, recorded; `eco-bag verify` says identical, and
names the first difference in a deliberately altered bag; `eco-bag play` publishes /clock and
the topics at the requested rate; csv and plot produce their files."""

import importlib.util
import shutil
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node

from eco_sim.config.scenario import load_scenario

_spec = importlib.util.spec_from_file_location("driver_rosproc", Path(__file__).with_name("rosproc.py"))
rosproc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rosproc)

REPO = Path(__file__).resolve().parents[2]
SCENARIO = "config/scenarios/pull_away_flat.yaml"
DURATION_S = 10.0


@pytest.fixture(scope="module")
def ros():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("replay_test", context=ctx)
    from rclpy.executors import SingleThreadedExecutor
    node.executor_ = SingleThreadedExecutor(context=ctx)
    node.executor_.add_node(node)
    yield node
    node.destroy_node()
    rclpy.shutdown(context=ctx)


@pytest.fixture(scope="module")
def scripted_bag(ros, tmp_path_factory):
    """Recorder and scripted driver first, the sim started paused, resumed once all are matched."""
    from eco_msgs.srv import SetPaused

    bag = tmp_path_factory.mktemp("replay") / "scripted"
    rec = rosproc.start("eco-record", "-o", str(bag), "--scenario", SCENARIO, "-x", "^/joy$",
                        "--driver", "scripted config/drivers/pull_away_schedule.yaml")
    drv = rosproc.start("eco-scripted-driver", "--ros-args", "-p", "exit_at_end:=false")
    sim = rosproc.start("sim", "--config", "config/ros/eco_sim.yaml", "--scenario", SCENARIO,
                        "--external-driver", "--duration", str(DURATION_S), "--paused",
                        *rosproc.wait_for_recorder_args())
    try:
        client = ros.create_client(SetPaused, "/eco_sim/set_paused")
        assert client.wait_for_service(timeout_sec=30), "the sim's set_paused service"
        for topic in ("/dashboard", "/driver/pedal_applied", "/joint_states"):
            rosproc.wait_subscribed(ros, topic, "eco_recorder")
        rosproc.wait_subscribed(ros, "/drivetrain/state", "eco_scripted_driver")
        time.sleep(0.5)
        fut = client.call_async(SetPaused.Request(paused=False))
        ros.executor_.spin_until_future_complete(fut, timeout_sec=10)
        assert fut.result() is not None and fut.result().success
        sim.wait(timeout=120)
        assert sim.returncode == 0, sim.stderr.read()
        time.sleep(2.5)                         # the recorder's lag window
    finally:
        for p in (sim, drv):
            if p.poll() is None:
                rosproc.stop(p)
        code, _, err = rosproc.stop(rec)
    assert code == 0, err
    return bag


def test_verify_identical_for_a_scripted_drive(scripted_bag):
    r = rosproc.run("eco-bag", "verify", str(scripted_bag), timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("identical:"), r.stdout


def test_verify_names_the_first_difference_of_an_altered_bag(scripted_bag, tmp_path):
    from eco_driver.bag.reader import read_bag
    from eco_driver.bag.writer import BagWriter
    from eco_msgs.msg import VehicleState
    from rclpy.serialization import deserialize_message, serialize_message

    c = read_bag(scripted_bag)
    altered = tmp_path / "altered"
    w = BagWriter(altered)
    done = None
    for topic, type_name in c.topics.items():
        w.add_topic(topic, type_name)
    halfway = int(DURATION_S / 2 * 1e9) // load_scenario(REPO / SCENARIO).step_ns
    for topic, log_ns, step, data in c.messages:
        if topic == "/vehicle/state" and done is None and step >= halfway:
            m = deserialize_message(data, VehicleState)
            m.speed_m_s = m.speed_m_s + 1e-9       # the smallest lie
            data, done = serialize_message(m), step
        w.write(topic, data, log_ns, step)
    w.close()
    r = rosproc.run("eco-bag", "verify", str(altered), timeout=120)
    assert r.returncode == 1
    assert f"differs at step {done}" in r.stdout and "topic /vehicle/state, field speed_m_s" in r.stdout


def test_info_csv_and_plot(scripted_bag, tmp_path):
    r = rosproc.run("eco-bag", "info", str(scripted_bag))
    assert r.returncode == 0, r.stdout
    assert "/dashboard" in r.stdout and "L/100 km" in r.stdout and "scenario config/scenarios/pull_away_flat.yaml" in r.stdout
    r = rosproc.run("eco-bag", "csv", str(scripted_bag), "-o", str(tmp_path / "csv"))
    assert r.returncode == 0
    lines = (tmp_path / "csv" / "dashboard.csv").read_text().splitlines()
    from eco_driver.bag.reader import read_bag
    n_dash = len(read_bag(scripted_bag).by_topic("/dashboard"))
    assert n_dash >= int(DURATION_S / 0.02)      # 50 Hz (step 0 goes out before DDS has matched)
    assert lines[0].startswith("step,log_time_s") and len(lines) == 1 + n_dash
    r = rosproc.run("eco-bag", "csv", str(scripted_bag), "-o", str(tmp_path / "m"), "--merged")
    assert "/vehicle/state:speed_m_s" in (tmp_path / "m" / "merged.csv").read_text().splitlines()[0]
    r = rosproc.run("eco-bag", "plot", str(scripted_bag), "-o", str(tmp_path / "p.png"))
    assert r.returncode == 0 and (tmp_path / "p.png").stat().st_size > 10_000


def test_play_publishes_clock_and_topics_at_the_rate(ros, scripted_bag):
    from eco_msgs.msg import Dashboard
    from rosgraph_msgs.msg import Clock

    clocks, dash = [], []
    s1 = ros.create_subscription(Clock, "/clock", lambda m: clocks.append((time.monotonic(), m)), 1000)
    s2 = ros.create_subscription(Dashboard, "/dashboard", lambda m: dash.append((time.monotonic(), m)), 1000)
    rate = 4.0
    # Start paused and resume once this node has discovered play's publishers: a volatile
    # subscription gets nothing a publisher sent before the two had matched on both sides.
    play = rosproc.start("eco-bag", "play", str(scripted_bag), "--rate", str(rate), "--start", "2",
                         "--topic", "/dashboard", "--paused")
    try:
        def drain():
            for _ in range(100):
                ros.executor_.spin_once(timeout_sec=0.0005)
        rosproc.wait_for(lambda: ros.count_publishers("/dashboard") > 0 and ros.count_publishers("/clock") > 0,
                         30, "play's publishers", spin=drain)
        from eco_msgs.srv import SetPaused
        client = ros.create_client(SetPaused, "/eco_bag_play/set_paused")
        assert client.wait_for_service(timeout_sec=20)
        resumed = client.call_async(SetPaused.Request(paused=False))
        rosproc.wait_for(resumed.done, 20, "play to resume", spin=drain)
        assert resumed.result().success
        rosproc.wait_for(lambda: play.poll() is not None, 60, "play to finish", spin=drain)
        for _ in range(20):
            drain()
    finally:
        code, _, err = rosproc.stop(play)
    ros.destroy_subscription(s1)
    ros.destroy_subscription(s2)
    assert code == 0, err
    from eco_driver.bag.reader import read_bag
    recorded = read_bag(scripted_bag).by_topic("/dashboard")
    start_ns = recorded[0][1] + 2_000_000_000
    assert len(dash) == sum(1 for m in recorded if m[1] >= start_ns)   # every /dashboard from 2 s on
    assert len(dash) >= int((DURATION_S - 2.0) / 0.02)
    assert dash[0][1].header.stamp.sec * 10**9 + dash[0][1].header.stamp.nanosec == start_ns
    assert clocks and clocks[0][1].clock.sec == 2
    sim_span = (dash[-1][1].header.stamp.sec + dash[-1][1].header.stamp.nanosec * 1e-9) - 2.0
    wall_span = dash[-1][0] - dash[0][0]
    assert wall_span == pytest.approx(sim_span / rate, rel=0.15)
