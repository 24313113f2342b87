"""Benchmark of the ROS mode: real-time factor and cost per step, split by part.

    python benchmarks/bench_ros.py [--sim-s 20] [--steps 0.0025,0.005] [--no-cpu-load]
                                   [--scenario config/scenarios/pull_away_flat.yaml]

For each step size (``--steps``, a scenario override; publication stays at ``publish_period_s`` of
config/ros/eco_sim.yaml, 50 Hz of sim time) it runs the scenario's first ``--sim-s`` seconds, in
one process, as fast as possible:

1. headless core (``eco_sim.scenario.runner.build_simulation`` + one ``Simulator.advance``), and
   the same advanced in pieces of ``publish_every`` steps, as the executor advances between two
   publications (each ``advance`` checks what the generated step read and writes the report ports);
2. ROS, every component (eco_sim.description) + driver on the deterministic executor, the
   scenario's driver, DDS publication of every topic: as it runs (CDR bytes from the encoders of
   :mod:`eco_sim.nodes.cdr`, the ROS executor spun only when a service request waits), and the way
   it ran before (message objects filled and converted by rclpy, the ROS executor spun every
   ``spin_period_s``), so the ratio of the two is from one run on one machine;
3. the same with an external driver (``/driver/pedal_demand`` polled every step, nobody sending);
4. run 2 beside a CPU-bound process (a Python busy loop; ``--no-cpu-load`` leaves it out).

For run 2 the wall time is split by wrapping each part with a timer: the core ``advance``, each
node's publication (encode + publish of its messages), the standard topics, /diagnostics, the ROS
spins; the rest is executor overhead (the loop itself, the timers' own cost included). Prints the
real-time factors and their ratio to the targets (100x quiet, 50x beside a CPU-bound process).
Nothing is asserted: speed is reported here, not tested.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET_RTF = 100.0
"""ROS mode, quiet machine."""
TARGET_LOADED_RTF = 50.0
"""ROS mode beside a CPU-bound process."""


def _timed(store: dict, key: str, fn):
    perf = time.perf_counter

    def wrapper(*a, **kw):
        t = perf()
        try:
            return fn(*a, **kw)
        finally:
            store[key] = store.get(key, 0.0) + perf() - t
    return wrapper


def core_run(scenario, steps: int, chunk: int | None = None) -> float:
    from eco_sim.scenario.runner import build_simulation
    sim, ctx = build_simulation(scenario)
    t = time.perf_counter()
    if chunk is None:
        sim.advance(ctx, steps)
    else:
        for _ in range(steps // chunk):
            sim.advance(ctx, chunk)
        sim.advance(ctx, steps % chunk)
    return time.perf_counter() - t


def _as_before(ex) -> None:
    """Publish message objects (no encoders) and spin the ROS executor every spin_period_s, as
    the executor did before the encoders and the services' wait set."""
    for c in ex.components:
        for o in c.outputs:
            o.encode = None
    for f in ex.standard.fillers.values():
        f.encode = None

    def serve(timeout_s):
        ex.spin(timeout_s)
        ex._last_look = time.monotonic()
    ex._serve = serve


def ros_run(scenario_path: str, sim_s: float, external: bool, split: bool, step_s: float,
            before: bool = False):
    import rclpy

    from eco_sim.config.scenario import load_scenario
    from eco_sim.executor import cli
    overrides = [f"step_s={step_s!r}"]
    args = cli.parse_args(["--config", str(REPO / "config/ros/eco_sim.yaml"),
                           "--scenario", scenario_path, "--duration", str(sim_s)]
                          + [a for o in overrides for a in ("--set", o)]
                          + (["--external-driver"] if external else []))
    scenario = load_scenario(args.scenario, overrides)
    rclpy.init(args=["bench", "--ros-args", "--params-file", args.config,
                     "--log-level", "error"])
    nodes = []
    times: dict = {}
    try:
        ex, settings = cli.build(args, scenario, external, nodes)
        if before:
            _as_before(ex)
        if split:
            ex.sim.advance = _timed(times, "core advance", ex.sim.advance)
            for c in ex.components:
                c.publish = _timed(times, f"publish {c.get_name()}", c.publish)
            ex.standard.publish = _timed(times, "publish standard (clock, odom, joints, dash)",
                                         ex.standard.publish)
            ex.standard.publish_diagnostics = _timed(times, "publish diagnostics",
                                                     ex.standard.publish_diagnostics)
            ex.spin = _timed(times, "ROS spin (services)", ex.spin)
            if ex._serve.__name__ != "serve":
                ex._serve = _timed(times, "look for service requests", ex._serve)
            if external:
                ex._poll_pedal = _timed(times, "pedal poll", ex._poll_pedal)
        t, c = time.perf_counter(), time.process_time()
        ex.run(settings.duration_ns)
        wall = time.perf_counter() - t
        times["__cpu__"] = time.process_time() - c
        return wall, ex.ctx.step, settings, times
    finally:
        for n in reversed(nodes):
            n.destroy_node()
        rclpy.shutdown()


def _busy_process():
    import subprocess
    return subprocess.Popen([sys.executable, "-c", "while True: pass"])


