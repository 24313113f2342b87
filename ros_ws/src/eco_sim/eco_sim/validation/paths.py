"""Where the validation scenario files are: ``config/scenarios/validation/`` of the repository.

Found from, in order: the ``ECO_SIM_CONFIG_DIR`` environment variable (the repository's
``config/`` folder), the current directory and its parents, then this source tree's parents.
"""

from __future__ import annotations

import os
from pathlib import Path

VALIDATION_SUBDIR = Path("scenarios") / "validation"


def config_dir() -> Path:
    """The repository's ``config/`` folder that holds ``scenarios/validation/``."""
    env = os.environ.get("ECO_SIM_CONFIG_DIR")
    if env:
        path = Path(env)
        if not (path / VALIDATION_SUBDIR).is_dir():
            raise FileNotFoundError(f"ECO_SIM_CONFIG_DIR={env}: no {VALIDATION_SUBDIR} folder in it")
        return path
    for start in (Path.cwd(), Path(__file__).resolve().parent):
        for d in (start, *start.parents):
            if (d / "config" / VALIDATION_SUBDIR).is_dir():
                return d / "config"
    raise FileNotFoundError(f"no config/{VALIDATION_SUBDIR} above {Path.cwd()}; "
                            "run from the repository or set ECO_SIM_CONFIG_DIR")


def validation_file(name: str) -> Path:
    """Path of ``config/scenarios/validation/<name>``."""
    return config_dir() / VALIDATION_SUBDIR / name
