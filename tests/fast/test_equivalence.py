"""The compiled fast path (eco_sim.fast) against the Python reference path, bit for bit.

Every shipped scenario (config/scenarios/*.yaml) on both vehicle presets runs once on each engine;
the recorded signals at every output step, the event sequence (time, block, witness, new mode:
every gear and clutch change) and the final states and modes must be equal — not within a
tolerance: the kernel does the reference's operations in its order, so its doubles are the same.
The cycle follower drives UDDS on both engines the same way. The kernel of each diagram shape is
compiled once per session (memoised in the process; numba's disk cache serves later sessions).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import pytest

from eco_sim.config.scenario import load_scenario
from eco_sim.scenario.runner import build_simulation, run

pytest.importorskip("numba")

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "config" / "scenarios").glob("*.yaml"))
PRESETS = {"report": ROOT / "config" / "vehicles" / "eco_academy_table3.yaml",
           "hatchback": ROOT / "config" / "vehicles" / "hatchback.yaml"}
LONG_S = 120.0
"""Scenarios longer than this run their first LONG_S seconds (UDDS: its schedule is all zero)."""


def _same(a, b) -> bool:
    """Equal floats, NaN equal to NaN (the dashboard's undefined consumption at rest)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b and (not isinstance(a, float) or math.copysign(1.0, a) == math.copysign(1.0, b))


def _scenario(path: Path, preset: str):
    overrides = [f"vehicle={PRESETS[preset]}"] if preset != "report" else []
    s = load_scenario(path, overrides)
    if s.duration_s > LONG_S:
        s = load_scenario(path, overrides + [f"duration_s={LONG_S!r}"])
    return s


def _run(scenario, engine):
    sim, ctx = build_simulation(scenario, engine=engine)
    assert sim.engine == engine, sim.engine_note
    result = run(sim, ctx, scenario.step_count, scenario.output_decimation * 25)
    return sim, ctx, result


@pytest.mark.parametrize("preset", sorted(PRESETS))
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_scenario_is_bit_identical_on_the_compiled_path(path, preset):
    scenario = _scenario(path, preset)
    _, ref_ctx, ref = _run(scenario, "python")
    _, fast_ctx, fast = _run(scenario, "numba")
    assert fast.steps == ref.steps and fast.times_ns == ref.times_ns
    for i, (r, f) in enumerate(zip(ref.rows, fast.rows)):
        bad = [n for n, a, b in zip(ref.signal_names, r, f) if not _same(a, b)]
        assert not bad, f"step {ref.steps[i]}: {bad[:5]} differ"
    assert fast.events == ref.events          # every gear and clutch change, same time and mode
    assert fast_ctx.states == ref_ctx.states and fast_ctx.modes == ref_ctx.modes
    assert fast_ctx.time_ns == ref_ctx.time_ns and fast_ctx.step == ref_ctx.step
    if path.stem == "pull_away_flat":
        assert len(ref.events) >= 8           # the drive shifts and locks: events were compared


def test_the_cycle_follower_drives_udds_the_same_on_both_engines():
    from eco_driver.cycle_follower import DriveCycle, FollowerGains
    from eco_driver.headless import follow_cycle
    from eco_sim.batch import _truncated
    cycle = _truncated(DriveCycle.from_csv(ROOT / "config" / "cycles" / "udds.csv"), 200.0)
    scenario = load_scenario(ROOT / "config" / "scenarios" / "udds_drive.yaml",
                             [f"duration_s={cycle.duration_s!r}"])
    ref = follow_cycle(scenario, cycle, FollowerGains())
    fast = follow_cycle(scenario, cycle, FollowerGains(), engine="numba")
    assert ref.distance_m > 500.0             # it drove: the first hills of UDDS
    assert (fast.fuel_l, fast.distance_m, fast.duration_s) == (ref.fuel_l, ref.distance_m,
                                                                ref.duration_s)
    assert fast.commands == ref.commands
    assert fast.trace_error.rms_m_s == ref.trace_error.rms_m_s


def test_a_block_without_compiled_form_runs_on_the_reference_path_and_says_so():
    from eco_sim.framework.block import SinkBlock
    from eco_sim.framework.diagram import DiagramBuilder

    class SpeedLog(SinkBlock):
        input_ports = ("speed_m_s",)

        def initial_state(self):
            return 0.0

        def update(self, t_s, x, u):
            return max(x, u[0])

    scenario = _scenario(ROOT / "config" / "scenarios" / "pull_away_flat.yaml", "report")
    builder = DiagramBuilder()
    builder.add(SpeedLog("speed_log"))
    with pytest.warns(RuntimeWarning, match=r"numba engine cannot run .*'speed_log'.*sink.*"
                                            r"Python reference path"):
        sim, ctx = build_simulation(scenario, builder=builder, engine="numba")
    assert sim.engine == "python" and "speed_log" in sim.engine_note
    sim.advance(ctx, 4000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        builder = DiagramBuilder()
        builder.add(SpeedLog("speed_log"))
        ref_sim, ref_ctx = build_simulation(scenario, builder=builder)
    ref_sim.advance(ref_ctx, 4000)
    assert ctx.states == ref_ctx.states and ctx.state_of("speed_log") > 5.0


def test_unknown_engine_is_an_error():
    scenario = _scenario(ROOT / "config" / "scenarios" / "hold_on_slope.yaml", "report")
    with pytest.raises(ValueError, match="engine must be 'python' or 'numba', got 'gpu'"):
        build_simulation(scenario, engine="gpu")


def test_the_report_steady_tyre_is_bit_identical_too():
    scenario = _scenario(ROOT / "config" / "scenarios" / "road1_80kmh.yaml", "report")
    runs = []
    for engine in ("python", "numba"):
        sim, ctx = build_simulation(scenario, tyre_model="steady", engine=engine)
        assert sim.engine == engine and type(sim.diagram.block("tyre")).__name__ == "SteadySlipTyreBlock"
        sim.advance(ctx, scenario.step_count)
        runs.append(ctx)
    ref, fast = runs
    assert fast.states == ref.states and fast.modes == ref.modes and fast.events == ref.events
    assert all(_same(a, b) for a, b in zip(ref.signals, fast.signals))
    assert ref.get("body.position_m") > 1000.0      # 100 s coasting from 80 km/h
