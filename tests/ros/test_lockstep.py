"""Lockstep with an external controller in a separate process (CARLA's wait-for-control)."""

import pytest

# The wall-clock wait for a command is long (30 s, not the default 1 s): on a loaded machine a
# controller process can be descheduled for more than a second, and a miss would change the
# trajectory these tests compare. The miss tests set their own short timeout.
LOCKSTEP = ("--lockstep", "--duration", "2.0", "--digest", "--publish-period", "0.02",
            "--lockstep-period", "0.02", "--lockstep-timeout", "30")


def drive(rt, tmp_path, name, *controller_args, sim_args=()):
    ctl = rt.start_helper("lockstep_controller", "--period", "20", *controller_args)
    try:
        summary = rt.run_sim(tmp_path, "--scenario", rt.SHORT, *LOCKSTEP, *sim_args, name=name)
        code, out = rt.finish(ctl, 30)
    finally:
        rt.stop(ctl)
    return summary, out


def test_lockstep_controller_drives_the_same_result_twice(rt, tmp_path):
    a, out_a = drive(rt, tmp_path, "a")
    b, out_b = drive(rt, tmp_path, "b")
    assert a["counters"]["lockstep_misses"] == 0, out_a
    assert a["digest"]["sha256"] == b["digest"]["sha256"]
    assert a["signals"] == b["signals"]
    # The controller did drive: it reached speed in a gear above first.
    assert float(a["signals"]["body.speed_m_s"]) > 2.0
    assert float(a["signals"]["driver.gear"]) >= 1.0
    # 2 s at 20-step periods: it answered the states at steps 0, 20, ..., 2000 (the last one
    # after the final step, which the sim no longer waits for).
    assert "answered 101" in out_a


def test_bad_pedal_messages_are_counted_and_leave_the_trajectory_alone(rt, tmp_path):
    good, _ = drive(rt, tmp_path, "good")
    bad, out = drive(rt, tmp_path, "bad", "--bad")
    c = bad["counters"]
    assert (c["rejected_non_finite"], c["rejected_unknown_gear"], c["rejected_stale"],
            c["clamped_out_of_range"]) == (1, 1, 1, 1), out
    assert good["counters"]["rejected_non_finite"] == 0
    # Rejected: the last good value stays (and the good command follows in the same period);
    # clamped: brake -0.5 became the 0.0 the good run sent. So every state topic is identical.
    assert rt.without(bad["digest"]["topics"], "/diagnostics") == \
        rt.without(good["digest"]["topics"], "/diagnostics")
    assert bad["signals"] == good["signals"]


@pytest.mark.parametrize("policy", ["brake", "hold"])
def test_stopped_controller_times_out_and_the_policy_applies(rt, tmp_path, policy):
    # A timeout well above a loaded machine's answer time (0.1 s once counted a late answer
    # before the stop as a miss); the stop late in the run keeps the waits short.
    summary, _ = drive(rt, tmp_path, policy, "--stop-after-step", "1800",
                       sim_args=("--lockstep-timeout", "0.5", "--miss-policy", policy,
                                 "--max-misses", "0"))
    # Periods start at 1820, 1840, ..., 1980: 9 misses, and the run still ends at 2 s.
    assert summary["step"] == 2000
    assert summary["counters"]["lockstep_misses"] == 9
    s = summary["signals"]
    if policy == "brake":
        assert (float(s["driver.throttle_demand"]), float(s["driver.brake_pedal"])) == (0.0, 1.0)
    else:
        assert float(s["driver.brake_pedal"]) == 0.0
        assert float(s["driver.throttle_demand"]) > 0.0


# -- the lockstep contract ------------------------------------------------------------------------

def _clock_ns(msgs) -> int:
    return max((m.clock.sec * 10**9 + m.clock.nanosec for m in msgs), default=-1)


