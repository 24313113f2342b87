"""Batch runs (eco_sim.batch) and ``eco-sim sweep``: each row is the reference run of its variant,
the table is the same whatever the number of Dask workers, a sweep file is validated on load."""

from __future__ import annotations

import csv
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests import stopping
from tests.driver import rosproc

from eco_sim.batch import grid_variants, run_batch, run_variant
from eco_sim.batch.sweep import load_sweep, main as sweep_main
from eco_sim.config.scenario import load_scenario
from eco_sim.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config"
PULL_AWAY = CONFIG / "scenarios" / "pull_away_flat.yaml"
UDDS_BASE = CONFIG / "scenarios" / "udds_drive.yaml"
UDDS = CONFIG / "cycles" / "udds.csv"
HWFET = CONFIG / "cycles" / "hwfet.csv"
FAST = {"step_s": 0.01}          # a short step count for CI (10 ms is within the tyre's limit)


def _tiny_variants():
    scheduled = grid_variants([PULL_AWAY], {"vehicle.body.mass_kg": [1200.0, 1800.0]},
                              fixed=FAST, duration_s=6.0)
    followed = grid_variants(grid={"gear_ratio_scale": [1.0, 1.2], "follower.up_rpm": [2500.0]},
                             cycles=[UDDS], base_scenario=UDDS_BASE, fixed=FAST, duration_s=40.0)
    return scheduled + followed


def _table(rows):
    """The rows without their wall time, NaN as its repr (NaN != NaN)."""
    return [{k: repr(v) if isinstance(v, float) else v for k, v in r.items() if k != "wall_s"}
            for r in rows]


@pytest.fixture(scope="module")
def cluster_client():
    """One LocalCluster of 2 workers for the module (as eco-sim sweep starts it): starting one
    costs seconds on a loaded machine."""
    from eco_sim.batch.cluster import start_client
    client, cluster = start_client(2, None)
    yield client
    client.close()
    cluster.close()


def test_grid_order_is_case_major_last_key_fastest():
    vs = grid_variants(grid={"a.b": [1, 2], "follower.up_rpm": [2000.0, 3000.0]},
                       cycles=[UDDS, HWFET], base_scenario=UDDS_BASE)
    assert [v.case for v in vs] == ["udds"] * 4 + ["hwfet"] * 4
    assert [dict(v.params) for v in vs[:4]] == [
        {"a.b": 1, "follower.up_rpm": 2000.0}, {"a.b": 1, "follower.up_rpm": 3000.0},
        {"a.b": 2, "follower.up_rpm": 2000.0}, {"a.b": 2, "follower.up_rpm": 3000.0}]
    assert vs[1].overrides == ("a.b=1",) and vs[1].follower_overrides == ("up_rpm=3000.0",)


def test_a_row_is_the_reference_run_of_its_variant():
    from eco_sim.scenario.runner import run_scenario
    from eco_driver.cycle_follower import load_gains
    from eco_driver.headless import follow_cycle

    scheduled, _, _, followed = _tiny_variants()
    row = run_variant(scheduled)
    ref = run_scenario(load_scenario(PULL_AWAY, ["step_s=0.01", "vehicle.body.mass_kg=1200.0",
                                                 "duration_s=6.0"]))
    assert row["error"] == ""
    assert row["fuel_l"] == ref.final("fuel.fuel_used_l") > 0.0
    assert row["distance_m"] == ref.final("body.position_m") > 0.0
    assert row["time_s"] == 6.0
    assert row["steps"] == 600 and math.isnan(row["trace_rms_m_s"])

    row = run_variant(followed)       # gear-set scale 1.2 on the first 40 s of UDDS
    scenario = load_scenario(UDDS_BASE, ["duration_s=40.0", "step_s=0.01",
                                         f"vehicle.gearbox.gear_ratios={[g * 1.2 for g in (12.0, 8.0, 5.33, 3.555, 2.37)]!r}"])
    assert scenario.vehicle.gearbox.gear_ratios[0] == 12.0 * 1.2
    from eco_sim.batch import _truncated
    from eco_driver.cycle_follower import DriveCycle
    ref = follow_cycle(scenario, _truncated(DriveCycle.from_csv(UDDS), 40.0),
                       load_gains(CONFIG / "drivers" / "cycle_follower.yaml", ["up_rpm=2500.0"]))
    assert (row["fuel_l"], row["distance_m"], row["trace_rms_m_s"]) == (
        ref.fuel_l, ref.distance_m, ref.trace_error.rms_m_s)
    assert row["steps"] == 4000 and 0.0 < row["trace_rms_m_s"] < 1.0


def test_a_bad_variant_is_a_row_with_its_error_not_a_failed_batch():
    vs = grid_variants([PULL_AWAY], {"vehicle.body.mass_kg": [-5.0]}, duration_s=1.0)
    row = run_variant(vs[0])
    assert "mass_kg" in row["error"] and math.isnan(row["fuel_l"])


