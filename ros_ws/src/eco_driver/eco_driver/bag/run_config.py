"""The configuration of a run, as recorded in a bag: what re-simulating it needs, and a hash.

``run_config(scenario=..., driver=...)`` collects

* ``scenario``: its repository-relative path and the text of it and of every file it references
  (vehicle, road, engine, gear set: YAML/JSON values naming an existing file, followed
  recursively), so ``eco-bag verify`` can rebuild the exact same model from the bag alone;
* ``step_ns``, ``driver`` (free text: which driver node and its settings), ``recorder`` settings;
* ``package_versions`` (eco_sim, eco_driver, rclpy, mcap, rosbags, numpy, PyYAML) and the git
  revision of the repository (with a ``dirty`` flag);

as YAML text, plus ``sha256`` of that text. The simulator may publish its own configuration on
``/eco_sim/config`` (std_msgs/String, YAML, transient local); the recorder records that topic too.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from importlib import metadata as importlib_metadata
from pathlib import Path

import yaml

CONFIG_TOPIC = "/eco_record/config"
SIM_CONFIG_TOPIC = "/eco_sim/config"
_PACKAGES = ("eco-sim", "eco-driver", "ros-rclpy", "mcap", "rosbags", "numpy", "PyYAML")


def package_versions() -> dict:
    out = {}
    for name in _PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_revision(root: Path) -> dict:
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                             timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=5).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        return {"revision": None, "dirty": None}
    return {"revision": rev or None, "dirty": dirty if rev else None}


def _referenced_files(path: Path, found: dict[Path, str]) -> None:
    if path in found:
        return
    text = path.read_text()
    found[path] = text
    try:
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (ValueError, yaml.YAMLError):
        return
    stack = [data]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
        elif isinstance(item, str) and item.endswith((".yaml", ".yml", ".json")):
            ref = (path.parent / item).resolve()
            if ref.is_file():
                _referenced_files(ref, found)


def scenario_files(scenario: Path, root: Path) -> dict[str, str]:
    """{path relative to ``root``: text} of ``scenario`` and every file it references."""
    found: dict[Path, str] = {}
    _referenced_files(Path(scenario).resolve(), found)
    out = {}
    for p, text in found.items():
        try:
            rel = p.relative_to(root.resolve())
        except ValueError:
            rel = Path("external") / p.name
        out[rel.as_posix()] = text
    return out


def run_config(root: Path, scenario: Path | None = None, driver: str = "", step_ns: int | None = None,
               recorder: dict | None = None, overrides: list[str] | None = None) -> dict:
    cfg: dict = {"format": "eco_sim run config 1"}
    if scenario is not None:
        files = scenario_files(scenario, root)
        cfg["scenario"] = {"path": next(iter(files)), "overrides": list(overrides or []), "files": files}
    cfg["step_ns"] = step_ns
    cfg["driver"] = driver
    cfg["recorder"] = recorder or {}
    cfg["package_versions"] = package_versions()
    cfg["git"] = git_revision(root)
    return cfg


def dump(cfg: dict) -> tuple[str, str]:
    """(YAML text, sha256 hex of it)."""
    text = yaml.safe_dump(cfg, sort_keys=True, allow_unicode=True, width=100)
    return text, hashlib.sha256(text.encode()).hexdigest()


def materialize(cfg: dict, into: Path) -> Path:
    """Write the recorded scenario files under ``into`` (same relative layout); the scenario's path."""
    files = cfg["scenario"]["files"]
    for rel, text in files.items():
        target = into / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
    return into / cfg["scenario"]["path"]
