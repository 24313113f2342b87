"""``eco-game``: the Eco Academy driving game in the browser, on the ROS sim.

::

    eco-game par [LEVEL ...] [--check]      (the levels' fuel pars: eco_driver.game.par)
    eco-game [--players N] [--host ADDR] [--port 8765] [--domain-base D] [--data DIR]
             [--realtime FACTOR] [--publish-period S] [--watchdog-s S] [--unlock-all] [--record all|game]

Serves the page (``eco_driver/game/static``: plain HTML, CSS and JavaScript on a canvas) and a
WebSocket (``/ws?player=K``) on 127.0.0.1 unless ``--host`` opens it (a warning is logged). Each
player K (0..N−1) has a node ``eco_game`` of its own in DDS domain ``D + K`` (``--domain-base``,
default ``ROS_DOMAIN_ID``), and each drive its own sim and recorder in that domain
(:mod:`eco_driver.game.drive`): the players never share a topic. The node subscribes to
``/dashboard`` and ``/vehicle/state`` and publishes the player's ``eco_msgs/PedalDemand`` on
``/driver/pedal_demand`` — on every change of the input from the page and 20 times a second — like any driver.
One thread serves every player's node (:class:`RosPoller`: it takes their messages every 10 ms
and hands the event loop all the states of a poll at once), so a player costs the server its
messages, not an executor of its own.

Safe stop (the teleops' rules): no input from the page for ``--watchdog-s`` of sim time (the page
sends its pedals at least 20 times a second) → throttle 0, full brake; a closed page → throttle 0,
full brake, and the drive is abandoned (its bag is closed, not scored). Ctrl-C or SIGTERM: every
drive is stopped the same way, the bags closed, exit 0.

Every message from the page is validated (:mod:`eco_driver.game.protocol`); dropped messages are
counted per player and logged every 10 s while any are. Files are served only from the package's
``static`` folder, plus each finished drive's plot by its id.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import logging
import math
import os
import shutil
import signal
import sys
import threading
import time
from dataclasses import asdict
from datetime import datetime, timezone
from pathlib import Path

import yaml

from eco_driver.command import PedalCommand, Watchdog
from eco_driver.game import protocol, reference_bag
from eco_driver.game.drive import DriveProcesses, run_tool, score_bag, stop_process, write_json
from eco_driver.game.leaderboard import Leaderboard
from eco_driver.game.levels import (GEAR_SETS, Level, Setup, drive_scenario, levels_dir, load_levels, load_pars,
                                    vehicle_presets)
from eco_driver.game.rules import DriveTracker
from eco_driver.nodes.params import repo_root

STATIC_DIR = Path(__file__).resolve().parent / "static"
NS_PER_S = 1_000_000_000
log = logging.getLogger("eco-game")


POLL_PERIOD_S = 0.01
"""How often the ROS thread takes the players' new messages [s, wall]: at most this much latency."""
TICK_PERIOD_S = 0.05
"""The pedals are re-published at least this often during a drive (20 Hz, as the teleops) [s, wall]."""


class RosPoller:
    """The one thread that serves every player's node: each :data:`POLL_PERIOD_S` it takes the
    messages that have arrived on their subscriptions (rclpy's ``take_message``, as an executor
    does, without an executor's wait set rebuilt per player and per message) and runs their
    20 Hz pedal re-publication."""

    def __init__(self, loop):
        self.loop = loop
        self.outbox = []                # (function, args) for the event loop, handed over once a poll
        self.nodes: list["PlayerNode"] = []
        self.lock = threading.Lock()
        self.stopped = threading.Event()
        self.thread = threading.Thread(target=self._run, name="eco-game-ros", daemon=True)
        self.thread.start()

    def add(self, node: "PlayerNode") -> None:
        with self.lock:
            self.nodes.append(node)

    def post(self, fn, *args) -> None:
        """Run ``fn(*args)`` in the event loop after this poll (one wake-up of the loop per poll
        for all players, not one per message)."""
        self.outbox.append((fn, args))

    @staticmethod
    def _run_posted(batch):
        for fn, args in batch:
            fn(*args)

    def _run(self):
        while not self.stopped.is_set():
            t0 = time.monotonic()
            with self.lock:
                nodes = list(self.nodes)
            for n in nodes:
                try:
                    n.poll(t0)
                except Exception as e:      # a context shut down under the take: that player is closing
                    if not n.closed:
                        log.error("player node in domain %d: %s", n.domain_id, e)
            if self.outbox:
                batch, self.outbox = self.outbox, []
                try:
                    self.loop.call_soon_threadsafe(self._run_posted, batch)
                except RuntimeError:        # the loop has closed: the game is stopping
                    pass
            self.stopped.wait(max(0.0, POLL_PERIOD_S - (time.monotonic() - t0)))

    def close(self):
        self.stopped.set()
        self.thread.join(timeout=2)


