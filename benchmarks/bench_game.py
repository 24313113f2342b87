"""eco-game benchmark: key press → applied pedal latency, page update rate, players per machine.

Latency: a WebSocket client plays the page's part: during a drive of the flat level it changes the
brake demand (0.2 ↔ 0.4, car at rest) every 250 ms and times, on the wall clock, from sending the
input to receiving the first state whose *applied* brake (the sim's /dashboard, i.e. after the
sim latched it at a step) is the new value. That is the round trip page → server → DDS → sim →
DDS → server → page, an upper bound of the key-press-to-applied-pedal time.

Update rate: states the page receives per wall second during the drive.

Players: ``eco-game --players N`` with one bot client per player, each driving the highway level
(throttle 0.5, shifting at 2500 rev/min) for ``--drive-s`` seconds, measured once every player
drives; each sim's summary lists its real-time overruns (a pacing deadline past by more than
``realtime_lag_tolerance_s``) with their sim times: those within the measured window are the
figure, those of the whole drives (while the other players' processes start and stop) are shown
beside it. Player K is in DDS domain BASE + K
(``--domain-base``, default ROS_DOMAIN_ID + 1); pick a range no one else uses.

    python benchmarks/bench_game.py [--players 1,2,4,8] [--drive-s 30] [--domain-base D]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


class Server:
    def __init__(self, data: Path, domain_base: int, players: int, publish_period: float = 0.02,
                 record: str = "all"):
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.log = open(data.parent / f"eco-game-{players}.log", "w")
        self.proc = subprocess.Popen([sys.executable, "-m", "eco_driver.game.server", "--port", "0",
                                      "--data", str(data), "--domain-base", str(domain_base),
                                      "--players", str(players), "--publish-period", str(publish_period), "--unlock-all",
                                      "--record", record],
                                     cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=self.log, text=True)
        self.base = None
        while self.base is None:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("eco-game exited")
            m = re.search(r"serving \d+ player\(s\) on (http://\S+)", line)
            if m:
                self.base = m.group(1).rstrip("/")

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(90)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


async def _next(ws, kind, timeout_s=60):
    async def go():
        async for m in ws:
            d = json.loads(m.data)
            if d["type"] == kind:
                return d
    return await asyncio.wait_for(go(), timeout_s)


async def latency(base: str, n: int = 40) -> dict:
    import aiohttp
    async with aiohttp.ClientSession() as s:
        ws = await s.ws_connect(f"{base}/ws?player=0")
        await _next(ws, "hello")
        await ws.send_str(json.dumps({"type": "start", "level": "flat", "name": "bench", "setup": {}}))
        await _next(ws, "state")
        samples, states, t_first = [], 0, time.monotonic()
        brake = 0.2
        for i in range(n):
            brake = 0.4 if brake == 0.2 else 0.2
            t0 = time.monotonic()
            await ws.send_str(json.dumps({"type": "input", "throttle": 0.0, "brake": brake, "gear": 1, "seq": i}))
            next_send = t0 + 0.25
            got = False
            while True:
                left = next_send - time.monotonic()
                if got and left <= 0:
                    break
                try:
                    m = await asyncio.wait_for(ws.receive(), max(left, 0.01) if got else 2.0)
                except asyncio.TimeoutError:
                    if not got:
                        raise RuntimeError("no state with the new brake within 2 s")
                    break
                d = json.loads(m.data)
                if d["type"] != "state":
                    continue
                states += 1
                if not got and d["brake"] == brake:
                    samples.append((time.monotonic() - t0) * 1e3)
                    got = True
                if not got:     # the watchdog (0.5 s) never trips: repeat the demand as the page does
                    pass
            # keep the input alive between changes, as the page's 40 Hz sender does
        rate = states / (time.monotonic() - t_first)
        await ws.send_str('{"type": "abort"}')
        await _next(ws, "results")
        await ws.close()
    samples.sort()
    return {"n": len(samples), "median_ms": statistics.median(samples), "p95_ms": samples[int(0.95 * len(samples)) - 1],
            "max_ms": samples[-1], "state_rate_hz": rate}


async def bot(base: str, k: int, drive_s: float, driving: asyncio.Event, stop: asyncio.Event, ready: list,
              sim_time: dict) -> None:
    import aiohttp
    async with aiohttp.ClientSession() as s:
        ws = await s.ws_connect(f"{base}/ws?player={k}")
        await _next(ws, "hello")
        await ws.send_str(json.dumps({"type": "start", "level": "highway", "name": f"bot{k}", "setup": {}}))
        await _next(ws, "state", 120)
        ready.append(k)
        gear, last = 1, None

        async def reader():
            nonlocal gear, last
            async for m in ws:
                d = json.loads(m.data)
                if d["type"] == "state":
                    last = d
                    sim_time[k] = d["t_s"]
                    if d["rpm"] and d["rpm"] > 2500 and gear < 5 and d["gear"] == gear:
                        gear += 1
                elif d["type"] == "results":
                    return d
        rt = asyncio.ensure_future(reader())
        while not stop.is_set():
            await ws.send_str(json.dumps({"type": "input", "throttle": 0.5, "brake": 0.0, "gear": gear}))
            await asyncio.sleep(0.025)
        await ws.send_str('{"type": "abort"}')
        await asyncio.wait_for(rt, 120)
        await ws.close()


def reference_cache(tmp: Path, domain: int) -> Path:
    """The highway level's reference drive, recorded once before the players are measured (a
    classroom's game does it on the level's first attempt, niced; the steady state is measured)."""
    data = tmp / "reference-cache"
    if not (data / "reference" / "highway" / "reference.json").exists():
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain))
        subprocess.run([sys.executable, "-m", "eco_driver.game.par", "--bags", "highway", "--data", str(data)],
                       cwd=ROOT, env=env, check=True, stdout=subprocess.DEVNULL)
    return data / "reference"


def players(n: int, drive_s: float, domain_base: int, tmp: Path, publish_period: float, record: str) -> dict:
    import shutil

    data = tmp / f"players-{n}-{record}-{publish_period:g}"
    shutil.copytree(reference_cache(tmp, domain_base), data / "reference")
    server = Server(data, domain_base, n, publish_period, record)
    try:
        load0 = os.getloadavg()[0]
        measured, window = {}, []     # window: each player's sim time at its start and its end

        async def all_bots():
            driving, stop, ready, sim_time = asyncio.Event(), asyncio.Event(), [], {}
            tasks = [asyncio.ensure_future(bot(server.base, k, drive_s, driving, stop, ready, sim_time))
                     for k in range(n)]
            while len(ready) < n:
                await asyncio.sleep(0.1)
                if any(t.done() for t in tasks):
                    await asyncio.gather(*tasks)
            await asyncio.sleep(2.0)                       # past the start-up
            t0, cpu0, tree0 = time.monotonic(), _cpu_s(), _tree_cpu_s(server.proc.pid)
            window[:] = [dict(sim_time)]
            await asyncio.sleep(drive_s)
            t1, cpu1, tree1 = time.monotonic(), _cpu_s(), _tree_cpu_s(server.proc.pid)
            window.append(dict(sim_time))
            by_kind = {}
            for pid in tree1:
                if pid in tree0:
                    by_kind[_kind(pid, server.proc.pid)] = by_kind.get(_kind(pid, server.proc.pid), 0.0) + \
                        (tree1[pid] - tree0[pid]) / (t1 - t0)
            measured.update(by_kind=by_kind, rss_mb=_rss_mb_by_kind(tree1, server.proc.pid))
            measured.update(wall=t1 - t0, machine=(cpu1 - cpu0) / (t1 - t0),
                            game=sum(tree1.get(p, 0) - tree0.get(p, 0) for p in tree1 if p in tree0) / (t1 - t0))
            stop.set()
            await asyncio.gather(*tasks)
        asyncio.run(all_bots())
    finally:
        server.stop()
    overruns, in_window, sim_s = [], [], []
    for summary in sorted(data.glob("drives/*/sim.json")):
        c = json.loads(summary.read_text())
        overruns.append(c["counters"]["realtime_overruns"])
        k = int(summary.parent.name.rsplit("_p", 1)[1])
        lo, hi = window[0].get(k, 0.0), window[1].get(k, 0.0)
        in_window.append(sum(1 for o in c["realtime_overruns"] if lo <= o["time_s"] <= hi))
        sim_s.append(c.get("time_s", c.get("final", {}).get("time_s", 0.0)))
    return {"players": n, "overruns": overruns, "overruns_in_window": in_window, "machine_cpu_s_per_wall_s": measured["machine"],
            "game_cpu_s_per_wall_s": measured["game"], "by_kind": measured["by_kind"], "rss_mb": measured["rss_mb"], "loadavg_before": load0, "wall_s": measured["wall"]}


def _kind(pid: int, server_pid: int) -> str:
    if pid == server_pid:
        return "eco-game"
    try:
        cmd = open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode()
    except OSError:
        return "gone"
    return "recorder" if "eco-record" in cmd else "sim" if "/sim " in cmd or cmd.startswith("sim ") or "executor.cli" in cmd else "other"


def _tree_cpu_s(root: int) -> dict:
    """CPU seconds (user + system) of ``root`` and every descendant: {pid: seconds}."""
    parent, cpu = {}, {}
    tck = os.sysconf("SC_CLK_TCK")
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parent[int(d)] = int(fields[1])
        cpu[int(d)] = (int(fields[11]) + int(fields[12])) / tck
    keep, frontier = {root}, [root]
    while frontier:
        p = frontier.pop()
        for c, pp in parent.items():
            if pp == p and c not in keep:
                keep.add(c)
                frontier.append(c)
    return {p: cpu[p] for p in keep if p in cpu}


def _rss_mb_by_kind(pids, server_pid: int) -> dict:
    """Resident memory [MiB] of the game's processes, summed by kind."""
    out = {}
    for pid in pids:
        try:
            with open(f"/proc/{pid}/statm") as f:
                rss = int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
        except OSError:
            continue
        k = _kind(pid, server_pid)
        out[k] = out.get(k, 0.0) + rss
    return out


