"""``eco-sim new-controller NAME [--dir DIR]``: write a controller package to start from.

The package is an ament_python package named NAME in DIR/NAME (DIR defaults to ``src`` when the
working folder has one, else the working folder), which builds with colcon in a workspace of
one's own, in this project's virtualenv or against a system ROS 2 Jazzy::

    NAME/package.xml, setup.py, setup.cfg, resource/NAME     the ament_python skeleton
    NAME/NAME/controller.py                                  the lockstep PI cruise controller
    NAME/README.md                                           how to build, run and test it
    NAME/test/test_drive.py                                  drives it against the sim for 30 s

The controller is :mod:`eco_sim.controller_template.cruise_controller`, copied with its node
named NAME; its docstring states the lockstep contract it follows.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

NAME_RULE = re.compile(r"^[a-z][a-z0-9_]*$")
"""A ROS package name (REP 144): lower case letters, digits and underscores, a letter first."""
RESERVED = {"eco_sim", "eco_msgs", "eco_driver", "test", "rclpy"}

PACKAGE_XML = """<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>{name}</name>
  <version>0.1.0</version>
  <description>A lockstep cruise controller for Eco Sim (made by eco-sim new-controller).</description>
  <maintainer email="student@example.org">Student</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>eco_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>eco_sim</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
"""

SETUP_PY = '''"""ament_python build of {name} (colcon build --packages-select {name})."""

from setuptools import setup

PACKAGE = "{name}"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=[PACKAGE],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml", "README.md"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Student",
    maintainer_email="student@example.org",
    description="A lockstep cruise controller for Eco Sim.",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={{"console_scripts": ["controller = {name}.controller:main"]}},
)
'''

SETUP_CFG = """[develop]
script_dir=$base/lib/{name}
[install]
install_scripts=$base/lib/{name}
"""

README = """# {name}

A lockstep PI cruise controller for Eco Sim, made by `eco-sim new-controller {name}`. It answers
every `/dashboard` state with a `/driver/pedal_demand` command for the same step (throttle and
brake from the speed error, gears by engine speed); `{name}/controller.py` explains the contract
line by line. Change `CruiseController.command` to make it yours.

## Build, drive, test