def _take_all(sub):
    """Every message waiting on ``sub``, oldest first."""
    out = []
    with sub.handle:
        while True:
            r = sub.handle.take_message(sub.msg_type, sub.raw)
            if r is None:
                return out
            out.append(r[0])


class PlayerNode:
    """The ROS side of one player: a node in its own context (its DDS domain), polled by the
    game's :class:`RosPoller`."""

    def __init__(self, domain_id: int, on_state, watchdog_s: float, poller: RosPoller):
        import rclpy
        from eco_msgs.msg import Dashboard, PedalDemand, VehicleState
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        from eco_driver.nodes.common import COMMAND_QOS, PEDAL_DEMAND_TOPIC, STATE_QOS

        self.domain_id = domain_id
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node("eco_game", context=self.context)
        self.pub = self.node.create_publisher(PedalDemand, PEDAL_DEMAND_TOPIC, COMMAND_QOS)
        self.dashboard_sub = self.node.create_subscription(Dashboard, "/dashboard", lambda m: None, STATE_QOS)
        self.vehicle_sub = self.node.create_subscription(VehicleState, "/vehicle/state", lambda m: None, STATE_QOS)
        self.on_state = on_state
        self.lock = threading.Lock()
        self.command = PedalCommand().safe_stop()
        self.watchdog = Watchdog(int(watchdog_s * NS_PER_S), 1.0)
        self.active = False            # a drive is on: publish
        self.closed = False
        self.t_ns = 0
        self.step = 0
        self.positions: dict[int, tuple[float, float]] = {}
        self.position = (0.0, 0.0)
        self.waiting = []              # dashboards whose /vehicle/state of the same step is not in yet
        self.next_tick = 0.0
        self.last_sent = None          # the command published last (the page repeats it 40 times a second)
        poller.add(self)

    def poll(self, now: float) -> None:
        if self.closed:
            return
        for msg in _take_all(self.vehicle_sub):
            self._on_vehicle(msg)
        held, self.waiting = self.waiting, []
        for msg in held:                # waited one poll for its position: goes now in any case
            self._on_dashboard(msg)
        fresh = _take_all(self.dashboard_sub)
        for i, msg in enumerate(fresh):
            if i == len(fresh) - 1 and int(msg.step) not in self.positions:
                self.waiting = [msg]    # its /vehicle/state may come with the next poll
                break
            self._on_dashboard(msg)
        if now >= self.next_tick:
            self.next_tick = now + TICK_PERIOD_S
            self._tick()

    def _on_vehicle(self, msg):
        self.positions[int(msg.step)] = (float(msg.position_m), float(msg.speed_m_s))
        if len(self.positions) > 64:
            for k in sorted(self.positions)[:32]:
                del self.positions[k]

    def _on_dashboard(self, msg):
        self.t_ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
        self.step = int(msg.step)
        self.watchdog.start(self.t_ns)
        self.position = self.positions.get(self.step, self.position)
        self.on_state(msg, self.position, self.t_ns)

    def _publish(self, cmd: PedalCommand):
        from eco_driver.nodes.common import pedal_demand
        if self.closed:
            return
        self.pub.publish(pedal_demand(cmd, self.step, self.t_ns))
        self.last_sent = cmd

    def _tick(self):
        with self.lock:
            if not self.active:
                return
            cmd = self.watchdog.apply(self.command, self.t_ns)
            self._publish(cmd)

    def input(self, cmd: PedalCommand):
        with self.lock:
            self.command = cmd
            self.watchdog.feed(self.t_ns)
            if self.active and cmd != self.last_sent:     # a change at once; the same again at the tick
                self._publish(cmd)

    def begin(self):
        with self.lock:
            self.command = PedalCommand(brake=1.0)
            self.watchdog = Watchdog(self.watchdog.timeout_ns, 1.0)
            self.positions.clear()
            self.position = (0.0, 0.0)
            self.t_ns = self.step = 0
            self.active = True

    def safe_stop(self, keep_active: bool = False):
        with self.lock:
            self.command = self.command.safe_stop()
            self._publish(self.command)
            self.active = keep_active

    def close(self):
        try:
            self.safe_stop()
        except Exception:
            pass
        with self.lock:
            self.closed = True
        try:
            self.node.destroy_node()
        except Exception:
            pass
        self.context.try_shutdown()


