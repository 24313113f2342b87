"""Step-size convergence (convergence.yaml): errors against a 0.1 ms reference.

Asserts that the error falls with a 4x smaller step in every case and quantity, that the default
step (5 ms) meets the stated bounds (docstring of eco_sim.validation.convergence.step_convergence)
and is the largest compared step that does (the rule the study states; 10 ms is not: engine
speed 20 rad/s off in the mixed drive), that the shipped drives and the ROS sim use it,
and that the pull-away converges at first order (the zero-order hold between blocks makes the
coupled scheme O(h); observed order between 0.8 and 1.5).
"""

from __future__ import annotations

from pathlib import Path

import yaml


def test_errors_fall_with_step_and_meet_bounds_at_default(validation_result):
    r = validation_result("step_convergence")
    failed = [f"{c.name}: {c.value_text()} (limit {c.limit_text()})" for c in r.failures]
    assert not failed, "\n".join(failed)
    assert len(r.checks) == 16
    # the default is the largest step within every bound (10 ms is not)
    assert r.meta["default_step_s"] == 0.005
    assert r.meta["largest_step_within_bounds_s"] == r.meta["default_step_s"]


def test_shipped_drives_and_the_ros_sim_use_the_default_step():
    from eco_sim.config.scenario import load_scenario
    from eco_sim.executor.settings import PARAMETERS
    from eco_sim.validation.paths import validation_file
    from eco_sim.validation.schemas import load_validation_file
    default_s = load_validation_file(validation_file("convergence.yaml")).default_step_s
    config = Path(validation_file("convergence.yaml")).parents[2]
    drives = [config / "scenarios" / n for n in ("pull_away_flat.yaml", "hold_on_slope.yaml",
                                                 "udds_drive.yaml", "validation/mixed_600s.yaml")]
    assert {p.name: load_scenario(p).step_s for p in drives} == {p.name: default_s for p in drives}
    assert PARAMETERS["step_s"][0] == default_s
    params = yaml.safe_load((config / "ros" / "eco_sim.yaml").read_text())
    assert params["eco_sim"]["ros__parameters"]["step_s"] == default_s


def test_pull_away_converges_at_first_order(validation_result):
    r = validation_result("step_convergence")
    for q, p in r.meta["order"]["pull_away"].items():
        assert 0.8 <= p <= 1.5, f"{q}: observed order {p:.2f}"
    table = r.series["table"]["pull_away"]
    steps = r.series["steps_s"]
    speed = [table[h]["speed_m_s"] for h in steps]
    assert speed == sorted(speed)       # every halving helps when no event depends on the grid
