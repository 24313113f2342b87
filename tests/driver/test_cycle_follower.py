"""The drive-cycle follower, headless on the core simulation (no ROS): trace error within bounds.

Bounds (stated, from the follower's design, not from a run): on the flat road with the Table 3
car at a 10 ms step and 10 Hz control, the RMS speed error over the whole cycle stays below
0.4 m/s (UDDS) and 0.25 m/s (HWFET), and the largest error below 3 m/s (the launch from rest and
the 1 s gear-change blend of §5.6, where the engine's torque is cut, are where it peaks). The
distance driven matches the trace's within 2 %.
"""

from pathlib import Path

import pytest

from eco_driver.cycle_follower import CycleFollower, DriveCycle, FollowerGains, VehicleForFollower, load_gains
from eco_driver.headless import cycle_scenario, follow_cycle
from eco_sim.config.scenario import load_scenario
from eco_sim.models.engine_map import EngineMap

ROOT = Path(__file__).resolve().parents[2]
CYCLES = ROOT / "config" / "cycles"
SCENARIO = ROOT / "config" / "scenarios" / "pull_away_flat.yaml"
GAINS = ROOT / "config" / "drivers" / "cycle_follower.yaml"


@pytest.mark.parametrize("name, rms_bound, max_bound", [("udds", 0.4, 3.0), ("hwfet", 0.25, 3.0)])
def test_follower_tracks_cycle(name, rms_bound, max_bound):
    cycle = DriveCycle.from_csv(CYCLES / f"{name}.csv")
    result = follow_cycle(cycle_scenario(SCENARIO, cycle, step_s=0.01), cycle, load_gains(GAINS))
    err = result.trace_error
    print(name, err.summary(), f"{result.l_per_100km:.2f} L/100 km")
    assert err.count == round(cycle.duration_s / 0.1)
    assert err.rms_m_s < rms_bound
    assert err.max_abs_m_s < max_bound
    assert result.distance_m == pytest.approx(cycle.distance_m(), rel=0.02)
    assert result.fuel_l > 0.0


def test_cycle_interpolation_and_acceleration():
    c = DriveCycle([0.0, 1.0, 3.0], [0.0, 2.0, 2.0], name="t")
    assert c.speed_at(0.5) == 1.0 and c.speed_at(2.0) == 2.0 and c.speed_at(9.0) == 2.0
    assert c.acceleration_at(0.5) == 2.0 and c.acceleration_at(1.5) == 0.0 and c.acceleration_at(5.0) == 0.0
    assert c.distance_m() == 5.0


def test_cycle_file_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,v\n0,0\n")
    with pytest.raises(ValueError, match="header"):
        DriveCycle.from_csv(bad)
    bad.write_text("time_s,speed_mps\n0,0\n1,x\n")
    with pytest.raises(ValueError, match=r"bad.csv:3: expected 'time_s,speed_mps' numbers"):
        DriveCycle.from_csv(bad)
    with pytest.raises(ValueError, match="times must increase"):
        DriveCycle([0.0, 0.0], [0.0, 1.0])


def test_throttle_inversion_and_rest_hold():
    sc = load_scenario(SCENARIO)
    emap = EngineMap.from_json(sc.vehicle.engine.map_file)
    f = CycleFollower(DriveCycle.from_csv(CYCLES / "udds.csv"), VehicleForFollower.from_params(sc.vehicle),
                      emap, FollowerGains())
    for omega, alpha in ((150.0, 0.3), (300.0, 0.7)):
        torque = emap.torque_nm_at(omega, alpha)
        found = f.throttle_for_torque(omega, torque)
        assert emap.torque_nm_at(omega, found) == pytest.approx(torque, abs=1e-3)
    assert f.throttle_for_torque(300.0, 1e6) == 1.0
    c = f.command(0, 0.0, 100.0)                           # UDDS starts with 20 s at rest
    assert (c.throttle, c.brake, c.gear) == (0.0, FollowerGains().hold_brake, 1)