class Player:
    """One player slot: its node, its page (one WebSocket at a time), its drive."""

    def __init__(self, game: "Game", index: int, domain_id: int):
        self.game = game
        self.index = index
        self.domain_id = domain_id
        self.loop = game.loop
        self.ws = None
        self.outq: asyncio.Queue | None = None
        self.rate = protocol.RateLimit()
        self.dropped = {k: 0 for k in protocol.DROP_KINDS}
        self.drive = None
        self.name = "player"
        self.node = PlayerNode(domain_id, self._state_from_ros, game.args.watchdog_s, game.poller)
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id))

    # -- ROS thread → page -------------------------------------------------------------------
    def _state_from_ros(self, msg, position, t_ns):
        d = self.drive
        if d is None or d.get("phase") not in ("starting", "driving"):
            return
        t_s = t_ns / NS_PER_S
        tracker: DriveTracker = d["tracker"]
        tracker.feed(t_s, position[0], position[1], float(msg.fuel_used_l))
        level: Level = d["level"]

        def num(v):
            return float(v) if math.isfinite(v) else None      # full precision: the page rounds once
        state = {"type": "state", "t_s": t_s, "step": int(msg.step),
                 "speed_km_h": num(msg.speed_km_h), "rpm": num(msg.engine_speed_rpm), "gear": int(msg.gear),
                 "throttle": num(msg.throttle), "brake": num(msg.brake),
                 "instant_l_100km": num(msg.instant_l_100km), "average_l_100km": num(msg.average_l_100km),
                 "fuel_l": num(msg.fuel_used_l), "distance_m": num(msg.distance_m),
                 "position_m": num(position[0]), "limit_km_h": level.limit_km_h(position[0]),
                 "penalties": tracker.penalties, "red_lights": len(tracker.red_lights),
                 "speeding_s": round(tracker.speeding_s, 2), "finished": tracker.finished,
                 "wall_ms": time.time() * 1000.0}
        self.game.poller.post(self._push_state, state, tracker.finished)

    def _push_state(self, state, finished):
        d = self.drive
        if d is None:
            return
        if d["phase"] == "starting":
            d["phase"] = "driving"
            self.send({"type": "drive", "phase": "driving", "level": d["level"].name})
        self.send(state)

    def send(self, obj):
        ws, q = self.ws, self.outq
        if ws is not None and not ws.closed and q is not None:
            q.put_nowait(json.dumps(obj, allow_nan=False))

    async def sender(self, ws, q: asyncio.Queue):
        """The page's messages, in order, by one task per connection (not a task per message)."""
        while True:
            text = await q.get()
            try:
                await ws.send_str(text)
            except (ConnectionError, RuntimeError):
                pass

    # -- page → ROS -------------------------------------------------------------------------
    def handle(self, text) -> None:
        if not self.rate.allow():
            self.dropped["rate"] += 1
            return
        try:
            msg = protocol.parse(text)
        except protocol.Dropped as e:
            self.dropped[e.kind] += 1
            log.debug("player %d: dropped (%s): %s", self.index, e.kind, e)
            return
        t = msg["type"]
        if t == "input":
            d = self.drive
            if d is not None and d["phase"] in ("starting", "driving"):
                top = d["top_gear"]
                self.node.input(PedalCommand(throttle=float(msg["throttle"]), brake=float(msg["brake"]),
                                             gear=min(int(msg["gear"]), top)))
        elif t == "start":
            asyncio.ensure_future(self.start_drive(msg))
        elif t == "abort":
            if self.drive is not None and self.drive["phase"] in ("starting", "driving"):
                self.drive["phase"] = "finishing"
                asyncio.ensure_future(self.finish_drive("abandoned"))
        elif t == "hello":
            self.send(self.game.hello(self))
        elif t == "ping":
            self.send({"type": "pong", "t": msg["t"]})

    # -- a drive ----------------------------------------------------------------------------
    async def start_drive(self, msg):
        game = self.game
        if self.drive is not None and self.drive["phase"] != "done":
            self.send({"type": "error", "message": "a drive is already on"})
            return
        level = game.levels.get(msg["level"])
        name = msg["name"].strip()
        if level is None:
            self.send({"type": "error", "message": f"no level {msg['level']!r}"})
            return
        if level.name not in game.unlocked(name):
            self.send({"type": "error", "message": f"{level.title} is locked: beat the par of the level before it"})
            return
        s = msg["setup"]
        if s.get("vehicle", "eco_academy_table3") not in game.presets:
            self.send({"type": "error", "message": f"no vehicle preset {s.get('vehicle')!r}"})
            return
        setup = Setup(vehicle=s.get("vehicle", "eco_academy_table3"), gears=s.get("gears", "base"),
                      mass_kg=s.get("mass_kg"), aids=bool(s.get("aids", True)))
        self.name = name
        stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S-%f")[:-3]
        drive_id = f"{stamp}_{level.name}_p{self.index}"
        folder = game.data / "drives" / drive_id
        folder.mkdir(parents=True)
        scenario = drive_scenario(level, setup)
        (folder / "scenario.yaml").write_text(yaml.safe_dump(scenario, sort_keys=False))
        procs = DriveProcesses(folder, self.env, game.params_file, game.args.realtime, game.args.publish_period,
                               game.args.record, finish_m=level.finish_m)
        self.drive = {"id": drive_id, "phase": "starting", "level": level, "setup": setup, "name": name,
                      "folder": folder, "procs": procs, "tracker": DriveTracker(level),
                      "top_gear": len(scenario["vehicle_overrides"]["gearbox.gear_ratios"])}
        ghosts = {}
        reference = reference_bag.load_ghost(game.data, level, game.pars.get(level.name))
        if reference is not None:
            ghosts["reference"] = reference
        else:
            game.record_reference(level)        # for the next attempt
        best = game.board.best_drive(name, level.name)
        if best and (game.data / "drives" / best / "ghost.json").exists():
            ghosts["best"] = json.loads((game.data / "drives" / best / "ghost.json").read_text())
        self.send({"type": "drive", "phase": "starting", "level": level.name, "id": drive_id,
                   "setup": asdict(setup), "ghosts": ghosts, "top_gear": self.drive["top_gear"]})
        self.node.begin()
        try:
            await procs.start()
        except Exception as e:
            log.error("player %d: drive %s did not start: %s", self.index, drive_id, e)
            self.send({"type": "error", "message": f"the sim did not start: {e}"})
            self.drive["phase"] = "done"
            self.node.safe_stop()
            await procs.stop()
            return
        self.drive["watch"] = asyncio.ensure_future(self._watch_sim(self.drive))
        log.info("player %d (%s): drive %s on %s started (domain %d)", self.index, name, drive_id,
                 level.name, self.domain_id)

    async def _watch_sim(self, d):
        """The sim ended the drive by itself (the finish line or the time limit): score it."""
        await d["procs"].sim.wait()
        if d["phase"] in ("starting", "driving"):
            d["phase"] = "finishing"
            await self.finish_drive("finished" if d["tracker"].finished else "time limit")

    async def finish_drive(self, why: str):
        d = self.drive
        game = self.game
        self.node.safe_stop(keep_active=True)
        if why == "abandoned":
            await d["procs"].stop()
        elif not await d["procs"].finish():
            log.warning("player %d: drive %s: the sim did not end by itself (exit status %s)", self.index,
                        d["id"], d["procs"].sim.returncode)
        self.node.safe_stop()
        if why == "abandoned":
            d["phase"] = "done"
            self.send({"type": "results", "abandoned": True, "level": d["level"].name, "id": d["id"]})
            return
        self.send({"type": "verifying", "id": d["id"]})
        bag = d["procs"].bag
        # eco-bag verify's re-simulation, which also gives the drive's ghost (eco_driver.game.ghost);
        # the plot beside it: two processes, two cores
        (rc, verdict, err), _ = await asyncio.gather(
            run_tool(self.env, sys.executable, "-m", "eco_driver.game.ghost", str(bag),
                     "-o", str(d["folder"] / "ghost.json")),
            run_tool(self.env, "eco-bag", "plot", str(bag), "-o", str(d["folder"] / "plot.png")))
        verdict = verdict.splitlines()[0] if verdict else f"not verified: {err[-300:]}"
        level = d["level"]
        par = game.pars.get(level.name, {}).get("fuel_l")
        try:
            result, _ = await asyncio.get_running_loop().run_in_executor(None, score_bag, bag, level, par)
        except Exception as e:
            log.error("player %d: scoring %s failed: %s", self.index, d["id"], e)
            result = {"finished": False, "score": 0, "error": str(e)}
        entry = dict(result, name=d["name"], drive=d["id"], level=level.name, setup=asdict(d["setup"]),
                     verdict=verdict, date=datetime.now(timezone.utc).isoformat(timespec="seconds"))
        admitted = game.board.admit(level.name, entry, rc == 0 and verdict.startswith("identical"))
        entry["admitted"] = admitted
        entry["why"] = why
        entry["plot"] = f"/drives/{d['id']}/plot.png" if (d["folder"] / "plot.png").exists() else None
        entry["reference"] = game.pars.get(level.name, {}).get("result")
        write_json(d["folder"] / "result.json", entry)
        d["phase"] = "done"
        log.info("player %d (%s): %s %s: verify %r, score %s%s", self.index, d["name"], level.name, why,
                 verdict, result.get("score"), "" if admitted else " (not admitted)")
        self.send(dict(entry, type="results"))
        self.send({"type": "leaderboard", "level": level.name, "entries": game.board.entries(level.name)})
        self.send(game.hello(self))

    async def disconnect(self):
        self.ws = None
        d = self.drive
        self.node.safe_stop()
        if d is not None and d["phase"] in ("starting", "driving"):
            d["phase"] = "finishing"
            log.warning("player %d: page closed during a drive: safe stop, drive abandoned", self.index)
            await self.finish_drive("abandoned")