From the workspace folder (the one holding `src/{name}`), in a shell where Eco Sim's `env.sh` is
sourced (or a system ROS 2 Jazzy with Eco Sim's workspace sourced):

```sh
colcon build --packages-select {name}
source install/setup.bash
# terminal 1: the simulator, waiting for a controller every 0.1 s of sim time (paths that do
# not exist here are taken from Eco Sim's checkout)
sim --config config/ros/eco_sim.yaml --scenario config/scenarios/udds_drive.yaml \\
    --lockstep --duration 60
# terminal 2: the controller (parameters: target_speed_km_h, kp, ki, upshift_rpm, downshift_rpm, gear_count)
ros2 run {name} controller --ros-args -p target_speed_km_h:=60.0
# or, without the ros2 command line (Eco Sim's virtualenv has none):
python -m {name}.controller --ros-args -p target_speed_km_h:=60.0
```

Two cars in one ROS domain: start each sim with `--ros-args -r __ns:=/car1` (and `/car2`), and
each controller with the same `--ros-args -r __ns:=/car1`: its topics are relative.

The test drives the controller against the sim for 30 s of sim time in lockstep and checks that
it never missed a period and holds the set speed:

```sh
colcon test --packages-select {name} --event-handlers console_direct+ && colcon test-result --verbose
# or: python -m pytest src/{name}/test
```

## Parameters

* `target_speed_km_h` (double, default: 50.0) [km/h]: set speed
* `kp` (double, default: 0.25) [1/(m/s)]: proportional gain
* `ki` (double, default: 0.05) [1/m]: integral gain
* `upshift_rpm` (double, default: 2500.0) [rev/min]: next gear above this engine speed
* `downshift_rpm` (double, default: 1200.0) [rev/min]: gear down below this engine speed
* `gear_count` (int, default: 5) [-]: forward gears of the car
"""

TEST_DRIVE = '''"""Drive {name} against Eco Sim for 30 s of sim time in lockstep (real DDS, two processes).

Needs Eco Sim importable (its env.sh sourced, or its workspace sourced over a system ROS 2) and
its configuration folder: ECO_SIM_ROOT, else the checkout eco_sim is installed from. Uses the
ROS_DOMAIN_ID of the shell.
"""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

DURATION_S = 30.0
TARGET_KM_H = 50.0
PACKAGE_DIR = Path(__file__).resolve().parents[1]


def eco_sim_root() -> Path:
    from eco_sim.executor.run_config import repo_root
    root = Path(repo_root())
    if not (root / "config" / "ros" / "eco_sim.yaml").is_file():
        pytest.fail(f"no Eco Sim configuration under {{root}}: set ECO_SIM_ROOT to the checkout")
    return root


def test_drives_30_s_in_lockstep_at_the_set_speed(tmp_path):
    root = eco_sim_root()
    env = dict(os.environ, PYTHONUNBUFFERED="1", PYTHONFAULTHANDLER="1")
    env["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_DIR), env.get("PYTHONPATH", "")])
    controller = subprocess.Popen(
        [sys.executable, "-m", "{name}.controller", "--ros-args",
         "-p", f"target_speed_km_h:={{TARGET_KM_H}}"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    summary = tmp_path / "summary.json"
    try:
        sim = subprocess.run(
            [sys.executable, "-m", "eco_sim.executor.cli",
             "--config", str(root / "config" / "ros" / "eco_sim.yaml"),
             "--scenario", str(root / "config" / "scenarios" / "udds_drive.yaml"),
             "--lockstep", "--duration", str(DURATION_S), "--summary", str(summary)],
            env=env, capture_output=True, text=True, timeout=600)
    finally:
        controller.send_signal(signal.SIGINT)
        try:
            out, _ = controller.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            controller.send_signal(signal.SIGABRT)   # faulthandler prints where it hangs
            try:
                out, _ = controller.communicate(timeout=5)
            except subprocess.TimeoutExpired:
                controller.kill()
                out, _ = controller.communicate()
            pytest.fail(f"the controller did not stop within 20 s of SIGINT:\\n{{out[-6000:]}}")
    assert sim.returncode == 0, sim.stdout + sim.stderr
    result = json.loads(summary.read_text())
    assert result["time_ns"] == int(DURATION_S * 1e9)
    assert result["counters"]["lockstep_misses"] == 0, sim.stderr
    speed_km_h = float(result["signals"]["body.speed_m_s"]) * 3.6
    assert abs(speed_km_h - TARGET_KM_H) < 3.0, f"{{speed_km_h:.1f}} km/h after 30 s\\n{{out}}"
    assert float(result["signals"]["driver.gear"]) >= 3.0      # it shifted up
    assert controller.returncode == 0, out
'''


class TemplateError(ValueError):
    """A package cannot be written (bad name, existing folder)."""


def controller_source(name: str) -> str:
    """The cruise controller's source with its node named ``name``."""
    text = resources.files(__package__).joinpath("cruise_controller.py").read_text()
    old = 'NODE_NAME = "cruise_controller"'
    assert old in text
    return text.replace(old, f'NODE_NAME = "{name}"', 1)


def package_files(name: str) -> dict[str, str]:
    """{relative path: text} of the package ``name``."""
    return {
        "package.xml": PACKAGE_XML.format(name=name),
        "setup.py": SETUP_PY.format(name=name),
        "setup.cfg": SETUP_CFG.format(name=name),
        f"resource/{name}": "",
        f"{name}/__init__.py": f'"""{name}: a lockstep controller for Eco Sim."""\n',
        f"{name}/controller.py": controller_source(name),
        "README.md": README.format(name=name),
        "test/test_drive.py": TEST_DRIVE.format(name=name),
    }


def new_controller(name: str, directory: str | Path | None = None) -> Path:
    """Write the package ``name`` into ``directory``/``name``; returns its folder."""
    if not NAME_RULE.match(name) or name in RESERVED:
        raise TemplateError(f"new-controller {name!r}: expected a ROS package name (lower case "
                            "letters, digits and _, a letter first; not "
                            f"{', '.join(sorted(RESERVED))})")
    if directory is None:
        directory = "src" if Path("src").is_dir() else "."
    target = Path(directory) / name
    if target.exists():
        raise TemplateError(f"new-controller: {target} exists already, not overwriting")
    for rel, text in package_files(name).items():
        path = target / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return target


def main(args) -> int:
    """The ``eco-sim new-controller`` command (``args.name``, ``args.dir``)."""
    import sys
    try:
        target = new_controller(args.name, args.dir)
    except (TemplateError, OSError) as e:
        print(f"eco-sim {e}", file=sys.stderr)
        return 2
    ws = target.resolve().parent.parent if target.resolve().parent.name == "src" \
        else target.resolve().parent
    print(f"wrote {target}/ (package {args.name}: README.md, {args.name}/controller.py, "
          "test/test_drive.py)")
    print("next, from the workspace folder" + (f" {ws}" if ws != Path.cwd() else "") + ":")
    print(f"  colcon build --packages-select {args.name} && source install/setup.bash")
    print(f"  python -m pytest {target}/test      # drives it against the sim for 30 s")
    return 0
