"""A cycle-follower variant of a batch (:mod:`eco_sim.batch`) run whole in the compiled kernel.

:func:`follow_cycle_compiled` is :func:`eco_driver.headless.follow_cycle` with the follower
(:mod:`eco_sim.fast.follower`) and the vehicle's steps in one kernel call (``follow`` in the
generated module): no Simulator is built, the initial state comes from the blocks' own
``initial_state``/``initial_mode``, and the result is the reference's to the bit (tests/fast).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from eco_sim.errors import SimulationError
from eco_sim.fast import kernel as K
from eco_sim.fast.follower import pack_follower
from eco_sim.fast.layouts import Unsupported, pack_mode, pack_params, pack_source, spec_of
from eco_sim.framework.block import DynamicBlock, SourceBlock


@dataclass
class CompiledFollow:
    """What a compiled follower drive gives (FollowResult's numbers)."""

    duration_s: float
    distance_m: float
    fuel_l: float
    trace_rms_m_s: float
    trace_max_m_s: float
    steps: int


def _arrays(diagram, module):
    P, offsets = [], []
    for w in diagram.wirings:
        offsets.append(len(P))
        pack_params(w.block, P)
    X = np.zeros(max(module.N_X, 1))
    M = np.zeros(max(module.N_M, 1))
    Q = np.zeros(max(module.N_Q, 1))
    for w in diagram.wirings:
        b, k = w.block, w.index
        if isinstance(b, DynamicBlock):
            n = len(b.state_names)
            if n:
                X[module.X_AT[k]:module.X_AT[k] + n] = [float(v) for v in b.initial_state()]
            nm = spec_of(b).n_mode
            if nm:
                M[module.M_AT[k]:module.M_AT[k] + nm] = pack_mode(b, b.initial_mode())
        elif isinstance(b, SourceBlock) and k in module.Q_AT:
            v = pack_source(b, b.initial_state())
            Q[module.Q_AT[k]:module.Q_AT[k] + len(v)] = v
    return (np.array(P or [0.0]), np.array(offsets, dtype=np.int64), X, M,
            np.zeros(max(module.N_OUT, 1)), Q)


def follow_cycle_compiled(scenario, cycle, gains) -> CompiledFollow:
    """Follow ``cycle`` with ``scenario``'s vehicle, road and step, all in the kernel."""
    from eco_sim.models.engine_map import EngineMap
    from eco_sim.models.road import Road
    from eco_sim.models.vehicle import DriverInputBlock, build_vehicle_diagram
    from eco_driver.cycle_follower import VehicleForFollower
    vehicle = scenario.vehicle
    engine_map = EngineMap.from_json(vehicle.engine.map_file)
    initial = scenario.initial
    diagram = build_vehicle_diagram(vehicle, Road.from_params(scenario.road, source="scenario road"),
                                    DriverInputBlock("driver", gear=initial.gear), engine_map,
                                    initial_wheel_speed_rad_s=initial.wheel_speed_rad_s,
                                    initial_clutch_locked=initial.clutch_locked)
    module = K.load_kernel(K.generate_source(diagram))
    if not module.HAS_FOLLOW:
        raise Unsupported("the diagram has no driver input block for the follower")
    P, O, X, M, S, Q = _arrays(diagram, module)
    F, FS = pack_follower(gains, VehicleForFollower.from_params(vehicle), cycle, engine_map,
                          initial.gear)
    F, FS = np.array(F), np.array(FS)
    step_ns = scenario.step_ns
    substeps = scenario.substeps
    period = max(1, round(gains.control_period_s * 1e9 / step_ns))
    n_steps = int(round(cycle.duration_s * 1e9)) // step_ns
    E = np.zeros((64, 3 + module.MAX_MODE))
    done, t_ns, nev, status = module.follow(P, O, X, M, S, Q, E, 0, n_steps, substeps,
                                            step_ns // substeps, 1, 1 << 62, F, FS, period)
    if status:
        raise SimulationError("state is not finite" if status == 1 else
                              f"more than {K.MAX_EVENTS_PER_SUBSTEP} events in one sub-step",
                              time_ns=int(t_ns), block="(compiled kernel)", state=None)
    names = diagram.signal_names
    duration_s = int(t_ns) * 1e-9
    count = FS[7]
    return CompiledFollow(duration_s, float(S[names.index("body.position_m")]),
                          float(S[names.index("fuel.fuel_used_l")]),
                          math.sqrt(FS[8] / count) if count else math.nan, float(FS[9]),
                          round(duration_s * 1e9) // step_ns)
