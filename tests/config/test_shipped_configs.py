"""Every file shipped under config/ loads, says what the report says, and rejects bad variants."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import re
from pathlib import Path

import pytest

from eco_sim.config.loader import EXTENDS, load, load_yaml, parse, reachable_dataclasses
from eco_sim.config.scenario import Scenario, load_scenario
from eco_sim.errors import ConfigError
from eco_sim.models.engine_mep import MepEngineModel
from eco_sim.models.parameters import (FUEL_TEST_GEAR_RATIOS, LONG_GEAR_RATIOS, SHORT_GEAR_RATIOS,
                                       EngineParams, GearboxParams, RoadParams, TyreParams,
                                       VehicleParams)

CONFIG = Path(__file__).resolve().parents[2] / "config"

SCHEMA_OF_FOLDER = {
    "engines": EngineParams,
    "engines/models": MepEngineModel,
    "gearsets": GearboxParams,
    "tyres": TyreParams,
    "roads": RoadParams,
    "vehicles": VehicleParams,
    "scenarios": Scenario,
}


def shipped(folder: str) -> list[Path]:
    return sorted((CONFIG / folder).glob("*.yaml"))


ALL_YAML = [(folder, p) for folder in SCHEMA_OF_FOLDER for p in shipped(folder)]


# Folders whose files other suites load with schemas of their own.
LOADED_ELSEWHERE = {
    "scenarios/validation": "tests/validation (eco_sim.validation.schemas.SCHEMA_OF_FILE)",
    "ros": "tests/ros (ROS params files, checked against their generator)",
    "drivers": "tests/driver (teleop profiles, scripted drivers, cycle-follower gains)",
    "assignments": "tests/grading (eco_sim.assignments.schema.Assignment)",
    "levels": "tests/game (eco_driver.game.levels.Level; pars.yaml by eco-game par --check)",
    "sweeps": "tests/batch (eco_sim.batch.sweep.SweepSpec)",
}


def test_every_config_yaml_is_in_a_known_folder():
    known = {p for _, p in ALL_YAML}
    known |= {p for folder in LOADED_ELSEWHERE for p in (CONFIG / folder).glob("*.yaml")}
    stray = [p for p in CONFIG.rglob("*.yaml") if p not in known]
    assert stray == [], f"YAML files under config/ that no test loads: {stray}"
    assert len(ALL_YAML) >= 14


def test_every_validation_file_has_a_schema():
    from eco_sim.validation.schemas import SCHEMA_OF_FILE

    files = {p.name for p in (CONFIG / "scenarios/validation").glob("*.yaml")}
    assert files and files <= set(SCHEMA_OF_FILE)


@pytest.mark.parametrize("folder, path", ALL_YAML, ids=[f"{f}/{p.name}" for f, p in ALL_YAML])
def test_shipped_yaml_loads(folder, path):
    obj = load(SCHEMA_OF_FOLDER[folder], path)
    assert isinstance(obj, SCHEMA_OF_FOLDER[folder])


@pytest.mark.parametrize("path", shipped("vehicles"), ids=lambda p: p.name)
def test_vehicle_files_state_every_parameter(path):
    """No parameter of a shipped vehicle silently falls back to a code default."""
    merged = _merged(VehicleParams, load_yaml(path), path.parent)
    for sub in reachable_dataclasses(VehicleParams)[1:]:
        name = next(f for f, t in VehicleParams.__annotations__.items()
                    if t in (sub.__name__, sub))
        present = set(merged[name])
        expected = {f for f in sub.__dataclass_fields__}
        assert present == expected, f"{path.name}: {name} lacks {sorted(expected - present)}"


def _merged(schema, raw, base_dir):
    """The vehicle mapping with extends and file references expanded (one level of sub-systems)."""
    if EXTENDS in raw:
        base = _merged(schema, load_yaml(base_dir / raw[EXTENDS]), (base_dir / raw[EXTENDS]).parent)
        for key, value in raw.items():
            if key == EXTENDS:
                continue
            if schema is not None:      # the vehicle's sub-systems; inside one a string is a value
                value = _expand(value, base_dir)
            base[key] = {**base.get(key, {}), **value} if isinstance(value, dict) else value
        return base
    if schema is None:
        return dict(raw)
    return {k: _expand(v, base_dir) for k, v in raw.items()}


def _expand(value, base_dir):
    if isinstance(value, str):  # a sub-system in a file of its own
        return _subsystem_file(base_dir / value)
    if isinstance(value, dict) and EXTENDS in value:
        return _merged(None, value, base_dir)
    return dict(value) if isinstance(value, dict) else value


def _subsystem_file(path):
    raw = load_yaml(path)
    if EXTENDS in raw:
        base = _subsystem_file(path.parent / raw[EXTENDS])
        base.update({k: v for k, v in raw.items() if k != EXTENDS})
        return base
    return dict(raw)


@pytest.mark.parametrize("path", [p for _, p in ALL_YAML], ids=lambda p: p.name)
def test_every_value_line_has_a_comment(path):
    """STYLE 11/13: each value in a shipped YAML has a comment on its line or just above it."""
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        stripped = line.strip()
        if not stripped or stripped.startswith("#") or stripped.startswith("- "):
            continue
        if re.match(r"^[A-Za-z_]\w*:\s*(>|\|)?\s*$", stripped):     # a section header or block text
            continue
        if not re.match(r"^[A-Za-z_]\w*:", stripped):               # continuation of block text
            continue
        above = lines[i - 1].strip() if i else ""
        assert "#" in line or above.startswith("#"), f"{path.name}:{i + 1} has no comment: {line}"


# ------------------------------------------------------------------------------------------------
# the report's values


def test_table3_vehicle_has_the_report_values():
    v = load(VehicleParams, CONFIG / "vehicles" / "eco_academy_table3.yaml")
    assert (v.body.mass_kg, v.body.drag_coefficient, v.body.frontal_area_m2,
            v.body.rolling_resistance_coefficient) == (1500.0, 0.3, 3.0, 0.015)
    assert (v.engine.inertia_kg_m2, v.wheel.inertia_kg_m2) == (1.0, 2.0)
    assert (v.engine.viscous_friction_nm_s_rad, v.wheel.viscous_friction_nm_s_rad) == (0.4, 0.1)
    assert v.gearbox.gear_ratios == (12.0, 8.0, 5.33, 3.555, 2.37)


def test_table5_vehicle_has_the_report_values():
    v = load(VehicleParams, CONFIG / "vehicles" / "eco_academy_table5.yaml")
    assert (v.body.mass_kg, v.body.drag_coefficient, v.body.frontal_area_m2,
            v.body.rolling_resistance_coefficient) == (1200.0, 0.3, 2.0, 0.015)
    assert (v.engine.inertia_kg_m2, v.wheel.inertia_kg_m2) == (0.1, 3.0)
    assert (v.engine.viscous_friction_nm_s_rad, v.wheel.viscous_friction_nm_s_rad) == (0.4, 0.05)
    assert v.gearbox.gear_ratios == FUEL_TEST_GEAR_RATIOS
    base = load(VehicleParams, CONFIG / "vehicles" / "eco_academy_table3.yaml")
    assert (v.tyre, v.brake, v.controller, v.clutch) == (base.tyre, base.brake, base.controller,
                                                         base.clutch)


@pytest.mark.parametrize("name, ratios", [("short", SHORT_GEAR_RATIOS), ("long", LONG_GEAR_RATIOS)])
def test_short_and_long_gear_sets_are_the_base_set_scaled_by_1_2(name, ratios):
    gears = load(GearboxParams, CONFIG / "gearsets" / f"{name}.yaml").gear_ratios
    assert gears == pytest.approx(ratios, rel=1e-15)
    vehicle = load(VehicleParams, CONFIG / "vehicles" / f"eco_academy_table3_{name}.yaml")
    assert vehicle.gearbox.gear_ratios == gears
    base = load(VehicleParams, CONFIG / "vehicles" / "eco_academy_table3.yaml")
    assert vehicle.body == base.body and vehicle.engine == base.engine


def test_engine_file_points_at_the_unchanged_seed_map():
    engine = load(EngineParams, CONFIG / "engines" / "2l_turbo_gasoline.yaml")
    path = Path(engine.map_file)
    assert path.resolve() == (CONFIG / "engines" / "2L_Turbo_Gasoline.json").resolve()
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    assert digest in (CONFIG / "engines" / "SOURCE.md").read_text()
    data = json.loads(path.read_text())
    assert sorted(data) == ["fuel", "speed", "throttle", "torque"]
    assert (len(data["speed"]), len(data["throttle"])) == (90, 70)
    assert all(len(row) == 90 for row in data["torque"] + data["fuel"])
    assert len(data["torque"]) == len(data["fuel"]) == 70
    assert data["speed"][0] == pytest.approx(-200 * 2 * math.pi / 60, rel=1e-9)


@pytest.mark.parametrize("yaml_name, json_name", [("flat", "flatRoad"), ("road1", "road1")])
def test_seed_roads_equal_their_json_copies(yaml_name, json_name):
    road = load(RoadParams, CONFIG / "roads" / f"{yaml_name}.yaml")
    seed = json.loads((CONFIG / "roads" / "seed" / f"{json_name}.json").read_text())
    assert (road.x_m, road.y_m, road.z_m) == tuple(tuple(float(v) for v in seed[k]) for k in "xyz")


def test_slope_road_is_a_10_percent_grade():
    road = load(RoadParams, CONFIG / "roads" / "slope_10pct.yaml")
    assert (road.z_m[-1] - road.z_m[0]) / (road.x_m[-1] - road.x_m[0]) == pytest.approx(0.1, rel=1e-15)


def test_drive_cycles_are_copied_with_their_hashes():
    note = (CONFIG / "cycles" / "SOURCE.md").read_text()
    cycles = sorted((CONFIG / "cycles").glob("*.csv"))
    assert [p.stem for p in cycles] == ["hwfet", "nedc", "udds", "us06", "wltc_class3a",
                                        "wltc_class3b"]
    for p in cycles:
        assert f"{hashlib.sha256(p.read_bytes()).hexdigest()}  {p.name}" in note
        with p.open() as f:
            rows = list(csv.reader(f))
        assert rows[0] == ["time_s", "speed_mps"]
        times = [float(r[0]) for r in rows[1:]]
        assert times[0] == 0.0 and all(b - a == 1.0 for a, b in zip(times, times[1:]))


def test_scenarios_resolve_to_whole_steps():
    s = load_scenario(CONFIG / "scenarios" / "pull_away_flat.yaml")
    assert (s.step_ns, s.duration_ns, s.step_count) == (5_000_000, 60_000_000_000, 12_000)
    assert s.inputs.shift is not None and s.inputs.gear is None
    hold = load_scenario(CONFIG / "scenarios" / "hold_on_slope.yaml")
    assert hold.input_at(0) == (0.0, 1.0, None, 0)
    assert hold.input_at(20_000_000_000) == (0.0, 0.0, None, 0)


# ------------------------------------------------------------------------------------------------
# STYLE 8 meta-test: every dataclass reachable from a top-level schema rejects an unknown key


TOP_LEVEL = (Scenario, VehicleParams, EngineParams, GearboxParams, RoadParams)


def _shipped_mapping_of(cls):
    """A valid raw mapping for ``cls`` taken from a shipped file, or None."""
    if cls in SCHEMA_OF_FOLDER.values():
        folder = next(f for f, c in SCHEMA_OF_FOLDER.items() if c is cls)
        return dict(load_yaml(shipped(folder)[0]))
    vehicle = load_yaml(CONFIG / "vehicles" / "eco_academy_table3.yaml")
    for name, value in vehicle.items():
        if VehicleParams.__dataclass_fields__[name].type in (cls.__name__, cls) and isinstance(value, dict):
            return dict(value)
    return None


REACHABLE = reachable_dataclasses(*TOP_LEVEL)


def test_meta_reachable_dataclasses_include_every_subsystem():
    names = {c.__name__ for c in REACHABLE}
    assert {"Scenario", "VehicleParams", "EngineParams", "ClutchParams", "GearboxParams",
            "WheelParams", "TyreParams", "BrakeParams", "VehicleBodyParams", "ControllerParams",
            "RoadParams", "InitialConditions", "Inputs", "PedalSchedule", "GearSchedule",
            "ShiftStrategy"} <= names
    for cls in REACHABLE:
        assert EXTENDS not in cls.__dataclass_fields__, f"{cls.__name__} uses the reserved key"


@pytest.mark.parametrize("cls", REACHABLE, ids=lambda c: c.__name__)
def test_meta_unknown_key_is_rejected_for_every_reachable_dataclass(cls, tmp_path):
    mapping = _shipped_mapping_of(cls) or {}
    mapping["surely_not_a_field"] = 1
    with pytest.raises(ConfigError, match=rf"f\.yaml: field 'x\.surely_not_a_field': got 1, expected "
                                          rf"one of the keys of {cls.__name__} \(.*\): "
                                          r"'surely_not_a_field' is an unknown key"):
        parse(cls, mapping, file="f.yaml", path="x", base_dir=_base_dir_for(cls))


def _base_dir_for(cls):
    if cls in SCHEMA_OF_FOLDER.values():
        return CONFIG / next(f for f, c in SCHEMA_OF_FOLDER.items() if c is cls)
    return CONFIG / "vehicles"


@pytest.mark.parametrize("cls", [c for c in REACHABLE if _shipped_mapping_of(c) is not None],
                         ids=lambda c: c.__name__)
def test_meta_the_same_mapping_without_the_unknown_key_loads(cls):
    """The passing side of the meta-test: the shipped mapping itself is accepted."""
    assert isinstance(parse(cls, _shipped_mapping_of(cls), base_dir=_base_dir_for(cls)), cls)


# ------------------------------------------------------------------------------------------------
# bad variants of the shipped files


def test_bad_value_in_a_copied_vehicle_names_file_line_field_and_range(tmp_path):
    text = (CONFIG / "vehicles" / "eco_academy_table3.yaml").read_text()
    text = text.replace("../", str(CONFIG) + "/").replace("mass_kg: 1500.0", "mass_kg: -3")
    f = tmp_path / "vehicle.yaml"
    f.write_text(text)
    line = next(i + 1 for i, ln in enumerate(text.splitlines()) if "mass_kg: -3" in ln)
    with pytest.raises(ConfigError, match=rf"vehicle\.yaml:{line}: field 'body\.mass_kg': got -3, "
                                         r"expected a number in \[50, 60000\] \[kg\]"):
        load(VehicleParams, f)


def test_tyre_model_choice_is_checked_by_the_parameters_and_reported_with_the_file(tmp_path):
    f = tmp_path / "v.yaml"
    f.write_text(f"extends: {CONFIG}/vehicles/eco_academy_table3.yaml\ntyre:\n  model: magic\n")
    with pytest.raises(ConfigError, match=r"v\.yaml:3: field 'tyre\.model': got 'magic', expected "
                                          r"one of transient, steady"):
        load(VehicleParams, f)


def test_override_on_a_shipped_scenario_goes_through_its_vehicle_file():
    path = CONFIG / "scenarios" / "pull_away_flat.yaml"
    short = CONFIG / "gearsets" / "short.yaml"     # a file named on the command line: from the cwd
    s = load_scenario(path, ["vehicle.body.mass_kg=1200", f"vehicle.gearbox={short}"])
    assert s.vehicle.body.mass_kg == 1200.0
    assert s.vehicle.gearbox.gear_ratios == load(GearboxParams, CONFIG / "gearsets" / "short.yaml") \
        .gear_ratios
    with pytest.raises(ConfigError, match=r"--set vehicle\.body\.mass=1200: field "
                                          r"'vehicle\.body\.mass': got 1200, expected one of the keys "
                                          r"of VehicleBodyParams .*did you mean 'mass_kg'\?"):
        load_scenario(path, ["vehicle.body.mass=1200"])
