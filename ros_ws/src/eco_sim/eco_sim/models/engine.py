"""Engine subsystem (§5.2, fig 6): map look-up, the engine's control unit, cumulative fuel.

Engine inertia and friction live in the clutch and transmission block (eqs 3a, 5), as in the
report's figure 4. The report's engine is the bare map (:class:`EngineMapBlock`). A modern engine
adds, each switched by a parameter of :class:`~eco_sim.models.parameters.EngineParams`:

* **overrun fuel cut-off** with hysteresis: no fuel while the throttle is closed, a gear engaged
  and the clutch closed, from above ω_cut until the engine falls below ω_resume (< ω_cut), the
  throttle opens or the clutch opens; the torque is then the map's closed-throttle (motoring)
  torque;
* **idle speed control** and **stall**: a proportional controller around α_ff, the opening that
  holds ω_idle with the accessories and no other load: α_idle = α_ff + k_idle (ω_idle − ω_e)/ω_idle,
  at least 0 above idle and at most α_ff + α_idle,max below it; the throttle is the larger of the
  pedal and α_idle, and below idle the pedal's opening beyond α_ff adds to α_idle (the anti-stall
  of a closing clutch), at most 1. Below ω_stall with the clutch closed in gear the engine stalls
  (no fuel, no torque but its friction) until a start request cranks it;
* **stop-start**: at standstill with the brake held and the throttle released the engine stops;
  brake release, throttle or a clutch press cranks it again; every start costs ``restart_fuel_g``,
  spread over its first second of running;

The accessory load on the crankshaft is a block of its own (:mod:`eco_sim.models.accessory`,
between this engine and the drivetrain); the idle controller's feed-forward opening accounts
for it.

Cranking: the starter drives the crankshaft with T_start (against the engine's friction) until
ω_e ≥ ω_start; a start that takes longer than ``crank_time_max_s`` gives up (stalled).

The control unit (:class:`EngineControlBlock`) holds the discrete state and decides at each step
start, with the inputs of that step; its outputs depend on the mode alone (no feedthrough), so the
vehicle controller may read whether the engine runs. :class:`EngineBlock` turns the unit's state,
the speed and the throttle into torque and fuel (direct feedthrough, like the map it replaces).
"""

from __future__ import annotations

from typing import NamedTuple

from eco_sim.framework.block import DynamicBlock, FunctionBlock
from eco_sim.models.accessory import accessory_torque_nm
from eco_sim.models.engine_map import EngineMap

G_PER_KG = 1000.0

STALLED = 0.0
RUNNING = 1.0
STOPPED = 2.0      # stop-start: off at standstill, restarts by itself
CRANKING = 3.0
ENGINE_STATE_NAMES = {STALLED: "stalled", RUNNING: "running", STOPPED: "stop-start off",
                      CRANKING: "cranking"}
"""Codes of :class:`EngineControlBlock`'s ``engine_state`` output."""

RESTART_FUEL_WINDOW_NS = 1_000_000_000
"""A start's extra fuel is spread over this much running time (1 s)."""
STOP_START_BRAKE = 0.05
"""Brake pedal above which stop-start counts the brake as held."""
STANDSTILL_M_S = 0.01
"""Vehicle speed below which stop-start counts the car as standing."""
CLUTCH_CLOSED = 0.5
"""Clutch pedal γ at or above which the clutch counts as closed (cut-off, stall)."""


def _time_ns(t_s: float) -> int:
    return round(t_s * 1e9)


class EngineMode(NamedTuple):
    """Discrete state of :class:`EngineControlBlock`."""

    state: float          # STALLED, RUNNING, STOPPED or CRANKING
    fuel_cut: bool        # overrun fuel cut-off active
    since_ns: int         # time of the last start (RUNNING) or of the crank's start (CRANKING)


