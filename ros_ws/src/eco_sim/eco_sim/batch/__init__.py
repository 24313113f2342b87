"""Batch runs: many variants of a scenario in one call, a table of results back.

A :class:`Variant` is one run: a scenario file with ``--set``-style overrides (dotted paths, e.g.
``vehicle.body.mass_kg``), and optionally a drive-cycle trace that the cycle follower drives
(:func:`eco_driver.headless.follow_cycle`, with the follower's own overrides such as ``up_rpm``).
Without a cycle the scenario's own driver runs it (:func:`eco_sim.scenario.runner.run_scenario`).
:func:`grid_variants` makes the variants of a parameter grid (every combination of the values,
for each scenario or cycle); :func:`run_batch` runs them and returns one row per variant, in the
variants' order:

=================  ===============================================================================
``fuel_l``         fuel used [L] (``fuel.fuel_used_l`` at the end)
``distance_m``     distance driven [m] (``body.position_m``, end minus start)
``time_s``         simulated time [s]
``l_per_100km``    fuel per distance [L/100 km]
``trace_rms_m_s``  RMS of the speed error against the cycle [m/s] (cycle runs; NaN otherwise)
``trace_max_m_s``  largest speed error [m/s] (cycle runs; NaN otherwise)
``steps``          vehicle steps simulated
``error``          why the variant did not run ('' when it ran)
=================  ===============================================================================

Each variant runs alone (on the reference Python path, or with ``engine="numba"`` in the compiled
kernel of :mod:`eco_sim.fast`, follower included: the same numbers), so a row depends only on its
variant: the table
is the same, bit for bit, whether it ran in this process (``workers=None``) or on a Dask cluster of
any size (:mod:`eco_sim.batch.cluster`, the cluster ``eco-grade`` uses). ``eco-sim sweep FILE``
(:mod:`eco_sim.batch.sweep`) drives it from a YAML grid and writes CSV and a figure.
"""

from __future__ import annotations

import itertools
import math
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from eco_sim.errors import EcoSimError
from eco_sim.executor import stop_signal

__all__ = ["Variant", "RESULT_COLUMNS", "FOLLOWER_PREFIX", "GEAR_RATIO_SCALE", "grid_variants",
           "run_variant", "run_batch"]

RESULT_COLUMNS = ("fuel_l", "distance_m", "time_s", "l_per_100km", "trace_rms_m_s",
                  "trace_max_m_s", "steps", "error")
FOLLOWER_PREFIX = "follower."
"""Grid keys starting with this set a cycle-follower parameter (``follower.up_rpm``)."""
GEAR_RATIO_SCALE = "gear_ratio_scale"
"""Grid key that multiplies every overall gear ratio of the scenario's vehicle (a gear-set scale)."""


@dataclass(frozen=True)
class Variant:
    """One run. ``params`` are the grid values that define it (the table's parameter columns)."""

    scenario: str
    overrides: tuple[str, ...] = ()
    cycle: str | None = None
    follower: str | None = None
    follower_overrides: tuple[str, ...] = ()
    gear_ratio_scale: float = 1.0
    duration_s: float | None = None
    case: str = ""
    params: tuple[tuple[str, Any], ...] = field(default=())


def _override_text(key: str, value: Any) -> str:
    return f"{key}={value!r}" if not isinstance(value, str) else f"{key}={value}"


