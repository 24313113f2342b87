"""The game in a real browser: Debian's headless Chromium, driven by selenium, plays the flat level.

eco-game runs for real (its node in the test domain, a sim and a recorder per drive); the page is
driven by key presses only (w held, e to shift up), as a player would. The test checks that

* the dashboard shows what the sim published: speed, gear and fuel read off the page match the
  recorded /dashboard message of the step the page showed, or the one before or after it;
* the page got every publication (50 per sim second: ≥ 20 updates per sim second);
* running the red light at 250 m (red for the first 30 s) is penalised;
* the results screen appears with the verdict, the leaderboard entry too — with the player's name
  shown as text, not markup — and the bag verifies again here (`eco-bag verify`).

Chromium absent: skipped with the reason, except under CI=true, where it is a failure (.ci/run
installs it).
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import pytest

from .conftest import ROOT, GameServer, game_domain

CHROMIUM = shutil.which("chromium")
CHROMEDRIVER = shutil.which("chromedriver")
NAME = "<b>Ann</b> & co"


def _browser_or_skip():
    if CHROMIUM and CHROMEDRIVER:
        return
    why = "Debian's chromium and chromium-driver are not installed (apt-get install chromium chromium-driver)"
    if os.environ.get("CI") == "true":
        pytest.fail(why + ": CI must install them (.ci/run)")
    pytest.skip(why)


@pytest.fixture
def browser(tmp_path):
    _browser_or_skip()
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


@pytest.fixture
def game(tmp_path):
    _browser_or_skip()
    # Twice real time: the drive takes half the wall time; every check is on the sim clock.
    server = GameServer(tmp_path, "--realtime", "2", domain=game_domain())
    try:
        yield server
    finally:
        assert server.stop() == 0, server.log_text()


def _wait(fn, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        v = fn()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


def test_play_the_flat_level_in_chromium(browser, game, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    browser.get(game.urls[0])
    _wait(lambda: browser.execute_script("return window.eco && window.eco.hello !== null"), 20, "the hello")
    name = browser.find_element(By.ID, "name")
    name.clear()
    name.send_keys(NAME)
    browser.find_element(By.CSS_SELECTOR, "#levels button[data-level=flat]").click()
    assert "light at 250 m" in browser.find_element(By.ID, "lesson-text").text
    ActionChains(browser).send_keys("\ue007").perform()                      # Enter: start
    _wait(lambda: browser.execute_script("return window.eco.phase") == "driving", 60, "the drive to start")

    ActionChains(browser).key_down("w").perform()                             # hold the throttle

    shown = []
    last_shift = 0.0
    while True:
        s = browser.execute_script(
            "const s = window.eco.state; return s && {step: s.step, rpm: s.rpm, gear: s.gear, x: s.position_m, "
            "t: s.t_s, phase: window.eco.phase, speed: document.getElementById('d-speed').textContent, "
            "gear_text: document.getElementById('d-gear').textContent, "
            "fuel: document.getElementById('d-fuel').textContent}")
        if s is None or s["phase"] != "driving":
            break
        if s["rpm"] and s["rpm"] > 2600 and 1 <= s["gear"] < 5 and s["t"] - last_shift > 1.5:
            ActionChains(browser).send_keys("e").perform()                    # shift up
            last_shift = s["t"]
        if len(shown) < 400 and s["t"] > 1.0:
            shown.append(s)
        if s["x"] and s["x"] > 150 and not (tmp_path / "driving.png").exists():
            browser.save_screenshot(str(tmp_path / "driving.png"))         # the light and the ghost in view
        time.sleep(0.05)
    ActionChains(browser).key_up("w").perform()
    if os.environ.get("ECO_GAME_SCREENSHOT"):
        shutil.copy(tmp_path / "driving.png", os.environ["ECO_GAME_SCREENSHOT"])

    results = _wait(lambda: browser.execute_script("return window.eco.results"), 120, "the results")
    assert not browser.find_element(By.ID, "results").get_attribute("class").count("hidden")
    assert results["finished"] and results["verdict"].startswith("identical"), results
    assert results["admitted"], results
    assert results["red_lights"] and results["penalties"]["red_lights"] == 250, results   # ran the red light
    assert results["score"] >= 0 and 1 <= results["stars"] <= 3
    assert "eco-bag verify: identical" in browser.find_element(By.ID, "r-verdict").text
    stats = browser.execute_script("return window.eco.stats")
    assert stats["states"] >= 20 * results["time_s"], stats                  # >= 20 updates per sim second

    # The leaderboard entry, on the page (name as text) and in the file.
    browser.find_element(By.ID, "r-menu").click()
    row = _wait(lambda: browser.find_elements(By.CSS_SELECTOR, "#leaderboard tr.lb-entry"), 10, "the entry")[0]
    assert NAME in row.text
    assert not browser.find_elements(By.CSS_SELECTOR, "#leaderboard b"), "a name was put in as HTML"
    board = json.loads((game.data / "leaderboard.json").read_text())
    assert board["levels"]["flat"][0]["name"] == NAME
    next_button = browser.find_element(By.CSS_SELECTOR, "#levels button[data-level=road1]")
    assert next_button.is_enabled() == results["beats_par"]

    # The dashboard showed what the sim published: each sample against the bag's /dashboard.
    drive = game.data / "drives" / results["drive"]
    from eco_driver.bag.reader import decoder, read_bag
    c = read_bag(drive / "bag", {"/dashboard"})
    decode = decoder(c)
    published = {}
    for topic, _, step, data in c.by_topic("/dashboard"):
        m = decode(topic, data)
        published[int(m.step)] = m
    steps = sorted(published)
    # The sim's very last publication (at the stop after the finish) may miss the bag; the page may
    # have shown it: only that one sample may be after the recorded ones.
    after = [s for s in shown if s["step"] > steps[-1]]
    every = steps[1] - steps[0]                 # the publication period in steps (0.02 s of sim time)
    assert len(after) <= 1 and all(s["step"] == steps[-1] + every for s in after), (after, steps[-1])
    shown = [s for s in shown if s["step"] <= steps[-1]]
    assert len(shown) > 20
    for s in shown:
        i = steps.index(s["step"])
        near = [published[k] for k in steps[max(0, i - 1):i + 2]]        # within one update
        assert any(f"{m.speed_km_h:.1f}" == s["speed"] and (("N" if m.gear == 0 else str(m.gear)) == s["gear_text"])
                   and f"{m.fuel_used_l:.3f}" == s["fuel"] for m in near), (json.dumps(s), [(m.step, m.speed_km_h, m.gear, m.fuel_used_l) for m in near])
    assert max(s["gear"] for s in shown) >= 3

    # The bag verifies here too.
    proc = subprocess.run([sys.executable, "-m", "eco_driver.bag.cli", "verify", str(drive / "bag")],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.startswith("identical"), proc.stdout + proc.stderr
