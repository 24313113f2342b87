"""Bad input gives a clear error, never a traceback or a silent default.

Each case was accepted, or ended in a traceback, before: a typo in the ROS params file (ignored), a
YAML syntax error in it (an RCLError traceback, exit 1), an integer for a double (refused by rclpy),
absurd masses, a negative fuel map, a deleted vehicle section (silently the defaults), a road
driven far past its end without a word. The errors name file and line, field, value and what was
expected.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from eco_sim.cli import main as eco_sim
from eco_sim.config.loader import load
from eco_sim.errors import ConfigError
from eco_sim.executor import params_file
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.parameters import VehicleParams

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config"
PARAMS = CONFIG / "ros" / "eco_sim.yaml"


def params_copy(tmp_path, old: str | None = None, new: str = "", *, append: str = "") -> Path:
    """The shipped params file, its engine map path made absolute, with ``old`` replaced."""
    text = PARAMS.read_text().replace("../engines/", f"{CONFIG}/engines/")
    if old is not None:
        assert old in text
        text = text.replace(old, new, 1)
    f = tmp_path / "params.yaml"
    f.write_text(text + append)
    return f


def line_of(path: Path, needle: str) -> int:
    return next(i + 1 for i, ln in enumerate(path.read_text().splitlines()) if needle in ln)


# -- the ROS params file, checked before rclpy reads it ------------------------------------------

def test_the_shipped_params_file_passes_and_values_have_their_declared_type():
    checked = params_file.check(PARAMS)
    assert checked["vehicle"]["body.mass_kg"] == 1500.0
    assert checked["eco_sim"]["step_s"] == 0.005 and checked["eco_sim"]["substeps"] == 1
    assert checked["drivetrain"]["gearbox.gear_ratios"] == [12.0, 8.0, 5.33, 3.555, 2.37]


def test_a_misspelt_parameter_is_refused_with_did_you_mean(tmp_path):
    """``mass_kgg: 900`` ran with 1500 kg."""
    f = params_copy(tmp_path, "mass_kg: 1500.0", "mass_kgg: 900")
    with pytest.raises(ConfigError, match=rf"params\.yaml:{line_of(f, 'mass_kgg')}: field "
                                          r"'vehicle\.ros__parameters\.body\.mass_kgg': got 900, expected a "
                                          r"parameter of node 'vehicle': 'body\.mass_kgg' is unknown; "
                                          r"did you mean 'body\.mass_kg'\?"):
        params_file.check(f)


def test_a_misspelt_node_section_is_refused(tmp_path):
    """A ``vehicel:`` section was ignored."""
    f = params_copy(tmp_path, "\nvehicle:", "\nvehicel:")
    with pytest.raises(ConfigError, match=rf"params\.yaml:{line_of(f, 'vehicel:')}: field 'vehicel': got "
                                          r"'vehicel', expected one of the nodes of sim \(eco_sim, "
                                          r".*engine, .*\): 'vehicel' is no node; did you mean 'vehicle'\?"):
        params_file.check(f)


def test_a_section_without_ros_parameters_is_refused(tmp_path):
    f = params_copy(tmp_path, "controller:   # vehicle controller (§5.6: launch clutch, neutral, "
                              "gear-change blend)\n  ros__parameters:",
                    "controller:\n  ros_parameters:")
    with pytest.raises(ConfigError, match=r"field 'controller': .*expected a mapping with the one key "
                                          r"'ros__parameters'; did you mean 'ros__parameters'\?"):
        params_file.check(f)


def test_a_yaml_syntax_error_names_the_line(tmp_path):
    f = params_copy(tmp_path, append="    bad: [1, 2\n")
    n = len(f.read_text().splitlines())
    with pytest.raises(ConfigError, match=rf"params\.yaml:{n}: field '\(YAML syntax\)': got 'bad: \[1, 2', "
                                          r"expected valid YAML \(while parsing a flow sequence"):
        params_file.check(f)


@pytest.mark.parametrize("old, new, message", [
    ("mass_kg: 1500.0", "mass_kg: 1e-300", r"got 1e-300, expected a number in \[50, 60000\] \[kg\]"),
    ("mass_kg: 1500.0", "mass_kg: 1e300", r"got 1e\+300, expected a number in \[50, 60000\] \[kg\]"),
    ("mass_kg: 1500.0", "mass_kg: heavy", r"got 'heavy', expected a finite number in \[50, 60000\] \[kg\]"),
    ("substeps: 1", "substeps: 1.5", r"eco_sim\.ros__parameters\.substeps': got 1\.5, expected an integer in \[1, 1000\]"),
    ("lockstep_miss_policy: hold", "lockstep_miss_policy: stop", r"got 'stop', expected one of 'hold', 'brake'"),
    ("initial_gear: 0", "initial_gear: 9", r"gearbox\.initial_gear': got 9, expected an integer gear index 0\.\.5"),
    ("map_file: ", "map_file: nowhere.json #", r"engine\.map_file': got 'nowhere\.json', expected the path of an "
                                             r"existing file"),
])
def test_a_bad_value_names_file_line_field_value_and_range(tmp_path, old, new, message):
    f = params_copy(tmp_path, old, new)
    with pytest.raises(ConfigError, match=r"params\.yaml:\d+: field '.*" + message):
        params_file.check(f)


def test_an_integer_for_a_double_is_taken_as_the_number(tmp_path):
    """rclpy refuses ``mass_kg: 1500`` and ``-p duration_s:=120`` for a double parameter."""
    f = params_copy(tmp_path, "mass_kg: 1500.0", "mass_kg: 1500")
    checked = params_file.check(f, ["-p", "duration_s:=120", "-p", "vehicle:body.mass_kg:=1200"])
    assert checked["vehicle"]["body.mass_kg"] == 1200.0 and type(checked["vehicle"]["body.mass_kg"]) is float
    assert checked["eco_sim"]["duration_s"] == 120.0 and type(checked["eco_sim"]["duration_s"]) is float


def test_a_bad_command_line_parameter_is_refused():
    with pytest.raises(ConfigError, match=r"--ros-args: field '-p body\.mas_kg:=1200': got 'body\.mas_kg', "
                                          r"expected a parameter of sim: 'body\.mas_kg' is unknown; did you "
                                          r"mean 'body\.mass_kg'\?"):
        params_file.check(PARAMS, ["-p", "body.mas_kg:=1200"])
    with pytest.raises(ConfigError, match=r"'-p step_s:=0': got 0, expected a number in \[1e-06, 1\] \[s\]"):
        params_file.check(PARAMS, ["-p", "step_s:=0"])


def test_the_wildcard_section_and_ros_own_parameters_are_accepted(tmp_path):
    f = params_copy(tmp_path, append="\n/**:\n  ros__parameters:\n    use_sim_time: false\n"
                                     "    body:\n      mass_kg: 1300\n")
    assert params_file.check(f)["vehicle"]["body.mass_kg"] == 1300.0


def _sim(*args, timeout=120):
    from tests.ros.conftest import env
    return subprocess.run([sys.executable, "-m", "eco_sim.executor.cli", *map(str, args)], env=env(),
                          cwd=REPO, capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("old, new, append, message", [
    (None, "", "    bad: [1, 2\n", r"field '\(YAML syntax\)'"),
    ("mass_kg: 1500.0", "mass_kgg: 900", "", r"did you mean 'body\.mass_kg'\?"),
    ("mass_kg: 1500.0", "mass_kg: 1e-300", "", r"got 1e-300, expected a number in \[50, 60000\] \[kg\]"),
])
def test_the_sim_exits_2_with_one_line_and_no_traceback(tmp_path, old, new, append, message):
    """The README promises exit 2 on a configuration error: it was an RCLError traceback and exit 1
    (syntax), a run with the default mass (typo), a SimulationError traceback (1e-300 kg)."""
    f = params_copy(tmp_path, old, new, append=append)
    r = _sim("--config", f, "--duration", "0.05")
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and re.search(r"^sim: .*params\.yaml:\d+: .*" + message,
                                                      r.stderr, re.M), r.stderr


def test_the_sim_runs_with_integers_for_doubles(tmp_path):
    """``duration_s: 1`` in the file (an integer for a double) is applied: 200 steps of 5 ms;
    ``-p body.mass_kg:=1200`` and a mixed list ``[12, 8.5]`` (which rcl itself refuses with an
    RCLError traceback) are taken too."""
    f = params_copy(tmp_path, "duration_s: 0.0", "duration_s: 1")
    summary = tmp_path / "summary.json"
    r = _sim("--config", f, "--summary", summary, "--ros-args", "-p", "body.mass_kg:=1200",
             "-p", "gearbox.gear_ratios:=[12, 8.5]")
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    assert json.loads(summary.read_text())["step"] == 200


def test_an_unknown_ros_argument_exits_2_without_traceback():
    r = _sim("--config", PARAMS, "--duration", "0.05", "--ros-args", "--bogus")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "sim: --ros-args: ['--bogus']" in r.stderr


# -- vehicle files ------------------------------------------------------------------------------

def test_a_deleted_vehicle_section_is_an_error_not_the_defaults(tmp_path):
    text = (CONFIG / "vehicles" / "eco_academy_table3.yaml").read_text().replace("../", f"{CONFIG}/")
    start = text.index("\nbody:")
    end = text.index("\ncontroller:")
    f = tmp_path / "vehicle.yaml"
    f.write_text(text[:start] + text[end:])
    with pytest.raises(ConfigError, match=r"vehicle\.yaml:\d+: field 'body': got nothing \(the key is missing\), "
                                          r"expected a mapping of VehicleBodyParams keys.*\(required key"):
        load(VehicleParams, f)
    f.write_text(text.replace("  drag_coefficient: 0.3", "  # drag_coefficient deleted"))
    with pytest.raises(ConfigError, match=r"vehicle\.yaml:\d+: field 'body\.drag_coefficient': got nothing"):
        load(VehicleParams, f)


def test_an_extends_overlay_may_still_change_only_some_keys():
    v = load(VehicleParams, CONFIG / "vehicles" / "eco_academy_table5.yaml")
    assert v.body.mass_kg == 1200.0 and v.body.gravity_m_s2 == 9.81


def test_a_negative_fuel_map_is_refused(tmp_path):
    """A negative fuel map gave -0.27 L of fuel."""
    data = json.loads((CONFIG / "engines" / "2L_Turbo_Gasoline.json").read_text())
    data["fuel"][3][7] = -0.5
    f = tmp_path / "map.json"
    f.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"map\.json: field 'fuel\[3\]\[7\]': got -0\.5, expected a fuel flow "
                                          r">= 0 \[g/s\] \(at throttle 0\.0434783, speed 33\.0044 rad/s\)"):
        EngineMap.from_json(f)
    data["fuel"][3][7] = 0.0
    data["throttle"][-1] = 1.5
    f.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"field 'throttle\[69\]': got 1\.5, expected a throttle in \[0, 1\]"):
        EngineMap.from_json(f)


# -- the road's end ---------------------------------------------------------------------------------

def test_driving_past_the_roads_end_is_said(tmp_path, capsys):
    """A 100 m road was driven for 1,058 m without a word. The road goes on straight past its last
    vertex (models/road.py); ``eco-sim run`` says where the car passed the end and how far beyond."""
    road = tmp_path / "short.yaml"
    road.write_text("x_m: [0.0, 100.0]\ny_m: [0.0, 0.0]\nz_m: [0.0, 0.0]\n")
    rc = eco_sim(["run", str(CONFIG / "scenarios" / "pull_away_flat.yaml"), "--set", f"road={road}"])
    out = capsys.readouterr().out
    assert rc == 0
    m = re.search(r"^road end +the road is 100\.0 m long: the car passed its end at t = ([0-9.]+) s and "
                  r"drove ([0-9.]+) m beyond it", out, re.M)
    assert m, out
    distance = float(re.search(r"^distance +([0-9.]+) m", out, re.M).group(1))
    assert float(m.group(2)) == pytest.approx(distance - 100.0, abs=0.1)
    rc = eco_sim(["run", str(CONFIG / "scenarios" / "pull_away_flat.yaml")])
    assert rc == 0 and "road end" not in capsys.readouterr().out


def test_every_parameter_is_accepted_and_each_misspelling_refused(tmp_path):
    """Meta-test over every declared parameter of every node of sim (STYLE 8): the name as
    declared passes, the name with one letter doubled is refused with "did you mean" the name."""
    f = tmp_path / "p.yaml"
    for node, params in params_file._declared().items():
        for name, (_tp, _meta, default) in params.items():
            value = list(default) if isinstance(default, tuple) else default
            if isinstance(default, str) and name.endswith("map_file"):
                value = str(CONFIG / "engines" / "2L_Turbo_Gasoline.json")
            f.write_text(f"{node}:\n  ros__parameters:\n    {name}: {json.dumps(value)}\n")
            assert params_file.check(f)[node][name] == value
            typo = name[:-1] + name[-1] * 2
            f.write_text(f"{node}:\n  ros__parameters:\n    {typo}: {json.dumps(value)}\n")
            with pytest.raises(ConfigError, match=rf"p\.yaml:3: .*'{re.escape(typo)}' is unknown; "
                                                  rf"did you mean '{re.escape(name)}'\?"):
                params_file.check(f)
