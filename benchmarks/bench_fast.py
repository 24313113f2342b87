"""Benchmark of the compiled fast path (eco_sim.fast) beside the Python path, in one run.

1. Single vehicle: the 600 s mixed drive (config/scenarios/validation/mixed_600s.yaml) at the
   default step, advanced in one call, on the Python path and on the numba kernel: real-time
   factor (simulated s per wall s; per CPU s beside it, for a loaded machine), their ratio, and the
   targets (RTF >= 12 000, the report's C++ at its 10 ms step; ratio >= 300).
2. Batch: full UDDS variants (1369 s, the cycle follower in the kernel), one after the other in
   this process (vehicle-steps/s/core; target 3 M) and as a real sweep of ``--sweep`` variants on
   a Dask LocalCluster of ``--workers`` processes (cluster start excluded); the 1000-variant UDDS
   sweep's time extrapolated from it (target < 60 s on this machine).
3. The kernel's first call in this process (numba's on-disk cache warm), and with ``--cold`` the
   compile time with an empty cache (a fresh process each, so it is the time CI pays once).

On a shared machine the figures move by tens of percent from run to run: the ratios printed come
from one run. A benchmark, not a test: it asserts nothing.

Run: python benchmarks/bench_fast.py [--repeat N] [--batch N] [--sweep N] [--workers W] [--cold]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "ros_ws" / "src" / "eco_sim"))
sys.path.insert(0, str(ROOT / "ros_ws" / "src" / "eco_driver"))

SCENARIO = ROOT / "config" / "scenarios" / "validation" / "mixed_600s.yaml"
BASE = ROOT / "config" / "scenarios" / "udds_drive.yaml"
UDDS = ROOT / "config" / "cycles" / "udds.csv"
TARGET_RTF = 12_000.0
TARGET_RATIO = 300.0
TARGET_STEPS = 3.0e6
TARGET_SWEEP_S = 60.0


def _timed(fn):
    t0, c0 = time.perf_counter(), time.thread_time()
    fn()
    return time.perf_counter() - t0, time.thread_time() - c0


def single(repeat: int) -> dict:
    from eco_sim.config.scenario import load_scenario
    from eco_sim.scenario.runner import build_simulation
    scenario = load_scenario(SCENARIO)
    sim_s = scenario.duration_ns * 1e-9
    out = {}
    for engine in ("python", "numba"):
        best = (float("inf"), float("inf"))
        for i in range(repeat if engine == "numba" else max(1, repeat // 2)):
            sim, ctx = build_simulation(scenario, engine=engine)
            if engine == "numba" and i == 0:
                out["first_call_s"] = sim._fast.compile_s
            wall, cpu = _timed(lambda: sim.advance(ctx, scenario.step_count))
            best = (min(best[0], wall), min(best[1], cpu))
        out[engine] = (sim_s / best[0], sim_s / best[1])
    ratio = out["numba"][0] / out["python"][0]
    print(f"bench_fast: single vehicle, {SCENARIO.name}, {sim_s:g} s at {scenario.step_ns * 1e-6:g} ms "
          f"({scenario.step_count} steps), best of {repeat}")
    print(f"  Python path RTF     {out['python'][0]:10.0f}x wall  ({out['python'][1]:.0f}x per CPU s)")
    print(f"  numba kernel RTF    {out['numba'][0]:10.0f}x wall  ({out['numba'][1]:.0f}x per CPU s); "
          f"target 12 000: ratio {out['numba'][0] / TARGET_RTF:.2f}")
    print(f"  numba / Python      {ratio:10.1f}x wall  ({out['numba'][1] / out['python'][1]:.1f}x per "
          f"CPU s); target 300: ratio {ratio / TARGET_RATIO:.2f}")
    print(f"  kernel first call in this process: {out['first_call_s']:.2f} s (a compile when numba's "
          "disk cache has no kernel for these sources yet, else a load)")
    out["ratio"] = ratio
    return out


def batch(n: int, n_sweep: int, workers: int) -> dict:
    from eco_sim.batch import grid_variants, run_batch, run_variant
    from eco_sim.config.scenario import load_scenario
    full_steps = load_scenario(BASE).step_count
    scales = [1.0 + 0.05 * (i - n // 2) for i in range(n)]
    variants = grid_variants(grid={"gear_ratio_scale": scales}, cycles=[UDDS], base_scenario=BASE)
    run_variant(variants[0], "numba")                       # the kernel loaded
    rows = []
    wall, cpu = _timed(lambda: rows.extend(run_batch(variants, engine="numba")))
    steps = sum(r["steps"] for r in rows)
    print(f"bench_fast: batch, {n} full UDDS variants ({full_steps} vehicle-steps each, cycle "
          f"follower in the kernel, set-up of each variant included)")
    print(f"  serial, 1 core:     {steps / wall:10.4g} vehicle-steps/s/core wall "
          f"({steps / cpu:.4g} per CPU s); target 3 M: ratio {steps / wall / TARGET_STEPS:.2f}")
    sweep_rate = None
    if n_sweep:
        from eco_sim.batch.cluster import timed_map
        scales = [0.8 + 0.4 * i / max(1, n_sweep - 1) for i in range(n_sweep)]
        sweep = grid_variants(grid={"gear_ratio_scale": scales}, cycles=[UDDS], base_scenario=BASE)
        # every worker's kernel loaded before the clock
        done, sweep_s = timed_map(workers, run_variant, sweep, "numba",
                                  warm_up=lambda: run_variant(sweep[0], "numba"))
        sweep_steps = sum(r["steps"] for r in done)
        sweep_rate = sweep_steps / sweep_s
        full = 1000 * full_steps / sweep_rate
        print(f"  Dask, {workers} workers: a real {n_sweep}-variant UDDS sweep in {sweep_s:.1f} s "
              f"({sweep_rate:.4g} vehicle-steps/s)")
        print(f"  1000-variant UDDS sweep, extrapolated from it: {full:.0f} s; target 60 s: "
              f"ratio {TARGET_SWEEP_S / full:.2f}")
    return {"steps_per_s_per_core": steps / wall, "sweep_rate": sweep_rate}


COLD = """
import sys, time
sys.path[:0] = {paths!r}
from eco_sim.config.scenario import load_scenario
from eco_sim.scenario.runner import build_simulation
t0 = time.perf_counter()
sim, ctx = build_simulation(load_scenario({scenario!r}), engine="numba")
print(time.perf_counter() - t0, sim._fast.compile_s)
"""


def cold() -> None:
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        code = COLD.format(paths=sys.path[:2], scenario=str(SCENARIO))
        for label in ("cold (empty cache)", "warm (from the cache)"):
            out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                 text=True, check=True).stdout.split()
            print(f"  compile, {label}: build {float(out[0]):.1f} s, of which the kernel's first "
                  f"call {float(out[1]):.1f} s")


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--batch", type=int, default=4, help="full UDDS variants run serially")
    p.add_argument("--sweep", type=int, default=20, help="variants of the real Dask sweep (0: none)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--cold", action="store_true", help="also time a compile with an empty cache")
    args = p.parse_args(argv)
    result = {"single": single(args.repeat), "batch": batch(args.batch, args.sweep, args.workers)}
    if args.cold:
        cold()
    print(f"  peak memory of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB "
          "(a compile in the process takes several hundred MiB of LLVM)")
    return result


if __name__ == "__main__":
    main()
