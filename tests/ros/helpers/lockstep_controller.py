"""A cruise controller in a process of its own, for the lockstep tests (not part of Eco Sim).

Answers every /dashboard message whose step is a multiple of ``--period`` with a PedalDemand
stamped with that step: throttle from the speed error to ``--target-m-s``, gear up at 2500 rev/min
and down at 1000 rev/min (1..5). The command depends only on the message, so two runs get the same
commands. ``--stop-after-step N``: exit once a state after step N arrives (a controller that dies
mid-run). ``--bad``: before the good command of some periods, also send a bad one (NaN throttle,
gear 99, a stale step) and at one period send brake = -0.5 (clamped to the 0 the good run sends).
A state with a step lower than the last one means the sim was reset: the controller starts again
(first gear). ``--ns NS``: the sim's namespace (topics NS/dashboard, NS/driver/pedal_demand).
``--publisher-first S``: advertise the command topic first and subscribe S seconds later (the
order that used to let a recorder's subscription start the sim). ``--always-step K``: stamp every
command with step K (a controller that never copies the step).
``--sleep-at-step N --sleep-s S``: sleep S s of wall time before answering the state of step N (a
controller descheduled on a loaded machine).
"""

import argparse
import math
import sys
import time

import rclpy
from eco_msgs.msg import Dashboard, PedalDemand
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from serving import serve   # this folder (a helper runs as a script)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--period", type=int, default=20)
    p.add_argument("--target-m-s", type=float, default=6.0)
    p.add_argument("--stop-after-step", type=int, default=None)
    p.add_argument("--bad", action="store_true")
    p.add_argument("--timeout", type=float, default=50.0)
    p.add_argument("--ns", default="")
    p.add_argument("--publisher-first", type=float, default=None, metavar="S")
    p.add_argument("--always-step", type=int, default=None)
    p.add_argument("--sleep-at-step", type=int, default=None)
    p.add_argument("--sleep-s", type=float, default=0.0)
    a = p.parse_args()
    rclpy.init()
    node = rclpy.create_node("test_lockstep_controller")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
    state = {"gear": 1, "done": False, "answered": 0, "last_step": -1, "resets": 0}
    pub = None

    def command(step, throttle, brake=0.0, gear=None):
        if a.always_step is not None:
            step = a.always_step
        m = PedalDemand()
        m.step = step
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(step * 1_000_000, 1_000_000_000)
        m.throttle, m.brake = throttle, brake
        m.gear = state["gear"] if gear is None else gear
        pub.publish(m)

    def on_dashboard(d):
        if d.step < state["last_step"]:
            state.update(gear=1, resets=state["resets"] + 1)    # a reset: a new run
        state["last_step"] = d.step
        if d.step % a.period:
            return
        if a.stop_after_step is not None and d.step > a.stop_after_step:
            state["done"] = True
            return
        if d.step == a.sleep_at_step:
            time.sleep(a.sleep_s)
            print(f"slept {a.sleep_s:g} s at step {d.step}", flush=True)
        if d.engine_speed_rpm >= 2500.0 and state["gear"] < 5:
            state["gear"] += 1
        elif d.engine_speed_rpm <= 1000.0 and state["gear"] > 1 and d.speed_m_s > 1.0:
            state["gear"] -= 1
        throttle = min(1.0, max(0.0, 0.3 * (a.target_m_s - d.speed_m_s)))
        brake = 0.0
        if a.bad:
            k = d.step // a.period
            if k == 5:
                command(d.step, math.nan)
            elif k == 10:
                command(d.step, throttle, gear=99)
            elif k == 15:
                command(d.step - a.period - 1, throttle)
            elif k == 20:
                brake = -0.5
        command(d.step, throttle, brake)
        state["answered"] += 1

    start = time.monotonic()
    if a.publisher_first is not None:
        pub = node.create_publisher(PedalDemand, a.ns + "/driver/pedal_demand", qos)
        time.sleep(a.publisher_first)
    sub = node.create_subscription(Dashboard, a.ns + "/dashboard", on_dashboard, qos)
    # Subscribe first and wait until matched, then advertise the command topic: the simulator
    # starts once it sees both.
    while sub.get_publisher_count() == 0 and time.monotonic() - start < a.timeout:
        rclpy.spin_once(node, timeout_sec=0.05)
    if pub is None:
        pub = node.create_publisher(PedalDemand, a.ns + "/driver/pedal_demand", qos)
    return serve(node, done=lambda: state["done"], start=start, timeout_s=a.timeout,
                 sim_gone=lambda: state["answered"] and sub.get_publisher_count() == 0,
                 report=lambda: f"answered {state['answered']}, resets {state['resets']}")


if __name__ == "__main__":
    sys.exit(main())
