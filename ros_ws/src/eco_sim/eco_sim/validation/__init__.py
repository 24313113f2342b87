"""Validation of the model against the report's §8, as numeric checks and as figures.

One function per test, each returning a :class:`~eco_sim.validation.result.ValidationResult`:

===========================  =====  ===================================================
function                     §      scenario file (``config/scenarios/validation/``)
===========================  =====  ===================================================
``clutch_transmission``      8.2    ``clutch_transmission.yaml``
``vehicle_inertia``          8.3    ``body_inertia.yaml``
``vehicle_aero``             8.3    ``body_aero.yaml``
``vehicle_rolling``          8.3    ``body_rolling.yaml``
``vehicle_gravity``          8.3    ``body_gravity.yaml``
``gear_sets``                8.4    ``gear_sets.yaml``
``fuel_efficiency``          8.4    ``fuel_efficiency.yaml``
``step_convergence``         -      ``convergence.yaml`` (+ the drives it names)
===========================  =====  ===================================================

:func:`run_all` runs them, writes a PNG per test and ``summary.md``, and returns the number of
failed checks; :func:`cli_main` is ``eco-sim validate --out DIR``.
"""

from eco_sim.validation.result import Check, ValidationResult
from eco_sim.validation.subsystem_tests import (clutch_transmission, vehicle_aero, vehicle_gravity,
                                                vehicle_inertia, vehicle_rolling)
from eco_sim.validation.vehicle_tests import fuel_efficiency, gear_sets
from eco_sim.validation.convergence import step_convergence
from eco_sim.validation.report import cli_main, run_all

__all__ = ["Check", "ValidationResult", "clutch_transmission", "vehicle_inertia", "vehicle_aero",
           "vehicle_rolling", "vehicle_gravity", "gear_sets", "fuel_efficiency", "step_convergence",
           "run_all", "cli_main"]
