"""The eco-driving lessons: pairs of drives on one car that differ in one habit or set-up.

Each lesson drives two (or more) variants headless on the flat road and compares fuel per
distance (or fuel, where the distance is the same by construction). Speed traces are followed by
the cycle follower (``eco_driver.cycle_follower``, imported when a lesson runs); drives without a
trace (coasting, idling) use scheduled pedals. Every variant records fuel against distance at each
0.1 s control period, which ``eco-sim lessons --out DIR`` plots (one PNG per lesson) beside a
Markdown table ``lessons.md``. ``tests/validation/test_lessons.py`` asserts each lesson's sign and
magnitude against published ranges (cited there).

Lessons (:data:`LESSONS`):

* ``town``      smooth (0.8 m/s², up-shift 2000 rev/min) vs aggressive (2.5 m/s² up to a higher
  speed, braking at 3 m/s², up-shift 3500 rev/min) stop-and-go blocks of the same length and time;
* ``shifts``    the same 0-70 km/h acceleration and cruise with up-shifts at 2000 vs 3500 rev/min;
* ``coasting``  80 km/h to a stop with the throttle released, in gear (cut-off) vs in neutral;
* ``speed``     steady 90 vs 120 km/h;
* ``idling``    60 s at a standstill with the brake held, stop-start off vs on (then moving off);
* ``setup``     steady 110 km/h: as built, with a roof box (C_d A × 1.25) and with under-inflated
  tyres (C_RR × 1.12, 25 % under pressure with C_RR ∝ p^-0.4);
* ``red_light`` a light 400 m ahead that turns green after 30 s: lift off early and roll up to it vs
  keep 60 km/h, brake late, wait and pull away.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from eco_sim.config.scenario import load_scenario, seconds_to_ns
from eco_sim.fuel_economy import l_per_100km
from eco_sim.validation.cycles import preset_path
from eco_sim.validation.paths import config_dir

DEFAULT_PRESET = "hatchback"
STEP_S = 0.005
KMH = 1.0 / 3.6


@dataclass
class Drive:
    """One variant: fuel and distance, and the samples of fuel against distance."""

    name: str
    distance_m: float
    fuel_l: float
    duration_s: float
    distances_m: list = field(default_factory=list, repr=False)
    fuels_l: list = field(default_factory=list, repr=False)
    extra: dict = field(default_factory=dict)

    @property
    def l_per_100km(self) -> float:
        return l_per_100km(self.fuel_l, self.distance_m)

    @property
    def fuel_ml(self) -> float:
        return 1000.0 * self.fuel_l


@dataclass
class Lesson:
    key: str
    title: str
    drives: list
    measure: str            # "l_per_100km" or "fuel_ml": what the lesson compares

    def value(self, drive: Drive) -> float:
        return getattr(drive, self.measure)

    def change_percent(self, variant: int, base: int = 0) -> float:
        """Change of the measure of drive ``variant`` relative to drive ``base``, in %."""
        b = self.value(self.drives[base])
        return 100.0 * (self.value(self.drives[variant]) - b) / b


# -- building blocks ---------------------------------------------------------------------------
def _scenario(preset: str, duration_s: float, overrides: Sequence[str] = ()):
    base = config_dir() / "scenarios" / "udds_drive.yaml"
    steps = max(1, round(duration_s / STEP_S))
    ns = steps * seconds_to_ns(STEP_S)                                  # whole steps
    duration = f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}"
    return load_scenario(base, [f"vehicle={preset_path(preset)}", "initial.engine_speed_rad_s=null",
                                f"duration_s={duration}", f"step_s={STEP_S!r}", *overrides])


def trace(segments, dt_s: float = 0.5):
    """A speed trace from segments ``(kind, value, ...)``: ("hold", v, t), ("ramp", v0, v1, a),
    ("stop", t). Returns (times, speeds) sampled every ``dt_s`` plus each segment's end."""
    times, speeds = [0.0], [segments[0][1] if segments[0][0] != "stop" else 0.0]
    t = 0.0
    for seg in segments:
        if seg[0] == "hold":
            v, dur = seg[1], seg[2]
            t += dur
            times.append(t)
            speeds.append(v)
        elif seg[0] == "stop":
            t += seg[1]
            times.append(t)
            speeds.append(0.0)
        else:
            v0, v1, a = seg[1], seg[2], seg[3]
            dur = abs(v1 - v0) / a
            n = max(1, math.ceil(dur / dt_s))
            for i in range(1, n + 1):
                times.append(t + dur * i / n)
                speeds.append(v0 + (v1 - v0) * i / n)
            t += dur
    return times, speeds


