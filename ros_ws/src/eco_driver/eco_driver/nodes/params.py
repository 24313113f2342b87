"""ROS parameters with descriptors (description with the unit, ranges rclpy enforces)."""

from __future__ import annotations

import os
from pathlib import Path

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


def declare(node, name: str, default, description: str, *, low=None, high=None):
    d = ParameterDescriptor(description=description)
    if low is not None and isinstance(default, float):
        d.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
    elif low is not None and isinstance(default, int) and not isinstance(default, bool):
        d.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
    return node.declare_parameter(name, default, d).value


def repo_root() -> Path:
    """ECO_SIM_ROOT (set by env.sh), else the source tree this file is in, else the cwd."""
    env = os.environ.get("ECO_SIM_ROOT")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "config" / "drivers").is_dir():
            return parent
    return Path.cwd()


def config_path(value: str) -> Path:
    """A config path as given, or relative to the repository root if it does not exist as given."""
    p = Path(value)
    if p.exists() or p.is_absolute():
        return p
    return repo_root() / p
