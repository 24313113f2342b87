"""Safety of the command path: no demand can hijack the car, only the run's driver drives, the sim
stops a car whose driver went quiet, a second simulator on the domain is refused, services answer
during long requests, and a signal ends the sim cleanly.

The rules themselves (pure Python) are tested first; then the sim in its own process, driven over
DDS by nodes of this test (their own rclpy context).
"""

import contextlib
import json
import math
import signal
import time
from types import SimpleNamespace

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from eco_msgs.msg import Dashboard, EngineState, PedalDemand
from eco_msgs.srv import ResetSim, SetPaused, SetRate, StepSim
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from eco_sim.nodes.driver import DriverOwnership, PedalLatch

WAIT_S = 30.0
EXIT_BOUND_S = 2.0
"""A program ends within a second of SIGINT/SIGTERM (the sim: 0.26-0.56 s measured from the
signal to its exit, 60 ms of it the sim's own shutdown, the rest the interpreter's and Fast DDS's
teardown); the tests' bound leaves room for a loaded 2-core machine (up to 1.4 s seen at a load
average of 14)."""
U64_MAX = 2**64 - 1
QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                 history=HistoryPolicy.KEEP_LAST)


def demand(step, throttle=0.0, brake=0.0, gear=1, stamp_ns=None, sec=None, nanosec=None):
    m = PedalDemand(step=step, throttle=throttle, brake=brake, gear=gear)
    t = step * 1_000_000 if stamp_ns is None else stamp_ns      # the short scenario: 1 ms steps
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(min(t, 2**31 * 10**9 - 1), 10**9)
    if sec is not None:
        m.header.stamp.sec = sec
    if nanosec is not None:
        m.header.stamp.nanosec = nanosec
    return m


# -- the rules (no ROS) ---------------------------------------------------------------------------
def latch_at(k: int) -> PedalLatch:
    now = {"k": k}
    latch = PedalLatch(5, (0.0,) * 5, sim_step=lambda: now["k"], step_ns=1_000_000,
                       window_steps=20)
    latch.now = now
    return latch


def test_a_demand_far_in_the_future_is_rejected_and_genuine_ones_still_drive():
    latch = latch_at(100)
    assert not latch.offer(demand(U64_MAX, throttle=1.0))          # the hijack of the stress test
    assert latch.counts["future"] == 1 and latch.newest_step == -1
    assert not latch.offer(demand(121, throttle=1.0))              # one step past the window
    assert latch.offer(demand(120, throttle=0.2))                  # within one control period
    latch.now["k"] = 130
    assert latch.offer(demand(119, throttle=0.3)) is False         # older than 120: stale
    assert latch.offer(demand(130, throttle=0.4))
    assert latch.pending[:2] == (0.4, 0.0)
    assert latch.counts["stale"] == 1 and latch.counts["future"] == 2


def test_a_stopping_demand_always_gets_through():
    latch = latch_at(50)
    assert latch.offer(demand(50, throttle=0.8))
    assert not latch.offer(demand(10, throttle=0.5))               # stale: rejected
    assert latch.offer(demand(10, throttle=0.0, brake=1.0))        # a safe stop: accepted
    assert latch.pending[:2] == (0.0, 1.0) and latch.newest_step == 50
    assert latch.counts["stale"] == 1


def test_a_stamp_is_checked_against_its_meaning():
    latch = latch_at(0)
    assert not latch.offer(demand(0, 0.1, nanosec=2_000_000_000))  # not a valid time
    assert not latch.offer(demand(0, 0.1, sec=-1))
    assert latch.counts["invalid_stamp"] == 2
    assert not latch.offer(demand(0, 0.1, stamp_ns=3600 * 10**9))  # a state not seen yet
    assert latch.counts["future"] == 1
    assert latch.offer(demand(0, 0.1, stamp_ns=20_000_000))        # within the window


