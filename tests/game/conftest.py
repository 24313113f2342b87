"""Shared helpers of the game tests: start eco-game on a free port and wait for its URL; Debian's
headless Chromium driven by selenium (absent: skipped with the reason, except under CI=true, where
it is a failure: .ci/run installs it)."""

import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LEVELS = ROOT / "config" / "levels"


def game_domain(offset: int = 0) -> int:
    return int(os.environ["ECO_SIM_TEST_DOMAIN_ID"]) + offset


class GameServer:
    def __init__(self, tmp_path: Path, *args, domain: int, players: int = 1):
        self.log = open(tmp_path / "eco-game.log", "w+")
        self.data = tmp_path / "data"
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "eco_driver.game.server", "--port", "0", "--data", str(self.data),
             "--domain-base", str(domain), "--players", str(players), *args],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=self.log, text=True)
        self.urls = []
        deadline = time.monotonic() + 60
        while len(self.urls) < players and time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            m = re.search(r"player \d+ \(DDS domain \d+\): (http://\S+)", line)
            if m:
                self.urls.append(m.group(1))
        if len(self.urls) < players:
            self.stop()
            raise RuntimeError("eco-game did not print its URLs: " + self.log_text())
        self.base = self.urls[0].split("?")[0].rstrip("/")

    def log_text(self) -> str:
        self.log.flush()
        return (Path(self.log.name).read_text())[-3000:]

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")


def browser_or_skip():
    if CHROMIUM and CHROMEDRIVER:
        return
    why = "Debian's chromium and chromium-driver are not installed (apt-get install chromium chromium-driver)"
    if os.environ.get("CI") == "true":
        pytest.fail(why + ": CI must install them (.ci/run)")
    pytest.skip(why)


@pytest.fixture
def browser(tmp_path):
    browser_or_skip()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--window-size=1280,1000",
                 "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
                 f"--user-data-dir={tempfile.mkdtemp(dir=tmp_path)}"):
        opts.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(30)
    try:
        yield driver
    finally:
        driver.quit()


def wait(fn, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        v = fn()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
