"""``eco-bag score``: the honest run is accepted and scored as the Gymnasium env scores the same
drive; a lighter car, a run cut short, a doctored message and an edited configuration are
rejected, each saying why."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from eco_driver.bag.reader import decoder, read_bag
from eco_driver.bag.writer import BagWriter
from eco_driver.grading.bag_score import score_bag
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ASSIGNMENT = HERE / "fixtures" / "udds_40s.yaml"
LEVEL = ROOT / "config" / "assignments" / "road1_hold_80kmh.yaml"

pytestmark = pytest.mark.timeout(300)


def eco_bag(*args):
    return subprocess.run([sys.executable, "-m", "eco_driver.bag.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_the_followers_run_is_accepted_with_its_score(bags):
    r = eco_bag("score", bags["follower"], "--assignment", ASSIGNMENT, "--json")
    assert r.returncode == 0, r.stdout + r.stderr
    v = json.loads(r.stdout)
    assert v["accepted"] and v["rejection"] is None and v["misses"] == 0
    assert v["verify"].startswith("identical:")
    s = v["score"]
    assert s["samples"] == 401                                   # 0..40 s every 0.1 s
    assert 0.0 < s["fuel_l"] < 0.2 and s["trace_rms_m_s"] < 0.5
    assert s["score"] == pytest.approx(sum(s["weights"][p] * s[p] for p in s["weights"]), rel=1e-12)
    text = eco_bag("score", bags["follower"], "--assignment", ASSIGNMENT)
    assert text.returncode == 0 and "ACCEPTED" in text.stdout and "fuel" in text.stdout


def test_the_gym_env_scores_the_same_drive_the_same(bags):
    """The cycle follower driving EcoDrive-v0 gives the bag's score: one scoring, one physics."""
    from eco_driver.cycle_follower import CycleFollower, DriveCycle, VehicleForFollower, load_gains
    from eco_sim.gym.env import EcoDriveEnv
    from eco_sim.models.engine_map import EngineMap

    env = EcoDriveEnv(ASSIGNMENT)
    sc = env.scenario
    f = CycleFollower(DriveCycle.from_csv(ROOT / "config/cycles/udds.csv"),
                      VehicleForFollower.from_params(sc.vehicle), EngineMap.from_json(sc.vehicle.engine.map_file),
                      load_gains(ROOT / "config/drivers/cycle_follower.yaml"), initial_gear=sc.initial.gear)
    env.reset(seed=0)
    done = False
    while not done:
        c = f.command(env.ctx.time_ns, env.ctx.get("body.speed_m_s"),
                      env.ctx.get("drivetrain.engine_speed_rad_s"))
        # the follower's command as its node publishes it (float64), not rounded to the float32
        # of env.action: a brake of 0.018208472158652796 would become 0.018208472058176994
        action = np.array([c.throttle, c.brake, c.gear / env.top_gear], dtype=np.float64)
        _, _, term, trunc, info = env.step(action)
        done = term or trunc
    bag = score_bag(bags["follower"], ASSIGNMENT, verify=False).score
    assert info["parts"]["fuel_l"] == pytest.approx(bag["fuel_l"], rel=1e-9)
    assert info["parts"]["score"] == pytest.approx(bag["score"], rel=1e-9)


def test_a_lighter_car_is_rejected_naming_the_mass(bags):
    r = eco_bag("score", bags["cheat_mass_900"], "--assignment", ASSIGNMENT)
    assert r.returncode == 1
    assert "REJECTED: the car differs" in r.stdout
    assert "vehicle.body.mass_kg is 900.0 in the bag, 1500.0 in the assignment" in r.stdout


def test_a_run_cut_short_is_rejected(bags):
    v = score_bag(bags["short_20s"], ASSIGNMENT)
    assert not v.accepted and "duration_s is 20.0 in the bag, 40.0 in the assignment" in v.rejection


def _copy_bag(src, dst, change):
    """Write ``src`` again as ``dst`` with ``change(topic, msg)`` applied to each decoded message
    (returning True when it changed it)."""
    from rclpy.serialization import serialize_message

    c = read_bag(src)
    decode = decoder(c)
    w = BagWriter(dst)
    for topic, type_name in c.topics.items():
        w.add_topic(topic, type_name)
    changed = 0
    for topic, log_ns, step, data in c.messages:
        msg = decode(topic, data)
        if change(topic, msg, step):
            changed += 1
            data = serialize_message(msg)
        w.write(topic, data, log_ns, step)
    w.close()
    assert changed
    return dst


def test_a_doctored_message_is_rejected_by_the_resimulation(bags, tmp_path):
    from eco_sim.assignments import load_assignment
    at_30_s = 30_000_000_000 // load_assignment(ASSIGNMENT).load_scenario().step_ns

    def less_fuel(topic, msg, step):
        if topic == "/dashboard" and step == at_30_s:
            msg.fuel_used_l *= 0.5
            return True
        return False
    doctored = _copy_bag(bags["follower"], tmp_path / "doctored", less_fuel)
    v = score_bag(doctored, ASSIGNMENT)
    assert not v.accepted
    assert "re-simulation does not match" in v.rejection and "fuel_used_l" in v.rejection


def test_an_edited_configuration_is_rejected(bags, tmp_path):
    def lighter(topic, msg, step):
        if topic == "/eco_sim/config":
            msg.data = msg.data.replace("mass_kg: 1500.0", "mass_kg: 900.0")
            return True
        return False
    edited = _copy_bag(bags["follower"], tmp_path / "edited", lighter)
    v = score_bag(edited, ASSIGNMENT)
    assert not v.accepted and "sha256 does not match" in v.rejection


def test_another_assignment_is_not_this_one(bags, tmp_path):
    v = score_bag(bags["follower"], LEVEL)
    assert not v.accepted and "road" in v.rejection
    not_a_bag = tmp_path / "empty"
    not_a_bag.mkdir()
    v = score_bag(not_a_bag, ASSIGNMENT)
    assert not v.accepted and "unreadable bag" in v.rejection
    shutil.rmtree(not_a_bag)
