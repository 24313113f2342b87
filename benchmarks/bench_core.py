"""Benchmark of the simulation core: the 600 s mixed drive, headless, at the default step.

Prints steps per second, the real-time factor (simulated seconds per wall-clock second), peak
memory, and the ratio to the 200x real-time target, at the scenario's step: the default step, the
largest step the convergence study (config/scenarios/validation/convergence.yaml) finds within its
bounds. For comparison: the same with the blocks' methods called rather than inlined
(``Simulator(inline=False)``, eco_sim.framework.inlining), and at 2.5 ms (the next smaller step of
the study, the default before the semi-implicit tyre) and 1 ms, so the trade-offs are in one place. A benchmark, not a test: it asserts nothing and its numbers depend on the
machine (on a shared VM, by +-20 % from run to run: take the best of a few, ``--repeat``; the
factor on the process's CPU time is printed beside the wall-clock one, for a loaded machine).

Run: python benchmarks/bench_core.py [--step S] [--scenario PATH]
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import resource
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "ros_ws" / "src" / "eco_sim"))

from eco_sim.config.scenario import load_scenario  # noqa: E402
import eco_sim.scenario.runner as runner  # noqa: E402
from eco_sim.framework.simulator import Simulator  # noqa: E402
from eco_sim.scenario.runner import build_simulation, run  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "validation" / "mixed_600s.yaml"
TARGET_REAL_TIME_FACTOR = 200.0


@dataclasses.dataclass
class Case:
    """One configuration of the benchmark: a scenario at a step, blocks inlined or called."""

    label: str
    scenario: object
    inline: bool = True
    best_s: float = float("inf")
    best_cpu_s: float = float("inf")

    def time_one_run(self) -> None:
        sim, ctx = self.build()
        t0, c0 = time.perf_counter(), time.process_time()
        run(sim, ctx, self.scenario.step_count, self.scenario.output_decimation)
        self.best_s = min(self.best_s, time.perf_counter() - t0)
        self.best_cpu_s = min(self.best_cpu_s, time.process_time() - c0)

    def build(self):
        simulator = runner.Simulator
        runner.Simulator = functools.partial(Simulator, inline=self.inline)
        try:
            return build_simulation(self.scenario)
        finally:
            runner.Simulator = simulator

    def run_heap_mb(self, steps: int = 20000) -> float:
        """Peak Python heap of ``steps`` steps of the run (not of building the simulation);
        tracemalloc makes it several times slower, so it is a separate, shorter run."""
        sim, ctx = self.build()
        tracemalloc.start()
        run(sim, ctx, min(self.scenario.step_count, steps), self.scenario.output_decimation)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return peak / 2**20

    def result(self) -> dict:
        s = self.scenario
        rtf = s.step_count * s.step_ns * 1e-9 / self.best_s
        return {"step_s": s.step_ns * 1e-9, "steps": s.step_count, "wall_s": self.best_s,
                "steps_per_s": s.step_count / self.best_s, "real_time_factor": rtf,
                "target_ratio": rtf / TARGET_REAL_TIME_FACTOR,
                "cpu_real_time_factor": s.step_count * s.step_ns * 1e-9 / self.best_cpu_s,
                "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                "peak_heap_mb_20k_steps": None}


def at_step(scenario, step_s: float | None):
    if step_s is None:
        return scenario
    return dataclasses.replace(scenario, step_s=step_s, output_decimation=max(1, round(0.1 / step_s)))


def bench(cases: list[Case], rounds: int) -> list[dict]:
    """Best wall time of each case over ``rounds``; each round runs every case once, so a slow
    phase of the machine weighs on all of them alike."""
    for _ in range(rounds):
        for case in cases:
            case.time_one_run()
    results = [c.result() for c in cases]
    results[0]["peak_heap_mb_20k_steps"] = cases[0].run_heap_mb()
    return results


def _line(name: str, r: dict) -> str:
    return (f"{name}: step {r['step_s'] * 1e3:g} ms, {r['steps']} steps in {r['wall_s']:.2f} s = "
            f"{r['steps_per_s']:,.0f} steps/s, real-time factor {r['real_time_factor']:.1f}x "
            f"({r['target_ratio']:.2f} of the {TARGET_REAL_TIME_FACTOR:g}x target; on CPU time "
            f"{r['cpu_real_time_factor']:.1f}x, what a machine shared with other work hides), "
            f"peak RSS {r['peak_rss_mb']:.0f} MB"
            + ("" if r["peak_heap_mb_20k_steps"] is None else
               f", run heap {r['peak_heap_mb_20k_steps']:.1f} MB per 20k steps recorded every 0.1 s"))


def main(argv=None) -> list[str]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", type=Path, default=SCENARIO)
    p.add_argument("--step", type=float, default=None, help="step [s]; default: the scenario's")
    p.add_argument("--repeat", type=int, default=3,
                   help="rounds (each runs every case once); the best run of each is reported")
    args = p.parse_args(argv)
    scenario = load_scenario(args.scenario)
    cases = [Case("core mixed_600s default step", at_step(scenario, args.step)),
             Case("  the same, blocks called (Simulator(inline=False))", at_step(scenario, args.step),
                  inline=False)]
    if args.step is None:  # for comparison: smaller steps of the convergence study
        cases += [Case(f"core mixed_600s {h * 1e3:g} ms step", at_step(scenario, h))
                  for h in (0.0025, 0.001)]
    lines = [_line(c.label, r) for c, r in zip(cases, bench(cases, args.repeat))]
    for line in lines:
        print(line, flush=True)
    return lines


if __name__ == "__main__":
    main()
