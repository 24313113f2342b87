"""Message definitions for MCAP ``ros2msg`` schemas, from the installed ``.msg`` files.

``definition("eco_msgs/msg/Dashboard")`` is the type's own ``.msg`` text followed by every type it
uses, each after a line of 80 ``=`` and ``MSG: pkg/Type`` — the layout rosbag2 writes and the MCAP
ros2msg profile specifies, which ``rosbags`` and ``mcap_ros2`` both parse. Files are found under
``share/<pkg>/msg/`` of each ``AMENT_PREFIX_PATH`` entry (the venv's wheels and ros_ws/install).
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from pathlib import Path

from eco_driver.bag import BagError

PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
              "int32", "uint32", "int64", "uint64", "string", "wstring"}


def normalize(type_name: str) -> str:
    """'std_msgs/Header' or 'std_msgs/msg/Header' → 'std_msgs/msg/Header'."""
    parts = type_name.split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    if len(parts) == 3:
        return type_name
    raise BagError(f"not a ROS message type name: {type_name!r}")


def _prefixes() -> list[Path]:
    return [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]


@lru_cache(maxsize=None)
def msg_file(type_name: str) -> Path:
    pkg, _, name = normalize(type_name).split("/")
    for prefix in _prefixes():
        f = prefix / "share" / pkg / "msg" / f"{name}.msg"
        if f.is_file():
            return f
    raise BagError(f"no definition for {type_name}: {pkg}/msg/{name}.msg is in no AMENT_PREFIX_PATH "
                   f"share folder (is env.sh sourced?)")


def _fields(text: str) -> list[tuple[str, str]]:
    """(type without array/bound suffix, name) of each field line; constants (NAME=value) skipped."""
    out = []
    for line in text.splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) < 2 or "=" in tokens[1] or (len(tokens) > 2 and tokens[2].startswith("=")):
            continue
        out.append((re.sub(r"(<=\d+)?(\[[^\]]*\])?$", "", tokens[0]), tokens[1]))
    return out


def _dependencies(type_name: str, text: str) -> list[str]:
    pkg = normalize(type_name).split("/")[0]
    deps = []
    for t, _ in _fields(text):
        if t in PRIMITIVES:
            continue
        if t == "Header":
            t = "std_msgs/Header"
        elif "/" not in t:
            t = f"{pkg}/{t}"
        deps.append(normalize(t))
    return deps


@lru_cache(maxsize=None)
def definition(type_name: str) -> str:
    """The full ros2msg schema text of ``type_name`` (its .msg, then each dependency once)."""
    root = normalize(type_name)
    text = msg_file(root).read_text()
    parts = [text.rstrip("\n")]
    seen = {root}
    queue = _dependencies(root, text)
    while queue:
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dep_text = msg_file(dep).read_text()
        pkg, _, name = dep.split("/")
        parts.append("=" * 80 + f"\nMSG: {pkg}/{name}\n" + dep_text.rstrip("\n"))
        queue.extend(_dependencies(dep, dep_text))
    return "\n".join(parts) + "\n"


@lru_cache(maxsize=None)
def field_list(type_name: str) -> tuple[tuple[str, str], ...]:
    """(type, name) of the top-level fields of ``type_name`` (constants left out)."""
    return tuple(_fields(msg_file(type_name).read_text()))


def stamp_layout(type_name: str) -> str:
    """How a message's sim time and step are found: 'header+step' (eco_msgs states: a Header,
    then ``uint64 step``), 'header' (a Header first), 'clock' (rosgraph_msgs/Clock) or 'none'."""
    t = normalize(type_name)
    if t == "rosgraph_msgs/msg/Clock":
        return "clock"
    try:
        fields = field_list(t)
    except BagError:
        return "none"
    if fields and fields[0][0] in ("std_msgs/Header", "Header"):
        if len(fields) > 1 and fields[1] == ("uint64", "step"):
            return "header+step"
        return "header"
    return "none"
