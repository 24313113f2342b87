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
from pathlib import Path

import yaml

# One implementation of what a run configuration records, shared with the sim's /eco_sim/config.
from eco_sim.executor.run_config import (  # noqa: F401  (re-exported for the recorder)
    SIM_CONFIG_TOPIC,
    git_revision,
    package_versions,
    scenario_files,
)

CONFIG_TOPIC = "/eco_record/config"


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
