"""Vehicle parameters: frozen dataclasses, one per subsystem of the report's model (§5).

Every field carries its SI unit in its name and, in ``field(metadata=...)``:

``unit``
    the SI unit (``"-"`` for dimensionless numbers, ``"path"`` for file names);
``symbol``
    the report's symbol (§2 List of Symbols, eqs 2–13), or a descriptive one where the report has none;
``doc``
    a one-line description;
``bounds``
    a :class:`~eco_sim.config.bounds.Bounds`, declared as ``_p(..., min=, max=, min_exclusive=,
    max_exclusive=)``: inclusive unless ``*_exclusive`` is True (a mass must be > 0, a pedal lies in
    [0, 1]). Bounds are physical where physics gives one (> 0) and plausible otherwise: wide enough
    for any road vehicle, narrow enough that a slipped exponent (``mass_kg: 1e300``) or a value
    that cannot be simulated (``mass_kg: 1e-300``) is refused with the range in the message.

The same ``Bounds`` object is what the config loader, ``--set``, the ROS parameter descriptors, the
params file's comments and the README's parameter table read (one declaration per parameter).
Each dataclass checks its own bounds in ``__post_init__`` (:func:`check_bounds`) and raises
:class:`~eco_sim.errors.ConfigError` naming the class, field, value and the expected range; the
config loader checks them first, so that its message names the file and line.

Defaults are the report's Table 3 vehicle (§8.4 gear-set test, base gear set) with the values the
report omits taken from the original code (see the package notes): tyre radius 0.2 m, Magic Formula
B C D E = 10 1.9 1 0.97, slip threshold 0.001 m/s, tyre load half the weight, clutch peak torque
1000 N m, brake peak torque 1000 N m, γ0 = 0.2, ω_thr = 100 rad/s, τ_trig = 1 s.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import ClassVar

from eco_sim.config.bounds import Bounds
from eco_sim.errors import ConfigError


def _p(default, unit: str, symbol: str, doc: str, *, min=None, max=None,
       min_exclusive: bool = False, max_exclusive: bool = False):
    """A dataclass field with its unit, report symbol, description and :class:`Bounds` as metadata."""
    meta = {"unit": unit, "symbol": symbol, "doc": doc}
    if min is not None or max is not None:
        meta["bounds"] = Bounds(min, max, min_exclusive, max_exclusive)
    if isinstance(default, (list, tuple)):
        value = tuple(default)
        return field(default_factory=lambda: value, metadata=meta)
    return field(default=default, metadata=meta)


def check_bounds(obj, owner: str | None = None) -> None:
    """Check every numeric field of dataclass ``obj`` (and each item of a tuple field) against its
    :class:`Bounds`; raise :class:`ConfigError` naming ``owner`` (default: the class name)."""
    owner = owner or type(obj).__name__
    for f in fields(obj):
        meta = f.metadata
        if "unit" not in meta or meta["unit"] in ("path", "choice"):
            continue
        value = getattr(obj, f.name)
        bounds = Bounds.of(meta) or Bounds()
        items = enumerate(value) if isinstance(value, tuple) else [(None, value)]
        for i, item in items:
            why = bounds.violation(item, meta["unit"])
            if why is not None:
                raise ConfigError(owner, f.name if i is None else f"{f.name}[{i}]", item, why)


class _Checked:
    def __post_init__(self):
        check_bounds(self)


MAP_TORQUE_MEANINGS = ("indicated", "brake")


@dataclass(frozen=True)
class EngineParams(_Checked):
    """Engine (§5.2) and its crankshaft inertia (§5.3)."""

    MOVED_KEYS = {     # (not a field: no annotation) keys of older files, and where they went
        "accessory_power_w": "the accessory load is the vehicle's `accessory:` section "
                             "(accessory.power_w, AccessoryParams)"}

    map_file: str = _p("2L_Turbo_Gasoline.json", "path", "-",
                       "engine torque and fuel-flow map (JSON), relative to the config file naming it")
    inertia_kg_m2: float = _p(1.0, "kg m^2", "I_e", "crankshaft and flywheel moment of inertia",
                              min=0.01, max=100.0)
    viscous_friction_nm_s_rad: float = _p(0.4, "N m s/rad", "b_e",
                                          "crankshaft coefficient of viscous friction", min=0.0, max=100.0)
    fuel_density_kg_l: float = _p(0.7489, "kg/L", "rho_f", "fuel density (petrol) for litres of fuel",
                                  min=0.0, max=2.0, min_exclusive=True)
    initial_speed_rad_s: float = _p(200.0, "rad/s", "omega_e(0)", "engine speed at the start of a run",
                                    min=0.0, max=2000.0)
    # What the map's torque means, and the engine features of eco_sim.models.engine. Every feature
    # is off by default: the report's engine (§5.2) has none of them.
    map_torque: str = _p("indicated", "choice", "-",
                         "meaning of the map's torque: 'indicated' (friction b_e omega_e is "
                         "subtracted by the drivetrain, eq 3a: the report's map) or 'brake' (net of "
                         "friction and pumping, so b_e must be 0)")
    fuel_cutoff: bool = _p(False, "choice", "-",
                           "overrun fuel cut-off on (true) or off: no fuel with the throttle closed, "
                           "in gear and clutch engaged, above the cut-off speed")
    fuel_cutoff_speed_rad_s: float = _p(157.08, "rad/s", "omega_cut",
                                        "engine speed above which the overrun fuel cut-off starts",
                                        min=0.0)
    fuel_cutoff_resume_speed_rad_s: float = _p(125.66, "rad/s", "omega_resume",
                                               "engine speed below which fuelling resumes (hysteresis)",
                                               min=0.0)
    idle_control: bool = _p(False, "choice", "-",
                            "idle speed control and stall on (true) or off: the engine holds idle "
                            "speed, and stalls below the stall speed with the clutch closed")
    idle_speed_rad_s: float = _p(83.57, "rad/s", "omega_idle", "idle speed the idle controller holds",
                                 min=0.0, min_exclusive=True)
    idle_control_gain: float = _p(2.0, "-", "k_idle",
                                  "idle controller: throttle added per relative speed error below idle",
                                  min=0.0)
    idle_control_max_throttle: float = _p(0.5, "-", "alpha_idle,max",
                                          "largest throttle the idle controller opens", min=0.0, max=1.0)
    stall_speed_rad_s: float = _p(41.89, "rad/s", "omega_stall",
                                  "with the clutch closed the engine stalls below this speed", min=0.0)
    starter_torque_nm: float = _p(60.0, "N m", "T_start", "starter motor torque while cranking", min=0.0)
    start_speed_rad_s: float = _p(62.83, "rad/s", "omega_start",
                                  "cranking ends and the engine runs above this speed", min=0.0)
    crank_time_max_s: float = _p(2.0, "s", "t_crank,max",
                                 "a start that has not reached the start speed after this gives up",
                                 min=0.0, min_exclusive=True)
    stop_start: bool = _p(False, "choice", "-",
                          "stop-start on (true) or off: the engine stops at standstill with the brake "
                          "held and restarts on brake release, throttle or clutch press")
    restart_fuel_g: float = _p(1.0, "g", "m_restart",
                               "extra fuel of each start, spread over the first second of running",
                               min=0.0)
    shift_min_speed_rad_s: float = _p(125.66, "rad/s", "omega_shift,min",
                                      "gear-shift indicator: lowest engine speed it recommends",
                                      min=0.0, max=200.0)
    shift_max_speed_rad_s: float = _p(418.88, "rad/s", "omega_shift,max",
                                      "gear-shift indicator: highest engine speed it recommends",
                                      min=200.0, max=2000.0, min_exclusive=True)

    def __post_init__(self):
        check_bounds(self)
        if self.map_torque not in MAP_TORQUE_MEANINGS:
            raise ConfigError("EngineParams", "map_torque", self.map_torque,
                              "one of " + ", ".join(MAP_TORQUE_MEANINGS))
        if self.map_torque == "brake" and self.viscous_friction_nm_s_rad != 0.0:
            raise ConfigError("EngineParams", "viscous_friction_nm_s_rad",
                              self.viscous_friction_nm_s_rad,
                              "0 with a brake-torque map (map_torque: brake holds friction and "
                              "pumping already; b_e would count friction twice)")
        for name in ("fuel_cutoff", "idle_control", "stop_start"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError("EngineParams", name, getattr(self, name), "true or false")
        if self.fuel_cutoff and self.fuel_cutoff_resume_speed_rad_s >= self.fuel_cutoff_speed_rad_s:
            raise ConfigError("EngineParams", "fuel_cutoff_resume_speed_rad_s",
                              self.fuel_cutoff_resume_speed_rad_s,
                              f"less than fuel_cutoff_speed_rad_s ({self.fuel_cutoff_speed_rad_s} "
                              "rad/s): the hysteresis needs resume < cut-off")
        if self.idle_control and self.stall_speed_rad_s >= self.idle_speed_rad_s:
            raise ConfigError("EngineParams", "stall_speed_rad_s", self.stall_speed_rad_s,
                              f"less than idle_speed_rad_s ({self.idle_speed_rad_s} rad/s)")
        if self.shift_min_speed_rad_s >= self.shift_max_speed_rad_s:
            raise ConfigError("EngineParams", "shift_min_speed_rad_s", self.shift_min_speed_rad_s,
                              f"less than shift_max_speed_rad_s ({self.shift_max_speed_rad_s} rad/s)")
        if self.stop_start and not self.idle_control:
            raise ConfigError("EngineParams", "stop_start", True,
                              "false unless idle_control is true (a restart needs the starter and "
                              "the idle controller)")

    @property
    def has_features(self) -> bool:
        """Any engine feature on (else the engine is the report's bare map, §5.2)."""
        return self.fuel_cutoff or self.idle_control or self.stop_start


@dataclass(frozen=True)
class ClutchParams(_Checked):
    """Clutch (§5.3, eq 2): Coulomb friction, capacity γ·T_cl,max."""

    peak_torque_nm: float = _p(1000.0, "N m", "T_cl,max",
                               "torque capacity with the pedal fully up (gamma = 1)",
                               min=0.0, max=100000.0, min_exclusive=True)


@dataclass(frozen=True)
class GearboxParams(_Checked):
    """Transmission (§5.3): overall speed ratios G = ω_t/ω_w per gear index 1..N; 0 is neutral."""

    gear_ratios: tuple[float, ...] = _p((12.0, 8.0, 5.33, 3.555, 2.37), "-", "G",
                                        "overall ratio of gear 1..N (engine speed / wheel speed)",
                                        min=0.0, max=100.0, min_exclusive=True)
    initial_gear: int = _p(0, "-", "i_G(0)", "gear index at the start of a run (0 = neutral)", min=0)

    def __post_init__(self):
        object.__setattr__(self, "gear_ratios", tuple(self.gear_ratios))
        if not self.gear_ratios:
            raise ConfigError("GearboxParams", "gear_ratios", self.gear_ratios,
                              "at least one gear ratio")
        check_bounds(self)
        if isinstance(self.initial_gear, bool) or not isinstance(self.initial_gear, int) \
                or self.initial_gear > len(self.gear_ratios):
            raise ConfigError("GearboxParams", "initial_gear", self.initial_gear,
                              f"an integer gear index 0..{len(self.gear_ratios)}")

    @property
    def gear_count(self) -> int:
        return len(self.gear_ratios)


TYRE_MODELS = ("transient", "steady")


@dataclass(frozen=True)
class TyreParams(_Checked):
    """Tyre (§5.4): Magic Formula (eq 8), slip ratio (eq 9) or its transient (relaxation) form."""

    radius_m: float = _p(0.2, "m", "r", "rolling radius of the driven wheels",
                        min=0.05, max=3.0)
    magic_formula_b: float = _p(10.0, "-", "B", "Magic Formula stiffness factor (eq 8)",
                                min=0.0, max=100.0, min_exclusive=True)
    magic_formula_c: float = _p(1.9, "-", "C", "Magic Formula shape factor (eq 8)",
                                min=0.0, max=10.0, min_exclusive=True)
    magic_formula_d: float = _p(1.0, "-", "D", "Magic Formula peak factor: peak friction coefficient (eq 8)",
                                min=0.0, max=5.0, min_exclusive=True)
    magic_formula_e: float = _p(0.97, "-", "E", "Magic Formula curvature factor (eq 8)",
                                min=-10.0, max=1.0)
    normal_force_weight_share: float = _p(0.5, "-", "F_z/(m g)",
                                          "share of the vehicle weight on the driven tyres; the original "
                                          "code used m g/2, the report says the full weight",
                                          min=0.0, max=1.0, min_exclusive=True)
    slip_threshold_m_s: float = _p(0.001, "m/s", "xdot_th",
                                   "speed below which eq 9 uses its regularised form (steady model)",
                                   min=0.0, max=10.0, min_exclusive=True)
    relaxation_length_m: float = _p(0.3, "m", "sigma",
                                    "longitudinal relaxation length of the transient slip model",
                                    min=0.05, max=10.0)
    low_speed_damping_n_s_m: float = _p(1000.0, "N s/m", "c_low",
                                        "tyre damping on slip velocity near standstill (transient model); "
                                        "with r, I_w and the Magic Formula slope it sets the largest stable "
                                        "step (eco_sim.models.tyre.stable_step_limit_s)",
                                        min=0.0, max=1e6)
    low_speed_damping_fade_m_s: float = _p(6.0, "m/s", "v_low",
                                           "speed at which the low-speed damping has faded to zero",
                                           min=0.0, max=100.0, min_exclusive=True)
    standstill_damping_n_s_m: float = _p(40000.0, "N s/m", "c_rest",
                                         "tyre damping on slip velocity while the brake holds the wheel "
                                         "(transient model)", min=0.0, max=1e7)
    damping_filter_time_s: float = _p(0.004, "s", "tau_d",
                                      "time constant of the slip-velocity filter of the damping term",
                                      min=0.001, max=1.0)
    model: str = _p("transient", "choice", "-",
                    "tyre slip model: 'transient' (relaxation length, default) or 'steady' (eq 9)")

    def __post_init__(self):
        check_bounds(self)
        if self.model not in TYRE_MODELS:
            raise ConfigError("TyreParams", "model", self.model, "one of " + ", ".join(TYRE_MODELS))


@dataclass(frozen=True)
class BrakeParams(_Checked):
    """Brake (§5.4): Coulomb friction at the wheel, capacity β·T_brake,max."""

    peak_torque_nm: float = _p(1000.0, "N m", "T_brake,max",
                               "brake torque capacity at the wheel with the pedal fully down (beta = 1)",
                               min=0.0, max=100000.0)


@dataclass(frozen=True)
class WheelParams(_Checked):
    """Wheel side of the drivetrain (§5.3): everything between clutch and road, at wheel speed."""

    inertia_kg_m2: float = _p(2.0, "kg m^2", "I_w",
                              "moment of inertia of transmission, shafts, axle and wheels at the wheel",
                              min=0.1, max=1000.0)
    viscous_friction_nm_s_rad: float = _p(0.1, "N m s/rad", "b_w",
                                          "wheel-side coefficient of viscous friction", min=0.0, max=1000.0)


@dataclass(frozen=True)
class VehicleBodyParams(_Checked):
    """Vehicle body (§5.5, eq 10): point mass on the road curve."""

    mass_kg: float = _p(1500.0, "kg", "m", "vehicle mass", min=50.0, max=60000.0)
    frontal_area_m2: float = _p(3.0, "m^2", "A", "frontal area", min=0.0, max=50.0)
    drag_coefficient: float = _p(0.3, "-", "C_d", "aerodynamic drag coefficient", min=0.0,
                                    max=5.0)
    rolling_resistance_coefficient: float = _p(0.015, "-", "C_RR", "coefficient of rolling resistance",
                                               min=0.0, max=1.0)
    air_density_kg_m3: float = _p(1.225, "kg/m^3", "rho", "ambient air density", min=0.0,
                                       max=10.0)
    gravity_m_s2: float = _p(9.81, "m/s^2", "g", "acceleration due to gravity", min=0.0,
                                  max=100.0)
    initial_position_m: float = _p(0.0, "m", "x(0)", "arc length along the road at the start of a run",
                                    min=-1e7, max=1e7)
    initial_speed_m_s: float = _p(0.0, "m/s", "xdot(0)", "vehicle speed at the start of a run",
                                   min=-100.0, max=100.0)


@dataclass(frozen=True)
class ControllerParams(_Checked):
    """Vehicle controller (§5.6): launch clutch, neutral, gear-change blend."""

    launch_clutch_start: float = _p(0.2, "-", "gamma_0", "clutch pedal position at the start of a launch",
                                    min=0.0, max=1.0)
    launch_threshold_speed_rad_s: float = _p(100.0, "rad/s", "omega_thr",
                                             "clutch-plate speed at which the launch clutch is fully up",
                                             min=0.0, max=2000.0, min_exclusive=True)
    gear_change_time_s: float = _p(1.0, "s", "tau_trig",
                                   "time over which throttle and clutch return after a gear change",
                                   min=0.0, max=10.0, min_exclusive=True)
    pull_away_min_throttle: float = _p(0.02, "-", "alpha_min",
                                       "throttle above which the controller lets the clutch in from rest",
                                       min=0.0, max=1.0)


@dataclass(frozen=True)
class AccessoryParams(_Checked):
    """Accessory load (alternator, air conditioning, pumps): a constant power from the crankshaft."""

    power_w: float = _p(0.0, "W", "P_acc", "power the accessories (alternator, air conditioning) "
                        "take from the crankshaft while the engine runs", min=0.0)
    full_power_speed_rad_s: float = _p(50.0, "rad/s", "omega_acc",
                                       "engine speed from which the accessories take their full "
                                       "power (below it their torque falls linearly to 0)",
                                       min=0.0, min_exclusive=True)


@dataclass(frozen=True)
class RoadParams(_Checked):
    """Road (§5.7): vertices of a piecewise-linear 3-D polyline (x forward, y left, z up).

    A road gives all three coordinate lists (``all_keys_required``)."""

    all_keys_required: ClassVar[bool] = True

    x_m: tuple[float, ...] = _p((0.0, 10000.0, 20000.0), "m", "P_x", "x coordinates of the vertices",
                                  min=-1e7, max=1e7)
    y_m: tuple[float, ...] = _p((0.0, 0.0, 0.0), "m", "P_y", "y coordinates of the vertices",
                                  min=-1e7, max=1e7)
    z_m: tuple[float, ...] = _p((0.0, 0.0, 0.0), "m", "P_z", "z coordinates (elevation) of the vertices",
                                  min=-1e5, max=1e5)

    def __post_init__(self):
        for name in ("x_m", "y_m", "z_m"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        check_bounds(self)
        if not (len(self.x_m) == len(self.y_m) == len(self.z_m)):
            raise ConfigError("RoadParams", "x_m/y_m/z_m",
                              (len(self.x_m), len(self.y_m), len(self.z_m)),
                              "three coordinate lists of equal length")
        if len(self.x_m) < 2:
            raise ConfigError("RoadParams", "x_m", self.x_m, "at least two vertices")


@dataclass(frozen=True)
class VehicleParams:
    """One vehicle: every subsystem's parameters (the road is separate: a scenario names both).

    A vehicle (file, inline mapping or ``extends`` overlay once merged) gives every section and
    every parameter of each (``all_keys_required``: the loader names what is missing). The
    defaults are for Python callers, never a silent stand-in for a line deleted from a file."""

    all_keys_required: ClassVar[bool] = True

    engine: EngineParams = field(default_factory=EngineParams, metadata={"doc": "engine (§5.2)"})
    clutch: ClutchParams = field(default_factory=ClutchParams, metadata={"doc": "clutch (§5.3)"})
    gearbox: GearboxParams = field(default_factory=GearboxParams, metadata={"doc": "gearbox (§5.3)"})
    wheel: WheelParams = field(default_factory=WheelParams, metadata={"doc": "wheel side (§5.3)"})
    tyre: TyreParams = field(default_factory=TyreParams, metadata={"doc": "tyre (§5.4)"})
    brake: BrakeParams = field(default_factory=BrakeParams, metadata={"doc": "brake (§5.4)"})
    body: VehicleBodyParams = field(default_factory=VehicleBodyParams,
                                    metadata={"doc": "vehicle body (§5.5)"})
    controller: ControllerParams = field(default_factory=ControllerParams,
                                         metadata={"doc": "vehicle controller (§5.6)"})
    accessory: AccessoryParams = field(default_factory=AccessoryParams, metadata={
        "doc": "accessory load on the crankshaft",
        # added after vehicle files and recorded drives were written: without it, its defaults
        "may_be_absent": True})

    @property
    def tyre_normal_force_n(self) -> float:
        """F_z of eq 8: the weight share on the driven tyres, N."""
        return self.tyre.normal_force_weight_share * self.body.mass_kg * self.body.gravity_m_s2


SHORT_GEAR_RATIOS = tuple(1.2 * g for g in GearboxParams().gear_ratios)
"""§8.4 short gear set: the base set × 1.2 (Table 2 rounds it)."""
LONG_GEAR_RATIOS = tuple(g / 1.2 for g in GearboxParams().gear_ratios)
"""§8.4 long gear set: the base set ÷ 1.2 (Table 2 rounds it)."""
FUEL_TEST_GEAR_RATIOS = (12.0, 7.5, 5.0, 4.0, 3.0, 2.0)
"""§8.4 fuel-efficiency test gear set (Table 4)."""
