"""Configuration: YAML files validated on load into frozen dataclasses.

``loader`` is the generic YAML-to-dataclass machinery (types, ranges, unknown keys, file references,
``--set`` overrides); ``scenario`` is the scenario schema (vehicle, road, initial conditions, time
step, input schedules) and the schedule evaluation used during a run.
"""

from eco_sim.config.loader import (InvalidField, apply_overrides, load, load_yaml, parse,
                                   reachable_dataclasses, schema_keys)

__all__ = ["InvalidField", "apply_overrides", "load", "load_yaml", "parse",
           "reachable_dataclasses", "schema_keys"]
