"""Batch runs in the compiled kernel: each row is the reference row of its variant, to the bit,
and the sweep's CSV is the same bytes serial, on Dask and on the Python path."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from eco_sim.batch import grid_variants, run_batch, run_variant
from eco_sim.batch.sweep import load_sweep, main as sweep_main, sweep_variants, write_csv

pytest.importorskip("numba")

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config"
HATCHBACK = CONFIG / "vehicles" / "hatchback.yaml"


def _table(rows):
    return [{k: repr(v) if isinstance(v, float) else v for k, v in r.items()
             if k not in ("wall_s", "engine")} for r in rows]


def test_compiled_rows_are_the_reference_rows():
    variants = grid_variants([CONFIG / "scenarios" / "pull_away_flat.yaml"],
                             {"vehicle.body.mass_kg": [1200.0, 1800.0]}, duration_s=20.0)
    variants += grid_variants(grid={"gear_ratio_scale": [0.9, 1.2], "follower.up_rpm": [2200.0]},
                              cycles=[CONFIG / "cycles" / "udds.csv", CONFIG / "cycles" / "hwfet.csv"],
                              base_scenario=CONFIG / "scenarios" / "udds_drive.yaml",
                              duration_s=120.0)
    variants += grid_variants(grid={"follower.up_rpm": [2500.0]}, cycles=[CONFIG / "cycles" / "udds.csv"],
                              base_scenario=CONFIG / "scenarios" / "udds_drive.yaml",
                              fixed={"vehicle": str(HATCHBACK), "initial.engine_speed_rad_s": "null"},
                              duration_s=120.0)
    ref = [run_variant(v) for v in variants]
    fast = [run_variant(v, "numba") for v in variants]
    assert all(r["error"] == "" and r["distance_m"] > 100.0 for r in ref), ref
    assert [r["engine"] for r in fast] == ["numba"] * len(variants)
    assert _table(fast) == _table(ref)


SWEEP = """
name: tiny
scenario: {config}/scenarios/udds_drive.yaml
cycles: [{config}/cycles/udds.csv, {config}/cycles/hwfet.csv]
duration_s: 60.0
grid:
  gear_ratio_scale: [0.9, 1.0, 1.2]
  follower.up_rpm: [2500.0]
"""


def test_compiled_sweep_csv_is_the_same_serial_on_dask_and_on_the_python_path(tmp_path):
    path = tmp_path / "sweep.yaml"
    path.write_text(SWEEP.format(config=CONFIG))
    assert sweep_main([str(path), "-o", str(tmp_path / "dask"), "--workers", "2",
                       "--engine", "numba", "--quiet"]) == 0
    assert sweep_main([str(path), "-o", str(tmp_path / "serial"), "--serial",
                       "--engine", "numba", "--quiet"]) == 0
    spec = load_sweep(path)
    write_csv(spec, run_batch(sweep_variants(spec)), tmp_path / "python.csv")
    dask = (tmp_path / "dask" / "results.csv").read_bytes()
    assert dask == (tmp_path / "serial" / "results.csv").read_bytes()
    assert dask == (tmp_path / "python.csv").read_bytes()
    rows = list(csv.DictReader((tmp_path / "dask" / "results.csv").open()))
    assert len(rows) == 6 and all(float(r["fuel_l"]) > 0 and r["error"] == "" for r in rows)


def test_unknown_batch_engine_is_an_error():
    with pytest.raises(ValueError, match="engine must be 'python' or 'numba'"):
        run_batch([], engine="cuda")
