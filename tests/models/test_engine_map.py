"""Engine maps (§5.2): bilinear, exact at the nodes, clamped outside the grid (bug 6)."""

import json

import pytest

from eco_sim.errors import ConfigError
from eco_sim.models.engine_map import EngineMap

SPEED = [0.0, 100.0, 200.0, 300.0]
THROTTLE = [0.0, 0.5, 1.0]
TORQUE = [[10.0, 20.0, 30.0, 40.0], [50.0, 70.0, 90.0, 60.0], [80.0, 120.0, 150.0, 100.0]]
FUEL = [[0.3, 0.4, 0.5, 0.6], [1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0]]


@pytest.fixture
def m():
    return EngineMap(SPEED, THROTTLE, TORQUE, FUEL)


def test_exact_at_every_node(m):
    for j, a in enumerate(THROTTLE):
        for i, w in enumerate(SPEED):
            assert m.lookup(w, a) == (TORQUE[j][i], FUEL[j][i])


def test_bilinear_inside_a_cell(m):
    # cell speed 100..200, throttle 0.5..1, at (125, 0.6): fs = 0.25, ft = 0.2
    t_lo = 0.75 * 70.0 + 0.25 * 90.0
    t_hi = 0.75 * 120.0 + 0.25 * 150.0
    assert m.torque_nm_at(125.0, 0.6) == pytest.approx(0.8 * t_lo + 0.2 * t_hi, rel=1e-14)
    f_lo = 0.75 * 2.0 + 0.25 * 3.0
    f_hi = 0.75 * 4.0 + 0.25 * 6.0
    assert m.fuel_g_s_at(125.0, 0.6) == pytest.approx(0.8 * f_lo + 0.2 * f_hi, rel=1e-14)


@pytest.mark.parametrize("w, a, node", [
    (-50.0, 0.5, (0, 1)), (900.0, 0.5, (3, 1)), (100.0, -0.3, (1, 0)), (100.0, 1.7, (1, 2)),
    (-1.0, -1.0, (0, 0)), (1e9, 1e9, (3, 2)),
])
def test_clamped_outside_the_grid(m, w, a, node):
    i, j = node
    assert m.lookup(w, a) == (TORQUE[j][i], FUEL[j][i])


def test_uneven_axis_uses_bisection_with_the_same_result():
    speed = [0.0, 50.0, 200.0, 300.0]
    m = EngineMap(speed, THROTTLE, TORQUE, FUEL)
    assert not m.speed.even and m.throttle.even
    assert m.torque_nm_at(125.0, 0.0) == pytest.approx(20.0 + 0.5 * 10.0, rel=1e-14)
    assert m.torque_nm_at(50.0, 1.0) == 120.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(speed_rad_s=[0.0, 0.0, 1.0, 2.0]), r"speed\[1\].*strictly increasing"),
    (dict(throttle=[0.0]), "at least two grid values"),
    (dict(throttle=[0.0, float("nan"), 1.0]), r"throttle\[1\]"),
    (dict(torque_nm=TORQUE[:2]), "3 rows"),
    (dict(fuel_g_s=[FUEL[0], FUEL[1], FUEL[2][:3]]), r"fuel\[2\].*4 values"),
    (dict(torque_nm=[TORQUE[0], TORQUE[1], [1.0, 2.0, "x", 4.0]]), r"torque\[2\]\[2\]"),
])
def test_bad_maps_rejected(kwargs, match):
    args = dict(speed_rad_s=SPEED, throttle=THROTTLE, torque_nm=TORQUE, fuel_g_s=FUEL)
    args.update(kwargs)
    with pytest.raises(ConfigError, match=match):
        EngineMap(**args)


def test_json_loading_and_its_errors(tmp_path):
    good = tmp_path / "e.json"
    good.write_text(json.dumps(dict(speed=SPEED, throttle=THROTTLE, torque=TORQUE, fuel=FUEL)))
    assert EngineMap.from_json(good).torque_nm_at(300.0, 1.0) == 100.0
    missing = tmp_path / "m.json"
    missing.write_text(json.dumps(dict(speed=SPEED, throttle=THROTTLE, torque=TORQUE)))
    with pytest.raises(ConfigError, match=r"m\.json: field 'fuel'"):
        EngineMap.from_json(missing)
    extra = tmp_path / "x.json"
    extra.write_text(json.dumps(dict(speed=SPEED, throttle=THROTTLE, torque=TORQUE, fuel=FUEL, rpm=1)))
    with pytest.raises(ConfigError, match="field 'rpm'"):
        EngineMap.from_json(extra)
    broken = tmp_path / "b.json"
    broken.write_text("{")
    with pytest.raises(ConfigError, match="valid JSON"):
        EngineMap.from_json(broken)
    with pytest.raises(ConfigError, match="readable"):
        EngineMap.from_json(tmp_path / "none.json")


def test_seed_map_facts(seed_map):
    """Facts from data/seed_engine/SOURCE.md: 90 × 70 grid, 10π N m at zero throttle, clamped fuel."""
    assert (seed_map.speed.n, seed_map.throttle.n) == (90, 70)
    assert seed_map.speed.even and seed_map.throttle.even
    for w in (-100.0, 0.0, 78.54, 400.0, 700.0):
        assert seed_map.torque_nm_at(w, 0.0) == pytest.approx(31.4159, abs=1e-4)
    # the original extrapolated to -1.20 g/s at (700 rad/s, throttle -0.1); clamped it is the
    # throttle-0 edge value, 0.300 g/s
    assert seed_map.fuel_g_s_at(700.0, -0.1) == pytest.approx(seed_map.fuel_g_s_at(664.97, 0.0))
    assert seed_map.fuel_g_s_at(700.0, -0.1) == pytest.approx(0.300, abs=1e-3)
    peak = max(seed_map.torque_nm_at(w, 1.0) for w in seed_map.speed.values)
    assert peak == pytest.approx(302.907, abs=1e-3)
