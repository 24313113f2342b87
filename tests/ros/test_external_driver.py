"""An external driver in free run: demands latched at step boundaries, the applied value
published on /driver/pedal_applied, bad demands rejected or clamped and counted."""

import json
import math
import time

import rclpy
from eco_msgs.msg import ControllerState, PedalDemand
from eco_msgs.srv import SetPaused, StepSim
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

WAIT_S = 20.0


def test_latching_applied_topic_and_bad_demands(rt, tmp_path):
    summary = tmp_path / "ext.json"
    sim = rt.start_sim("--scenario", rt.SHORT, "--external-driver", "--paused", summary=summary)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("test_external_driver", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
    applied, controller = [], []
    node.create_subscription(PedalDemand, "/driver/pedal_applied", applied.append, qos)
    node.create_subscription(ControllerState, "/controller/state", controller.append, qos)
    pub = node.create_publisher(PedalDemand, "/driver/pedal_demand", qos)

    def spin_until(cond, what):
        deadline = time.monotonic() + WAIT_S
        while not cond() and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        assert cond(), what

    def call(srv, name, **kw):
        cli = node.create_client(srv, name)
        assert cli.wait_for_service(timeout_sec=WAIT_S)
        fut = cli.call_async(srv.Request(**kw))
        spin_until(fut.done, f"{name} answered")
        return fut.result()

    def send(step, throttle, gear=1, brake=0.0):
        m = PedalDemand(step=step, throttle=throttle, brake=brake, gear=gear)
        pub.publish(m)

    try:
        rt.wait_for_the_sims_demand_reader(lambda t: ex.spin_once(timeout_sec=t), node, pub)
        send(0, 0.4)
        time.sleep(0.3)         # the paused sim takes it in its spin: the newest before step 0
        r = call(StepSim, "/eco_sim/step", steps=5)
        assert r.step == 5
        spin_until(lambda: any(m.step == 0 for m in applied), "applied at step 0")
        first = next(m for m in applied if m.step == 0 and m.throttle == 0.4)
        assert first.gear == 1
        spin_until(lambda: any(m.step == 5 for m in controller), "state after 5 steps")
        assert next(m for m in controller if m.step == 5).throttle_demand == 0.4
        # Bad demands: NaN and gear 99 rejected, step 2 < 5 stale; throttle 1.5 clamped to 1.
        send(5, math.nan)
        send(5, 0.7, gear=99)
        send(5, 1.5, gear=2)
        send(2, 0.1)
        time.sleep(0.3)
        r = call(StepSim, "/eco_sim/step", steps=5)
        assert r.step == 10
        spin_until(lambda: any(m.step == 5 for m in applied), "applied at step 5")
        latest = [m for m in applied if m.step == 5][-1]
        assert (latest.throttle, latest.gear) == (1.0, 2)
        call(SetPaused, "/eco_sim/set_paused", paused=False)
        code, out = rt.finish(sim, 40)
    finally:
        rt.stop(sim)
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    assert code == 0, out
    c = json.loads(summary.read_text())["counters"]
    assert (c["rejected_non_finite"], c["rejected_unknown_gear"], c["rejected_stale"],
            c["clamped_out_of_range"]) == (1, 1, 1, 1)
    # Each kind is logged once.
    assert out.count("pedal demand non_finite") == 1 and out.count("pedal demand stale") == 1
