"""The eco reference driver's drive of a level, recorded like a player's, and its ghost.

``eco-game par --bags [LEVEL ...]`` (and the game itself, the first time a level is played without
one) drives each level with the reference driver (:class:`~eco_driver.game.reference.AnticipatingDriver`)
through the real ROS sim and records it: ``eco-record`` (the game's topics), then
``sim --lockstep --lockstep-period 0.1 --stop-at-position FINISH`` as fast as possible, and the
driver as a node (:class:`ReferenceDriverNode`) that answers each control period's state with its
command. The lockstep sim applies each command at the step its state was published, exactly as the
headless par run (:func:`~eco_driver.game.reference.drive_reference`) sets it, so the bag is that
drive to the last bit: its fuel at the finish is the par (checked).

The ghost then comes from re-simulating the bag (:func:`eco_driver.game.ghost.ghost_of_bag`, with
``eco-bag verify``), as the player's best run's does. The cache folder ``<data>/reference/<level>/``
holds ``bag/``, ``ghost.json`` and ``reference.json`` (the level's digest, the drive scenario's
sha256, the par it must match, the verdict); it is fresh while those match the level files and
``pars.yaml``, and recorded again otherwise.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml

from eco_driver.game.ghost import ghost_of_bag, write_json
from eco_driver.game.levels import Level, Setup, drive_scenario, level_digest

NS_PER_S = 1_000_000_000
CONTROL_PERIOD_S = 0.1          # the reference driver's (eco_driver.game.reference.drive_reference)
RAD_S_PER_RPM = 2.0 * 3.141592653589793 / 60.0
TOPICS = ("/clock", "/dashboard", "/vehicle/state", "/driver/pedal_applied", "/driver/pedal_demand",
          "/eco_sim/config")


def scenario_sha256(level: Level) -> str:
    return hashlib.sha256(yaml.safe_dump(drive_scenario(level, Setup()), sort_keys=True).encode()).hexdigest()[:16]


def cache_dir(data: Path, level: Level) -> Path:
    return Path(data) / "reference" / level.name


def fresh(data: Path, level: Level, par: dict | None) -> bool:
    """The cached reference drive of ``level`` matches the level files, its scenario and its par."""
    meta_file = cache_dir(data, level) / "reference.json"
    if par is None or not meta_file.exists() or not (cache_dir(data, level) / "ghost.json").exists():
        return False
    try:
        meta = json.loads(meta_file.read_text())
    except ValueError:
        return False
    return (meta.get("digest") == level_digest(level) and meta.get("scenario_sha256") == scenario_sha256(level)
            and meta.get("par_fuel_l") == par.get("fuel_l") and meta.get("verdict", "").startswith("identical"))


def load_ghost(data: Path, level: Level, par: dict | None) -> list | None:
    """The reference ghost of ``level`` from the cache, if fresh; else None."""
    if not fresh(data, level, par):
        return None
    return json.loads((cache_dir(data, level) / "ghost.json").read_text())


class ReferenceDriverNode:
    """The reference driver as a ROS node (own context): joins /vehicle/state and
    /drivetrain/state by step and, at the first step of each control period, publishes its
    command for that step on /driver/pedal_demand — the command the lockstep sim waits for."""

    def __init__(self, level: Level, top_gear: int, initial_gear: int):
        import rclpy
        from eco_msgs.msg import DrivetrainState, PedalDemand, VehicleState
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        from eco_driver.game.reference import AnticipatingDriver
        from eco_driver.nodes.common import (COMMAND_QOS, DRIVETRAIN_STATE_TOPIC, PEDAL_DEMAND_TOPIC,
                                             STATE_QOS, VEHICLE_STATE_TOPIC, StepJoin, pedal_demand, stamp_ns)

        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("eco_reference_driver", context=self.context)
        self.driver = AnticipatingDriver(level, top_gear)
        self.driver.gear = initial_gear
        self.commands = 0
        pub = self.node.create_publisher(PedalDemand, PEDAL_DEMAND_TOPIC, COMMAND_QOS)
        period_ns = round(CONTROL_PERIOD_S * NS_PER_S)

        def ready(step, msgs):
            vs, ds = msgs[VEHICLE_STATE_TOPIC], msgs[DRIVETRAIN_STATE_TOPIC]
            t_ns = stamp_ns(vs.header.stamp)
            if t_ns % period_ns:
                return
            cmd = self.driver.command(t_ns / NS_PER_S, vs.position_m, vs.speed_m_s,
                                      ds.engine_speed_rad_s / RAD_S_PER_RPM)
            pub.publish(pedal_demand(cmd, step, t_ns))
            self.commands += 1

        topics = (VEHICLE_STATE_TOPIC, DRIVETRAIN_STATE_TOPIC)
        join = StepJoin(topics, ready)
        for topic, msg_type in zip(topics, (VehicleState, DrivetrainState)):
            self.node.create_subscription(msg_type, topic, lambda m, t=topic: join.add(t, m), STATE_QOS)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, name="eco-reference-driver", daemon=True)
        self.thread.start()

    def _spin(self):
        try:
            while self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except Exception:       # the context was shut down under the wait
            pass

    def close(self):
        self.context.try_shutdown()
        self.thread.join(timeout=2)
        try:
            self.node.destroy_node()
        except Exception:
            pass


def _wait_text(path: Path, text: str, proc, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        if proc.poll() is not None:
            raise RuntimeError(f"{path.name}: exited early: {path.read_text(errors='replace')[-800:]}")
        time.sleep(0.05)
    raise RuntimeError(f"no {text!r} in {path} within {timeout_s:g} s")


def _stop(proc, timeout_s: float = 30.0) -> None:
    if proc is not None and proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def record_reference(level: Level, par: dict, data: Path, params_file: Path, timeout_s: float = 600.0) -> dict:
    """Record the reference driver's drive of ``level`` into the cache, re-simulate it for the
    ghost, check it against the par; the ``reference.json`` written (raises RuntimeError when
    the drive cannot be recorded or does not match the par)."""
    from eco_driver.bag.reader import decoder, read_bag

    folder = cache_dir(data, level)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    scenario = drive_scenario(level, Setup())
    (folder / "scenario.yaml").write_text(yaml.safe_dump(scenario, sort_keys=False))
    env = dict(os.environ)
    t0 = time.monotonic()
    recorder = sim = node = None
    try:
        recorder = subprocess.Popen(
            ["eco-record", "-o", str(folder / "bag"), "--scenario", str(folder / "scenario.yaml"),
             "--driver", "eco reference driver (eco_driver.game.reference)", *TOPICS],
            stdout=subprocess.DEVNULL, stderr=open(folder / "recorder.log", "w"), env=env, start_new_session=True)
        _wait_text(folder / "recorder.log", "eco-record: recording to", recorder, 30)
        node = ReferenceDriverNode(level, len(scenario["vehicle_overrides"]["gearbox.gear_ratios"]),
                                   int(scenario["initial"]["gear"]))
        wait_for = [a for t in TOPICS if t not in ("/driver/pedal_demand", "/eco_sim/config") for a in ("--wait-for", t)]
        sim = subprocess.Popen(
            ["sim", "--config", str(params_file), "--scenario", str(folder / "scenario.yaml"), "--lockstep",
             "--lockstep-period", f"{CONTROL_PERIOD_S:g}", "--lockstep-timeout", "30", "--max-misses", "1",
             "--publish-period", "0.02", "--stop-at-position", repr(float(level.finish_m)), *wait_for,
             "--summary", str(folder / "sim.json")],
            stdout=subprocess.DEVNULL, stderr=open(folder / "sim.log", "w"), env=env, start_new_session=True)
        try:
            rc = sim.wait(timeout_s)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"{level.name}: the reference drive did not end within {timeout_s:g} s")
        if rc != 0:
            raise RuntimeError(f"{level.name}: the sim exited {rc}: {(folder / 'sim.log').read_text()[-800:]}")
        _stop(recorder)
    finally:
        _stop(sim)
        _stop(recorder)
        if node is not None:
            node.close()
    drive_s = time.monotonic() - t0
    verdict, ghost = ghost_of_bag(folder / "bag")
    c = read_bag(folder / "bag", {"/dashboard"})
    decode = decoder(c)
    last = None
    for topic, _, _, raw in c.by_topic("/dashboard"):
        last = decode(topic, raw)
    fuel = round(float(last.fuel_used_l), 6) if last is not None else None
    meta = {"level": level.name, "digest": level_digest(level), "scenario_sha256": scenario_sha256(level),
            "par_fuel_l": par.get("fuel_l"), "bag_fuel_l": fuel,
            "finish_time_s": round(last.header.stamp.sec + last.header.stamp.nanosec / NS_PER_S, 3) if last else None,
            "verdict": verdict.summary, "commands": node.commands if node else 0,
            "record_wall_s": round(drive_s, 1)}
    if not verdict.ok:
        raise RuntimeError(f"{level.name}: the reference bag does not verify: {verdict.summary}")
    if fuel != par.get("fuel_l"):
        raise RuntimeError(f"{level.name}: the reference bag used {fuel} L at the finish, the par "
                           f"(headless) is {par.get('fuel_l')} L: the ROS drive is not the par's")
    write_json(folder / "ghost.json", [list(p) for p in ghost])
    write_json(folder / "reference.json", meta)
    return meta


def main(argv=None) -> int:
    """``eco-game par --bags [LEVEL ...] [--data DIR] [--force]`` (see :mod:`eco_driver.game.par`)."""
    from eco_driver.game.levels import levels_dir, load_levels, load_pars
    from eco_driver.nodes.params import repo_root

    p = argparse.ArgumentParser(prog="eco-game par --bags", description=__doc__.split("\n\n")[0])
    p.add_argument("levels", nargs="*", help="level names (default: all)")
    p.add_argument("--data", default=None, help="the game's data folder (default bags/game): the cache is DATA/reference")
    p.add_argument("--folder", default=None, help="levels folder (default config/levels)")
    p.add_argument("--force", action="store_true", help="record again even when the cached drive is fresh")
    args = p.parse_args(argv)
    folder = Path(args.folder) if args.folder else levels_dir()
    data = Path(args.data) if args.data else repo_root() / "bags" / "game"
    levels = {lv.name: lv for lv in load_levels(folder)}
    pars = load_pars(folder)
    params_file = repo_root() / "config" / "ros" / "eco_sim.yaml"
    status = 0
    try:
        for n in args.levels or list(levels):
            status = max(status, _one(n, levels, pars, data, params_file, args.force))
    except KeyboardInterrupt:          # Ctrl-C, or the game stopping: the drive was not cached
        print("eco-game par --bags: interrupted; the drive was not cached", file=sys.stderr)
        return 0
    return status


def _one(n, levels, pars, data, params_file, force) -> int:
    if n not in levels:
        print(f"eco-game par --bags: no level {n!r} (levels: {', '.join(levels)})", file=sys.stderr)
        return 2
    lv = levels[n]
    if pars.get(n) is None:
        print(f"eco-game par --bags: {n}: no par in pars.yaml; run `eco-game par {n}` first", file=sys.stderr)
        return 1
    if not force and fresh(data, lv, pars[n]):
        print(f"eco-game par --bags: {n:10s} reference bag fresh ({cache_dir(data, lv)})")
        return 0
    try:
        meta = record_reference(lv, pars[n], data, params_file)
    except RuntimeError as e:
        print(f"eco-game par --bags: {e}", file=sys.stderr)
        return 1
    print(f"eco-game par --bags: {n:10s} recorded {cache_dir(data, lv) / 'bag'}: {meta['verdict']}; "
          f"fuel {meta['bag_fuel_l']} L = par; finish at {meta['finish_time_s']} s "
          f"[{meta['record_wall_s']} s]", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
