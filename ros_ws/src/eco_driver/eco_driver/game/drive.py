"""One drive of the game: the sim and the recorder as processes, and the scoring of the bag.

A drive is a folder ``<data>/drives/<id>/`` holding ``scenario.yaml`` (the level with the set-up,
:func:`eco_driver.game.levels.drive_scenario`), the bag ``bag/``, the sim's ``sim.json`` summary,
the plot ``plot.png`` (``eco-bag plot``) and ``result.json``. The recorder starts first; the sim
runs the scenario in real time with an external driver (the game's node is its only publisher of
``/driver/pedal_demand``) and waits until every recorded topic has its subscriber, so the bag holds
the drive from step 0. ``record="game"`` records only :data:`GAME_TOPICS` (what scoring, the plot
and verify need), which costs a classroom less. The sim ends the drive by itself, the way it ends
any run: at the finish line (``sim --stop-at-position``: the first publication at or past it) or at
the level's time limit (the sim's duration); it publishes its last state, waits until the recorder
has acknowledged everything and writes its summary, and only then is the recorder stopped. No
signal and no timing guess decide what the bag holds: its last state is the finish. Only an
abandoned drive (the page closed, Esc, the server stopped) stops the sim with SIGINT.

Scoring (:func:`score_bag`) reads the bag after ``eco-bag verify`` has re-simulated it: the samples of
``/vehicle/state`` and ``/dashboard`` of the same step go through :class:`~eco_driver.game.rules.DriveTracker`,
the recorded positions every 0.5 s of sim time come with it (the game's ghosts come from the
re-simulation instead: :mod:`eco_driver.game.ghost`).
"""

from __future__ import annotations

import asyncio
import json
import os
import signal
import sys
from pathlib import Path

import yaml

from eco_driver.game.levels import Level
from eco_driver.game.rules import DriveTracker

RECORDED_TOPICS = ("/clock", "/odom", "/joint_states", "/dashboard", "/diagnostics", "/engine/state",
                   "/drivetrain/state", "/wheel/state", "/vehicle/state", "/road/state",
                   "/controller/state", "/driver/pedal_applied")
GAME_TOPICS = ("/clock", "/dashboard", "/vehicle/state", "/driver/pedal_applied", "/driver/pedal_demand",
               "/eco_sim/config")
"""``--record game``: what the game, the plot and verify need (a classroom of many players)."""
NS_PER_S = 1_000_000_000


async def _wait_line(proc, stream_path: Path, text: str, timeout_s: float) -> None:
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout_s
    while loop.time() < deadline:
        if stream_path.exists() and text in stream_path.read_text(errors="replace"):
            return
        if proc.returncode is not None:
            raise RuntimeError(f"{stream_path.stem} exited early: {stream_path.read_text()[-800:]}")
        await asyncio.sleep(0.05)
    raise RuntimeError(f"no {text!r} in {stream_path} within {timeout_s} s")


async def stop_process(proc, sig=signal.SIGINT, timeout_s: float = 15.0) -> int | None:
    if proc is None:
        return None
    if proc.returncode is None:
        try:
            proc.send_signal(sig)
        except ProcessLookupError:
            pass
        try:
            await asyncio.wait_for(proc.wait(), timeout_s)
        except asyncio.TimeoutError:
            proc.kill()
            await proc.wait()
    return proc.returncode


