"""Past the road's end the ROS sim says so, as ``eco-sim run`` does: one log line, and in
/diagnostics (``road_end``, ``beyond_road_end_m``, WARN) and the summary, at the same sim time as
the headless run's ``road end`` line (both look at the 20-step publication grid)."""

import re

from eco_sim.config.scenario import load_scenario
from eco_sim.models.road import Road
from eco_sim.scenario.runner import run_scenario


def test_the_ros_sim_says_when_the_car_passes_the_roads_end(rt, tmp_path):
    road = tmp_path / "two_metres.yaml"
    road.write_text("x_m: [0.0, 2.0]\ny_m: [0.0, 0.0]\nz_m: [0.0, 0.0]\n")
    summary = tmp_path / "road_end.json"
    proc = rt.start_sim("--scenario", rt.SHORT, "--set", f"road={road}", summary=summary)
    try:
        code, out = rt.finish(proc, 120)
    finally:
        rt.stop(proc)
    assert code == 0, out
    lines = [line for line in out.splitlines() if "road end:" in line]
    assert len(lines) == 1, out                                      # logged once
    m = re.search(r"the road is 2\.0 m long; the car passed its end at t = ([0-9.]+) s", lines[0])
    assert m, lines[0]

    scenario = load_scenario(rt.SHORT, [f"road={road}"])
    result = run_scenario(scenario)
    r = Road.from_params(scenario.road)
    positions = result.column("body.position_m")
    first = next(i for i, x in enumerate(positions) if r.beyond_end_m(x) > 0.0)
    assert m.group(1) == f"{result.times_s[first]:.3f}"             # as eco-sim run says

    import json
    end = json.loads(summary.read_text())["road_end"]
    assert end["road_end"] == f"passed at t = {m.group(1)} s"
    assert float(end["beyond_road_end_m"]) == round(r.beyond_end_m(positions[-1]), 1)


def test_on_the_road_nothing_is_said(rt, tmp_path):
    s = rt.run_sim(tmp_path, "--scenario", rt.SHORT, name="on_road")
    assert s["road_end"] == {"road_end": "not reached"}