def _sweep_file(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "sweep.yaml"
    p.write_text(body.format(config=CONFIG))
    return p


GOOD = """
name: tiny
scenario: {config}/scenarios/udds_drive.yaml
cycles: [{config}/cycles/udds.csv, {config}/cycles/hwfet.csv]
duration_s: 8.0
set: {{step_s: 0.01}}
grid:
  gear_ratio_scale: [1.0, 1.2]
  follower.up_rpm: [2500.0]
"""


def test_shipped_sweep_loads():
    spec = load_sweep(CONFIG / "sweeps" / "gearset_udds_hwfet.yaml")
    assert len(spec.cycles) == 2 and list(spec.grid) == ["gear_ratio_scale", "follower.up_rpm"]


@pytest.mark.parametrize("grid, field, words", [
    ("vehicle.body.mass_kgg: [1.0]", "vehicle.body.mass_kgg", "mass_kg"),
    ("vehicle.body.mass_kg: [1500.0, -3.0]", "grid.vehicle.body.mass_kg[1]", "-3.0"),
    ("follower.up_rpmm: [2000.0]", "grid.follower.up_rpmm[0]", "up_rpm"),
    ("gear_ratio_scale: [0.0]", "grid.gear_ratio_scale[0]", "> 0"),
    ("step_s: []", "grid.step_s", "non-empty"),
])
def test_a_bad_sweep_file_names_file_field_and_value(tmp_path, grid, field, words):
    body = GOOD.split("grid:")[0] + "grid:\n  " + grid + "\n"
    path = _sweep_file(tmp_path, body)
    with pytest.raises(ConfigError) as e:
        load_sweep(path)
    text = str(e.value)
    assert str(path) in text and field in text and words in text, text


def test_sweep_cli_on_a_scheduler_writes_the_serial_csv_and_a_figure(
        tmp_path, capsys, cluster_client):
    from eco_sim.batch.sweep import sweep_variants, write_csv
    path = _sweep_file(tmp_path, GOOD)
    address = cluster_client.scheduler.address
    assert sweep_main([str(path), "-o", str(tmp_path / "a"), "--scheduler", address]) == 0
    spec = load_sweep(path)
    write_csv(spec, run_batch(sweep_variants(spec)), tmp_path / "serial.csv")
    a = (tmp_path / "a" / "results.csv").read_bytes()
    assert a == (tmp_path / "serial.csv").read_bytes()
    rows = list(csv.DictReader((tmp_path / "a" / "results.csv").open()))
    assert [r["case"] for r in rows] == ["udds", "udds", "hwfet", "hwfet"]
    assert all(float(r["fuel_l"]) > 0 and r["error"] == "" for r in rows)
    assert (tmp_path / "a" / "fuel.png").stat().st_size > 10_000
    out = capsys.readouterr().out
    assert "4 variant(s)" in out and out.count("eco-sim sweep: [") == 4   # a line per variant
    assert "[4/4]" in out and "L/100 km" in out


def test_sweep_cli_usage_and_config_errors_exit_2(tmp_path, capsys):
    assert sweep_main([str(tmp_path / "missing.yaml")]) == 2
    bad = _sweep_file(tmp_path, GOOD.replace("duration_s: 8.0", "duration_s: -1"))
    assert sweep_main([str(bad), "--serial"]) == 2
    assert "duration_s" in capsys.readouterr().err


def test_the_table_is_identical_serial_and_on_two_and_one_dask_workers(cluster_client):
    variants = _tiny_variants()
    serial = _table(run_batch(variants))
    seen = []
    two = _table(run_batch(variants, client=cluster_client,
                           progress=lambda d, n, r: seen.append((d, n))))
    workers = list(cluster_client.scheduler_info()["workers"])
    assert len(workers) == 2
    cluster_client.retire_workers(workers=workers[1:])
    assert len(cluster_client.scheduler_info()["workers"]) == 1
    one = _table(run_batch(variants, client=cluster_client))
    assert serial == two == one
    assert seen[-1] == (4, 4) and len(seen) == 4
    light, heavy = serial[0], serial[1]
    # same pedals for 6 s: the heavier car accelerates less (eq 12: m xddot = F_x - resistances)
    assert float(heavy["distance_m"]) < float(light["distance_m"])
    assert all(r["error"] == "" for r in serial)


LONG = """
name: long
scenario: {config}/scenarios/udds_drive.yaml
cycles: [{config}/cycles/udds.csv]
duration_s: 300.0
grid:
  gear_ratio_scale: [0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25]
  follower.up_rpm: [2000.0, 2500.0, 3000.0]
"""


@pytest.mark.parametrize("how, sig", [(["--serial"], signal.SIGTERM), (["--workers", "1"], signal.SIGINT),
                                      (["--workers", "1"], signal.SIGTERM)])
def test_a_signal_stops_a_sweep_cleanly(tmp_path, how, sig):
    """SIGINT or SIGTERM during a sweep: the cluster stopped, nothing written, exit 0 (the signal
    sets a flag the wait for results reads; a KeyboardInterrupt raised by the handler could be
    dropped inside a finalizer and leave the sweep running)."""
    path = _sweep_file(tmp_path, LONG)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "eco_sim.cli", "sweep", str(path), "-o", str(out), *how],
                            cwd=ROOT, env=rosproc.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()               # the sweep has started
        assert "variant(s) of 'long'" in line, line + proc.stderr.read()
        time.sleep(1.0)
        t0 = time.monotonic()
        _, _, err = stopping.stop(proc, sig, timeout=60)
        took_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err[-3000:]
    assert "interrupted; the cluster stopped, nothing written" in err, err[-3000:]
    assert not (out / "results.csv").exists()
    assert took_s < 30.0, f"{took_s:.1f} s"
    if "--serial" in how:
        assert "Traceback" not in err, err[-3000:]
