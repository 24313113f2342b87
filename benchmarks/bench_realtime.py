"""Benchmark of a real-time sim's CPU: cores used by one sim paced at 1x, and by its recorder.

    python benchmarks/bench_realtime.py [--window-s 10] [--no-record]
                                        [--scenario config/scenarios/road1_80kmh.yaml]

What a player of ``eco-game`` costs the machine: one ``sim`` paced at real time (rate 1, publication
every 0.02 s of sim time, an external driver), a driver process sending a PedalDemand 40 times a
wall second (as the game's page does), and ``eco-record`` recording every topic. After a 4 s
start, the CPU time (user + system, ``/proc/PID/stat``) each process uses over ``--window-s``
wall seconds is printed in cores, and the sim's split by thread (the Python main thread, the
middleware's). The physics alone at 1x costs 400 steps a second, about 1 % of a core. Nothing
is asserted.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TCK = os.sysconf("SC_CLK_TCK")

DRIVER = """
import signal, time, rclpy
from eco_msgs.msg import PedalDemand
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
rclpy.init()
node = rclpy.create_node("bench_realtime_driver")
pub = node.create_publisher(PedalDemand, "/driver/pedal_demand", QoSProfile(
    depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST))
running = [True]
signal.signal(signal.SIGINT, lambda *a: running.__setitem__(0, False))
while running[0]:
    pub.publish(PedalDemand(throttle=0.3, gear=5))
    time.sleep(0.025)
node.destroy_node()
rclpy.try_shutdown()
"""


def _threads(pid: int) -> dict:
    """{thread id: (name, CPU seconds)} of process ``pid``."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            raw = open(f"/proc/{pid}/task/{tid}/stat").read()
        except OSError:
            continue
        fields = raw.rsplit(")", 1)[1].split()
        out[int(tid)] = (raw[raw.index("(") + 1:raw.rindex(")")],
                         (int(fields[11]) + int(fields[12])) / TCK)
    return out


def _stop(procs) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--window-s", type=float, default=10.0)
    p.add_argument("--no-record", dest="record", action="store_false")
    p.add_argument("--scenario", default=str(REPO / "config/scenarios/road1_80kmh.yaml"))
    a = p.parse_args(argv if argv is not None else [])
    procs: dict[str, subprocess.Popen] = {}
    with tempfile.TemporaryDirectory() as tmp:
        logs = Path(tmp)
        try:
            if a.record:
                log = logs / "recorder.log"
                procs["recorder"] = subprocess.Popen(
                    ["eco-record", "-o", str(logs / "bag"), "--scenario", a.scenario,
                     "--driver", "bench_realtime"], cwd=REPO, stdout=subprocess.DEVNULL,
                    stderr=open(log, "w"))
                deadline = time.monotonic() + 60
                while "recording to" not in log.read_text():
                    if time.monotonic() > deadline or procs["recorder"].poll() is not None:
                        raise RuntimeError(f"eco-record did not start: {log.read_text()}")
                    time.sleep(0.1)
            procs["sim"] = subprocess.Popen(
                ["sim", "--config", str(REPO / "config/ros/eco_sim.yaml"), "--scenario",
                 a.scenario, "--external-driver", "--realtime", "1", "--publish-period", "0.02",
                 "--duration", str(a.window_s + 30)]
                + (["--wait-for", "/dashboard"] if a.record else []),
                cwd=REPO, stdout=subprocess.DEVNULL, stderr=open(logs / "sim.log", "w"))
            procs["driver"] = subprocess.Popen([sys.executable, "-c", DRIVER], cwd=REPO)
            time.sleep(4.0)
            before = {k: _threads(pr.pid) for k, pr in procs.items()}
            t0 = time.monotonic()
            time.sleep(a.window_s)
            wall = time.monotonic() - t0
            after = {k: _threads(pr.pid) for k, pr in procs.items()}
        finally:
            _stop(list(procs.values()))
    print(f"bench_realtime: one sim at 1x (publication 50 Hz, external driver at 40 Hz)"
          f"{', recorded' if a.record else ''}; {wall:.1f} s wall, load average "
          f"{os.getloadavg()[0]:.1f}")
    for kind in ("sim", "recorder", "driver"):
        if kind not in after:
            continue
        pid = procs[kind].pid
        split: dict[str, float] = {}
        for tid, (name, cpu) in after[kind].items():
            if tid in before[kind]:
                key = "main thread" if tid == pid else "middleware threads"
                split[key] = split.get(key, 0.0) + (cpu - before[kind][tid][1]) / wall
        total = sum(split.values())
        print(f"  {kind:9s} {total:6.3f} cores  ("
              + ", ".join(f"{k} {v:.3f}" for k, v in sorted(split.items())) + ")")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