def follow(name: str, preset: str, times, speeds, *, gains: Sequence[str] = (),
           overrides: Sequence[str] = (), initial_gear: int = 0) -> Drive:
    """Follow the trace with the cycle follower; record fuel against distance every period."""
    from eco_driver.cycle_follower import CycleFollower, DriveCycle, VehicleForFollower, load_gains
    from eco_driver.headless import driver_state
    from eco_sim.models.engine_map import EngineMap
    from eco_sim.models.vehicle import DriverInputBlock
    from eco_sim.scenario.runner import build_simulation

    cycle = DriveCycle(times, speeds, name=name)
    init = []
    if speeds[0] > 0.0:
        init = [f"initial.speed_m_s={speeds[0]!r}", f"initial.gear={initial_gear}",
                "initial.clutch_locked=true", "initial.engine_speed_rad_s=null"]
    sc = _scenario(preset, cycle.duration_s, [*init, *overrides])
    g = load_gains(config_dir() / "drivers" / "cycle_follower.yaml", list(gains))
    sim, ctx = build_simulation(sc, driver=DriverInputBlock("driver", gear=sc.initial.gear))
    follower = CycleFollower(cycle, VehicleForFollower.from_params(sc.vehicle),
                             EngineMap.from_json(sc.vehicle.engine.map_file), g,
                             initial_gear=sc.initial.gear)
    period = max(1, round(g.control_period_s / STEP_S))
    n_steps = sc.step_count
    x0 = ctx.get("body.position_m")
    drive = Drive(name, 0.0, 0.0, cycle.duration_s)
    while ctx.step < n_steps:
        cmd = follower.command(ctx.time_ns, ctx.get("body.speed_m_s"),
                               ctx.get("drivetrain.engine_speed_rad_s"))
        ctx.set_source_state("driver", driver_state(cmd))
        sim.refresh_outputs(ctx)
        sim.advance(ctx, min(period, n_steps - ctx.step))
        drive.distances_m.append(ctx.get("body.position_m") - x0)
        drive.fuels_l.append(ctx.get("fuel.fuel_used_l"))
    drive.distance_m = drive.distances_m[-1]
    drive.fuel_l = drive.fuels_l[-1]
    drive.extra["trace_rms_m_s"] = follower.error.rms_m_s
    return drive


def scheduled(name: str, preset: str, duration_s: float, overrides: Sequence[str]) -> Drive:
    """A drive with the scenario's scheduled pedals (``inputs.*`` overrides)."""
    from eco_sim.scenario.runner import run_scenario

    sc = _scenario(preset, duration_s, overrides)
    r = run_scenario(sc)
    x = r.column("body.position_m")
    f = r.column("fuel.fuel_used_l")
    drive = Drive(name, x[-1] - x[0], f[-1], duration_s, [v - x[0] for v in x], f)
    rate = r.column("engine.fuel_rate_kg_s")
    cut = r.column("ecu.fuel_cut_active")
    drive.extra["cut_s"] = sum(1 for c in cut if c > 0.5) * (duration_s / max(1, len(cut) - 1))
    drive.extra["fuel_rate_when_cut_kg_s"] = max([q for q, c in zip(rate, cut) if c > 0.5],
                                                 default=0.0)
    drive.extra["final_speed_m_s"] = r.final("body.speed_m_s")
    return drive


# -- the lessons -------------------------------------------------------------------------------
def _town_block(v_kmh: float, accel: float, decel: float, length_m: float, period_s: float):
    v = v_kmh * KMH
    d_acc, d_dec = v * v / (2 * accel), v * v / (2 * decel)
    t_cruise = (length_m - d_acc - d_dec) / v
    t_move = v / accel + t_cruise + v / decel
    return [("ramp", 0.0, v, accel), ("hold", v, t_cruise), ("ramp", v, 0.0, decel),
            ("stop", period_s - t_move)]


