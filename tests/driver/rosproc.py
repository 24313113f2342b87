"""Helpers of the driver's ROS tests: start console scripts as processes, wait with bounds."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests import stopping
from eco_sim.description import published_topics

ROOT = Path(__file__).resolve().parents[2]


def script(name: str) -> list[str]:
    """Run an eco_driver/eco_sim console script through this Python (source tree on the path)."""
    targets = {
        "eco-record": "eco_driver.nodes.recorder", "eco-bag": "eco_driver.bag.cli",
        "eco-joy": "eco_driver.nodes.joy_teleop", "eco-keyboard": "eco_driver.nodes.keyboard_teleop",
        "eco-scripted-driver": "eco_driver.nodes.scripted_driver", "sim": "eco_sim.executor.cli",
    }
    return [sys.executable, "-m", targets[name]]


def env() -> dict:
    e = dict(os.environ)
    src = [str(ROOT / "ros_ws" / "src" / "eco_driver"), str(ROOT / "ros_ws" / "src" / "eco_sim")]
    e["PYTHONPATH"] = os.pathsep.join(src + [e.get("PYTHONPATH", "")])
    e["ECO_SIM_ROOT"] = str(ROOT)
    e["PYTHONUNBUFFERED"] = "1"
    e["PYTHONFAULTHANDLER"] = "1"      # SIGABRT prints every thread's stack (see stop)
    return e


def start(name: str, *args, **kw) -> subprocess.Popen:
    return subprocess.Popen(script(name) + list(args), env=env(), cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def run(name: str, *args, timeout=60) -> subprocess.CompletedProcess:
    return subprocess.run(script(name) + list(args), env=env(), cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def stop(proc: subprocess.Popen, sig=signal.SIGINT, timeout=20) -> tuple[int, str, str]:
    return stopping.stop(proc, sig, timeout)


def wait_for(predicate, timeout: float, what: str, spin=None):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if spin is not None:
            spin()
        if predicate():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def wait_subscribed(node, topic: str, node_name: str, timeout: float = 20.0):
    wait_for(lambda: any(i.node_name == node_name for i in node.get_subscriptions_info_by_topic(topic)),
             timeout, f"{node_name} to subscribe {topic}")


SIM_OUTPUTS = tuple(published_topics())
"""The topics the sim publishes from step 0 on, from its description (scripts/run_drive.sh waits
for the same)."""


def wait_for_recorder_args() -> list[str]:
    """``sim`` arguments that hold step 0 until each of SIM_OUTPUTS has a subscriber (a recorder
    started first), so the bag has step 0 as well: otherwise the paused sim's first round can go
    out before the recorder's readers have matched, and verify rightly calls the bag incomplete."""
    return [a for t in SIM_OUTPUTS for a in ("--wait-for", t)]
