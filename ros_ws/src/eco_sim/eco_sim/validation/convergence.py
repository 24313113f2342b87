"""Step-size convergence: the same drives at several steps against a much finer reference step.

For each case of ``convergence.yaml`` (a scenario cut to ``duration_s``) and each step h, the run
is sampled on a common grid (every ``sample_s``) and compared with the reference run: the error of
a quantity is its largest absolute difference on the grid. The order of convergence between two
steps is log(e(h2)/e(h1))/log(h2/h1).

Why first order: blocks exchange signals held over a step (zero-order hold, §6.4), so a block
integrated with RK4 sees its inputs frozen for h; the coupled scheme is then O(h), whatever the
order of RK4 inside each block. Events (clutch lock, stops) are located within the step, but pedal
and gear inputs and the shift rule act on the step grid.

Runs are independent, so they are spread over processes (one per core, at most ``workers``);
each run is deterministic, so the result does not depend on how they were spread.
"""

from __future__ import annotations

import dataclasses
import math
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from eco_sim.config.scenario import load_scenario, seconds_to_ns
from eco_sim.errors import SimulationError
from eco_sim.scenario.runner import run_scenario
from eco_sim.validation.paths import validation_file
from eco_sim.validation.result import Check, ValidationResult
from eco_sim.validation.schemas import QUANTITIES, load_validation_file

RATIO = 4.0
"""Step ratio over which the error must fall (see :func:`step_convergence`)."""

UNITS = {"speed_m_s": "m/s", "position_m": "m", "engine_speed_rad_s": "rad/s", "fuel_used_kg": "kg"}


def run_sampled(scenario_path: str, duration_s: float, step_s: float, sample_s: float) -> dict:
    """Run a scenario cut to ``duration_s`` at ``step_s``; the QUANTITIES every ``sample_s``.

    Returns ``{"t_s": [...], quantity: [...], ...}``, or ``{"error": text}`` if the run failed
    (an unstable step raises SimulationError on a non-finite state).
    """
    scenario = load_scenario(scenario_path)
    decimation = seconds_to_ns(sample_s) // seconds_to_ns(step_s)
    scenario = dataclasses.replace(scenario, duration_s=duration_s, step_s=step_s,
                                   output_decimation=decimation)
    try:
        result = run_scenario(scenario)
    except SimulationError as e:
        return {"error": str(e)}
    out = {"t_s": result.times_s}
    for name, signal in QUANTITIES.items():
        out[name] = result.column(signal)
    return out


def _job(args):
    return args[:2], run_sampled(*args[2:])


def errors_against(reference: dict, run: dict) -> dict:
    """Largest |run − reference| per quantity on the common grid (inf if the run failed)."""
    if "error" in run or len(run["t_s"]) != len(reference["t_s"]):
        return {q: math.inf for q in QUANTITIES}
    out = {}
    for q in QUANTITIES:
        diffs = [abs(a - b) for a, b in zip(run[q], reference[q])]
        out[q] = max(diffs) if all(math.isfinite(d) for d in diffs) else math.inf
    return out


def step_convergence(study=None, workers: int | None = None) -> ValidationResult:
    """The step-size study of ``convergence.yaml``.

    Checks, per case and quantity:

    * **converges**: the error falls when the step falls by a factor of 4 or more, over every such
      pair of steps that both ran (value: the number of pairs where it did not; limit 0). Not
      every halving: the shift rule decides on the step grid, and the launch from rest passes the
      stiff standstill region (clutch lock and wheel reversals), so the instants of those events
      carry an O(h) offset of irregular size and neighbouring steps can swap places. A step that failed to run
      counts as an infinite error, so an unstable step is visible in the table and does not
      fail the check by itself; the default step must run.
    * **bounded at the default step**: the error at ``default_step_s`` is within ``bounds``
      (the resolution of what a student reads off the dashboard and the fuel display: 0.25 m/s
      ≈ 1 km/h, 1 m, 10 rad/s ≈ 100 rev/min, 0.5 g of fuel).

    ``meta["largest_step_within_bounds_s"]`` is the largest step whose errors meet every bound in
    every case: the step the study supports for speed.
    """
    study = load_validation_file(validation_file("convergence.yaml")) if study is None else study
    base_dir = Path(validation_file("convergence.yaml")).parent
    steps = list(study.steps_s)
    jobs = []
    for label, case in study.cases.items():
        path = case.scenario if case.scenario.is_absolute() else base_dir / case.scenario.name
        path = case.scenario if Path(case.scenario).exists() else path
        for h in [study.reference_step_s] + steps:
            jobs.append((label, h, str(path), case.duration_s, h, study.sample_s))
    jobs.sort(key=lambda j: j[3] / j[4], reverse=True)   # longest runs first
    n = workers if workers is not None else min(len(jobs), os.cpu_count() or 1)
    if n > 1:
        with ProcessPoolExecutor(max_workers=n) as pool:
            done = dict(pool.map(_job, jobs))
    else:
        done = dict(map(_job, jobs))
    res = ValidationResult("step_convergence", "Step-size convergence", "-")
    table = {}
    for label in study.cases:
        ref = done[(label, study.reference_step_s)]
        if "error" in ref:
            raise SimulationError(f"convergence reference run of {label!r} failed: {ref['error']}")
        table[label] = {h: errors_against(ref, done[(label, h)]) for h in steps}
        for q in QUANTITIES:
            errs = [table[label][h][q] for h in steps]
            ran = [(h, e) for h, e in zip(steps, errs) if math.isfinite(e)]
            not_falling = sum(1 for i, (h1, e1) in enumerate(ran) for h2, e2 in ran[i + 1:]
                              if h2 >= RATIO * h1 and not e1 < e2)
            res.add(Check.at_most(f"{label}: {q} error falls with a {RATIO:g}x smaller step "
                                  "(pairs that do not)", not_falling, 0))
            if q in study.bounds:
                res.add(Check.at_most(f"{label}: {q} error at h = {study.default_step_s * 1e3:g} ms",
                                      table[label][study.default_step_s][q], study.bounds[q], UNITS[q]))
    res.series = {"table": table, "steps_s": steps,
                  "failed": {f"{label} h={h}": done[(label, h)]["error"]
                             for label in study.cases for h in steps if "error" in done[(label, h)]}}
    within = [h for h in steps if all(table[label][h][q] <= b for label in study.cases
                                      for q, b in study.bounds.items())]
    res.meta = {"reference_step_s": study.reference_step_s, "default_step_s": study.default_step_s,
                "bounds": dict(study.bounds),
                "largest_step_within_bounds_s": max(within) if within else None,
                "order": {label: {q: observed_order(steps, [table[label][h][q] for h in steps])
                                  for q in QUANTITIES} for label in study.cases}}
    return res


def observed_order(steps, errors) -> float:
    """Least-squares slope of log(error) on log(step) over the steps that ran with error > 0."""
    pts = [(math.log(h), math.log(e)) for h, e in zip(steps, errors) if math.isfinite(e) and e > 0]
    if len(pts) < 2:
        return math.nan
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)
