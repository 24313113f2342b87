"""``eco-sim sweep FILE``: a parameter grid from YAML, run as a batch, written as CSV and a figure.

::

    eco-sim sweep config/sweeps/gearset_udds_hwfet.yaml [-o OUT/] [--workers N]
                  [--scheduler tcp://HOST:8786] [--serial] [--duration S] [--quiet]
                  [--engine python|numba]

The file (schema :class:`SweepSpec`, validated on load: a bad key, path or value names the file,
the field, the value and what was expected) gives the cases (``cycles`` followed by the cycle
follower with ``scenario``'s vehicle, road and step, or a list of ``scenarios``), fixed ``set``
overrides and the ``grid``; every combination of the grid's values runs for each case
(:func:`eco_sim.batch.grid_variants`). Writes to OUT/ (default ``sweeps/<file stem>``):
``results.csv`` (one row per variant, floats as ``repr``; the same bytes whatever the number of
workers) and ``fuel.png`` (fuel per distance against the grid's first key, a line per value of
the second, a panel per case). Runs on a Dask ``LocalCluster`` of ``--workers`` processes on
127.0.0.1 (default: one per core) or on ``--scheduler``; ``--serial`` runs in this process.
``--engine numba`` runs each variant in the compiled kernel (:mod:`eco_sim.fast`, the cycle
follower included): the same CSV, bit for bit, in a fraction of the time. Progress: a bar on a terminal, a line per finished variant elsewhere (a log), none with ``--quiet``.
Exit status 0 when every variant ran, 1 when some failed (their ``error`` column says why), 2 on a
usage or configuration error; Ctrl-C and SIGTERM stop the cluster and exit 0.
"""

from __future__ import annotations

import csv
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from eco_sim.batch import FOLLOWER_PREFIX, GEAR_RATIO_SCALE, RESULT_COLUMNS, Variant, grid_variants
from eco_sim.config.loader import InvalidField, load
from eco_sim.errors import ConfigError
from eco_sim.executor import stop_signal

GridValue = Any


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: the cases, the fixed overrides and the grid (see the module docstring)."""

    grid: dict[str, list[GridValue]] = field(metadata={
        "doc": "dotted parameter path -> the values it takes: a scenario path "
               "(vehicle.body.mass_kg, step_s), follower.<key> (a cycle-follower parameter, "
               "follower.up_rpm) or gear_ratio_scale (every overall gear ratio times this)"})
    name: str = field(default="", metadata={"doc": "short title (the figure's)"})
    description: str = field(default="", metadata={"doc": "what the sweep shows"})
    scenario: Optional[Path] = field(default=None, metadata={
        "doc": "base scenario of the cycles (vehicle, road, initial state, step)"})
    cycles: tuple[Path, ...] = field(default=(), metadata={
        "doc": "drive-cycle traces (config/cycles/*.csv), each followed by the cycle follower"})
    scenarios: tuple[Path, ...] = field(default=(), metadata={
        "doc": "scenario files run with their own drivers (instead of cycles)"})
    follower: Optional[Path] = field(default=None, metadata={
        "doc": "cycle-follower file (default config/drivers/cycle_follower.yaml)"})
    set: dict[str, Any] = field(default_factory=dict, metadata={
        "doc": "dotted path -> value applied to every variant before the grid's"})
    duration_s: Optional[float] = field(default=None, metadata={
        "unit": "s", "min": 0.0, "min_exclusive": True,
        "doc": "run only the first seconds of each case (null = all of it)"})

    def __post_init__(self):
        if bool(self.cycles) == bool(self.scenarios):
            raise InvalidField("cycles", list(map(str, self.cycles)),
                               "either a list of cycles (with a scenario) or a list of scenarios")
        if self.cycles and self.scenario is None:
            raise InvalidField("scenario", None, "the base scenario whose vehicle follows the cycles")
        if not self.grid:
            raise InvalidField("grid", {}, "at least one parameter path with a list of values")
        for key, values in self.grid.items():
            if not values:
                raise InvalidField(f"grid.{key}", values, "a non-empty list of values")


def _check_paths(spec: SweepSpec, file: str) -> None:
    """Every grid and set value applied alone to each case's scenario (and follower) must load."""
    from eco_sim.config.scenario import load_scenario
    from eco_sim.batch import load_variant_scenario
    bases = [spec.scenario] if spec.cycles else list(spec.scenarios)
    fixed = {k: v for k, v in spec.set.items()}
    items = [(f"set.{k}", k, v) for k, v in fixed.items()]
    items += [(f"grid.{k}[{i}]", k, v) for k, vs in spec.grid.items() for i, v in enumerate(vs)]
    for fld, key, value in items:
        if key.startswith(FOLLOWER_PREFIX) and not spec.cycles:
            raise ConfigError(file, fld, key, "a scenario parameter path: follower.* needs cycles")
        for base in bases:
            try:
                if key == GEAR_RATIO_SCALE:
                    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                        raise ConfigError(file, fld, value, "a gear-ratio scale > 0")
                    v = grid_variants([base], {key: [value]})[0]
                    load_variant_scenario(v)
                elif key.startswith(FOLLOWER_PREFIX):
                    from eco_driver.cycle_follower import load_gains
                    load_gains(_follower_file(spec), [f"{key[len(FOLLOWER_PREFIX):]}={value!r}"])
                else:
                    load_scenario(base, [f"{key}={value!r}" if not isinstance(value, str)
                                         else f"{key}={value}"])
            except ConfigError as e:
                if e.file == file:
                    raise
                raise ConfigError(file, fld, value, f"a value {base.name} accepts: {e}") from None