class EngineControlBlock(DynamicBlock):
    """The engine's control unit: run, stall, stop-start, crank, overrun fuel cut-off.

    ===============================  =====  ==============================================
    port                             unit   meaning
    ===============================  =====  ==============================================
    in  engine_speed_rad_s           rad/s  ω_e
    in  throttle                       -    α from the vehicle controller
    in  gear_ratio                     -    G of the engaged gear (0 in neutral)
    in  clutch_pedal                   -    γ applied (0 open .. 1 closed)
    in  brake_pedal                    -    β
    in  vehicle_speed_m_s             m/s   ẋ
    in  clutch_override                -    > 0.5: the driver works the clutch
    in  clutch_demand                  -    the driver's clutch pedal (with the override)
    in  start_request                  -    > 0.5: crank a stalled engine (the key)
    out engine_state                   -    STALLED 0, RUNNING 1, STOPPED 2 (stop-start), CRANKING 3
    out engine_running                 -    1.0 running, else 0.0
    out fuel_cut_active                -    1.0 while the overrun cut-off holds the fuel off
    out restart_fuel_rate_kg_s       kg/s   a start's extra fuel (1 s after each start)
    ===============================  =====  ==============================================

    No continuous state; mode :class:`EngineMode`. Outputs depend on the mode and time only.
    """

    input_ports = ("engine_speed_rad_s", "throttle", "gear_ratio", "clutch_pedal", "brake_pedal",
                   "vehicle_speed_m_s", "clutch_override", "clutch_demand", "start_request")
    output_ports = ("engine_state", "engine_running", "fuel_cut_active", "restart_fuel_rate_kg_s")
    state_names = ()

    def __init__(self, name: str, params):
        """``params``: :class:`~eco_sim.models.parameters.EngineParams`."""
        super().__init__(name)
        self.params = params
        self.cutoff = bool(params.fuel_cutoff)
        self.cut_rad_s = float(params.fuel_cutoff_speed_rad_s)
        self.resume_rad_s = float(params.fuel_cutoff_resume_speed_rad_s)
        self.idle_control = bool(params.idle_control)
        self.stall_rad_s = float(params.stall_speed_rad_s)
        self.stop_start = bool(params.stop_start)
        self.start_rad_s = float(params.start_speed_rad_s)
        self.crank_max_ns = round(params.crank_time_max_s * 1e9)
        self.restart_kg_s = params.restart_fuel_g / G_PER_KG / (RESTART_FUEL_WINDOW_NS * 1e-9)
        self.inert = not (self.cutoff or self.idle_control or self.stop_start)   # always running

    def initial_state(self):
        return ()

    def initial_mode(self):
        running = (not self.idle_control) or self.params.initial_speed_rad_s >= self.stall_rad_s
        return EngineMode(RUNNING if running else STALLED, False, -RESTART_FUEL_WINDOW_NS)

    def derivatives(self, t_s, x, u, mode):
        return ()

    def output(self, t_s, x, u, mode):
        if self.inert:
            return (RUNNING, 1.0, 0.0, 0.0)
        state = mode[0]
        extra = 0.0
        if state == RUNNING and _time_ns(t_s) - mode[2] < RESTART_FUEL_WINDOW_NS:
            extra = self.restart_kg_s
        return (state, 1.0 if state == RUNNING else 0.0, 1.0 if mode[1] else 0.0, extra)

    def _clutch_closed(self, u) -> bool:
        return u[2] != 0.0 and u[3] >= CLUTCH_CLOSED

    def update_mode(self, t_s, x, u, mode):
        if self.inert:
            return mode, x
        state, cut, since = mode
        w = u[0]
        if state == RUNNING:
            if self.idle_control and w < self.stall_rad_s and self._clutch_closed(u):
                return EngineMode(STALLED, False, since), x
            if (self.stop_start and abs(u[5]) < STANDSTILL_M_S and u[4] > STOP_START_BRAKE
                    and u[1] <= 0.0 and not (u[6] > 0.5 and u[7] < CLUTCH_CLOSED)):
                return EngineMode(STOPPED, False, since), x
            if self.cutoff:
                closed = u[1] <= 0.0
                engaged = self._clutch_closed(u)
                if cut:
                    if not closed or not engaged or w < self.resume_rad_s:
                        return EngineMode(RUNNING, False, since), x
                elif closed and engaged and w > self.cut_rad_s:
                    return EngineMode(RUNNING, True, since), x
            return mode, x
        t = _time_ns(t_s)
        if state == STOPPED:
            if u[4] <= STOP_START_BRAKE or u[1] > 0.0 or (u[6] > 0.5 and u[7] < CLUTCH_CLOSED):
                return EngineMode(CRANKING, False, t), x
            return mode, x
        if state == STALLED:
            if u[8] > 0.5:
                return EngineMode(CRANKING, False, t), x
            return mode, x
        # cranking
        if w >= self.start_rad_s:
            return EngineMode(RUNNING, False, t), x
        if t - since >= self.crank_max_ns:
            return EngineMode(STALLED, False, since), x
        return mode, x


