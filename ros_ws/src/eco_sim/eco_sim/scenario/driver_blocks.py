"""Scenario drivers: the pedal demand of a scenario file, as blocks of the vehicle diagram.

Both write the driver ports of :data:`eco_sim.models.vehicle.DRIVER_PORTS` (throttle_demand,
brake_pedal, gear, clutch_override, clutch_demand), as
:class:`~eco_sim.models.vehicle.DriverInputBlock` does for a driver outside the solver, so the
vehicle diagram does not care who drives:

* :class:`ScheduledDriverBlock` (source) — pedals and gear from the scenario's schedules of time;
* :class:`ShiftingDriverBlock` (dynamic, no continuous state) — pedals from schedules, gear from a
  shift rule on the engine speed (:func:`eco_sim.config.scenario.shift_gear`).

Schedules are evaluated at integer nanoseconds (:func:`eco_sim.config.scenario.schedule_value`).
"""

from __future__ import annotations

from eco_sim.config.scenario import Inputs, ShiftStrategy, schedule_value, shift_gear
from eco_sim.framework.block import DynamicBlock, SourceBlock
from eco_sim.models.vehicle import DRIVER_PORTS


def _time_ns(t_s: float) -> int:
    # t_s is always ctx.time_ns * 1e-9: rounding recovers that integer exactly (|t| < 2**53 ns).
    return round(t_s * 1e9)     # round() of a float is an int


class _Pedals:
    """The pedal part of a scenario's inputs, evaluated at integer time."""

    def __init__(self, inputs: Inputs):
        self.throttle, self.brake, self.clutch = inputs.throttle, inputs.brake, inputs.clutch

    def at(self, t_ns: int, gear: float) -> tuple:
        clutch = self.clutch
        return (schedule_value(self.throttle, t_ns), schedule_value(self.brake, t_ns), gear,
                0.0 if clutch is None else 1.0,
                0.0 if clutch is None else schedule_value(clutch, t_ns))


class ScheduledDriverBlock(SourceBlock):
    """Pedals and gear from schedules; with no gear schedule the gear stays ``initial_gear``."""

    output_ports = DRIVER_PORTS

    def __init__(self, name: str, inputs: Inputs, initial_gear: int):
        super().__init__(name)
        self.pedals = _Pedals(inputs)
        self.gear = inputs.gear
        self.initial_gear = float(initial_gear)

    def output(self, t_s, x):
        t = _time_ns(t_s)
        gear = self.initial_gear if self.gear is None else float(schedule_value(self.gear, t))
        return self.pedals.at(t, gear)


class ShiftingDriverBlock(DynamicBlock):
    """Pedals from schedules; the gear from a shift rule on engine speed ω_e.

    Mode ``(gear, time of the last shift in ns)``. At each step start, with ω_e held, the gear
    becomes ``shift_gear(strategy, gear, ω_e)``, but not within ``hold_s`` of the last shift: the
    gear-change blend takes τ_trig (§5.6), and the engine speed means little until it is over.

    ==== ==================== ======= ============================
    in   engine_speed_rad_s    rad/s   ω_e
    out  driver ports          -       see the module docstring
    ==== ==================== ======= ============================
    """

    input_ports = ("engine_speed_rad_s",)
    output_ports = DRIVER_PORTS

    def __init__(self, name: str, inputs: Inputs, strategy: ShiftStrategy, top_gear: int,
                 initial_gear: int, hold_s: float):
        super().__init__(name)
        self.pedals = _Pedals(inputs)
        self.strategy = strategy
        self.top_gear = top_gear
        self.initial_gear = int(initial_gear)
        self.hold_ns = int(round(hold_s * 1e9))

    def initial_state(self):
        return ()

    def initial_mode(self):
        return (self.initial_gear, -self.hold_ns)

    def derivatives(self, t_s, x, u, mode):
        return ()

    def update_mode(self, t_s, x, u, mode):
        gear, last_ns = mode
        t = _time_ns(t_s)
        if t - last_ns < self.hold_ns:
            return mode, x
        new = shift_gear(self.strategy, gear, u[0], self.top_gear)
        return ((new, t) if new != gear else mode), x

    def output(self, t_s, x, u, mode):
        return self.pedals.at(_time_ns(t_s), float(mode[0]))
