"""Benchmark of batch runs (eco_sim.batch): vehicle-steps per second per core, and a 1000-variant
UDDS sweep's time extrapolated from a measured sample, as ratios against the targets.

The sample: ``--variants`` variants of the Table 3 car (gear-set scales around 1) following the
first ``--seconds`` of UDDS with the cycle follower, at the default 5 ms step, on the reference
Python path. Measured twice: one after the other in this process (one core: vehicle-steps/s/core)
and on a Dask LocalCluster of ``--workers`` processes (the sweep's own set-up, cluster start-up
excluded, task overhead included). A full UDDS variant is 1369 s / 5 ms = 273 800 vehicle-steps;
the 1000-variant sweep's time is 1000 x that divided by the cluster's measured vehicle-steps/s
(a sim step's cost does not depend on where in the cycle it is, to first order; the follower's
command every 0.1 s is in the sample). Targets: 3 M vehicle-steps/s per core, 1000-variant UDDS
in under 60 s on this machine. A benchmark, not a test: it asserts nothing.

Run: python benchmarks/bench_batch.py [--seconds S] [--variants N] [--workers W]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "ros_ws" / "src" / "eco_sim"))
sys.path.insert(0, str(ROOT / "ros_ws" / "src" / "eco_driver"))

from eco_sim.batch import grid_variants, run_batch  # noqa: E402
from eco_sim.config.scenario import load_scenario  # noqa: E402

BASE = ROOT / "config" / "scenarios" / "udds_drive.yaml"
UDDS = ROOT / "config" / "cycles" / "udds.csv"
TARGET_STEPS_PER_S_PER_CORE = 3.0e6
TARGET_SWEEP_S = 60.0
SWEEP_VARIANTS = 1000


def _warm_up() -> None:
    import eco_driver.headless  # noqa: F401
    import eco_sim.scenario.runner  # noqa: F401


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=60.0, help="simulated seconds of UDDS a variant")
    p.add_argument("--variants", type=int, default=4)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = p.parse_args(argv)
    scales = [1.0 + 0.05 * (i - args.variants // 2) for i in range(args.variants)]
    variants = grid_variants(grid={"gear_ratio_scale": scales}, cycles=[UDDS], base_scenario=BASE,
                             duration_s=args.seconds)
    base = load_scenario(BASE)
    full_steps = base.step_count            # 1369 s at the scenario's step

    t0 = time.perf_counter()
    serial = run_batch(variants)
    serial_s = time.perf_counter() - t0
    steps = sum(r["steps"] for r in serial)
    per_core = steps / serial_s

    from eco_sim.batch import run_variant
    from eco_sim.batch.cluster import timed_map
    # workers up and the simulator imported before the clock
    rows, cluster_s = timed_map(args.workers, run_variant, variants * args.workers,
                                warm_up=_warm_up)
    cluster_steps = sum(r["steps"] for r in rows)
    cluster_rate = cluster_steps / cluster_s
    sweep_s = SWEEP_VARIANTS * full_steps / cluster_rate
    result = {"vehicle_steps_per_s_per_core": per_core, "cluster_vehicle_steps_per_s": cluster_rate,
              "sweep_1000_udds_s": sweep_s}
    print(f"bench_batch: {len(variants)} variants x {args.seconds:g} s of UDDS at "
          f"{base.step_ns * 1e-6:g} ms (cycle follower, Python path)")
    print(f"  serial, 1 core:        {per_core:10.4g} vehicle-steps/s/core "
          f"({steps} steps in {serial_s:.2f} s); target 3 M: ratio {per_core / TARGET_STEPS_PER_S_PER_CORE:.4f}")
    print(f"  Dask, {args.workers} worker(s):     {cluster_rate:10.4g} vehicle-steps/s "
          f"({len(rows)} variants in {cluster_s:.2f} s), "
          f"{cluster_rate / args.workers:.4g} per worker")
    print(f"  1000-variant UDDS sweep ({full_steps} steps each), extrapolated: {sweep_s:,.0f} s "
          f"({sweep_s / 3600:.2f} h); target 60 s: ratio {TARGET_SWEEP_S / sweep_s:.5f} "
          f"({sweep_s / TARGET_SWEEP_S:.0f}x too slow)")
    return result


if __name__ == "__main__":
    main()
