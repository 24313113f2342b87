"""``eco-sim``: the command line of Eco Sim.

Sub-commands::

    eco-sim run SCENARIO.yaml [--csv OUT.csv] [--set key=value ...] [--tyre steady|transient]
                [--engine python|numba]
    eco-sim validate --out DIR        # every §8 validation test, PNG figures and summary.md
    eco-sim lessons --out DIR [--vehicle PRESET]   # eco-driving lessons: lessons.md + PNG each
    eco-sim cycles [--out FILE.md]    # every preset over UDDS, HWFET, US06, WLTC 3b (README table)
    eco-sim engine-map MODEL.yaml --out MAP.json   # brake-torque map of an engine model
    eco-sim sim --config ... [...]    # the ROS 2 simulator (all components in one process)
    eco-sim new-controller NAME [--dir DIR]   # a lockstep controller package to start from
    eco-sim sweep SWEEP.yaml [...]    # a parameter grid as a batch on Dask: CSV + figure

``run`` is headless (no ROS): it loads the scenario (a bad file is an error naming file, field,
value and what was expected), runs it, optionally writes every signal per output step to CSV, and
prints a summary. ``--set`` overrides any scenario or vehicle parameter by dotted path, e.g.
``--set vehicle.body.mass_kg=1200 --set step_s=0.002``.
"""

from __future__ import annotations

import argparse
import sys
import time

from eco_sim.errors import EcoSimError
from eco_sim.executor import stop_signal
from eco_sim.fuel_economy import l_per_100km, mpg_us


def _progress_bar(total_steps: int, enabled: bool):
    """A rich progress bar on a terminal; None elsewhere (CI logs stay clean)."""
    if not enabled:
        return None, None
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("simulating"), BarColumn(), TextColumn("{task.percentage:>3.0f} %"),
                   TimeRemainingColumn(), transient=True)
    task = bar.add_task("run", total=total_steps)
    return bar, (lambda done, total: bar.update(task, completed=done))


def _say_road_end(scenario, result) -> None:
    """One line when the car drove past the road's last vertex (the road goes on straight)."""
    from eco_sim.models.road import Road
    road = Road.from_params(scenario.road)
    positions = result.column("body.position_m")
    first = next((i for i, x in enumerate(positions) if road.beyond_end_m(x) > 0.0), None)
    if first is not None:
        print(f"road end      the road is {road.length_m:.1f} m long: the car passed its end at "
              f"t = {result.times_s[first]:.3f} s and drove {road.beyond_end_m(max(positions)):.1f} m "
              f"beyond it, straight on along its last segment (see models/road.py)")


def cmd_run(args) -> int:
    from eco_sim.config.scenario import load_scenario
    from eco_sim.scenario.runner import run_scenario

    scenario = load_scenario(args.scenario, args.set or ())
    bar, progress = _progress_bar(scenario.step_count, sys.stderr.isatty() and not args.quiet)
    start = time.perf_counter()
    if bar is not None:
        with bar:
            result = run_scenario(scenario, tyre_model=args.tyre, progress=progress,
                                  engine=args.engine)
    else:
        result = run_scenario(scenario, tyre_model=args.tyre, engine=args.engine)
    wall_s = time.perf_counter() - start
    if args.csv:
        result.write_csv(args.csv)
    distance_m = result.final("body.position_m") - result.rows[0][
        result.signal_names.index("body.position_m")]
    fuel_l = result.final("fuel.fuel_used_l")
    sim_s = scenario.duration_ns * 1e-9
    print(f"scenario      {scenario.name or args.scenario}")
    print(f"simulated     {sim_s:.3f} s in {scenario.step_count} steps of "
          f"{scenario.step_ns * 1e-6:g} ms ({wall_s:.2f} s wall, {sim_s / wall_s:.0f}x real time)")
    print(f"engine        {result.engine}" + (" (compiled kernel, eco_sim.fast)"
                                               if result.engine == "numba" else " (reference)"))
    print(f"distance      {distance_m:.1f} m, final speed {result.final('body.speed_m_s') * 3.6:.1f} km/h")
    print(f"fuel          {fuel_l:.4f} L, {l_per_100km(fuel_l, distance_m):.2f} L/100 km, "
          f"{mpg_us(fuel_l, distance_m):.1f} mpg (US)")
    print(f"clutch events {len(result.events)}")
    _say_road_end(scenario, result)
    if args.csv:
        print(f"csv           {args.csv} ({len(result.rows)} rows x {len(result.signal_names) + 2} columns)")
    return 0


