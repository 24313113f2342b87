"""Diagrams of one subsystem with prescribed inputs, for the §8.2 and §8.3 tests.

Each diagram is the model's own block (the very block the full vehicle uses) fed by a small source
block that plays the scenario's input schedules; nothing is re-implemented here::

    clutch_inputs (source) → drivetrain (ClutchTransmissionBlock)       §8.2
    body_inputs (source)   → body (VehicleDynamicsBlock)                §8.3

Runs return a :class:`eco_sim.scenario.runner.RunResult` (every signal by 'block.port', the
located events).
"""

from __future__ import annotations

import dataclasses

from eco_sim.config.scenario import schedule_value
from eco_sim.framework.block import SourceBlock
from eco_sim.framework.diagram import DiagramBuilder
from eco_sim.framework.simulator import Simulator
from eco_sim.models.clutch_transmission import ClutchTransmissionBlock
from eco_sim.models.vehicle_dynamics import VehicleDynamicsBlock
from eco_sim.scenario.runner import RunResult, run


def _time_ns(t_s: float) -> int:
    return int(round(t_s * 1e9))  # t_s is ctx.time_ns * 1e-9: this recovers the integer exactly


class ClutchTestInputs(SourceBlock):
    """Prescribed inputs of the clutch and transmission block (§8.2).

    ==============================  =====  =========================================
    port                            unit   meaning
    ==============================  =====  =========================================
    out engine_torque_nm             N m   T_e, from the scenario's schedule
    out wheel_torque_nm              N m   T_w = 0: no wheel load
    out clutch_pedal                  -    γ, from the scenario's schedule
    out gear                          -    1: the one gear
    out brake_torque_capacity_nm     N m   0: no brake
    ==============================  =====  =========================================
    """

    output_ports = ("engine_torque_nm", "wheel_torque_nm", "clutch_pedal", "gear",
                    "brake_torque_capacity_nm")

    def __init__(self, name: str, engine_torque, clutch_pedal):
        super().__init__(name)
        self.engine_torque = engine_torque
        self.clutch_pedal = clutch_pedal

    def output(self, t_s, x):
        t = _time_ns(t_s)
        return (schedule_value(self.engine_torque, t), 0.0, schedule_value(self.clutch_pedal, t),
                1.0, 0.0)


class BodyTestInputs(SourceBlock):
    """Prescribed inputs of the vehicle dynamics block (§8.3).

    ==================  =====  ======================================
    port                unit   meaning
    ==================  =====  ======================================
    out tyre_force_n      N    F_w, from the scenario's schedule
    out gradient_rad     rad   θ, from the scenario's schedule
    ==================  =====  ======================================
    """

    output_ports = ("tyre_force_n", "gradient_rad")

    def __init__(self, name: str, tyre_force, gradient):
        super().__init__(name)
        self.tyre_force = tyre_force
        self.gradient = gradient

    def output(self, t_s, x):
        t = _time_ns(t_s)
        return (schedule_value(self.tyre_force, t), schedule_value(self.gradient, t))


def clutch_diagram(test):
    """``clutch_inputs → drivetrain`` for a :class:`~eco_sim.validation.schemas.ClutchTestScenario`."""
    b = DiagramBuilder()
    b.add(ClutchTestInputs("clutch_inputs", test.engine_torque_nm, test.clutch_pedal))
    b.add(ClutchTransmissionBlock("drivetrain", test.engine, test.wheel, test.clutch, test.gearbox,
                                  test.initial_wheel_speed_rad_s))
    b.auto_connect()
    return b.build()


def body_diagram(test, body):
    """``body_inputs → body`` for a :class:`~eco_sim.validation.schemas.BodyTestScenario`."""
    b = DiagramBuilder()
    b.add(BodyTestInputs("body_inputs", test.tyre_force_n, test.gradient_rad))
    b.add(VehicleDynamicsBlock("body", body))
    b.auto_connect()
    return b.build()


def run_diagram(diagram, step_ns: int, step_count: int, decimation: int = 1) -> RunResult:
    sim = Simulator(diagram, step_ns=step_ns)
    return run(sim, sim.create_context(), step_count, decimation)


def run_clutch_test(test) -> RunResult:
    return run_diagram(clutch_diagram(test), test.step_ns, test.step_count, test.output_decimation)


def run_body_test(test) -> list[tuple[object, object, RunResult]]:
    """One run per sweep value: ``[(value, body params, result), ...]``."""
    runs = []
    for value in test.cases_values():
        body = test.body_for(value)
        runs.append((value, body, run_diagram(body_diagram(test, body), test.step_ns,
                                              test.step_count, test.output_decimation)))
    return runs


def with_step(test, step_s: float, decimation: int = 1):
    """The same test at another step (the grid is recomputed and checked)."""
    return dataclasses.replace(test, step_s=step_s, output_decimation=decimation)