def _cpu_s() -> float:
    """Machine-wide busy CPU seconds (all processes: /proc/stat user+nice+system+irq+softirq)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (v[0] + v[1] + v[2] + v[5] + v[6]) / os.sysconf("SC_CLK_TCK")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--players", default="1,2,4", help="comma-separated player counts (default 1,2,4)")
    p.add_argument("--drive-s", type=float, default=20.0)
    p.add_argument("--publish-period", default="0.02", help="comma-separated publish periods [s] (default 0.02)")
    p.add_argument("--domain-base", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0") or 0) + 1)
    p.add_argument("--record", default="all", help="eco-game --record: all or game (default all)")
    p.add_argument("--skip-latency", action="store_true")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if not args.skip_latency:
            server = Server(tmp / "latency", args.domain_base, 1)
            try:
                r = asyncio.run(latency(server.base))
            finally:
                server.stop()
            print(f"key press -> applied pedal (round trip page -> sim -> page, {r['n']} changes): "
                  f"median {r['median_ms']:.1f} ms, p95 {r['p95_ms']:.1f} ms, max {r['max_ms']:.1f} ms "
                  f"(bar: < 100 ms)")
            print(f"page updates: {r['state_rate_hz']:.1f} states per wall second (bar: >= 20 Hz)")
        for n, period in [(int(x), float(pp)) for x in args.players.split(",") if x
                          for pp in args.publish_period.split(",") if pp]:
            args.period = period
            r = players(n, args.drive_s, args.domain_base, tmp, period, args.record)
            ok = ("no overrun" if not any(r["overruns_in_window"])
                  else f"overruns per sim {r['overruns_in_window']}")
            whole = ("none" if not any(r["overruns"]) else
                     f"{sum(r['overruns'])} in {sum(1 for o in r['overruns'] if o)} sim(s)")
            per = r["game_cpu_s_per_wall_s"] / n
            cores = os.cpu_count() or 2
            print(f"--players {n:2d} --record {args.record} --publish-period {args.period:g}: {args.drive_s:g} s of real-time driving each: {ok} (over the whole drives, start and end included: {whole}); the game's processes "
                  f"use {r['game_cpu_s_per_wall_s']:.2f} cores ({per * 100:.1f} % of a core per player: "
                  f"{cores} cores hold ~{int(cores / per)} players); machine busy "
                  f"{r['machine_cpu_s_per_wall_s']:.2f} of {cores} cores (load average before {r['loadavg_before']:.1f})",
                  flush=True)
            print("    cores by process: " + ", ".join(f"{k} {v:.2f}" for k, v in sorted(r["by_kind"].items())), flush=True)
            print("    resident memory: " + ", ".join(f"{k} {v:.0f} MiB" for k, v in sorted(r["rss_mb"].items())), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