def cmd_validate(args) -> int:
    from eco_sim.validation import cli_main

    return cli_main(["--out", args.out])


def cmd_new_controller(args) -> int:
    from eco_sim.controller_template import main as new_controller_main

    return new_controller_main(args)


def cmd_engine_map(args) -> int:
    from eco_sim.models.engine_mep import load_model, map_json_text

    text = map_json_text(load_model(args.model))
    with open(args.out, "w") as f:
        f.write(text)
    print(f"engine map of {args.model} written to {args.out}")
    return 0


def cmd_lessons(args) -> int:
    from eco_sim.validation.lessons import cli_main

    return cli_main(["--out", args.out] + (["--vehicle", args.vehicle] if args.vehicle else []))


def cmd_cycles(args) -> int:
    from eco_sim.validation.cycles import cli_main

    return cli_main(["--out", args.out] if args.out else [])


def cmd_sim(args, rest) -> int:
    from eco_sim.executor.cli import sim_main

    return sim_main(rest)


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="eco-sim", description="Eco Sim vehicle simulator")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario headless (no ROS)")
    run.add_argument("scenario", help="scenario YAML file (config/scenarios/...)")
    run.add_argument("--csv", help="write every signal per output step to this CSV file")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="override a scenario or vehicle parameter (dotted path); repeatable")
    run.add_argument("--tyre", choices=("transient", "steady"),
                     help="tyre slip model (default: the vehicle's; steady = report eq 9)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--engine", choices=("python", "numba"), default="python",
                     help="python: the reference step; numba: the compiled kernel (eco_sim.fast, "
                          "the same numbers; falls back to python, saying why, when it cannot)")
    val = sub.add_parser("validate", help="run the report's §8 validation tests, write figures")
    val.add_argument("--out", required=True, help="output folder for PNG figures and summary.md")
    emap = sub.add_parser("engine-map", help="write the brake-torque map of an engine model (JSON)")
    emap.add_argument("model", help="engine model YAML (config/engines/models/...)")
    emap.add_argument("--out", required=True, help="map file to write (JSON)")
    les = sub.add_parser("lessons", help="run the eco-driving lessons, write a table and figures")
    les.add_argument("--out", required=True, help="output folder for lessons.md and one PNG per lesson")
    les.add_argument("--vehicle", help="vehicle preset (config/vehicles/<name>.yaml; default hatchback)")
    cyc = sub.add_parser("cycles", help="drive every preset over the drive cycles (README table)")
    cyc.add_argument("--out", help="also write the table to this Markdown file")
    sub.add_parser("sim", help="run the ROS 2 simulator (see eco-sim sim --help)", add_help=False)
    new = sub.add_parser("new-controller", help="write a lockstep controller package (ament_python)")
    new.add_argument("name", help="ROS package name (lower case, digits, _)")
    new.add_argument("--dir", help="folder to write NAME/ into (default: ./src if it exists, else .)")
    sub.add_parser("sweep", help="run a parameter grid as a batch (see eco-sim sweep --help)",
                   add_help=False)

    if argv and argv[0] == "sim":
        return cmd_sim(None, argv[1:])
    if argv and argv[0] == "sweep":
        from eco_sim.batch.sweep import main as sweep_main
        return sweep_main(argv[1:])
    args = parser.parse_args(argv)
    try:
        with stop_signal.sigterm_as_ctrl_c():
            return {"run": cmd_run, "validate": cmd_validate, "engine-map": cmd_engine_map,
                    "lessons": cmd_lessons, "cycles": cmd_cycles,
                    "new-controller": cmd_new_controller}[args.command](args)
    except KeyboardInterrupt:       # Ctrl-C or SIGTERM
        print(f"eco-sim {args.command}: interrupted", file=sys.stderr)
        return 0
    except EcoSimError as e:
        print(f"eco-sim: error: {e}", file=sys.stderr)
        return 2
    except (FileNotFoundError, IsADirectoryError) as e:
        print(f"eco-sim: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