def bench_step(a, step_s: float) -> None:
    from eco_sim import description
    from eco_sim.config.scenario import load_scenario
    scenario = load_scenario(a.scenario, [f"step_s={step_s!r}"])
    steps = int(round(a.sim_s * 1e9)) // scenario.step_ns
    core_wall = core_run(scenario, steps)
    wall, n, settings, times = ros_run(a.scenario, a.sim_s, False, False, step_s)
    cpu = times.pop("__cpu__")
    pub_every = settings.publish_every
    chunk_wall = core_run(scenario, steps, pub_every)
    wall_b, _, _, times_b = ros_run(a.scenario, a.sim_s, False, False, step_s, before=True)
    cpu_b = times_b.pop("__cpu__")
    wall_x, _, _, times_x = ros_run(a.scenario, a.sim_s, True, False, step_s)
    cpu_x = times_x.pop("__cpu__")
    wall_l = cpu_l = None
    if a.cpu_load:
        busy = _busy_process()
        try:
            time.sleep(0.5)
            wall_l, _, _, times_l = ros_run(a.scenario, a.sim_s, False, False, step_s)
            cpu_l = times_l.pop("__cpu__")
        finally:
            busy.kill()
            busy.wait()
    wall_s, _, _, times = ros_run(a.scenario, a.sim_s, False, True, step_s)
    times.pop("__cpu__")
    wall_sb, _, _, times_sb = ros_run(a.scenario, a.sim_s, False, True, step_s, before=True)
    times_sb.pop("__cpu__")
    sim_s = n * settings.step_ns * 1e-9
    print(f"bench_ros: {Path(a.scenario).name}, {sim_s:g} s sim, step {settings.step_ns / 1e6:g} ms, "
          f"publication every {pub_every} steps "
          f"({1e9 / (pub_every * settings.step_ns):g} Hz of sim time), "
          f"{len(description.components()) + 2} nodes")
    rows = [("headless core", core_wall, None, None),
            (f"headless core, advanced {pub_every} steps at a time", chunk_wall, None, None),
            ("ROS, scenario driver", wall, cpu, TARGET_RTF),
            ("ROS, scenario driver, as before (messages)", wall_b, cpu_b, TARGET_RTF),
            ("ROS, external driver (poll every step)", wall_x, cpu_x, TARGET_RTF)]
    if wall_l is not None:
        rows.append(("ROS, scenario driver, beside a busy process", wall_l, cpu_l,
                     TARGET_LOADED_RTF))
    for name, w, c, target in rows:
        rtf = sim_s / w
        print(f"  {name:46s} RTF {rtf:7.1f}x  ({w / n * 1e6:6.1f} us/step)"
              + ("" if target is None else f"  ratio to {target:g}x target: {rtf / target:5.2f}")
              + ("" if c is None else f"  (on CPU time {sim_s / c:.1f}x)"))
    print(f"  ROS now / as before, real-time factor: {wall_b / wall:.2f}; "
          f"ROS / headless core cost per step: {wall / core_wall:.2f}")
    rounds = n / pub_every + 1
    for label, w, tm in (("now", wall_s, times), ("as before", wall_sb, times_sb)):
        print(f"  cost per step, ROS run with scenario driver, {label} (timed run: "
              f"{sim_s / w:.1f}x):")
        accounted = 0.0
        for key, t in sorted(tm.items(), key=lambda kv: -kv[1]):
            accounted += t
            print(f"    {key:46s} {t / n * 1e6:7.2f} us/step  ({100 * t / w:4.1f} %)")
        rest = w - accounted
        print(f"    {'executor overhead (loop, timers)':46s} {rest / n * 1e6:7.2f} us/step  "
              f"({100 * rest / w:4.1f} %)")
        pubs = sum(t for k, t in tm.items() if k.startswith("publish"))
        print(f"    one publication round (every topic): {pubs / rounds * 1e6:.0f} us")
    pub_now = sum(t for k, t in times.items() if k.startswith("publish"))
    pub_before = sum(t for k, t in times_sb.items() if k.startswith("publish"))
    spin_now = sum(t for k, t in times.items() if "spin" in k or "look" in k)
    spin_before = sum(t for k, t in times_sb.items() if "spin" in k)
    print(f"  publication round as before / now: {pub_before / pub_now:.2f}; "
          f"spinning as before / now: {spin_before / max(spin_now, 1e-9):.1f}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Eco Sim ROS-mode benchmark")
    p.add_argument("--sim-s", type=float, default=20.0, help="sim seconds per run")
    p.add_argument("--steps", default="0.0025,0.005",
                   help="comma-separated step sizes [s] (a scenario override each)")
    p.add_argument("--no-cpu-load", dest="cpu_load", action="store_false",
                   help="skip the run beside a CPU-bound process")
    p.add_argument("--scenario", default=str(REPO / "config/scenarios/pull_away_flat.yaml"))
    a = p.parse_args(argv if argv is not None else [])
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    for step_s in [float(x) for x in a.steps.split(",") if x]:
        bench_step(a, step_s)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