def lesson_town(preset: str) -> Lesson:
    segs_s, segs_a = [("stop", 2.0)], [("stop", 2.0)]
    for _ in range(3):
        segs_s += _town_block(50.0, 0.8, 0.8, 500.0, 60.0)
        segs_a += _town_block(55.0, 2.5, 3.0, 500.0, 60.0)
    smooth = follow("smooth", preset, *trace(segs_s), gains=["up_rpm=2000", "down_rpm=1100"])
    aggressive = follow("aggressive", preset, *trace(segs_a), gains=["up_rpm=3500", "down_rpm=1500"])
    return Lesson("town", "Smooth vs aggressive acceleration and braking in town",
                  [smooth, aggressive], "l_per_100km")


def lesson_shifts(preset: str) -> Lesson:
    segs = [("stop", 2.0), ("ramp", 0.0, 70 * KMH, 1.2), ("hold", 70 * KMH, 30.0)]
    early = follow("up-shift at 2000 rev/min", preset, *trace(segs),
                   gains=["up_rpm=2000", "down_rpm=1100"])
    late = follow("up-shift at 3500 rev/min", preset, *trace(segs),
                  gains=["up_rpm=3500", "down_rpm=1500"])
    return Lesson("shifts", "Early vs late up-shifts on the same acceleration", [early, late],
                  "l_per_100km")


COAST_S = 25.0


def lesson_coasting(preset: str) -> Lesson:
    start = ["initial.speed_m_s=22.2222", "initial.clutch_locked=true", "inputs.throttle=0.0",
             "inputs.brake=0.0"]
    in_gear = scheduled("in gear (cut-off)", preset, COAST_S, start + ["initial.gear=4"])
    neutral = scheduled("in neutral (idling)", preset, COAST_S,
                        ["initial.speed_m_s=22.2222", "initial.gear=0", "inputs.throttle=0.0",
                         "inputs.brake=0.0"])
    return Lesson("coasting", f"Coasting from 80 km/h for {COAST_S:g} s: in gear vs in neutral",
                  [in_gear, neutral], "fuel_ml")


def lesson_speed(preset: str) -> Lesson:
    def steady(v_kmh):
        v = v_kmh * KMH
        return follow(f"steady {v_kmh:g} km/h", preset, [0.0, 60.0], [v, v], initial_gear=5)
    return Lesson("speed", "Steady 90 vs 120 km/h on the flat", [steady(90.0), steady(120.0)],
                  "l_per_100km")


IDLE_S = 60.0


def lesson_idling(preset: str) -> Lesson:
    common = ["initial.gear=1", "inputs.throttle={points: [[0, 0.0], [60.0, 0.0], [60.5, 0.3]]}",
              "inputs.brake={points: [[0, 0.5], [60.0, 0.0]]}"]
    idle = scheduled("idling 60 s", preset, IDLE_S + 2.0, common)
    ss = scheduled("stop-start", preset, IDLE_S + 2.0, common + ["vehicle.engine.stop_start=true"])
    return Lesson("idling", "60 s standing with the brake held: idling vs stop-start, then moving off",
                  [idle, ss], "fuel_ml")


def lesson_setup(preset: str) -> Lesson:
    from eco_sim.config.loader import load
    from eco_sim.models.parameters import VehicleParams

    body = load(VehicleParams, preset_path(preset)).body
    v = 110 * KMH

    def steady(name, overrides):
        return follow(name, preset, [0.0, 60.0], [v, v], initial_gear=5, overrides=overrides)
    base = steady("as built", [])
    roof = steady("roof box (C_d A x 1.25)",
                  [f"vehicle.body.drag_coefficient={body.drag_coefficient * 1.25!r}"])
    tyres = steady("tyres 25 % under-inflated (C_RR x 1.12)",
                   [f"vehicle.body.rolling_resistance_coefficient="
                    f"{body.rolling_resistance_coefficient * 1.12!r}"])
    return Lesson("setup", "Steady 110 km/h: roof box and under-inflated tyres", [base, roof, tyres],
                  "l_per_100km")


