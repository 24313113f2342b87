"""Benchmark of the simulation core: the 600 s mixed drive, headless, at the default step.

Prints steps per second, the real-time factor (simulated seconds per wall-clock second), peak
memory, and the ratio to the 200x real-time target, at the scenario's step: the default step, the
largest step the convergence study (config/scenarios/validation/convergence.yaml) finds within its
bounds. For comparison, the same at 2 ms (the next smaller step of the study) and 1 ms, so the
trade-off is in one place. A benchmark, not a test: it asserts nothing and its numbers depend on the
machine (on a shared VM, by +-20 % from run to run: take the best of a few, ``--repeat``).

Run: python benchmarks/bench_core.py [--step S] [--scenario PATH]
"""

from __future__ import annotations

import argparse
import dataclasses
import resource
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "ros_ws" / "src" / "eco_sim"))

from eco_sim.config.scenario import load_scenario  # noqa: E402
from eco_sim.scenario.runner import build_simulation, run  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "validation" / "mixed_600s.yaml"
TARGET_REAL_TIME_FACTOR = 200.0


def bench(scenario_path: Path, step_s: float | None = None, repeat: int = 1) -> dict:
    """Time one headless run (best of ``repeat``); peak Python heap from a separate traced run."""
    scenario = load_scenario(scenario_path)
    if step_s is not None:
        scenario = dataclasses.replace(scenario, step_s=step_s,
                                       output_decimation=max(1, round(0.1 / step_s)))
    best = float("inf")
    for _ in range(repeat):
        sim, ctx = build_simulation(scenario)
        t0 = time.perf_counter()
        run(sim, ctx, scenario.step_count, scenario.output_decimation)
        best = min(best, time.perf_counter() - t0)
    tracemalloc.start()
    sim, ctx = build_simulation(scenario)
    run(sim, ctx, min(scenario.step_count, 20000), scenario.output_decimation)
    _, peak_heap = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    sim_s = scenario.step_count * scenario.step_ns * 1e-9
    rtf = sim_s / best
    return {"step_s": scenario.step_ns * 1e-9, "steps": scenario.step_count, "wall_s": best,
            "steps_per_s": scenario.step_count / best, "real_time_factor": rtf,
            "target_ratio": rtf / TARGET_REAL_TIME_FACTOR,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "peak_heap_mb_20k_steps": peak_heap / 2**20}


def _line(name: str, r: dict) -> str:
    return (f"{name}: step {r['step_s'] * 1e3:g} ms, {r['steps']} steps in {r['wall_s']:.2f} s = "
            f"{r['steps_per_s']:,.0f} steps/s, real-time factor {r['real_time_factor']:.1f}x "
            f"({r['target_ratio']:.2f} of the {TARGET_REAL_TIME_FACTOR:g}x target), "
            f"peak RSS {r['peak_rss_mb']:.0f} MB, traced heap {r['peak_heap_mb_20k_steps']:.1f} MB "
            f"per 20k recorded-every-0.1 s steps")


def main(argv=None) -> list[str]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", type=Path, default=SCENARIO)
    p.add_argument("--step", type=float, default=None, help="step [s]; default: the scenario's")
    p.add_argument("--repeat", type=int, default=3, help="runs per step; the best is reported")
    args = p.parse_args(argv)
    lines = [_line("core mixed_600s default step", bench(args.scenario, args.step, args.repeat))]
    if args.step is None:  # for comparison: smaller steps of the convergence study
        for step_s in (0.002, 0.001):
            lines.append(_line(f"core mixed_600s {step_s * 1e3:g} ms step",
                               bench(args.scenario, step_s, args.repeat)))
    for line in lines:
        print(line, flush=True)
    return lines


if __name__ == "__main__":
    main()
