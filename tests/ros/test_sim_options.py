"""The sim's command line: every option is documented in the README, the lockstep defaults agree
with the shipped controller, and the namespace handling (no DDS needed)."""

import re
from pathlib import Path

import pytest

from eco_sim.executor import cli
from eco_sim.executor.settings import PARAMETERS

REPO = Path(__file__).resolve().parents[2]


def test_every_sim_option_is_in_the_readme(capsys):
    with pytest.raises(SystemExit):
        cli.parse_args(["--help"])
    options = set(re.findall(r"(--[a-z][a-z-]+)", capsys.readouterr().out)) - {"--help"}
    readme = (REPO / "ros_ws" / "src" / "eco_sim" / "README.md").read_text()
    assert {"--lockstep-period", "--set", "--max-misses"} <= options
    missing = sorted(o for o in options if f"`{o}" not in readme)
    assert not missing, f"eco_sim/README.md does not describe {missing}"


def test_default_lockstep_period_is_the_cycle_followers_control_period():
    from eco_driver.cycle_follower import load_gains
    gains = load_gains(REPO / "config" / "drivers" / "cycle_follower.yaml")
    assert PARAMETERS["lockstep_period_s"][0] == gains.control_period_s == 0.1


@pytest.mark.parametrize("args, ns, rest", [
    (["-r", "__ns:=/car1", "-p", "x:=1"], "/car1", ["-p", "x:=1"]),
    (["--remap", "__ns:=car2/"], "/car2", []),
    (["-r", "__ns:=/"], "", []),
    (["-r", "/clock:=/c"], "", ["-r", "/clock:=/c"]),
])
def test_namespace_is_taken_from_the_ros_arguments(args, ns, rest):
    assert cli.split_namespace(args) == (ns, rest)


def test_real_time_pacing_catches_up_within_the_lag_tolerance_and_counts_an_overrun_beyond():
    from eco_sim.executor.executor import pace_action
    tol = int(PARAMETERS["realtime_lag_tolerance_s"][0] * 1e9)
    assert tol == 50_000_000                       # the page's frame at 20 Hz
    deadline = 10_000_000_000
    assert pace_action(deadline - 1, deadline, tol) == "sleep"
    assert pace_action(deadline, deadline, tol) == "sleep"
    assert pace_action(deadline + 1, deadline, tol) == "catch up"
    assert pace_action(deadline + tol, deadline, tol) == "catch up"
    assert pace_action(deadline + tol + 1, deadline, tol) == "overrun"
    assert pace_action(deadline + 1, deadline, 0) == "overrun"     # 0: any lateness (the old rule)
