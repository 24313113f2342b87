"""Pause, step N, run to a sim time, reset, set rate: the services do what they say.

The simulator runs in its own process; this test is a client over DDS (its own rclpy context).
"""

import time

import pytest
import rclpy
from builtin_interfaces.msg import Time
from eco_msgs.srv import ResetSim, RunUntil, SetPaused, SetRate, StepSim
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

WAIT_S = 20.0


@pytest.fixture
def client():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("test_services_client", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    node.spin = lambda timeout: ex.spin_once(timeout_sec=timeout)
    try:
        yield node
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


def call(node, srv_type, name, **fields):
    cli = node.create_client(srv_type, name)
    assert cli.wait_for_service(timeout_sec=WAIT_S), f"{name} not available"
    req = srv_type.Request(**fields)
    fut = cli.call_async(req)
    deadline = time.monotonic() + WAIT_S
    while not fut.done() and time.monotonic() < deadline:
        node.spin(0.05)
    assert fut.done(), f"{name} did not answer within {WAIT_S} s"
    node.destroy_client(cli)
    return fut.result()


def test_pause_step_run_until_reset_and_rate(rt, client, tmp_path):
    summary = tmp_path / "services.json"
    sim = rt.start_sim("--scenario", rt.SHORT, "--paused", summary=summary)
    clocks = []
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
    client.create_subscription(Clock, "/clock", lambda m: clocks.append(m.clock), qos)
    try:
        r = call(client, StepSim, "/eco_sim/step", steps=7)
        assert (r.success, r.step, r.stamp.sec, r.stamp.nanosec) == (True, 7, 0, 7_000_000)
        r = call(client, StepSim, "/eco_sim/step", steps=13)
        assert (r.success, r.step) == (True, 20)
        # Still paused: a moment later nothing has moved.
        time.sleep(0.3)
        r = call(client, StepSim, "/eco_sim/step", steps=0)
        assert r.step == 20
        r = call(client, RunUntil, "/eco_sim/run_until", sim_time=Time(sec=0, nanosec=250_000_000))
        assert (r.success, r.step, r.stamp.nanosec) == (True, 250, 250_000_000)
        r = call(client, RunUntil, "/eco_sim/run_until", sim_time=Time(sec=0, nanosec=100_000_000))
        assert not r.success and "not after" in r.message and r.step == 250
        # The state after each request is published: /clock saw 7 ms, 20 ms and 250 ms.
        deadline = time.monotonic() + WAIT_S
        while time.monotonic() < deadline and Time(sec=0, nanosec=250_000_000) not in clocks:
            client.spin(0.05)
        ns = {c.sec * 10**9 + c.nanosec for c in clocks}
        assert {7_000_000, 20_000_000, 250_000_000} <= ns
        r = call(client, ResetSim, "/eco_sim/reset")
        assert (r.success, r.step, r.stamp.sec, r.stamp.nanosec) == (True, 0, 0, 0)
        r = call(client, StepSim, "/eco_sim/step", steps=5)
        assert r.step == 5
        r = call(client, SetRate, "/eco_sim/set_rate", rate_factor=-1.0)
        assert not r.success
        r = call(client, SetRate, "/eco_sim/set_rate", rate_factor=0.0)
        assert r.success
        r = call(client, SetPaused, "/eco_sim/set_paused", paused=False)
        assert r.success and r.step == 5
        code, out = rt.finish(sim, 60)
    finally:
        rt.stop(sim)
    assert code == 0, out
    import json
    final = json.loads(summary.read_text())
    assert final["step"] == 3000