def _follower_file(spec: SweepSpec) -> Path:
    if spec.follower is not None:
        return spec.follower
    from eco_sim.executor.run_config import repo_root
    return repo_root() / "config" / "drivers" / "cycle_follower.yaml"


def load_sweep(path: str | Path) -> SweepSpec:
    """Load and validate a sweep file (every value checked against the scenario it sets)."""
    spec = load(SweepSpec, path)
    _check_paths(spec, str(path))
    return spec


def sweep_variants(spec: SweepSpec, duration_s: float | None = None) -> list[Variant]:
    return grid_variants(spec.scenarios, spec.grid, cycles=spec.cycles, base_scenario=spec.scenario,
                         fixed=spec.set, follower=_follower_file(spec) if spec.cycles else None,
                         duration_s=duration_s if duration_s is not None else spec.duration_s)


def csv_columns(spec: SweepSpec) -> tuple[str, ...]:
    return ("variant", "case", *spec.grid) + RESULT_COLUMNS


def csv_cell(v) -> str:
    """A table cell: floats exactly (``repr``), a non-finite float or None empty."""
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    if v is None:
        return ""
    return str(v)


def write_table_csv(path: Path, columns, rows) -> None:
    """``rows`` (sequences of values in ``columns``' order) under a header of ``columns``."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in rows:
            w.writerow([csv_cell(v) for v in row])


def write_csv(spec: SweepSpec, rows: list[dict], path: Path) -> None:
    cols = csv_columns(spec)
    write_table_csv(path, cols, ([i if c == "variant" else r.get(c) for c in cols]
                                 for i, r in enumerate(rows)))


def _label(key: str) -> str:
    return {GEAR_RATIO_SCALE: "gear-ratio scale [-]"}.get(key, key)


def plot(spec: SweepSpec, rows: list[dict], png: Path) -> None:
    """Fuel per distance against the first grid key, a line per value of the second, per case."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = list(spec.grid)
    x_key = keys[0]
    s_key = keys[1] if len(keys) > 1 else None
    cases = list(dict.fromkeys(r["case"] for r in rows))
    fig, axes = plt.subplots(1, len(cases), figsize=(5.5 * len(cases), 4.2), squeeze=False,
                             sharey=False)
    numeric_x = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in spec.grid[x_key])
    for ax, case in zip(axes[0], cases):
        mine = [r for r in rows if r["case"] == case]
        series = list(dict.fromkeys(r.get(s_key) for r in mine)) if s_key else [None]
        for s in series:
            pts = [(r[x_key], r["l_per_100km"]) for r in mine if s_key is None or r.get(s_key) == s]
            # other grid keys (a third and more) give several points at one x: their mean
            by_x: dict = {}
            for x, y in pts:
                if isinstance(y, float) and math.isfinite(y):
                    by_x.setdefault(x if numeric_x else str(x), []).append(y)
            xs = list(by_x)
            ys = [sum(v) / len(v) for v in by_x.values()]
            ax.plot(xs, ys, marker="o", label=f"{s_key} = {s}" if s_key else None)
        ax.set_title(case)
        ax.set_xlabel(_label(x_key))
        ax.set_ylabel("fuel [L/100 km]")
        ax.grid(True, alpha=0.3)
        if s_key:
            ax.legend(fontsize=8)
    fig.suptitle(spec.name or "sweep")
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)