def test_the_first_publisher_drives_and_a_named_driver_node_only():
    graph = {b"a": "/keyboard", b"b": "/intruder"}
    publishers = lambda refresh: dict(graph)                          # noqa: E731
    own = DriverOwnership()
    assert own.allows(b"a", publishers) and own.owner_name == "/keyboard"
    assert not own.allows(b"b", publishers) and not own.allows(b"b", publishers)
    assert own.rejected == {"/intruder": 2} and own.rejected_total == 2
    del graph[b"a"]                                                   # the keyboard was killed
    graph[b"c"] = "/keyboard"                                         # ... and started again
    assert own.allows(b"c", publishers) and own.owner == b"c"
    assert not own.allows(b"b", publishers)
    named = DriverOwnership("intruder")
    assert not named.allows(b"c", publishers) and named.allows(b"b", publishers)
    assert DriverOwnership("/intruder").allows(b"b", publishers)
    assert not DriverOwnership("/ns/intruder").allows(b"b", publishers)


def test_the_keyboard_space_bar_brakes_fully_while_held():
    """A terminal auto-repeats a held key (here after 500 ms, then every 33 ms): while space is
    held the command is zero throttle, full brake; released, the brake ramps down."""
    from eco_driver.keyboard import KeyboardDriver, KeyboardProfile

    ms = 1_000_000
    p = KeyboardProfile()
    k = KeyboardDriver(p, 0)
    k.press("w", 0)
    k.press(" ", 200 * ms)                                          # the first press
    presses = list(range(700 * ms, 1500 * ms, 33 * ms))            # the auto-repeat
    got = {}
    for t in range(200 * ms, 1501 * ms, 10 * ms):
        while presses and presses[0] <= t:
            k.press(" ", presses.pop(0))
        c = k.command(t)
        got[t // ms] = (c.throttle, c.brake)
    assert all(v == (0.0, 1.0) for v in got.values()), got
    last = 700 + 33 * ((1500 - 700 - 1) // 33)                    # the last repeat [ms]
    released = (last + p.repeat_window_s * 1000 + 250) * ms        # 250 ms after the release
    c = k.command(int(released))
    assert c.throttle == 0.0 and c.brake == pytest.approx(1.0 - 0.25 * p.brake_fall_per_s)


# -- the sim in its own process -------------------------------------------------------------------
@pytest.fixture
def ros():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    nodes = []

    def node(name):
        n = rclpy.create_node(name, context=ctx)
        ex.add_node(n)
        nodes.append(n)
        return n

    def spin_until(cond, what, timeout=WAIT_S):
        deadline = time.monotonic() + timeout
        while not cond() and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.02)
        assert cond(), what

    def call_async(n, srv, name, **kw):
        cli = n.create_client(srv, name)
        assert cli.wait_for_service(timeout_sec=WAIT_S), name
        return cli.call_async(srv.Request(**kw))

    def call(n, srv, name, **kw):
        fut = call_async(n, srv, name, **kw)
        spin_until(fut.done, f"{name} answered")
        return fut.result()

    try:
        yield SimpleNamespace(node=node, spin_until=spin_until, call=call, call_async=call_async,
                              spin=lambda s=0.02: ex.spin_once(timeout_sec=s))
    finally:
        ex.shutdown()
        for n in nodes:
            n.destroy_node()
        rclpy.shutdown(context=ctx)


def driving(rt, ros, name):
    n = ros.node(name)
    pub = n.create_publisher(PedalDemand, "/driver/pedal_demand", QOS)
    rt.wait_for_the_sims_demand_reader(ros.spin, n, pub)
    return n, pub


def watch(ros, n):
    seen = SimpleNamespace(applied=[], dash=[], diag=[], engine=[])
    n.create_subscription(PedalDemand, "/driver/pedal_applied", seen.applied.append, QOS)
    n.create_subscription(EngineState, "/engine/state", seen.engine.append, QOS)
    n.create_subscription(Dashboard, "/dashboard", seen.dash.append, QOS)
    n.create_subscription(DiagnosticArray, "/diagnostics", seen.diag.append, QOS)
    return seen


def settle(ros, s=0.3):
    end = time.monotonic() + s
    while time.monotonic() < end:
        ros.spin(0.02)


@contextlib.contextmanager
def a_paused_sim_driven(rt, ros, summary, driver, *args):
    """A paused sim with an external driver (more sim ``args`` may follow) and a node of the
    test, ``driver``, driving it and watching its outputs. Yields (node, demand publisher,
    :func:`watch`'s record, end); ``end()`` resumes the run, waits (bounded) for the sim to end,
    spins 0.4 s more for its last messages and returns (exit code, output). The sim is stopped
    on leaving."""
    sim = rt.start_sim("--scenario", rt.SHORT, "--external-driver", "--paused", *args,
                       summary=summary)
    try:
        n, pub = driving(rt, ros, driver)
        seen = watch(ros, n)

        def end():
            ros.call(n, SetPaused, "/eco_sim/set_paused", paused=False)
            result = rt.finish(sim, 60)
            for _ in range(20):
                ros.spin(0.02)
            return result
        yield n, pub, seen, end
    finally:
        rt.stop(sim)


def test_a_uint64_max_step_cannot_hijack_the_car_and_a_brake_gets_through(rt, ros, tmp_path):
    summary = tmp_path / "hijack.json"
    with a_paused_sim_driven(rt, ros, summary, "test_driver") as (n, pub, seen, end):
        pub.publish(demand(U64_MAX, throttle=1.0))        # the one-message hijack
        pub.publish(demand(0, throttle=0.3))
        settle(ros)
        assert ros.call(n, StepSim, "/eco_sim/step", steps=5).step == 5
        pub.publish(demand(5, throttle=0.6))
        pub.publish(demand(3, throttle=0.0, brake=1.0))                 # stale, but a brake
        pub.publish(demand(5, throttle=0.5, nanosec=1_500_000_000))    # invalid stamp
        settle(ros)
        assert ros.call(n, StepSim, "/eco_sim/step", steps=5).step == 10
        ros.spin_until(lambda: any(m.step == 5 for m in seen.applied), "applied at step 5")
        code, out = end()
    assert code == 0, out
    at = {m.step: (m.throttle, m.brake) for m in seen.applied}
    assert at[0] == (0.3, 0.0)             # the genuine demand, not the hijacker's throttle 1
    assert at[5] == (0.0, 1.0)             # the brake came last and got through
    c = json.loads(summary.read_text())["counters"]
    assert (c["rejected_future"], c["rejected_stale"], c["rejected_invalid_stamp"]) == (1, 0, 1)
    assert "pedal demand future" in out


def last_diagnostics(seen) -> dict:
    return {kv.key: kv.value for kv in seen.diag[-1].status[0].values}


def test_a_paused_sims_repeated_diagnostics_say_who_drives(rt, ros, tmp_path):
    """A paused sim repeats /diagnostics every second; the repeat carries the same entries on who
    drives as the diagnostics of a running one (before: the counters only)."""
    summary = tmp_path / "paused.json"
    with a_paused_sim_driven(rt, ros, summary, "test_driver") as (n, pub, seen, end):
        pub.publish(demand(0, throttle=0.2))
        settle(ros)
        assert ros.call(n, StepSim, "/eco_sim/step", steps=5).step == 5

        def repeat():
            for d in seen.diag:
                kv = {v.key: v.value for v in d.status[0].values}
                if kv["step"] == "5" and kv["mode"] == "paused" and "driver" in kv:
                    return kv
        ros.spin_until(repeat, "a paused repeat of /diagnostics at step 5 naming the driver")
        assert repeat()["driver"] == "/test_driver" and repeat()["road_end"] == "not reached"
        code, out = end()
    assert code == 0, out


def test_only_the_first_publisher_drives_others_are_counted_by_node(rt, ros, tmp_path):
    summary = tmp_path / "owner.json"
    with a_paused_sim_driven(rt, ros, summary, "test_driver_a") as (n, pub, seen, end):
        intruder = ros.node("test_intruder").create_publisher(PedalDemand, "/driver/pedal_demand",
                                                              QOS)
        rt.wait_for_the_sims_demand_reader(ros.spin, n, intruder)
        pub.publish(demand(0, throttle=0.3))
        settle(ros)
        ros.call(n, StepSim, "/eco_sim/step", steps=5)
        for _ in range(3):
            intruder.publish(demand(5, throttle=1.0))
            intruder.publish(demand(5, throttle=0.0, brake=1.0))   # a brake from another: no
        settle(ros)
        ros.call(n, StepSim, "/eco_sim/step", steps=5)
        code, out = end()
    assert code == 0, out
    assert {(m.throttle, m.brake) for m in seen.applied if m.step > 0} <= {(0.3, 0.0)}
    assert json.loads(summary.read_text())["counters"]["rejected_not_owner"] == 6
    d = last_diagnostics(seen)
    assert d["driver"] == "/test_driver_a"
    assert d["rejected_not_owner /test_intruder"] == "6"
    assert "pedal demand not_owner: /test_intruder may not drive" in out


def test_a_driver_node_parameter_names_the_one_who_drives(rt, ros, tmp_path):
    summary = tmp_path / "named.json"
    with a_paused_sim_driven(rt, ros, summary, "test_driver_a", "--ros-args", "-p",
                             "eco_sim:driver_node:=test_driver_b") as (n, first, seen, end):
        named = ros.node("test_driver_b").create_publisher(PedalDemand, "/driver/pedal_demand", QOS)
        rt.wait_for_the_sims_demand_reader(ros.spin, n, named)
        first.publish(demand(0, throttle=0.9))               # first, but not the named node
        # The sim names a publisher from the ROS graph, which learns node names a moment after
        # their writers (on a loaded machine, later still): until then the named node's demands
        # are rejected too, so it sends until one is applied, as a teleop does at 20 Hz.
        for k in range(0, 200, 5):
            named.publish(demand(k, throttle=0.4))
            settle(ros, 0.1)
            ros.call(n, StepSim, "/eco_sim/step", steps=5)
            settle(ros, 0.1)
            if any(m.throttle == 0.4 for m in seen.applied):
                break
        code, out = end()
    assert code == 0, out
    throttles = {m.throttle for m in seen.applied}
    assert 0.4 in throttles and 0.9 not in throttles          # the first one never drove
    assert last_diagnostics(seen)["rejected_not_owner /test_driver_a"] == "1"


def test_no_demand_for_input_timeout_s_brakes_the_car_until_the_driver_is_back(rt, ros, tmp_path):
    """A free run whose driver went quiet (kill -9 of the teleop): after input_timeout_s (1 s) of
    sim time without a demand the sim applies zero throttle and full brake (as /dashboard shows),
    counts it and says so in /diagnostics and on /dashboard (``input_timeout_active``,
    ``input_timeouts``); the next demand drives again."""
    summary = tmp_path / "timeout.json"
    with a_paused_sim_driven(rt, ros, summary, "test_driver") as (n, pub, seen, end):
        pub.publish(demand(0, throttle=0.8))
        settle(ros)
        ros.call(n, StepSim, "/eco_sim/step", steps=1500)      # 1.5 s of sim time, no demand
        ros.spin_until(lambda: any(d.step == 1500 for d in seen.dash), "the state at 1.5 s")
        at = {m.step: (m.throttle, m.brake) for m in seen.applied}
        assert at[0] == (0.8, 0.0) and at[1000] == (0.0, 1.0), at
        dash = {d.step: d for d in seen.dash}
        # /dashboard at 1 s shows the state before the timeout's brake applies from that step
        assert (dash[1000].throttle, dash[1000].brake) == (0.8, 0.0)
        assert (dash[1020].throttle, dash[1020].brake) == (0.0, 1.0)
        assert (dash[1500].throttle, dash[1500].brake) == (0.0, 1.0)
        shown = {k: (dash[k].input_timeout_active, dash[k].input_timeouts) for k in (1000, 1020, 1500)}
        assert shown == {1000: (False, 0), 1020: (True, 1), 1500: (True, 1)}
        ros.spin_until(lambda: any(e.step == 1500 for e in seen.engine), "/engine/state at 1.5 s")
        engine = next(e for e in seen.engine if e.step == 1500)    # the same ports as /engine/state
        assert (dash[1500].idle_control_active, dash[1500].accessory_torque_nm) == \
            (engine.idle_control_active, engine.accessory_torque_nm)
        diag = [{kv.key: kv.value for kv in m.status[0].values} for m in seen.diag]
        at_1s = [(d["input_timeout"], d["input_timeouts"]) for d in diag if d["step"] == "1000"]
        assert at_1s == [("no", "0"), ("braking", "1")]     # the period's, then the timeout's
        pub.publish(demand(1500, throttle=0.2))                # the driver is back
        settle(ros)
        ros.call(n, StepSim, "/eco_sim/step", steps=20)
        ros.spin_until(lambda: any(d.step == 1520 for d in seen.dash), "the state at 1.52 s")
        d = next(d for d in seen.dash if d.step == 1520)
        assert (d.throttle, d.brake) == (0.2, 0.0)
        assert (d.input_timeout_active, d.input_timeouts) == (False, 1)
        ros.spin_until(lambda: last_diagnostics(seen)["input_timeout"] == "no", "no timeout")
        code, out = end()
    assert code == 0, out
    assert json.loads(summary.read_text())["counters"]["input_timeouts"] >= 1
    assert "no pedal demand from the driver for 1 s of sim time at step 1000" in out


def test_a_reset_starts_the_counters_from_zero(rt, ros, tmp_path):
    summary = tmp_path / "reset.json"
    with a_paused_sim_driven(rt, ros, summary, "test_driver") as (n, pub, seen, end):
        pub.publish(demand(0, throttle=math.nan))
        pub.publish(demand(0, throttle=0.1, gear=9))
        pub.publish(demand(0, throttle=0.2))                # taken after the two: in order
        for _ in range(40):                                 # until the sim has taken them
            ros.call(n, StepSim, "/eco_sim/step", steps=5)
            settle(ros, 0.1)
            if any(m.throttle == 0.2 for m in seen.applied):
                break
        assert any(m.throttle == 0.2 for m in seen.applied)
        assert ros.call(n, ResetSim, "/eco_sim/reset").success
        ros.spin_until(lambda: seen.diag and last_diagnostics(seen)["step"] == "0", "diagnostics")
        d = last_diagnostics(seen)
        code, out = end()
    assert code == 0, out
    assert "pedal demand non_finite" in out and "pedal demand unknown_gear" in out   # counted
    assert d["rejected_non_finite"] == "0" and d["rejected_unknown_gear"] == "0"
    c = json.loads(summary.read_text())["counters"]
    assert c["rejected_non_finite"] == 0 and c["rejected_unknown_gear"] == 0


def test_a_second_simulator_on_the_domain_refuses_to_start_and_the_first_warns(rt, ros, tmp_path):
    """Of two sims on one domain the one that started later gives way, whichever sees the other
    first (each announces itself on /eco_sim/presence): it refuses to start (exit 2) when it
    hears of the first before its step 0, and the first logs it as an error; if discovery is
    slower than that (a loaded machine), it starts and both log the other as an error. The first
    never refuses (before: seen in its own start-up, the second made it refuse)."""
    import subprocess

    first = rt.start_sim("--scenario", rt.SHORT, "--paused", "--duration", "0")
    second = None
    try:
        n = ros.node("test_observer")
        ros.spin_until(lambda: n.count_publishers("/clock") == 1, "the first sim's /clock")
        second = rt.start_sim("--scenario", rt.SHORT, "--paused", "--duration", "0")
        try:
            out2, _ = second.communicate(timeout=20)
            code2 = second.returncode
        except subprocess.TimeoutExpired:
            second.send_signal(signal.SIGTERM)
            out2, _ = second.communicate(timeout=30)
            code2 = None
        settle(ros, 0.5)
        first.send_signal(signal.SIGTERM)
        code1, out1 = rt.finish(first, 30)
    finally:
        rt.stop(first)
        if second is not None:
            rt.stop(second)
    assert "Traceback" not in out2
    assert code1 == 0, out1                       # the first one runs on
    if code2 is None:                             # started: then it said so loudly
        assert "ANOTHER SIMULATOR on ROS_DOMAIN_ID" in out2 and "before this one" in out2, out2
    else:
        assert code2 == 2, out2
        assert "another simulator is running on ROS_DOMAIN_ID" in out2
        assert "1 started before this one" in out2, out2
    assert "ANOTHER SIMULATOR on ROS_DOMAIN_ID" in out1 and "after this one" in out1, out1


def test_the_earlier_of_two_announced_simulators_is_the_one_that_runs():
    """The order of two sims: their start time, the run id breaking a tie, so exactly one of
    them gives way; anything that is not an announcement is ignored."""
    from eco_sim.executor.presence import Announcement

    a = Announcement("aa", 1_000, 1, "/eco_sim")
    b = Announcement("bb", 2_000, 2, "/eco_sim")
    tie = Announcement("ab", 1_000, 3, "/eco_sim")
    assert a.order < b.order and a.order < tie.order and not tie.order < a.order
    assert Announcement.from_json(b.to_json()) == b
    for bad in ("", "{}", "[1]", '{"run_id": "x", "started_unix_ns": "soon", "pid": 1, '
                '"node": "/n"}'):
        assert Announcement.from_json(bad) is None


def test_services_answer_during_a_long_step_request_and_refuse_out_of_range(rt, ros, tmp_path):
    summary = tmp_path / "long.json"
    sim = rt.start_sim("--scenario", rt.SHORT, "--paused", "--duration", "0", summary=summary)
    try:
        n = ros.node("test_services_client")
        r = ros.call(n, StepSim, "/eco_sim/step", steps=2**31 - 1)
        assert not r.success and "at most 10000000" in r.message
        for bad in (1e9, -1.0, math.inf):
            r = ros.call(n, SetRate, "/eco_sim/set_rate", rate_factor=bad)
            assert not r.success and "0..1000" in r.message
        long = ros.call_async(n, StepSim, "/eco_sim/step", steps=5_000_000)   # ~1.4 h of sim
        settle(ros, 0.5)
        t0 = time.monotonic()
        assert ros.call(n, SetRate, "/eco_sim/set_rate", rate_factor=0.0).success
        r = ros.call(n, SetPaused, "/eco_sim/set_paused", paused=False)   # ends the step
        answered_s = time.monotonic() - t0
        assert r.success
        ros.spin_until(long.done, "the step request ended by set_paused(false)")
        assert "resumed" in long.result().message and long.result().step < 5_000_000
        sim.send_signal(signal.SIGTERM)
        code, out = rt.finish(sim, 30)
    finally:
        rt.stop(sim)
    assert answered_s < 10.0          # answered while the steps ran (before: at their end)
    assert code == 0, out
    assert json.loads(summary.read_text())["step"] > 0


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_ends_the_sim_cleanly_within_a_second_with_its_summary(rt, ros, tmp_path, sig):
    summary = tmp_path / "signal.json"
    sim = rt.start_sim("--scenario", rt.SHORT, "--duration", "0", "--realtime", "1",
                       summary=summary)
    try:
        n = ros.node("test_clock_watch")
        from rosgraph_msgs.msg import Clock
        clocks = []
        n.create_subscription(Clock, "/clock", clocks.append, QOS)
        ros.spin_until(lambda: len(clocks) > 10, "the sim runs")
        t0 = time.monotonic()
        sim.send_signal(sig)
        code, out = rt.finish(sim, 30)
        took_s = time.monotonic() - t0
    finally:
        rt.stop(sim)
    assert code == 0, out
    assert "Traceback" not in out and "RCLError" not in out
    assert took_s < EXIT_BOUND_S, f"{took_s:.2f} s"
    assert json.loads(summary.read_text())["step"] > 0


def start_node(rt, module, *args):
    import subprocess
    import sys
    return subprocess.Popen([sys.executable, "-m", f"eco_driver.nodes.{module}", *args],
                            env=rt.env(), cwd=rt.REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def publishes_demands(n, node_name):
    return any(i.node_name == node_name
               for i in n.get_publishers_info_by_topic("/driver/pedal_demand"))


def test_the_drivers_end_cleanly_on_sigterm_and_sigint_within_a_second(rt, ros, tmp_path):
    sim = rt.start_sim("--scenario", rt.SHORT, "--external-driver", "--realtime", "1",
                       "--duration", "0")
    drivers = {"scripted_driver": ("eco_scripted_driver", signal.SIGTERM),
               "cycle_follower": ("eco_cycle_follower", signal.SIGINT),
               "joy_teleop": ("eco_joy_teleop", signal.SIGTERM)}
    procs = {m: start_node(rt, m, "--ros-args", "-p", "exit_at_end:=false") if m != "joy_teleop"
             else start_node(rt, m) for m in drivers}
    results = {}
    try:
        n = ros.node("test_graph")
        for module, (name, sig) in drivers.items():
            ros.spin_until(lambda: publishes_demands(n, name), f"{name} publishes")
        settle(ros, 1.0)
        for module, (name, sig) in drivers.items():
            t0 = time.monotonic()
            procs[module].send_signal(sig)
            code, out = rt.finish(procs[module], 30)
            results[module] = (code, out, time.monotonic() - t0)
        sim.send_signal(signal.SIGTERM)
        code, out = rt.finish(sim, 30)
    finally:
        for p in list(procs.values()) + [sim]:
            rt.stop(p)
    assert code == 0, out
    for module, (code, out, took_s) in results.items():
        assert code == 0, (module, out)
        assert "Traceback" not in out, (module, out)
        assert took_s < EXIT_BOUND_S, (module, f"{took_s:.2f} s")


@contextlib.contextmanager
def a_follower_driving(rt, ros, *follower_args):
    """A real-time sim with an external driver, and eco-cycle-follower driving it (its commands
    applied); yields (sim, follower) and stops both on leaving (a stopped sim is continued)."""
    sim = rt.start_sim("--scenario", rt.SHORT, "--external-driver", "--realtime", "1",
                       "--duration", "0")
    follower = start_node(rt, "cycle_follower", *follower_args)
    try:
        n = ros.node("test_graph")
        applied = []
        n.create_subscription(PedalDemand, "/driver/pedal_applied", applied.append, QOS)
        ros.spin_until(lambda: publishes_demands(n, "eco_cycle_follower"), "the follower")
        ros.spin_until(lambda: len(applied) > 1, "the sim applies the follower's commands")
        yield sim, follower
    finally:
        if sim.poll() is None:
            sim.send_signal(signal.SIGCONT)
        rt.stop(follower)
        rt.stop(sim)


def test_the_cycle_follower_notices_a_sim_that_is_gone(rt, ros, tmp_path):
    summary = tmp_path / "follower.json"
    with a_follower_driving(rt, ros, "--ros-args", "-p", f"summary:={summary}") as (sim, follower):
        sim.send_signal(signal.SIGTERM)
        code_sim, _ = rt.finish(sim, 30)
        code, out = rt.finish(follower, 30)       # before: it waited for ever
    assert code_sim == 0
    assert code == 1, out
    assert "the simulator has gone" in out and "Traceback" not in out
    assert "drive summary" in out and summary.is_file()


def test_the_cycle_follower_notices_a_sim_that_stopped_answering(rt, ros, tmp_path):
    """A sim frozen by SIGSTOP stays in the ROS graph until its DDS lease runs out (20 s); the
    follower takes it as gone after SIM_SILENT_S (10 s) without a message from it."""
    from eco_driver.nodes.cycle_follower import SIM_SILENT_S

    with a_follower_driving(rt, ros) as (sim, follower):
        t0 = time.monotonic()
        sim.send_signal(signal.SIGSTOP)
        code, out = rt.finish(follower, 60)
        took_s = time.monotonic() - t0
    assert code == 1, out
    assert f"nothing from it for {SIM_SILENT_S:g} s of wall time" in out, out
    assert SIM_SILENT_S <= took_s < 20.0, f"{took_s:.1f} s"     # before the lease ran out


def test_with_a_scenario_the_params_files_differing_component_values_are_named(rt, tmp_path):
    """--scenario replaces the component sections of the params file; a value there that differs
    is not ignored silently but named in a warning (the shipped file, equal to the scenario's
    vehicle and road, gives none)."""
    import subprocess
    import sys

    text = rt.CONFIG.read_text().replace("mass_kg: 1500.0", "mass_kg: 900.0")
    text = text.replace("map_file: ../engines/", f"map_file: {rt.CONFIG.parent}/../engines/")
    params = tmp_path / "eco_sim.yaml"
    params.write_text(text)

    def run(config):
        r = subprocess.run([sys.executable, "-m", "eco_sim.executor.cli", "--config", str(config),
                            "--scenario", str(rt.SHORT), "--duration", "0.01"], env=rt.env(),
                           cwd=rt.REPO, capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        return r.stdout + r.stderr

    out = run(params)
    assert "1 component value(s) of" in out and "body.mass_kg: 900.0 (scenario: 1500.0)" in out
    assert "are ignored" not in run(rt.CONFIG)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_the_keyboard_teleop_ends_cleanly_on_a_signal(rt, sig):
    """eco-keyboard in a terminal (a pty): a signal ends it within a second, exit 0, with its
    safe stop sent and the terminal restored."""
    import os
    import pty
    import select
    import subprocess
    import sys

    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "eco_driver.nodes.keyboard_teleop"],
                            stdin=slave, stdout=slave, stderr=slave, env=rt.env(), cwd=rt.REPO,
                            close_fds=True)
    os.close(slave)
    screen = b""

    def pump(s):
        nonlocal screen
        end = time.monotonic() + s
        while time.monotonic() < end:
            r, _, _ = select.select([master], [], [], 0.05)
            if r:
                try:
                    screen += os.read(master, 4096)
                except OSError:
                    return

    try:
        deadline = time.monotonic() + 60
        while b"no key-up events" not in screen and time.monotonic() < deadline:
            pump(0.1)
        assert b"no key-up events" in screen, screen[-2000:]
        pump(0.5)
        t0 = time.monotonic()
        proc.send_signal(sig)
        while proc.poll() is None and time.monotonic() - t0 < 30:
            pump(0.02)
        took_s = time.monotonic() - t0
        pump(0.2)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        os.close(master)
    assert proc.returncode == 0, screen[-2000:]
    assert b"Traceback" not in screen
    assert b"sent zero throttle, full brake" in screen
    assert took_s < EXIT_BOUND_S, f"{took_s:.2f} s"


def test_a_message_is_taken_with_the_gid_of_its_publisher(ros):
    """rcl's publisher GID (which rclpy's message info leaves out) through GidTaker: the GID the
    graph shows for the writer, per message, deserialized or raw."""
    from rclpy.serialization import serialize_message

    from eco_sim.executor.take_with_gid import GidTaker

    reader = ros.node("test_gid_reader")
    sub = reader.create_subscription(PedalDemand, "/eco_test/gid", lambda m: None, QOS)
    reader._subscriptions.remove(sub)            # taken here only, not by the executor
    pubs = [ros.node(f"test_gid_writer_{i}").create_publisher(PedalDemand, "/eco_test/gid", QOS)
            for i in range(2)]
    ros.spin_until(lambda: sub.get_publisher_count() == 2, "both writers matched")
    gids = {bytes(i.endpoint_gid[:16]): i.node_name
            for i in reader.get_publishers_info_by_topic("/eco_test/gid")}
    from rclpy.serialization import deserialize_message

    def take_n(taker, n):
        got = []
        deadline = time.monotonic() + WAIT_S
        while len(got) < n and time.monotonic() < deadline:
            t = taker.take()
            if t is None:
                time.sleep(0.02)
            else:
                got.append(t)
        assert len(got) == n
        return got

    raw = GidTaker(sub, PedalDemand, raw=True)
    pubs[0].publish(demand(1, throttle=0.1))
    pubs[1].publish(demand(2, throttle=0.2))
    pubs[0].publish(demand(3, throttle=0.3))
    got = take_n(raw, 3)
    assert {deserialize_message(data, PedalDemand).step: gids[g] for data, g in got} == \
        {1: "test_gid_writer_0", 2: "test_gid_writer_1", 3: "test_gid_writer_0"}
    assert serialize_message(demand(2, throttle=0.2)) in [data for data, _ in got]
    taker = GidTaker(sub, PedalDemand)
    pubs[1].publish(demand(4, throttle=0.4))
    (msg, gid), = take_n(taker, 1)
    assert (msg.step, gids[gid]) == (4, "test_gid_writer_1")
    assert taker.take() is None