def grid_variants(scenarios: Sequence[str | Path] = (), grid: Mapping[str, Sequence[Any]] | None = None,
                  *, cycles: Sequence[str | Path] = (), base_scenario: str | Path | None = None,
                  fixed: Mapping[str, Any] | None = None, follower: str | Path | None = None,
                  duration_s: float | None = None) -> list[Variant]:
    """Every combination of ``grid`` values, for each case.

    The cases are the ``cycles`` (each followed with ``base_scenario``'s vehicle, road and step, by
    the cycle follower configured by ``follower``, default ``config/drivers/cycle_follower.yaml``) or
    else the ``scenarios``. ``fixed`` overrides apply to every variant, before the grid's.
    ``duration_s`` caps every run (the first seconds of each cycle or scenario). The order is
    case-major, then the grid keys in their order, the last varying fastest.
    """
    grid = dict(grid or {})
    fixed = dict(fixed or {})
    keys = list(grid)
    combos = list(itertools.product(*(list(grid[k]) for k in keys)))
    cases: list[tuple[str, str | None, str]] = []
    if cycles:
        if base_scenario is None:
            raise ValueError("grid_variants: cycles need a base_scenario (vehicle, road, step)")
        for c in cycles:
            cases.append((str(base_scenario), str(c), Path(c).stem))
        if follower is None:
            from eco_sim.executor.run_config import repo_root
            follower = repo_root() / "config" / "drivers" / "cycle_follower.yaml"
    else:
        for s in scenarios:
            cases.append((str(s), None, Path(s).stem))
    variants = []
    for scenario, cycle, case in cases:
        for combo in combos:
            values = dict(zip(keys, combo))
            overrides, follower_overrides, scale = [], [], 1.0
            for k, v in list(fixed.items()) + list(values.items()):
                if k == GEAR_RATIO_SCALE:
                    scale = float(v)
                elif k.startswith(FOLLOWER_PREFIX):
                    follower_overrides.append(_override_text(k[len(FOLLOWER_PREFIX):], v))
                else:
                    overrides.append(_override_text(k, v))
            variants.append(Variant(scenario, tuple(overrides), cycle,
                                    str(follower) if cycle is not None else None,
                                    tuple(follower_overrides), scale, duration_s, case,
                                    tuple(values.items())))
    return variants


def _truncated(cycle, duration_s: float):
    """The first ``duration_s`` of a drive cycle (linear between its samples, as it is read)."""
    from eco_driver.cycle_follower import DriveCycle
    if duration_s >= cycle.times_s[-1]:
        return cycle
    times, speeds = [], []
    for t, v in zip(cycle.times_s, cycle.speeds_m_s):
        if t >= duration_s:
            break
        times.append(t)
        speeds.append(v)
    times.append(duration_s)
    speeds.append(cycle.speed_at(duration_s))
    return DriveCycle(times, speeds, cycle.name)


def load_variant_scenario(v: Variant):
    """The variant's scenario, validated (its overrides last; the gear-set scale applied)."""
    from eco_sim.config.scenario import load_scenario
    overrides = list(v.overrides)
    if v.gear_ratio_scale != 1.0:
        base = load_scenario(v.scenario, overrides)
        ratios = [r * v.gear_ratio_scale for r in base.vehicle.gearbox.gear_ratios]
        overrides.append(f"vehicle.gearbox.gear_ratios={ratios!r}")
    return overrides, load_scenario(v.scenario, overrides)