class EngineBlock(FunctionBlock):
    """Engine torque and fuel flow: the map, the control unit's state, idle control, accessories.

    ===============================  =====  ==============================================
    port                             unit   meaning
    ===============================  =====  ==============================================
    in  engine_speed_rad_s           rad/s  ω_e
    in  throttle                       -    α from the vehicle controller (the pedal)
    in  engine_state                   -    :class:`EngineControlBlock` state code
    in  fuel_cut_active                -    1.0: overrun cut-off
    in  restart_fuel_rate_kg_s       kg/s   a start's extra fuel
    out engine_torque_nm              N m   T_e at the crankshaft (the accessory load, a block of
                                            its own, takes its share after it)
    out fuel_rate_kg_s               kg/s   ḟ
    out throttle_effective             -    α applied to the map (pedal or idle controller)
    out idle_control_active            -    1.0 while the idle controller opens more than the pedal
    ===============================  =====  ==============================================

    With every feature off (the report's engine) the outputs are the map's, bit for bit as
    :class:`EngineMapBlock` gives them.
    """

    input_ports = ("engine_speed_rad_s", "throttle", "engine_state", "fuel_cut_active",
                   "restart_fuel_rate_kg_s")
    output_ports = ("engine_torque_nm", "fuel_rate_kg_s", "throttle_effective", "idle_control_active")

    def __init__(self, name: str, engine_map: EngineMap, params, accessory=None):
        """``params``: :class:`~eco_sim.models.parameters.EngineParams`; ``accessory``: the
        vehicle's :class:`~eco_sim.models.parameters.AccessoryParams` (the load the idle
        controller's feed-forward holds idle against; None: no accessory load)."""
        super().__init__(name)
        self.engine_map = engine_map
        self.params = params
        self.featured = bool(params.has_features)
        self.brake_map = params.map_torque == "brake"
        self.idle_control = bool(params.idle_control)
        self.idle_rad_s = float(params.idle_speed_rad_s)
        self.inv_idle = 1.0 / self.idle_rad_s
        self.idle_gain = float(params.idle_control_gain)
        self.idle_max = float(params.idle_control_max_throttle)
        self.accessory = accessory
        self.fade_rad_s = 0.5 * self.idle_rad_s
        self.starter_nm = float(params.starter_torque_nm)
        self.idle_feedforward = self._idle_feedforward() if self.idle_control else 0.0

    # -- pieces ------------------------------------------------------------------------------
    def accessory_torque_nm(self, w: float) -> float:
        """T_acc of the vehicle's accessory load at ω_e = ``w`` with the engine running
        (:func:`eco_sim.models.accessory.accessory_torque_nm`)."""
        a = self.accessory
        return 0.0 if a is None else accessory_torque_nm(w, a.power_w, a.full_power_speed_rad_s)

    def motoring_torque_nm(self, w: float) -> float:
        """Torque of the unfired engine: the brake map's closed-throttle row (an indicated map
        has its friction in b_e: 0), faded linearly to 0 below half the idle speed so that a
        stopped engine comes to rest."""
        if not self.brake_map:
            return 0.0
        t = self.engine_map.torque_nm_at(w, 0.0)
        if w < self.fade_rad_s:
            return t * (w / self.fade_rad_s if w > 0.0 else 0.0)
        return t

    def _idle_feedforward(self) -> float:
        """α_ff: the throttle that holds ω_idle with the accessories and no other load."""
        w = self.idle_rad_s
        need = self.accessory_torque_nm(w) + (0.0 if self.brake_map else
                                              self.params.viscous_friction_nm_s_rad * w)
        lo, hi = 0.0, 1.0
        if self.engine_map.torque_nm_at(w, lo) >= need:
            return 0.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if self.engine_map.torque_nm_at(w, mid) < need:
                lo = mid
            else:
                hi = mid
        return hi

    # -- FunctionBlock -----------------------------------------------------------------------
    def output(self, u):
        if not self.featured:
            torque, fuel_g_s = self.engine_map.lookup(u[0], u[1])
            return (torque, fuel_g_s / G_PER_KG, u[1], 0.0)
        return self._featured_output(u)

    def _featured_output(self, u):
        w, pedal, state = u[0], u[1], u[2]
        if state == RUNNING:
            if u[3] > 0.5:                       # overrun fuel cut-off
                return (self.motoring_torque_nm(w), 0.0, 0.0, 0.0)
            alpha = pedal
            isc = 0.0
            if self.idle_control:
                a = self.idle_feedforward + self.idle_gain * (self.idle_rad_s - w) * self.inv_idle
                if w < self.idle_rad_s:         # below idle: open more (anti-stall), on the pedal
                    if a > self.idle_feedforward + self.idle_max:
                        a = self.idle_feedforward + self.idle_max
                    if pedal > self.idle_feedforward:
                        a += pedal - self.idle_feedforward
                    if a > 1.0:
                        a = 1.0
                elif a < 0.0:                   # above idle: close, down to the idle air only
                    a = 0.0
                if a > alpha:
                    alpha = a
                    isc = 1.0
            torque, fuel_g_s = self.engine_map.lookup(w, alpha)
            return (torque, fuel_g_s / G_PER_KG + u[4], alpha, isc)
        if state == CRANKING:
            return (self.starter_nm + self.motoring_torque_nm(w), 0.0, 0.0, 0.0)
        return (self.motoring_torque_nm(w), 0.0, 0.0, 0.0)


