"""Vehicle presets over the regulatory drive cycles: L/100 km, mpg and trace error per preset.

``eco-sim cycles [--out FILE.md]`` drives every preset of ``config/vehicles/`` named in
:data:`PRESETS` over UDDS, HWFET, US06 and WLTC class 3b with the headless cycle follower
(``eco_driver.headless.follow_cycle``, its gains from ``config/drivers/cycle_follower.yaml``) at the
default step, on the flat road, and prints the Markdown table the README shows. The presets'
tests (``tests/validation/test_presets.py``) check the realistic preset's figures against the
published ranges.

The follower lives in ``eco_driver`` (a driver, not physics); it is imported when the command runs.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from eco_sim.fuel_economy import mpg_us_from_l_per_100km
from eco_sim.validation.paths import config_dir

PRESETS = ("report", "hatchback")
"""Vehicle presets (``config/vehicles/<name>.yaml``) of the table."""
CYCLES = (("udds", "UDDS"), ("hwfet", "HWFET"), ("us06", "US06"), ("wltc_class3b", "WLTC 3b"))
"""Drive cycles (``config/cycles/<file>.csv``) and their names."""
STEP_S = 0.005
"""The default step (config/scenarios/validation/convergence.yaml)."""


def preset_path(name: str) -> Path:
    """``config/vehicles/<name>.yaml``; an unknown name is a ValueError listing the presets."""
    path = config_dir() / "vehicles" / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in (config_dir() / "vehicles").glob("*.yaml"))
        raise ValueError(f"unknown vehicle preset {name!r}: expected one of {', '.join(known)}")
    return path


@dataclass(frozen=True)
class CycleResult:
    preset: str
    cycle: str
    l_per_100km: float
    trace_rms_m_s: float
    trace_max_m_s: float
    distance_ratio: float

    @property
    def mpg(self) -> float:
        return mpg_us_from_l_per_100km(self.l_per_100km)


def drive(preset: str, cycle_file: str, step_s: float = STEP_S) -> CycleResult:
    """``preset`` over ``config/cycles/<cycle_file>.csv`` with the headless cycle follower."""
    from eco_driver.cycle_follower import DriveCycle, load_gains
    from eco_driver.headless import cycle_scenario, follow_cycle

    cfg = config_dir()
    cycle = DriveCycle.from_csv(cfg / "cycles" / f"{cycle_file}.csv")
    scenario = cycle_scenario(cfg / "scenarios" / "udds_drive.yaml", cycle, step_s=step_s,
                              overrides=[f"vehicle={preset_path(preset)}",
                                         "initial.engine_speed_rad_s=null"])
    r = follow_cycle(scenario, cycle, load_gains(cfg / "drivers" / "cycle_follower.yaml"))
    return CycleResult(preset, cycle_file, r.l_per_100km, r.trace_error.rms_m_s,
                       r.trace_error.max_abs_m_s, r.distance_m / cycle.distance_m())


def table(results: Sequence[CycleResult]) -> str:
    """The Markdown table: one row per preset and cycle."""
    names = dict(CYCLES)
    lines = ["| preset | cycle | L/100 km | mpg (US) | trace error RMS / max (m/s) |",
             "|---|---|---:|---:|---:|"]
    for r in results:
        lines.append(f"| `{r.preset}` | {names.get(r.cycle, r.cycle)} | {r.l_per_100km:.2f} | "
                     f"{r.mpg:.1f} | {r.trace_rms_m_s:.2f} / {r.trace_max_m_s:.2f} |")
    return "\n".join(lines) + "\n"


def cli_main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="eco-sim cycles",
                                     description="Drive every preset over UDDS, HWFET, US06, WLTC 3b.")
    parser.add_argument("--out", help="also write the table to this Markdown file")
    args = parser.parse_args(argv)
    results = []
    for preset in PRESETS:
        for cycle_file, name in CYCLES:
            r = drive(preset, cycle_file)
            print(f"cycles: {preset:10s} {name:8s} {r.l_per_100km:6.2f} L/100 km", flush=True)
            if not math.isfinite(r.l_per_100km):
                return 1
            results.append(r)
    text = table(results)
    print(text, end="")
    if args.out:
        Path(args.out).write_text(text)
    return 0