def test_reset_in_lockstep_leaves_nothing_of_the_old_run(rt, client, tmp_path):
    """A reset while the controller is answering: the new run is the run without the reset
    (no stale rejections of its step-0 commands, no misses, the same final state).

    The reset's client is matched with the service before the run starts (the sim waits for its
    controller first): created when the run is under way, its discovery could take longer, on a
    loaded machine, than the rest of the 2 s run."""
    from eco_msgs.srv import ResetSim
    from rosgraph_msgs.msg import Clock
    plain, _ = drive(rt, tmp_path, "plain")
    clocks = []
    client.create_subscription(Clock, "/clock", clocks.append, 100)
    summary = tmp_path / "reset.json"
    sim = rt.start_sim("--scenario", rt.SHORT, *LOCKSTEP, summary=summary)
    reset = client.create_client(ResetSim, "/eco_sim/reset")
    ctl = None
    try:
        assert reset.wait_for_service(timeout_sec=60), "/eco_sim/reset not available"
        for _ in range(20):                 # its response reader matched too, a moment later
            client.spin(0.05)
        ctl = rt.start_helper("lockstep_controller", "--period", "20")
        rt.wait_until(client, lambda: _clock_ns(clocks) >= 500_000_000, 60, "t = 0.5 s")
        fut = reset.call_async(ResetSim.Request())
        rt.wait_until(client, fut.done, 30, "the reset's answer")
        r = fut.result()
        assert r.success and r.step == 0
        code, out = rt.finish(sim, 60)
        _, ctl_out = rt.finish(ctl, 30)
    finally:
        client.destroy_client(reset)
        rt.stop(sim)
        if ctl is not None:
            rt.stop(ctl)
    assert code == 0, out
    assert "resets 1" in ctl_out
    import json
    after = json.loads(summary.read_text())
    c = after["counters"]
    assert c["lockstep_misses"] == 0, out
    assert "older than the last accepted" not in out
    assert after["step"] == plain["step"] == 2000
    assert after["signals"] == plain["signals"]


def test_start_waits_for_the_controllers_own_subscription_not_a_recorders(rt, client, tmp_path):
    """A /dashboard subscriber of another node (a recorder) and a controller that advertises its
    command topic 4 s before it subscribes (longer than the sim takes to start): step 0 waits for
    the controller's subscription, so the run is the one of a controller that subscribed first."""
    from eco_msgs.msg import Dashboard
    reference, _ = drive(rt, tmp_path, "reference")
    client.create_subscription(Dashboard, "/dashboard", lambda m: None, 100)
    late, out = drive(rt, tmp_path, "late", "--publisher-first", "4")
    assert late["counters"]["lockstep_misses"] == 0, out
    assert late["digest"]["sha256"] == reference["digest"]["sha256"]


def test_dead_controller_ends_the_run_with_a_verdict(rt, tmp_path):
    code, out, s = rt.run_sim_with_helper(
        tmp_path, ("lockstep_controller", "--period", "20", "--stop-after-step", "500"),
        "--scenario", rt.SHORT, *LOCKSTEP, "--lockstep-timeout", "0.1", "--max-misses", "5",
        name="dead")
    assert code == 3, out
    # Periods at 520, 540, ..., 600 go unanswered: the 5th miss ends the run at step 600.
    assert s["step"] == 600 and s["counters"]["lockstep_misses"] == 5
    assert "5 lockstep misses" in s["verdict"] and "last command accepted for step 500" in \
        s["verdict"]
    assert "nothing arrived instead" in s["verdict"]
    assert "lockstep run ended at step 600" in out


def test_a_controller_that_never_copies_the_step_is_told_what_arrived(rt, tmp_path):
    code, out, s = rt.run_sim_with_helper(
        tmp_path, ("lockstep_controller", "--period", "20", "--always-step", "0"),
        "--scenario", rt.SHORT, *LOCKSTEP, "--lockstep-timeout", "0.2", "--max-misses", "3",
        name="step0")
    assert code == 3, out
    assert s["counters"]["lockstep_misses"] == 3 and s["step"] == 60
    assert "arrived instead: 1 command(s) for step 0" in out


def test_use_sim_time_timer_node_answers_by_its_stamp(rt, tmp_path):
    """A use_sim_time node on a 10 Hz timer, stamping get_clock().now() and leaving step 0, at the
    default lockstep period (0.1 s): every tick answers its period; only step 0 can go unanswered
    (a timer first fires one period after it starts)."""
    ctl = rt.start_helper("timer_controller")
    try:
        s = rt.run_sim(tmp_path, "--scenario", rt.SHORT, "--lockstep", "--duration", "3.0",
                       "--external-driver", "--lockstep-timeout", "0.5", name="timer")
        rt.finish(ctl, 30)
    finally:
        rt.stop(ctl)
    assert s["step"] == 3000
    assert s["counters"]["lockstep_misses"] <= 1
    assert float(s["signals"]["driver.throttle_demand"]) == 0.3
    assert float(s["signals"]["body.speed_m_s"]) > 1.0



def test_a_controller_stalled_for_seconds_drives_the_same_trajectory(rt, tmp_path):
    """Lockstep does not depend on the controller's pacing: the controller sleeps 1.5 s of wall
    time before answering one state — longer than the default 1 s command timeout, as a process
    descheduled on a loaded machine — and the run is bit-identical to an undisturbed one."""
    ref, _ = drive(rt, tmp_path, "ref")
    stalled, out = drive(rt, tmp_path, "stalled", "--sleep-at-step", "600", "--sleep-s", "1.5")
    assert "slept 1.5 s at step 600" in out
    assert stalled["counters"]["lockstep_misses"] == 0
    assert stalled["digest"]["sha256"] == ref["digest"]["sha256"]
    assert stalled["signals"] == ref["signals"]
