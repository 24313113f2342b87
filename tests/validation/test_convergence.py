"""Step-size convergence (convergence.yaml): errors against a 0.1 ms reference.

Asserts that the error falls with a 4x smaller step in every case and quantity, that the default
step (2 ms) meets the stated bounds (docstring of eco_sim.validation.convergence.step_convergence),
and that the pull-away converges at first order (the zero-order hold between blocks makes the
coupled scheme O(h); observed order between 0.8 and 1.5).
"""

from __future__ import annotations


def test_errors_fall_with_step_and_meet_bounds_at_default(validation_result):
    r = validation_result("step_convergence")
    failed = [f"{c.name}: {c.value_text()} (limit {c.limit_text()})" for c in r.failures]
    assert not failed, "\n".join(failed)
    assert len(r.checks) == 16
    assert r.meta["default_step_s"] == 0.002
    assert r.meta["largest_step_within_bounds_s"] >= r.meta["default_step_s"]


def test_pull_away_converges_at_first_order(validation_result):
    r = validation_result("step_convergence")
    for q, p in r.meta["order"]["pull_away"].items():
        assert 0.8 <= p <= 1.5, f"{q}: observed order {p:.2f}"
    table = r.series["table"]["pull_away"]
    steps = r.series["steps_s"]
    speed = [table[h]["speed_m_s"] for h in steps]
    assert speed == sorted(speed)       # every halving helps when no event depends on the grid