def _progress(total: int, terminal: bool, quiet: bool):
    """A progress bar on a terminal; elsewhere (a log) a line per finished variant; or nothing."""
    if quiet:
        return None, None
    if not terminal:
        def line(done, n, row):
            params = ", ".join(f"{k}={v}" for k, v in row.items()
                               if k not in RESULT_COLUMNS and k not in ("case", "wall_s"))
            what = (f"{row['l_per_100km']:.3f} L/100 km" if not row["error"]
                    else f"FAILED: {row['error']}")
            print(f"eco-sim sweep: [{done}/{n}] {row['case']} {params} ({row['wall_s']:.1f} s): "
                  f"{what}", flush=True)
        return None, line
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
    bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                   transient=True)
    task = bar.add_task("sweep", total=total)
    return bar, (lambda done, n, row: bar.update(task, completed=done))


def main(argv=None) -> int:
    import argparse
    p = argparse.ArgumentParser(prog="eco-sim sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("file", help="sweep file (config/sweeps/*.yaml)")
    p.add_argument("-o", "--output", type=Path, help="folder for results.csv and fuel.png")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="worker processes of the embedded cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="tcp://HOST:8786", help="a running Dask scheduler instead")
    p.add_argument("--serial", action="store_true", help="run in this process, no cluster")
    p.add_argument("--duration", type=float, metavar="S", help="first S seconds of each case only")
    p.add_argument("--quiet", action="store_true",
                   help="no progress (bar on a terminal, else a line per variant)")
    p.add_argument("--engine", choices=("python", "numba"), default="python",
                   help="python: the reference step; numba: the compiled kernel (the same CSV)")
    args = p.parse_args(argv)
    if args.workers < 1:
        print(f"eco-sim sweep: --workers {args.workers}: expected at least 1", file=sys.stderr)
        return 2
    if args.duration is not None and not args.duration > 0:
        print(f"eco-sim sweep: --duration {args.duration}: expected a time > 0 s", file=sys.stderr)
        return 2
    try:
        spec = load_sweep(args.file)
    except (ConfigError, FileNotFoundError, IsADirectoryError) as e:
        print(f"eco-sim sweep: error: {e}", file=sys.stderr)
        return 2
    from eco_sim.batch import run_batch
    variants = sweep_variants(spec, args.duration)
    out = args.output or Path("sweeps") / Path(args.file).stem
    out.mkdir(parents=True, exist_ok=True)
    where = ("this process" if args.serial else args.scheduler
             or f"a local cluster of {args.workers} worker(s) on 127.0.0.1")
    print(f"eco-sim sweep: {len(variants)} variant(s) of '{spec.name or args.file}' on {where}, "
          f"engine {args.engine}", flush=True)
    bar, progress = _progress(len(variants), sys.stderr.isatty(), args.quiet)
    t0 = time.perf_counter()
    try:
        kw = dict(workers=None if args.serial else args.workers,
                  scheduler=None if args.serial else args.scheduler, progress=progress,
                  engine=args.engine)
        with stop_signal.handled():     # Ctrl-C and SIGTERM: the cluster stopped, nothing written
            if bar is not None:
                with bar:
                    rows = run_batch(variants, **kw)
            else:
                rows = run_batch(variants, **kw)
    except KeyboardInterrupt:
        print("eco-sim sweep: interrupted; the cluster stopped, nothing written", file=sys.stderr)
        return 0
    wall = time.perf_counter() - t0
    write_csv(spec, rows, out / "results.csv")
    plot(spec, rows, out / "fuel.png")
    failed = [(i, r) for i, r in enumerate(rows) if r["error"]]
    steps = sum(r["steps"] for r in rows)
    print(f"eco-sim sweep: {len(rows)} variant(s), {steps} vehicle-steps in {wall:.1f} s "
          f"({steps / wall:.3g} vehicle-steps/s); {len(failed)} failed")
    for i, r in failed[:10]:
        print(f"  variant {i} ({r['case']}): {r['error']}", file=sys.stderr)
    print(f"eco-sim sweep: {out / 'results.csv'}, {out / 'fuel.png'}")
    return 1 if failed else 0