LIGHT_M = 400.0
GREEN_S = 30.0
RED_LIGHT_END_M = 800.0


def lesson_red_light(preset: str) -> Lesson:
    v = 60 * KMH
    # late: cruise, brake at 3 m/s^2 to stop at the light, wait for green, 1.5 m/s^2 back to 60
    d_brake = v * v / 6.0
    t_cruise = (LIGHT_M - d_brake) / v
    late_segs = [("hold", v, t_cruise), ("ramp", v, 0.0, 3.0),
                 ("stop", GREEN_S - t_cruise - v / 3.0), ("ramp", 0.0, v, 1.5)]
    d_acc = v * v / 3.0
    late_segs.append(("hold", v, (RED_LIGHT_END_M - LIGHT_M - d_acc) / v))
    # anticipating: lift off at once, roll down to reach the light as it turns green
    v1 = 2.0 * LIGHT_M / GREEN_S - v            # constant deceleration, arrive at GREEN_S
    decel = (v - v1) / GREEN_S
    d_acc1 = (v * v - v1 * v1) / 3.0
    early_segs = [("ramp", v, v1, decel), ("ramp", v1, v, 1.5),
                  ("hold", v, (RED_LIGHT_END_M - LIGHT_M - d_acc1) / v)]
    late = follow("brake late, stop, pull away", preset, *trace(late_segs), initial_gear=3)
    early = follow("lift off early, roll up to the light", preset, *trace(early_segs), initial_gear=3)
    return Lesson("red_light", "A red light 400 m ahead, green after 30 s: anticipate vs brake late",
                  [early, late], "l_per_100km")


LESSONS = (("town", lesson_town), ("shifts", lesson_shifts), ("coasting", lesson_coasting),
           ("speed", lesson_speed), ("idling", lesson_idling), ("setup", lesson_setup),
           ("red_light", lesson_red_light))


# -- report ------------------------------------------------------------------------------------
def table(lessons: Sequence[Lesson]) -> str:
    lines = ["| lesson | variant | distance (m) | fuel (mL) | L/100 km | change |",
             "|---|---|---:|---:|---:|---:|"]
    for les in lessons:
        for i, d in enumerate(les.drives):
            change = "" if i == 0 else f"{les.change_percent(i):+.1f} % ({les.measure.replace('_', ' ')})"
            lines.append(f"| {les.title if i == 0 else ''} | {d.name} | {d.distance_m:.0f} | "
                         f"{d.fuel_ml:.1f} | {d.l_per_100km:.2f} | {change} |")
    return "\n".join(lines) + "\n"


def plot(lesson: Lesson, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for d in lesson.drives:
        ax.plot(d.distances_m, [1000.0 * f for f in d.fuels_l],
                label=f"{d.name}: {d.fuel_ml:.1f} mL, {d.l_per_100km:.2f} L/100 km")
    ax.set_xlabel("distance (m)")
    ax.set_ylabel("fuel used (mL)")
    ax.set_title(lesson.title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_all(out: str | Path, preset: str = DEFAULT_PRESET, only: Sequence[str] = ()) -> list:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = []
    for key, fn in LESSONS:
        if only and key not in only:
            continue
        les = fn(preset)
        plot(les, out / f"{key}.png")
        print(f"lessons: {les.title}: " + ", ".join(
            f"{d.name} {les.value(d):.2f} {'mL' if les.measure == 'fuel_ml' else 'L/100 km'}"
            for d in les.drives), flush=True)
        done.append(les)
    text = f"# Eco-driving lessons on the `{preset}` preset\n\n" + table(done) + "\n" + "\n".join(
        f"![{les.title}]({les.key}.png)" for les in done) + "\n"
    (out / "lessons.md").write_text(text)
    return done


def cli_main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="eco-sim lessons",
                                     description="Run the eco-driving lessons; write lessons.md and PNGs.")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--vehicle", default=DEFAULT_PRESET, help="vehicle preset (default hatchback)")
    parser.add_argument("--only", nargs="+", choices=[k for k, _ in LESSONS], help="run only these")
    args = parser.parse_args(argv)
    run_all(args.out, args.vehicle, args.only or ())
    print(f"lessons: table in {Path(args.out) / 'lessons.md'}")
    return 0