class Game:
    def __init__(self, args, loop):
        self.args = args
        self.loop = loop
        self.data = Path(args.data).resolve()
        (self.data / "drives").mkdir(parents=True, exist_ok=True)
        self.levels = {lv.name: lv for lv in load_levels(args.levels)}
        self.pars = load_pars(args.levels)
        self.presets = vehicle_presets()
        self.board = Leaderboard(self.data / "leaderboard.json")
        self.params_file = repo_root() / "config" / "ros" / "eco_sim.yaml"
        base = args.domain_base
        self.poller = RosPoller(loop)
        self.players = [Player(self, k, base + k) for k in range(args.players)]
        self.reference_env = dict(os.environ, ROS_DOMAIN_ID=str(args.reference_domain))
        self.reference_lock = asyncio.Lock()
        self.reference_pending: set[str] = set()
        self.reference_proc = None

    def record_reference(self, level: Level) -> None:
        """Record the reference driver's drive of ``level`` in the background (one at a time, in
        the reference DDS domain) unless it is under way: its ghost is there for the next attempt."""
        if level.name in self.reference_pending or self.pars.get(level.name) is None:
            return
        self.reference_pending.add(level.name)

        async def go():
            try:
                async with self.reference_lock:
                    log.info("recording the eco reference driver's drive of %s (domain %d) for its ghost",
                             level.name, self.args.reference_domain)
                    proc = self.reference_proc = await asyncio.create_subprocess_exec(
                        sys.executable, "-m", "eco_driver.game.par", "--bags", level.name, "--data", str(self.data),
                        "--folder", str(self.args.levels or levels_dir()), stdout=asyncio.subprocess.PIPE,
                        stderr=asyncio.subprocess.STDOUT, env=self.reference_env,
                        preexec_fn=lambda: os.nice(10))     # after the players' real-time sims
                    out, _ = await proc.communicate()
                    text = out.decode(errors="replace").strip().splitlines()
                    (log.info if proc.returncode == 0 else log.error)(
                        "reference drive of %s: %s", level.name, text[-1] if text else proc.returncode)
            finally:
                self.reference_proc = None
                self.reference_pending.discard(level.name)
        asyncio.ensure_future(go())

    def unlocked(self, name: str) -> list[str]:
        if self.args.unlock_all:
            return list(self.levels)
        return self.board.unlocked(name, list(self.levels))

    def hello(self, player) -> dict:
        unlocked = self.unlocked(player.name)
        return {"type": "hello", "player": player.index, "players": len(self.players), "name": player.name,
                "levels": [dict(lv.as_json(), par=self.pars.get(lv.name, {}).get("fuel_l"),
                                reference=self.pars.get(lv.name, {}).get("result"),
                                unlocked=lv.name in unlocked,
                                leaderboard=self.board.entries(lv.name)[:10]) for lv in self.levels.values()],
                "presets": self.presets, "gear_sets": list(GEAR_SETS),
                "publish_period_s": self.args.publish_period}

    async def report_dropped(self, period_s: float = 10.0):
        """Log each player's dropped-message counts every ``period_s`` while they grow."""
        seen = {p.index: dict(p.dropped) for p in self.players}
        while True:
            await asyncio.sleep(period_s)
            for p in self.players:
                if p.dropped != seen[p.index]:
                    log.warning("player %d: dropped messages so far: %s", p.index,
                                ", ".join(f"{k} {v}" for k, v in p.dropped.items() if v))
                    seen[p.index] = dict(p.dropped)

    async def close(self):
        for p in self.players:
            d = p.drive
            if d is not None and d["phase"] in ("starting", "driving", "finishing"):
                p.node.safe_stop()
                await d["procs"].stop()
        if self.reference_proc is not None:          # a reference drive being recorded: stopped, not cached
            await stop_process(self.reference_proc, signal.SIGINT, 30)
        self.poller.close()
        for p in self.players:
            p.node.close()