class EngineMapBlock(FunctionBlock):
    """Engine torque and fuel flow from the static maps (§5.2, fig 5, 6).

    ===================  ======  ===================================================
    port                 unit    meaning
    ===================  ======  ===================================================
    in  engine_speed_rad_s rad/s crankshaft speed ω_e
    in  throttle           -     throttle pedal α (clamped to the map's grid, 0..1)
    out engine_torque_nm   N m   T_e = map_T(ω_e, α), bilinear, clamped
    out fuel_rate_kg_s     kg/s  ḟ = map_f(ω_e, α) / 1000 (the map is in g/s)
    ===================  ======  ===================================================
    """

    input_ports = ("engine_speed_rad_s", "throttle")
    output_ports = ("engine_torque_nm", "fuel_rate_kg_s")

    def __init__(self, name: str, engine_map: EngineMap):
        super().__init__(name)
        self.engine_map = engine_map

    def output(self, u):
        torque, fuel_g_s = self.engine_map.lookup(u[0], u[1])
        return (torque, fuel_g_s / G_PER_KG)


class FuelIntegratorBlock(DynamicBlock):
    """Cumulative fuel f = ∫ ḟ dt (§5.2, fig 6).

    ===================  ======  ============================================
    port                 unit    meaning
    ===================  ======  ============================================
    in  fuel_rate_kg_s     kg/s  fuel flow ḟ
    out fuel_used_kg       kg    cumulative fuel f (state)
    out fuel_used_l        L     f / ρ_f, with ρ_f the fuel density in kg/L
    ===================  ======  ============================================

    State: ``fuel_used_kg`` (kg). ḟ = u (eq 1 with A = 0, B = 1).
    """

    input_ports = ("fuel_rate_kg_s",)
    output_ports = ("fuel_used_kg", "fuel_used_l")
    state_names = ("fuel_used_kg",)
    derivatives_from_input_only = True      # ḟ = u: one evaluation serves all four RK4 stages

    def __init__(self, name: str, fuel_density_kg_l: float, initial_fuel_kg: float = 0.0):
        super().__init__(name)
        if not fuel_density_kg_l > 0.0:
            raise ValueError(f"{name}: fuel density must be > 0 kg/L, got {fuel_density_kg_l!r}")
        self.inv_density_l_kg = 1.0 / fuel_density_kg_l
        self.initial_fuel_kg = float(initial_fuel_kg)

    def initial_state(self):
        return (self.initial_fuel_kg,)

    def derivatives(self, t_s, x, u, mode):
        return (u[0],)

    def output(self, t_s, x, u, mode):
        return (x[0], x[0] * self.inv_density_l_kg)
