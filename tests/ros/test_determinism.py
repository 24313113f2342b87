"""A ROS run of a scenario is deterministic and equals the headless core run to the last bit.

The executor's publish hook digests the CDR bytes of every published message in order (per topic
and overall); the DDS side is checked in test_topics.py (a separate process receives exactly those
bytes).
"""

import subprocess
import sys

import pytest


def test_two_idle_runs_publish_identical_messages(rt, idle_run, tmp_path):
    again = rt.run_sim(tmp_path, "--scenario", rt.SHORT, "--digest")
    assert again["digest"]["sha256"] == idle_run["digest"]["sha256"]
    assert again["digest"]["topics"] == idle_run["digest"]["topics"]
    assert idle_run["step"] == 3000
    # 3 s at 20 ms: steps 0, 20, ..., 3000 -> 151 messages on every state topic.
    assert idle_run["digest"]["topics"]["/dashboard"]["count"] == 151


def test_ros_run_equals_headless_core_run(rt, idle_run):
    rows_sha, final = rt.headless_rows_sha256(rt.SHORT, idle_run["row_steps"])
    assert idle_run["row_steps"] == list(range(0, 3001, 20))
    assert idle_run["signals"] == final           # every signal, repr: bit for bit
    assert idle_run["rows_sha256"] == rows_sha    # every published step, every signal


def test_identical_with_a_cpu_burning_process_beside_it(rt, idle_run, tmp_path):
    burners = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded = rt.run_sim(tmp_path, "--scenario", rt.SHORT, "--digest", name="loaded")
    finally:
        for b in burners:
            b.kill()
            b.wait(timeout=10)
    assert loaded["digest"]["sha256"] == idle_run["digest"]["sha256"]


def test_identical_in_real_time_paced_mode(rt, idle_run, tmp_path):
    paced = rt.run_sim(tmp_path, "--scenario", rt.SHORT, "--digest", "--realtime", "3",
                       name="paced", timeout=40)
    # /diagnostics names the mode (and would count overruns); every other topic is identical.
    assert rt.without(paced["digest"]["topics"], "/diagnostics") == \
        rt.without(idle_run["digest"]["topics"], "/diagnostics")
    assert paced["signals"] == idle_run["signals"]
    assert paced["rows_sha256"] == idle_run["rows_sha256"]
