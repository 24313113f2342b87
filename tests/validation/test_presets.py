"""Vehicle presets: the report's car unchanged, and the realistic hatchback against published data.

The hatchback's bounds are the issue's published ranges for hot, flat, unadjusted laboratory
figures of 1200-1650 kg petrol cars (UDDS about 5.4-6.9 L/100 km, HWFET 3.9-5.0, US06 5.9-7.7,
WLTC 3b 5.2-6.7; EPA test-car data and WLTP type approvals), widened to the ranges the presets
must meet: UDDS 5.0-7.0, HWFET 3.8-5.2, US06 5.5-8.0, WLTC 3b 5.0-7.0 L/100 km; warm idle of a
1.4-2.0 L petrol engine 0.5-1.0 L/h (Argonne's idle-reduction data: a compact 2 L sedan about
0.6 L/h); 0-100 km/h at full throttle in 8-13 s (the class's catalogue figures).

The cycle follower runs at the default 5 ms step (the step the README's table states). Trace-error
bounds are
those of the report car's tests (tests/driver/test_cycle_follower.py: UDDS RMS < 0.4 m/s, HWFET
< 0.25, max < 3 m/s) and, for US06 (3.8 m/s^2 peaks beyond an 84 kW, 1.37 t car) and WLTC, the
bounds stated below.
"""

import json
from pathlib import Path

import pytest

from eco_sim.config.loader import load
from eco_sim.config.scenario import load_scenario
from eco_sim.errors import ConfigError
from eco_sim.models.engine_mep import load_model, map_json_text
from eco_sim.models.parameters import EngineParams, VehicleParams
from eco_sim.scenario.runner import run_scenario
from eco_sim.validation.cycles import drive, preset_path, table, CycleResult

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config"
BASE = CONFIG / "scenarios" / "pull_away_flat.yaml"


def test_report_preset_is_the_table3_car():
    assert load(VehicleParams, preset_path("report")) == \
        load(VehicleParams, CONFIG / "vehicles" / "eco_academy_table3.yaml")


def test_unknown_preset_names_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown vehicle preset 'sportscar': expected one of .*"
                                         r"hatchback.*report"):
        preset_path("sportscar")


def test_hatchback_is_a_brake_map_car_without_double_friction():
    v = load(VehicleParams, preset_path("hatchback"))
    assert v.engine.map_torque == "brake" and v.engine.viscous_friction_nm_s_rad == 0.0
    assert 1300.0 <= v.body.mass_kg <= 1500.0
    assert v.engine.fuel_cutoff and v.engine.idle_control and not v.engine.stop_start
    with pytest.raises(ConfigError, match="viscous_friction_nm_s_rad.*counts? friction twice|"
                                          "would count friction twice"):
        EngineParams(map_torque="brake", viscous_friction_nm_s_rad=0.4)


def test_shipped_map_is_the_one_its_model_gives():
    model = load_model(CONFIG / "engines" / "models" / "hatchback_1l6.yaml")
    shipped = (CONFIG / "engines" / "hatchback_1l6_petrol.json").read_text()
    assert shipped == map_json_text(model)
    data = json.loads(shipped)
    # brake map: closed throttle is the (negative) motoring torque at every running speed
    assert all(t < 0.0 for t, s in zip(data["torque"][0], data["speed"]) if s > 50.0)
    peak_w = max(t * s for t, s in zip(data["torque"][-1], data["speed"]))
    assert peak_w == pytest.approx(84000.0, rel=0.02)          # P_rated of the drag curve's source


CYCLE_BOUNDS = {  # cycle: (L/100 km range, RMS bound, max bound) [m/s]
    "udds": ((5.0, 7.0), 0.4, 3.0),
    "hwfet": ((3.8, 5.2), 0.25, 3.0),
    "us06": ((5.5, 8.0), 1.2, 7.0),
    "wltc_class3b": ((5.0, 7.0), 0.3, 3.0),
}


@pytest.mark.parametrize("cycle", sorted(CYCLE_BOUNDS))
def test_hatchback_cycle_consumption(cycle):
    (lo, hi), rms, mx = CYCLE_BOUNDS[cycle]
    r = drive("hatchback", cycle)
    print(table([r]))
    assert lo <= r.l_per_100km <= hi
    assert r.trace_rms_m_s < rms and r.trace_max_m_s < mx
    assert r.distance_ratio == pytest.approx(1.0, abs=0.02)


def _hatchback(duration_s, *overrides):
    return load_scenario(BASE, [f"vehicle={preset_path('hatchback')}", "initial.engine_speed_rad_s=null",
                                f"duration_s={duration_s}", "inputs.shift=null", *overrides])


def test_hatchback_idles_at_its_idle_speed_within_the_published_fuel_rate():
    sc = _hatchback(30, "inputs.throttle=0.0", "inputs.brake=0.0", "inputs.gear=0")
    r = run_scenario(sc)
    l_per_h = r.final("fuel.fuel_used_l") / 30.0 * 3600.0
    assert 0.5 <= l_per_h <= 1.0
    assert r.final("drivetrain.engine_speed_rad_s") == pytest.approx(sc.vehicle.engine.idle_speed_rad_s,
                                                                     rel=0.01)
    assert r.final("ecu.engine_running") == 1.0


def test_hatchback_0_to_100_kmh_at_full_throttle():
    sc = _hatchback(20, "inputs.throttle=1.0", "inputs.brake=0.0",
                    "inputs.shift={up_rpm: 6000, down_rpm: 1000}")
    r = run_scenario(sc)
    t = next(t for t, v in zip(r.times_s, r.column("body.speed_m_s")) if v >= 100.0 / 3.6)
    assert 8.0 <= t <= 13.0


def test_cycle_table_layout():
    text = table([CycleResult("hatchback", "udds", 6.0, 0.2, 1.0, 1.0)])
    assert "| `hatchback` | UDDS | 6.00 | 39.2 | 0.20 / 1.00 |" in text
