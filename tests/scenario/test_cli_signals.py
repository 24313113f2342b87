"""Ctrl-C (SIGINT) and SIGTERM end the headless programs cleanly: exit 0, one line saying so, no
traceback, nothing half-written."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests import stopping
from tests.driver.rosproc import ROOT, env

TCK = os.sysconf("SC_CLK_TCK")


def _cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TCK


#: (module and arguments, what it says when stopped, CPU seconds after which it is at work: its
#: imports take about 0.1 s; the whole work 14 s and 2.8 s here)
PROGRAMS = {
    "eco-sim run": (["eco_sim.cli", "run", "config/scenarios/pull_away_flat.yaml", "--quiet",
                     "--set", "duration_s=3000"], "eco-sim run: interrupted", 2.0),
    "eco-game par": (["eco_driver.game.par", "--check"], "eco-game par: interrupted; nothing written", 1.0),
}


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="Linux /proc needed")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("program", list(PROGRAMS))
def test_a_signal_ends_a_headless_program_cleanly(program, sig):
    args, said, at_work_cpu_s = PROGRAMS[program]
    proc = subprocess.Popen([sys.executable, "-m", *args], cwd=ROOT, env=env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while _cpu_s(proc.pid) < at_work_cpu_s:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the program did not get going within 60 s"
            time.sleep(0.05)
        _, _, err = stopping.stop(proc, sig, timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err[-3000:]
    assert said in err, err[-3000:]
    assert "Traceback" not in err, err[-3000:]