class DriveProcesses:
    """The recorder and the sim of one drive, in the player's DDS domain."""

    def __init__(self, folder: Path, env: dict, params_file: Path, realtime: float, publish_period_s: float,
                 record: str = "all", finish_m: float | None = None):
        self.record = record
        self.finish_m = finish_m
        self.folder = folder
        self.env = env
        self.params_file = params_file
        self.realtime = realtime
        self.publish_period_s = publish_period_s
        self.recorder = None
        self.sim = None
        self.bag = folder / "bag"

    async def start(self) -> None:
        scenario = self.folder / "scenario.yaml"
        rec_log = self.folder / "recorder.log"
        self.recorder = await asyncio.create_subprocess_exec(
            "eco-record", "-o", str(self.bag), "--scenario", str(scenario), "--driver", "eco-game (browser)",
            *(GAME_TOPICS if self.record == "game" else ()),
            stdout=open(self.folder / "recorder.out", "w"), stderr=open(rec_log, "w"),
            env=self.env, start_new_session=True)
        await _wait_line(self.recorder, rec_log, "eco-record: recording to", 30)
        topics = [t for t in GAME_TOPICS if t in RECORDED_TOPICS] if self.record == "game" else RECORDED_TOPICS
        wait_for = [a for t in topics for a in ("--wait-for", t)]
        self.sim = await asyncio.create_subprocess_exec(
            "sim", "--config", str(self.params_file), "--scenario", str(scenario), "--external-driver",
            "--realtime", f"{self.realtime:g}", "--publish-period", f"{self.publish_period_s:g}",
            *wait_for, "--summary", str(self.folder / "sim.json"),
            *(("--stop-at-position", repr(float(self.finish_m))) if self.finish_m is not None else ()),
            stdout=open(self.folder / "sim.out", "w"), stderr=open(self.folder / "sim.log", "w"),
            env=self.env, start_new_session=True)

    async def finish(self, timeout_s: float = 60.0) -> bool:
        """The drive has ended in the sim (finish line or time limit): wait until the sim has
        exited by itself (its last state acknowledged by the recorder, its summary written), then
        stop the recorder. Whether the sim ended by itself with exit status 0 (else, after
        ``timeout_s``, it was stopped like an abandoned drive)."""
        ok = True
        if self.sim is not None and self.sim.returncode is None:
            try:
                await asyncio.wait_for(self.sim.wait(), timeout_s)
            except asyncio.TimeoutError:
                ok = False
                await stop_process(self.sim, signal.SIGINT, 20)
        ok = ok and self.sim is not None and self.sim.returncode == 0
        await stop_process(self.recorder, signal.SIGINT, 30)
        return ok

    async def stop(self) -> None:
        """An abandoned drive: SIGINT to the sim first (it ends its run and waits, briefly, for
        the recorder's acknowledgements), the recorder last."""
        await stop_process(self.sim, signal.SIGINT, 20)
        await stop_process(self.recorder, signal.SIGINT, 30)

    def kill(self) -> None:
        for p in (self.sim, self.recorder):
            if p is not None and p.returncode is None:
                try:
                    p.send_signal(signal.SIGINT)
                except ProcessLookupError:
                    pass


async def run_tool(env: dict, *args) -> tuple[int, str, str]:
    proc = await asyncio.create_subprocess_exec(*args, stdout=asyncio.subprocess.PIPE,
                                                stderr=asyncio.subprocess.PIPE, env=env)
    out, err = await proc.communicate()
    return proc.returncode, out.decode(errors="replace").strip(), err.decode(errors="replace").strip()


def score_bag(bag: Path, level: Level, par_fuel_l: float | None) -> tuple[dict, list]:
    """(result, recorded positions every 0.5 s) of a recorded drive: the rules on the bag's samples."""
    from eco_driver.bag.reader import decoder, read_bag

    c = read_bag(bag, {"/vehicle/state", "/dashboard"})
    decode = decoder(c)
    positions = {}
    for topic, _, step, data in c.by_topic("/vehicle/state"):
        m = decode(topic, data)
        positions[int(m.step)] = (float(m.position_m), float(m.speed_m_s))
    tracker = DriveTracker(level)
    ghost = []
    next_ghost = 0.0
    for topic, _, step, data in c.by_topic("/dashboard"):
        m = decode(topic, data)
        p = positions.get(int(m.step))
        if p is None:
            continue
        t_s = (m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec) / NS_PER_S
        tracker.feed(t_s, p[0], p[1], float(m.fuel_used_l))
        if t_s >= next_ghost:
            ghost.append((round(t_s, 3), round(p[0], 2)))
            next_ghost += 0.5
    return tracker.result(par_fuel_l), ghost


def write_json(path: Path, data) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)
