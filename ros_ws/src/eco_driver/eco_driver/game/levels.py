"""Game levels (``config/levels/*.yaml``): a road, its speed limits and traffic lights, the rules.

A level is validated on load like a scenario (:mod:`eco_sim.config.loader`: file, field, value and
what was expected). The road is a road file of ``config/roads``; positions are arc lengths along it
[m]. Traffic lights run a fixed cycle on the sim clock from t = 0: green, amber, red, repeated,
starting ``offset_s`` into the cycle, so a light's phase at any sim time is a pure function
(:meth:`TrafficLight.phase`) and the penalties of a drive can be recomputed from its bag.

The fuel par and the reference driver's time are not typed in: ``eco-game par`` drives every level
with the anticipating reference driver (:mod:`eco_driver.game.reference`) and writes
``config/levels/pars.yaml`` (with a digest of the level and vehicle files it was computed from, so a
stale par is detected).

Each drive runs a scenario written from the level and the set-up menu (:func:`drive_scenario`):
the vehicle preset, the gear set, the mass; the sim runs it in real time with an external driver.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Optional

import yaml

from eco_sim.config.loader import InvalidField, load
from eco_sim.errors import ConfigError
from eco_sim.models.parameters import RoadParams

KM_H = 1.0 / 3.6        # m/s per km/h


@dataclass(frozen=True)
class SpeedLimit:
    """A speed-limit sign: the limit holds from ``from_m`` to the next sign."""

    from_m: float = field(metadata={"unit": "m", "min": 0.0, "doc": "position of the sign"})
    limit_km_h: float = field(metadata={"unit": "km/h", "min": 0.0, "min_exclusive": True,
                                        "max": 200.0, "doc": "speed limit"})


@dataclass(frozen=True)
class TrafficLight:
    """A traffic light at a stop line; cycle green → amber → red on the sim clock from t = 0."""

    position_m: float = field(metadata={"unit": "m", "min": 0.0, "doc": "stop line position"})
    green_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True, "doc": "green time"})
    amber_s: float = field(default=3.0, metadata={"unit": "s", "min": 0.0, "doc": "amber time"})
    red_s: float = field(default=20.0, metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                                 "doc": "red time"})
    offset_s: float = field(default=0.0, metadata={"unit": "s", "min": 0.0,
                                                   "doc": "time into the cycle at t = 0"})

    @property
    def cycle_s(self) -> float:
        return self.green_s + self.amber_s + self.red_s

    def phase(self, t_s: float) -> tuple[str, float]:
        """(phase, seconds left in it) at sim time ``t_s``: phase is green, amber or red."""
        c = math.fmod(t_s + self.offset_s, self.cycle_s)
        if c < self.green_s:
            return "green", self.green_s - c
        if c < self.green_s + self.amber_s:
            return "amber", self.green_s + self.amber_s - c
        return "red", self.cycle_s - c


@dataclass(frozen=True)
class Rules:
    """Penalties in score points."""

    speeding_tolerance_km_h: float = field(default=3.0, metadata={
        "unit": "km/h", "min": 0.0, "doc": "speed over the limit before speeding counts"})
    speeding_penalty_per_s: float = field(default=10.0, metadata={
        "unit": "points/s", "min": 0.0, "doc": "penalty per second of speeding"})
    red_light_penalty: float = field(default=250.0, metadata={
        "unit": "points", "min": 0.0, "doc": "penalty for crossing a stop line on red"})
    late_penalty_per_s: float = field(default=5.0, metadata={
        "unit": "points/s", "min": 0.0, "doc": "penalty per second over the target time"})


@dataclass(frozen=True)
class Level:
    """One level of the game (schema of ``config/levels/*.yaml``)."""

    title: str = field(metadata={"doc": "name shown in the menu"})
    lesson: str = field(metadata={"doc": "the sentence shown before the level starts"})
    order: int = field(metadata={"unit": "-", "min": 1, "doc": "position in the unlock order"})
    road: Path = field(metadata={"unit": "path", "doc": "road file (config/roads/*.yaml)"})
    finish_m: float = field(metadata={"unit": "m", "min": 0.0, "min_exclusive": True,
                                      "doc": "finish line position"})
    target_time_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                           "doc": "time to beat; later costs points"})
    time_limit_s: float = field(metadata={"unit": "s", "min": 0.0, "min_exclusive": True,
                                          "doc": "the drive ends here (sim duration)"})
    speed_limits: tuple[SpeedLimit, ...] = field(metadata={"doc": "speed-limit signs, by position"})
    traffic_lights: tuple[TrafficLight, ...] = field(default=(), metadata={"doc": "traffic lights"})
    rules: Rules = field(default_factory=Rules, metadata={"doc": "penalties"})
    initial_speed_km_h: float = field(default=0.0, metadata={"unit": "km/h", "min": 0.0,
                                                              "doc": "speed at the start"})
    initial_gear: int = field(default=0, metadata={"unit": "-", "min": 0,
                                                   "doc": "gear at the start (0 = neutral)"})
    reference_cruise_fraction: float = field(default=0.9, metadata={
        "unit": "-", "min": 0.3, "max": 1.0,
        "doc": "the reference driver cruises at this fraction of the limit"})
    name: str = field(default="", metadata={"doc": "set from the file name"})

    def __post_init__(self):
        if not self.speed_limits:
            raise InvalidField("speed_limits", [], "at least one sign, the first at from_m: 0")
        if self.speed_limits[0].from_m != 0.0:
            raise InvalidField("speed_limits[0].from_m", self.speed_limits[0].from_m,
                               "0 (the first sign stands at the start)")
        for i in range(1, len(self.speed_limits)):
            if self.speed_limits[i].from_m <= self.speed_limits[i - 1].from_m:
                raise InvalidField(f"speed_limits[{i}].from_m", self.speed_limits[i].from_m,
                                   f"> {self.speed_limits[i - 1].from_m} (signs in order of position)")
        for i, light in enumerate(self.traffic_lights):
            if light.position_m >= self.finish_m:
                raise InvalidField(f"traffic_lights[{i}].position_m", light.position_m,
                                   f"< finish_m = {self.finish_m}")
        if self.time_limit_s < self.target_time_s:
            raise InvalidField("time_limit_s", self.time_limit_s,
                               f">= target_time_s = {self.target_time_s}")

    def limit_km_h(self, position_m: float) -> float:
        limit = self.speed_limits[0].limit_km_h
        for s in self.speed_limits:
            if position_m >= s.from_m:
                limit = s.limit_km_h
            else:
                break
        return limit

    def as_json(self) -> dict:
        """What the page needs to draw the level."""
        road = load(RoadParams, self.road)
        return {
            "name": self.name, "title": self.title, "lesson": self.lesson, "order": self.order,
            "finish_m": self.finish_m, "target_time_s": self.target_time_s,
            "time_limit_s": self.time_limit_s,
            "road": {"x_m": list(road.x_m), "z_m": list(road.z_m)},
            "speed_limits": [{"from_m": s.from_m, "limit_km_h": s.limit_km_h} for s in self.speed_limits],
            "traffic_lights": [{"position_m": t.position_m, "green_s": t.green_s, "amber_s": t.amber_s,
                                "red_s": t.red_s, "offset_s": t.offset_s} for t in self.traffic_lights],
            "rules": {k: getattr(self.rules, k) for k in Rules.__dataclass_fields__},
        }


def levels_dir() -> Path:
    from eco_driver.nodes.params import repo_root
    return repo_root() / "config" / "levels"


def load_level(path: str | Path) -> Level:
    """Load and validate one level file; the road must be longer than the finish."""
    path = Path(path)
    level = load(Level, path)
    road = load(RoadParams, level.road)
    length = sum(math.dist((road.x_m[i], road.y_m[i], road.z_m[i]),
                           (road.x_m[i + 1], road.y_m[i + 1], road.z_m[i + 1]))
                 for i in range(len(road.x_m) - 1))
    if level.finish_m > length:
        raise ConfigError(str(path), "finish_m", repr(level.finish_m),
                          f"<= the road's length {length:.1f} m ({level.road})")
    object.__setattr__(level, "name", path.stem)
    return level


def load_levels(folder: str | Path | None = None) -> list[Level]:
    """Every level of ``folder`` (default config/levels), in unlock order; orders must be unique."""
    folder = Path(folder) if folder else levels_dir()
    levels = [load_level(p) for p in sorted(folder.glob("*.yaml")) if p.name != PARS_FILE]
    seen = {}
    for lv in levels:
        if lv.order in seen:
            raise ConfigError(str(folder / f"{lv.name}.yaml"), "order", repr(lv.order),
                              f"a number no other level has (taken by {seen[lv.order]})")
        seen[lv.order] = lv.name
    return sorted(levels, key=lambda lv: lv.order)


# -- the set-up menu ----------------------------------------------------------------------------
GEAR_SETS = ("short", "base", "long")


@dataclass(frozen=True)
class Setup:
    """What the set-up menu chooses; validated like every message from the page."""

    vehicle: str = "eco_academy_table3"   # a file stem of config/vehicles
    gears: Literal["short", "base", "long"] = "base"
    mass_kg: Optional[float] = None       # None: the preset's
    aids: bool = True                     # shift advice and ideal-speed band shown


MASS_RANGE_KG = (600.0, 3500.0)


def vehicle_presets() -> list[str]:
    from eco_driver.nodes.params import repo_root
    return sorted(p.stem for p in (repo_root() / "config" / "vehicles").glob("*.yaml")
                  if not p.stem.endswith(("_short", "_long")))


def drive_scenario(level: Level, setup: Setup, step_s: float = 0.005) -> dict:
    """The scenario (a mapping, to write as YAML) of one drive of ``level`` with ``setup``."""
    from eco_driver.nodes.params import repo_root

    root = repo_root() / "config"
    vehicle = root / "vehicles" / f"{setup.vehicle}.yaml"
    if setup.vehicle not in vehicle_presets():
        raise ValueError(f"vehicle preset {setup.vehicle!r}: expected one of {vehicle_presets()}")
    gears = yaml.safe_load((root / "gearsets" / f"{setup.gears}.yaml").read_text())
    overrides = {"gearbox.gear_ratios": [float(g) for g in gears["gear_ratios"]]}
    if setup.mass_kg is not None:
        overrides["body.mass_kg"] = float(setup.mass_kg)
    steps = round(level.time_limit_s / step_s)
    return {
        "name": f"{level.title} (game level {level.name})",
        "description": level.lesson,
        "vehicle": str(vehicle),
        "road": str(Path(level.road).resolve()),
        "vehicle_overrides": overrides,
        "initial": {"speed_m_s": level.initial_speed_km_h * KM_H, "position_m": 0.0,
                    "gear": level.initial_gear, "clutch_locked": level.initial_speed_km_h > 0},
        "duration_s": steps * step_s,
        "step_s": step_s,
    }


# -- pars ----------------------------------------------------------------------------------------
PARS_FILE = "pars.yaml"


def level_digest(level: Level, setup: Setup = Setup()) -> str:
    """sha256 over the level file, its road and every vehicle, engine, tyre and gear-set file: the
    files a par depends on (a change of the models' code shows in the recomputed fuel instead)."""
    from eco_driver.nodes.params import repo_root
    h = hashlib.sha256()
    files = [levels_dir() / f"{level.name}.yaml", Path(level.road)]
    for folder in ("vehicles", "engines", "tyres", "gearsets"):
        files += sorted((repo_root() / "config" / folder).glob("*"))
    for f in files:
        if Path(f).is_file():
            h.update(Path(f).name.encode() + b"\0" + Path(f).read_bytes())
    return h.hexdigest()[:16]


def load_pars(folder: str | Path | None = None) -> dict:
    folder = Path(folder) if folder else levels_dir()
    p = folder / PARS_FILE
    if not p.exists():
        return {}
    data = yaml.safe_load(p.read_text()) or {}
    return data.get("levels", {})