def run_variant(v: Variant, engine: str = "python") -> dict:
    """Run one variant: its row (``RESULT_COLUMNS``, ``wall_s``, ``engine``). ``engine``:
    ``"python"``, the reference path, or ``"numba"``, the compiled kernel (:mod:`eco_sim.fast`;
    a cycle variant runs follower and vehicle in one kernel call): the same row, bit for bit."""
    from eco_sim.fuel_economy import l_per_100km
    t0 = time.perf_counter()
    row: dict[str, Any] = {"case": v.case, **dict(v.params)}
    nan = math.nan
    try:
        overrides, scenario = load_variant_scenario(v)
        if v.cycle is not None:
            from eco_driver.cycle_follower import DriveCycle, load_gains
            from eco_driver.headless import follow_cycle
            from eco_sim.config.scenario import load_scenario
            cycle = DriveCycle.from_csv(v.cycle)
            if v.duration_s is not None:
                cycle = _truncated(cycle, v.duration_s)
            # the scenario lasts as long as the cycle (as eco_driver.headless.cycle_scenario does)
            scenario = load_scenario(v.scenario, [f"duration_s={cycle.duration_s!r}", *overrides])
            gains = load_gains(v.follower, v.follower_overrides)
            if engine == "numba":
                from eco_sim.fast.batch import follow_cycle_compiled
                c = follow_cycle_compiled(scenario, cycle, gains)
                fuel, distance = c.fuel_l, c.distance_m - scenario.initial.position_m
                rms, worst, steps = c.trace_rms_m_s, c.trace_max_m_s, c.steps
            else:
                r = follow_cycle(scenario, cycle, gains)
                fuel, distance = r.fuel_l, r.distance_m - scenario.initial.position_m
                rms, worst = r.trace_error.rms_m_s, r.trace_error.max_abs_m_s
                steps = round(r.duration_s * 1e9) // scenario.step_ns
            sim_s = steps * scenario.step_ns / 1e9
        else:
            from eco_sim.config.scenario import load_scenario
            from eco_sim.scenario.runner import build_simulation
            if v.duration_s is not None and v.duration_s < scenario.duration_s:
                scenario = load_scenario(v.scenario, [*overrides, f"duration_s={v.duration_s!r}"])
            sim, ctx = build_simulation(scenario, engine=engine)
            x0 = ctx.get("body.position_m")
            sim.advance(ctx, scenario.step_count)
            fuel = ctx.get("fuel.fuel_used_l")
            distance = ctx.get("body.position_m") - x0
            sim_s = ctx.time_ns / 1e9
            rms = worst = nan
            steps = scenario.step_count
        row.update(fuel_l=fuel, distance_m=distance, time_s=sim_s,
                   l_per_100km=l_per_100km(fuel, distance) if distance > 0 else nan,
                   trace_rms_m_s=rms, trace_max_m_s=worst, steps=steps, error="")
    except (EcoSimError, ValueError, OSError) as e:   # one bad variant must not stop the batch
        row.update({c: nan for c in RESULT_COLUMNS[:-2]}, steps=0, error=f"{type(e).__name__}: {e}")
    row["wall_s"] = time.perf_counter() - t0
    row["engine"] = engine
    return row


def run_batch(variants: Iterable[Variant], *, workers: int | None = None,
              scheduler: str | None = None, client=None,
              progress: Callable[[int, int, dict], None] | None = None,
              engine: str = "python") -> list[dict]:
    """Run ``variants``; their rows in the same order.

    ``workers=None``, no ``scheduler`` and no ``client``: one after the other in this process.
    Otherwise as Dask tasks on a ``LocalCluster`` of ``workers`` processes on 127.0.0.1, on the
    running cluster at ``scheduler`` (``tcp://HOST:8786``), or through an open Dask ``client``
    (left open: several batches on one cluster). ``progress(done, total, row)`` is called as each
    variant finishes. ``engine``: :func:`run_variant`'s (``"numba"``: the compiled kernel, the
    same table).
    """
    if engine not in ("python", "numba"):
        raise ValueError(f"engine must be 'python' or 'numba', got {engine!r}")
    variants = list(variants)
    n = len(variants)
    rows: list[dict | None] = [None] * n
    if workers is None and scheduler is None and client is None:
        for i, v in enumerate(variants):
            stop_signal.raise_if_requested()    # Ctrl-C or SIGTERM in eco-sim sweep --serial
            rows[i] = run_variant(v, engine)
            if progress is not None:
                progress(i + 1, n, rows[i])
        return rows
    from eco_sim.batch.cluster import completed, start_client
    own = client is None
    cluster = None
    if own:
        client, cluster = start_client(workers or 1, scheduler)
    try:
        batch = uuid.uuid4().hex[:8]       # keys of their own on a shared scheduler
        futures = [client.submit(run_variant, v, engine, key=f"variant-{batch}-{i}", pure=False)
                   for i, v in enumerate(variants)]
        index = {f.key: i for i, f in enumerate(futures)}
        for done, fut in enumerate(completed(futures), 1):
            i = index[fut.key]
            rows[i] = fut.result()
            fut.release()
            if progress is not None:
                progress(done, n, rows[i])
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
    return rows