def make_app(game: Game):
    from aiohttp import WSMsgType, web

    async def index(request):
        return web.FileResponse(STATIC_DIR / "index.html")

    async def plot(request):
        drive_id = request.match_info["drive"]
        folder = game.data / "drives" / drive_id
        if "/" in drive_id or drive_id.startswith(".") or not (folder / "plot.png").is_file():
            raise web.HTTPNotFound()
        return web.FileResponse(folder / "plot.png")

    async def stats(request):
        return web.json_response({"players": [{"player": p.index, "domain": p.domain_id, "dropped": p.dropped,
                                               "phase": p.drive["phase"] if p.drive else None}
                                              for p in game.players]})

    async def websocket(request):
        try:
            k = int(request.query.get("player", "0"))
        except ValueError:
            raise web.HTTPBadRequest(text="player: expected an integer")
        if not 0 <= k < len(game.players):
            raise web.HTTPNotFound(text=f"no player {k} (0..{len(game.players) - 1})")
        player = game.players[k]
        if player.ws is not None:
            raise web.HTTPConflict(text=f"player {k} already has a page open")
        ws = web.WebSocketResponse(max_msg_size=64 * 1024, heartbeat=10.0)
        await ws.prepare(request)
        player.outq = asyncio.Queue()
        sender = asyncio.ensure_future(player.sender(ws, player.outq))
        player.ws = ws
        player.send(game.hello(player))
        try:
            async for m in ws:
                if m.type == WSMsgType.TEXT:
                    player.handle(m.data)
                elif m.type == WSMsgType.BINARY:
                    player.dropped["oversized" if len(m.data) > protocol.MAX_MESSAGE_BYTES else "malformed"] += 1
                elif m.type == WSMsgType.ERROR:
                    player.dropped["oversized"] += 1
                    break
        finally:
            if player.ws is ws:
                await player.disconnect()
            sender.cancel()
        return ws

    app = web.Application(client_max_size=64 * 1024)
    app.router.add_get("/", index)
    app.router.add_get("/ws", websocket)
    app.router.add_get("/stats", stats)
    app.router.add_get("/drives/{drive}/plot.png", plot)
    app.router.add_static("/static/", STATIC_DIR, follow_symlinks=False)
    return app


