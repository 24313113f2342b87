"""The simulator node's own ROS parameters (node ``eco_sim`` in the params YAML).

====================================  ======  =======  ==================================================
name                                  type    default  meaning [unit]
====================================  ======  =======  ==================================================
step_s                                double  0.005    fixed step h without ``--scenario`` (a scenario
                                                       brings its own) [s]
substeps                              int     1        RK4 sub-steps per step [-]
duration_s                            double  0.0      sim time to run; 0 = until stopped [s]
publish_period_s                      double  0.02     DDS publication period of every topic, in sim time;
                                                       a whole number of steps, 0 = every step [s]
diagnostics_period_s                  double  1.0      /diagnostics period in sim time [s]
spin_period_s                         double  0.01     wall time between ROS callback spins when running as
                                                       fast as possible (services answer within it) [s]
realtime_factor                       double  0.0      sim seconds per wall second; 0 = as fast as possible [-]
realtime_lag_tolerance_s              double  0.05     real time: how far behind the wall clock the sim may
                                                       fall and catch up (its steps run without a sleep)
                                                       before a real-time overrun is counted and the
                                                       pacing re-anchored; 0 = any lateness [s]
start_paused                          bool    false    start paused (drive with /eco_sim/step, run_until) [-]
lockstep                              bool    false    wait for an external controller every control period [-]
lockstep_period_s                     double  0.1      control period of the lockstep mode in sim time, a
                                                       whole number of steps (the cycle follower's 0.1 s) [s]
lockstep_timeout_s                    double  1.0      wall-clock wait for a command before a miss [s]
lockstep_max_misses                   int     10       end the run (exit status 3, a verdict in the log,
                                                       /diagnostics and the summary) at this many misses;
                                                       0 = never [-]
lockstep_startup_timeout_s            double  10.0     wall-clock wait for a controller to connect (a
                                                       publisher on /driver/pedal_demand, a subscriber
                                                       on /dashboard) before step 0 [s]
lockstep_miss_policy                  string  hold     on a miss: ``hold`` the last command, or ``brake``
                                                       (throttle 0, brake 1, gear kept) [-]
input_timeout_s                       double  1.0      free run with an external driver: no new demand
                                                       from the driver for this long in sim time → throttle
                                                       0, brake ``input_timeout_brake`` (counted, shown in
                                                       /diagnostics); 0 = never [s]
input_timeout_brake                   double  1.0      brake applied on an input timeout [-]
driver_node                           string  ""       the node allowed to drive (a name or /ns/name); empty:
                                                       the first publisher of the run drives [-]
qos_depth                             int     1000     history depth of every publisher (reliable) [-]
====================================  ======  =======  ==================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)

from eco_sim.config.bounds import Bounds
from eco_sim.config.scenario import seconds_to_ns

POLICIES = ("hold", "brake")

# name: (default, unit, description, min, max): min/max inclusive, as a Bounds (inf = none)
PARAMETERS = {
    "step_s": (0.005, "s", "fixed step h when no scenario gives one (the default step of the convergence study)", 1e-6, 1.0),
    "substeps": (1, "-", "RK4 sub-steps per step", 1, 1000),
    "duration_s": (0.0, "s", "sim time to run; 0 = until stopped", 0.0, math.inf),
    "publish_period_s": (0.02, "s", "DDS publication period of every topic in sim time "
                                    "(whole steps; 0 = every step)", 0.0, 3600.0),
    "diagnostics_period_s": (1.0, "s", "/diagnostics period in sim time", 0.0, 3600.0),
    "spin_period_s": (0.01, "s", "wall time between ROS callback spins (services) when running "
                                 "as fast as possible", 0.0, 3600.0),
    "realtime_factor": (0.0, "-", "sim seconds per wall second; 0 = as fast as possible",
                        0.0, 1000.0),
    "realtime_lag_tolerance_s": (0.05, "s", "real time: how far behind the wall clock the sim may "
                                            "fall and catch up (its steps run without a sleep) "
                                            "before a real-time overrun is counted and the pacing "
                                            "re-anchored; 0 = any lateness", 0.0, 10.0),
    "start_paused": (False, "-", "start paused", None, None),
    "lockstep": (False, "-", "wait for an external controller every control period", None, None),
    "lockstep_period_s": (0.1, "s", "control period of the lockstep mode in sim time (a whole "
                                    "number of steps)", 1e-9, 3600.0),
    "lockstep_timeout_s": (1.0, "s", "wall-clock wait for a command before a miss", 0.0, 3600.0),
    "lockstep_max_misses": (10, "-", "end a lockstep run at this many misses (0 = never)",
                            0, 10**9),
    "lockstep_startup_timeout_s": (10.0, "s", "wall-clock wait for a controller to connect before "
                                              "the first step of a lockstep run", 0.0, 3600.0),
    "lockstep_miss_policy": ("hold", "-", "on a lockstep miss: 'hold' the last command or "
                                          "'brake' (throttle 0, brake 1, gear kept)", None, None),
    "input_timeout_s": (1.0, "s", "free run with an external driver: no new demand from the "
                                  "driver for this long in sim time -> throttle 0 and "
                                  "input_timeout_brake; 0 = never", 0.0, 3600.0),
    "input_timeout_brake": (1.0, "-", "brake applied on an input timeout", 0.0, 1.0),
    "driver_node": ("", "-", "the node allowed to drive (a node name or /namespace/name); empty: "
                             "the first publisher of the run drives", None, None),
    "qos_depth": (1000, "-", "history depth of every publisher (reliable, keep last): the messages DDS can still repeat to a subscriber that fell behind", 1, 100000),
}


def declare_settings(node) -> None:
    """Declare every setting on ``node`` with a descriptor (unit, range)."""
    def check(params):
        for p in params:
            if p.name == "lockstep_miss_policy" and p.value not in POLICIES:
                return SetParametersResult(successful=False,
                                           reason=f"lockstep_miss_policy {p.value!r}: expected "
                                                  "'hold' or 'brake'")
        return SetParametersResult(successful=True)
    node.add_on_set_parameters_callback(check)
    for name, (default, unit, text, lo, hi) in PARAMETERS.items():
        d = ParameterDescriptor(name=name, description=f"{text} [{unit}]")
        bounds = Bounds(lo, hi) if lo is not None or hi is not None else None
        if isinstance(default, bool) or isinstance(default, str) or bounds is None:
            pass
        elif isinstance(default, int):
            lo_i, hi_i = bounds.closed_range(integer=True)
            d.integer_range = [IntegerRange(from_value=lo_i, to_value=hi_i, step=1)]
        else:
            lo_f, hi_f = bounds.closed_range()
            d.floating_point_range = [FloatingPointRange(from_value=lo_f, to_value=hi_f, step=0.0)]
        node.declare_parameter(name, default, d)


def _steps(period_s: float, step_ns: int, name: str, zero_means_every: bool = True) -> int:
    ns = seconds_to_ns(period_s)
    if ns == 0:
        if zero_means_every:
            return 1
        raise ValueError(f"{name} = 0: expected a period > 0 s")
    if ns % step_ns:
        raise ValueError(f"{name} = {period_s!r} s: expected a whole number of steps of "
                         f"{step_ns} ns")
    return ns // step_ns


@dataclass
class SimSettings:
    """The executor's settings, in steps where the loop needs steps."""

    step_ns: int
    substeps: int
    duration_ns: int | None
    publish_every: int
    diagnostics_every: int
    spin_period_s: float
    realtime_factor: float
    start_paused: bool
    lockstep: bool
    lockstep_period_steps: int
    lockstep_timeout_s: float
    lockstep_max_misses: int
    lockstep_miss_policy: str
    lockstep_startup_timeout_s: float
    qos_depth: int
    input_timeout_ns: int = 1_000_000_000
    input_timeout_brake: float = 1.0
    driver_node: str = ""
    realtime_lag_tolerance_ns: int = 50_000_000

    @classmethod
    def from_node(cls, node, step_ns: int | None = None, substeps: int | None = None,
                  **overrides) -> "SimSettings":
        """From the node's parameters; ``step_ns``/``substeps`` (a scenario's) win when given,
        ``overrides`` (command-line options) win over everything."""
        p = {n: node.get_parameter(n).value for n in PARAMETERS}
        p.update({k: v for k, v in overrides.items() if v is not None})
        step = step_ns if step_ns is not None else seconds_to_ns(p["step_s"])
        if step <= 0:
            raise ValueError("step_s: expected a step of at least 1 ns")
        sub = substeps if substeps is not None else int(p["substeps"])
        dur = seconds_to_ns(p["duration_s"])
        return cls(step_ns=step, substeps=sub, duration_ns=dur or None,
                   publish_every=_steps(p["publish_period_s"], step, "publish_period_s"),
                   diagnostics_every=_steps(p["diagnostics_period_s"], step,
                                            "diagnostics_period_s"),
                   spin_period_s=float(p["spin_period_s"]),
                   realtime_factor=float(p["realtime_factor"]),
                   start_paused=bool(p["start_paused"]), lockstep=bool(p["lockstep"]),
                   lockstep_period_steps=_steps(p["lockstep_period_s"], step,
                                                "lockstep_period_s", zero_means_every=False),
                   lockstep_timeout_s=float(p["lockstep_timeout_s"]),
                   lockstep_max_misses=int(p["lockstep_max_misses"]),
                   lockstep_miss_policy=str(p["lockstep_miss_policy"]),
                   lockstep_startup_timeout_s=float(p["lockstep_startup_timeout_s"]),
                   qos_depth=int(p["qos_depth"]),
                   input_timeout_ns=seconds_to_ns(p["input_timeout_s"]),
                   input_timeout_brake=float(p["input_timeout_brake"]),
                   driver_node=str(p["driver_node"]),
                   realtime_lag_tolerance_ns=seconds_to_ns(p["realtime_lag_tolerance_s"]))
