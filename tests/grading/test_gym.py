"""EcoDrive-v0: Gymnasium's checker, determinism, the reward as the assignment's score, and the same
episode through the ROS sim's executor giving the same fuel, bit for bit."""

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import eco_sim.gym  # noqa: F401  (registers EcoDrive-v0)
from eco_sim.gym.env import OBSERVATION, EcoDriveEnv

ROOT = Path(__file__).resolve().parents[2]
LEVEL = ROOT / "config" / "assignments" / "road1_hold_80kmh.yaml"
UDDS_40 = Path(__file__).resolve().parent / "fixtures" / "udds_40s.yaml"


def cruise(obs):
    """A proportional cruise controller on the observation, gear by speed."""
    v, v_ref = float(obs[0]), float(obs[2])
    err = v_ref - v
    gear = 1 if v < 4 else 2 if v < 8 else 3 if v < 12 else 4 if v < 17 else 5
    if v_ref <= 0.0 and v < 0.5:
        return (0.0, 0.4, 1)
    return (min(max(0.25 + 0.4 * err, 0.0), 1.0), min(max(-0.3 * err, 0.0), 1.0) if err < -0.5 else 0.0,
            gear)


def episode(env, seed=0):
    obs, info = env.reset(seed=seed)
    u = env.unwrapped
    trajectory, rewards, actions = [obs], [], []
    done = False
    while not done:
        action = u.action(*cruise(obs))
        actions.append(u.driver_state(action))
        obs, r, terminated, truncated, info = env.step(action)
        trajectory.append(obs)
        rewards.append(r)
        done = terminated or truncated
    return np.array(trajectory), rewards, actions, info


def test_registered_and_passes_gymnasiums_checker():
    env = gym.make("EcoDrive-v0", assignment=str(LEVEL), duration_s=5.0)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (len(OBSERVATION),)
    assert env.action_space.shape == (3,)


def test_seeded_episodes_are_identical_and_rewards_sum_to_minus_the_score():
    env = EcoDriveEnv(LEVEL, duration_s=20.0)
    a = episode(env, seed=3)
    b = episode(env, seed=3)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    rewards, info = a[1], a[3]
    assert len(rewards) == 200                                    # 20 s of 0.1 s periods
    parts = info["parts"]
    assert -sum(rewards) == pytest.approx(parts["score"], rel=1e-9)
    assert parts["score"] == pytest.approx(10.0 * parts["fuel_l"] + 0.2 * parts["trace_rms_m_s"]
                                           + 0.01 * parts["jerk_rms_m_s3"] + 0.05 * parts["outside_band_s"])
    # holding 80 km/h over the first 20 s of road 1: within the 5 km/h band, fuel burnt
    assert parts["outside_band_s"] == 0.0 and parts["fuel_l"] > 0.0
    assert info["distance_m"] == pytest.approx(20.0 * 80 / 3.6, rel=0.05)


def test_the_same_episode_through_the_ros_sim_gives_the_same_fuel():
    """The env's actions, applied through the ROS sim's components on its deterministic executor
    (the replay API that ``eco-bag verify`` uses), give the same fuel and distance to the bit."""
    import rclpy

    from eco_sim.executor.cli import build_replay, replay_context

    env = EcoDriveEnv(UDDS_40)
    _, _, actions, info = episode(env)
    params = ROOT / "config" / "ros" / "eco_sim.yaml"
    context = replay_context(["gym-replay", "--ros-args", "--params-file", str(params)])
    nodes = []
    try:
        ex = build_replay(env.scenario, params, context=context, digest=None, nodes=nodes)
        for state in actions:
            ex.apply_driver_state(state)
            ex.advance(env.period_steps)
        fuel, distance = ex.ctx.get("fuel.fuel_used_l"), ex.ctx.get("body.position_m")
    finally:
        for n in reversed(nodes):
            n.destroy_node()
        rclpy.shutdown(context=context)
    assert info["fuel_used_l"] > 0.0
    assert fuel == info["fuel_used_l"] and distance == info["distance_m"]


def test_bad_duration_is_refused():
    with pytest.raises(ValueError, match="whole number of sample periods"):
        EcoDriveEnv(LEVEL, duration_s=0.05)
    env = EcoDriveEnv(LEVEL, duration_s=0.1)
    env.reset()
    env.step(env.action(0.0, 0.0, 5))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(env.action(0.0, 0.0, 5))
    assert math.isfinite(env.score.running())