def parse_args(argv):
    p = argparse.ArgumentParser(prog="eco-game", description="The Eco Academy driving game in the browser, "
                                "on the ROS sim (one sim and one recording per drive).")
    p.add_argument("--players", type=int, default=1, help="player slots, each in its own DDS domain (default 1)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8765, help="TCP port (default 8765; 0: any free port)")
    p.add_argument("--domain-base", type=int, default=None,
                   help="player K uses DDS domain BASE+K (default: ROS_DOMAIN_ID, else 0)")
    p.add_argument("--data", default=None, help="folder for drives and the leaderboard (default bags/game)")
    p.add_argument("--levels", default=None, help="levels folder (default config/levels)")
    p.add_argument("--realtime", type=float, default=1.0, help="sim seconds per wall second (default 1)")
    p.add_argument("--publish-period", type=float, default=0.02,
                   help="the sim's publication period = the page's update period [s sim] (default 0.02: 50 Hz)")
    p.add_argument("--record", choices=("all", "game"), default="all",
                   help="topics each drive records: all of the sim's (default) or only what the game, "
                        "the plot and verify need (/clock, /dashboard, /vehicle/state, the pedals, the config)")
    p.add_argument("--reference-domain", type=int, default=None,
                   help="DDS domain of the eco reference driver's recorded drives (the ghosts; default: "
                        "the one after the players')")
    p.add_argument("--unlock-all", action="store_true",
                   help="every level open from the start (a teacher's choice; default: beat the par to unlock)")
    p.add_argument("--watchdog-s", type=float, default=0.5,
                   help="sim seconds without input from the page before the safe stop (default 0.5)")
    args = p.parse_args(argv)
    if args.domain_base is None:
        args.domain_base = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    if not 1 <= args.players or args.domain_base + args.players - 1 > 232 or args.domain_base < 0:
        p.error(f"--players {args.players} from domain {args.domain_base}: domains must stay in 0..232")
    if args.reference_domain is None:
        args.reference_domain = args.domain_base + args.players
    if not 0 <= args.reference_domain <= 232:
        p.error(f"--reference-domain {args.reference_domain}: expected 0..232")
    if not (0 < args.publish_period <= 0.05):
        p.error("--publish-period: expected 0 < S <= 0.05 (the page updates at 20 Hz or more)")
    if not 0 < args.realtime <= 10:
        p.error("--realtime: expected 0 < FACTOR <= 10")
    if args.data is None:
        args.data = str(repo_root() / "bags" / "game")
    return args


def main(argv=None) -> int:
    from aiohttp import web

    from eco_sim.errors import EcoSimError

    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["par"]:
        from eco_driver.game.par import main as par_main
        return par_main(argv[1:])
    args = parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s", stream=sys.stderr)
    logging.getLogger("aiohttp.access").setLevel(logging.WARNING)
    for tool in ("sim", "eco-record", "eco-bag"):
        if shutil.which(tool) is None:
            print(f"eco-game: {tool} is not on PATH; source env.sh first", file=sys.stderr)
            return 2
    loop = asyncio.new_event_loop()
    asyncio.set_event_loop(loop)
    try:
        game = Game(args, loop)
    except EcoSimError as e:
        print(f"eco-game: {e}", file=sys.stderr)
        return 2
    app = make_app(game)
    runner = web.AppRunner(app, handle_signals=False, access_log=None)
    stop = asyncio.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)

    async def serve():
        await runner.setup()
        site = web.TCPSite(runner, args.host, args.port)
        await site.start()
        port = site._server.sockets[0].getsockname()[1]
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            log.warning("listening on %s: anyone who can reach this machine on port %d can play "
                        "(and drive the sims); DDS stays on localhost", args.host, port)
        shown = "127.0.0.1" if args.host in ("0.0.0.0", "::") else args.host
        for p in game.players:
            q = "" if len(game.players) == 1 else f"?player={p.index}"
            print(f"eco-game: player {p.index} (DDS domain {p.domain_id}): http://{shown}:{port}/{q}", flush=True)
        print(f"eco-game: serving {len(game.players)} player(s) on http://{shown}:{port}/ ; Ctrl-C to stop", flush=True)
        reporter = asyncio.ensure_future(game.report_dropped())
        await stop.wait()
        reporter.cancel()
        log.info("stopping: safe stop for every car, closing the bags")
        await game.close()
        await runner.cleanup()

    try:
        loop.run_until_complete(serve())
    finally:
        loop.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
