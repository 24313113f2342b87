"""scripts/setup.sh checks its prerequisites and says exactly what to install.

Runs the real script on a folder that was never set up, with a PATH from which one tool has
been removed; the check fails before anything is created.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def _path_without(tmp_path: Path, removed: set) -> str:
    """A PATH of one folder with links to every command on the current PATH but ``removed``."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for folder in os.environ["PATH"].split(os.pathsep):
        if not os.path.isdir(folder):
            continue
        for name in os.listdir(folder):
            target = os.path.join(folder, name)
            link = bin_dir / name
            if name in removed or link.exists() or not os.access(target, os.X_OK):
                continue
            link.symlink_to(target)
    return str(bin_dir)


@pytest.fixture
def bare_checkout(repo_root, tmp_path):
    work = tmp_path / "checkout"
    shutil.copytree(repo_root / "scripts", work / "scripts")
    shutil.copytree(repo_root / "requirements", work / "requirements")
    (work / "ros_ws" / "src").mkdir(parents=True)
    return work


@pytest.mark.parametrize("removed, package", [("cmake", "cmake"), ("c++", "g++")])
def test_missing_tool_is_named_with_its_apt_package(bare_checkout, tmp_path, removed, package):
    env = dict(os.environ, PATH=_path_without(tmp_path, {removed}),
               ECO_SIM_PYTHON=os.path.realpath(sys._base_executable))
    proc = subprocess.run(["bash", str(bare_checkout / "scripts" / "setup.sh")], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "missing prerequisites" in proc.stderr
    assert f"({removed})" in proc.stderr
    assert f"sudo apt-get install -y {package}\n" in proc.stderr
    assert not (bare_checkout / ".venv").exists()


def test_unusable_python_is_refused(bare_checkout):
    env = dict(os.environ, ECO_SIM_PYTHON="/bin/false")
    proc = subprocess.run(["bash", str(bare_checkout / "scripts" / "setup.sh")], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1
    assert "ECO_SIM_PYTHON=/bin/false is not a working Python 3.12 or 3.11" in proc.stderr
    assert not (bare_checkout / ".venv").exists()
