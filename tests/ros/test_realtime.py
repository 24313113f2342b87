"""A real-time sim that falls behind the wall clock says so: counted, listed in its summary with the
sim time and the lag, and logged (rate-limited)."""

import json
import signal
import time

from rosgraph_msgs.msg import Clock


def test_a_real_time_sim_that_falls_behind_lists_its_overruns(rt, client, tmp_path):
    summary = tmp_path / "sim.json"
    sim = rt.start_sim("--scenario", rt.SHORT, "--realtime", "1", "--duration", "5", summary=summary)
    clock = []
    client.create_subscription(Clock, "/clock", lambda m: clock.append(m.clock.sec + m.clock.nanosec * 1e-9), 10)
    try:
        rt.wait_until(client, lambda: clock and clock[-1] >= 1.0, 60, "the sim at t = 1 s")
        sim.send_signal(signal.SIGSTOP)            # the machine "too busy" for 0.6 s of wall time
        time.sleep(0.6)
        sim.send_signal(signal.SIGCONT)
        code, out = rt.finish(sim, 60)
    finally:
        if sim.poll() is None:
            sim.send_signal(signal.SIGCONT)
            rt.stop(sim)
    assert code == 0, out
    result = json.loads(summary.read_text())
    listed = result["realtime_overruns"]
    assert len(listed) == result["counters"]["realtime_overruns"] >= 1
    stopped = [o for o in listed if o["behind_s"] >= 0.5]   # the stop, less what a sleep absorbs
    assert stopped, listed
    assert 1.0 <= stopped[0]["time_s"] <= 5.0
    assert "behind the wall clock" in out, out
