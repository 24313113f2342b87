"""`make run`'s pair: the sim drives a scenario while dashboard_summary, a separate process,
prints the drive's summary from /dashboard over DDS; its figures are the run's final signals."""

import json
import re
import sys

from eco_sim.fuel_economy import MPG_US_TIMES_L_PER_100KM


def test_summary_printed_from_dds_matches_the_run(rt, tmp_path):
    import subprocess
    summary = tmp_path / "sim.json"
    dash = subprocess.Popen([sys.executable, "-m", "eco_sim.nodes.dashboard_summary",
                             "--timeout", "30", "--idle", "2"], env=rt.env(), cwd=rt.REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        sim = rt.start_sim("--scenario", rt.SHORT, "--wait-for", "/dashboard", summary=summary)
        code_sim, out_sim = rt.finish(sim, 40)
        code, out = rt.finish(dash, 40)
    finally:
        rt.stop(dash)
    assert code_sim == 0, out_sim
    assert code == 0, out
    s = json.loads(summary.read_text())["signals"]
    distance = float(s["body.position_m"])
    fuel_l = float(s["fuel.fuel_used_l"])
    l_100km = fuel_l / distance * 100_000.0
    assert "sim time 3.000 s, step 3000" in out
    assert re.search(rf"distance\s+{distance:.1f} m", out), out
    assert re.search(rf"fuel used\s+{fuel_l:.4f} L", out), out
    assert re.search(rf"consumption\s+{l_100km:.2f} L/100 km", out), out
    assert re.search(rf"economy\s+{MPG_US_TIMES_L_PER_100KM / l_100km:.2f} mpg", out), out


import pytest  # noqa: E402


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_ends_dashboard_summary_cleanly(rt, client, sig):
    """Waiting for a sim that never comes, SIGINT or SIGTERM ends it with exit 0, no traceback."""
    import signal
    import subprocess
    dash = subprocess.Popen([sys.executable, "-m", "eco_sim.nodes.dashboard_summary", "--timeout", "60"],
                            env=rt.env(), cwd=rt.REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        rt.wait_until(client, lambda: "dashboard_summary" in client.get_node_names(), 60,
                      "dashboard_summary in the graph")
        dash.send_signal(getattr(signal, sig))
        code, out = rt.finish(dash, 20)
    finally:
        rt.stop(dash)
    assert code == 0, out
    assert "Traceback" not in out, out
