"""The game in a real browser: Debian's headless Chromium, driven by selenium, plays the flat level.

eco-game runs for real (its node in the test domain, a sim and a recorder per drive); the page is
driven by key presses only (w held, e to shift up), as a player would. The test checks that

* the dashboard shows what the sim published: speed, gear and fuel read off the page match the
  recorded /dashboard message of the step the page showed, or the one before or after it;
* the page got every publication (50 per sim second: ≥ 20 updates per sim second);
* running the red light at 250 m (red for the first 30 s) is penalised;
* the results screen appears with the verdict, the leaderboard entry too — with the player's name
  shown as text, not markup — and the bag verifies again here (`eco-bag verify`);
* the sim ended the drive by itself at the finish: the bag's last state is the finish, and holds
  every state the page showed;
* the next attempt shows both ghosts, each re-simulated from a bag: the player's best run and the
  eco reference driver's drive, which the game recorded meanwhile.

Chromium absent: skipped with the reason, except under CI=true, where it is a failure (.ci/run
installs it).
"""

import json
import os
import shutil
import subprocess
import sys
import time

import pytest

from .conftest import ROOT, GameServer, browser_or_skip, game_domain, wait

NAME = "<b>Ann</b> & co"


@pytest.fixture
def game(tmp_path):
    browser_or_skip()
    # Twice real time: the drive takes half the wall time; every check is on the sim clock.
    server = GameServer(tmp_path, "--realtime", "2", domain=game_domain())
    try:
        yield server
    finally:
        assert server.stop() == 0, server.log_text()


def test_play_the_flat_level_in_chromium(browser, game, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    browser.get(game.urls[0])
    wait(lambda: browser.execute_script("return window.eco && window.eco.hello !== null"), 20, "the hello")
    name = browser.find_element(By.ID, "name")
    name.clear()
    name.send_keys(NAME)
    browser.find_element(By.CSS_SELECTOR, "#levels button[data-level=flat]").click()
    assert "light at 250 m" in browser.find_element(By.ID, "lesson-text").text
    ActionChains(browser).send_keys("\ue007").perform()                      # Enter: start
    wait(lambda: browser.execute_script("return window.eco.phase") == "driving", 60, "the drive to start")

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

    results = wait(lambda: browser.execute_script("return window.eco.results"), 120, "the results")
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
    # (read in one script: the menu is rebuilt on every hello, which may come at any moment)
    wait(lambda: browser.find_elements(By.CSS_SELECTOR, "#leaderboard tr.lb-entry"), 10, "the entry")
    page = browser.execute_script(
        "return {row: document.querySelector('#leaderboard tr.lb-entry').textContent, "
        "html: document.querySelectorAll('#leaderboard b').length, "
        "road1: !document.querySelector('#levels button[data-level=road1]').disabled}")
    assert NAME in page["row"]
    assert page["html"] == 0, "a name was put in as HTML"
    board = json.loads((game.data / "leaderboard.json").read_text())
    assert board["levels"]["flat"][0]["name"] == NAME
    assert page["road1"] == results["beats_par"]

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
    # The sim ended the drive by itself at the finish: nothing the page showed is missing from the
    # bag, whose last state is the first publication at or past the finish line, the sim's last.
    assert all(s["step"] in published for s in shown), [s["step"] for s in shown if s["step"] not in published]
    assert len(shown) > 20
    c = read_bag(drive / "bag", {"/vehicle/state"})
    positions = [decode(t, d).position_m for t, _, _, d in c.by_topic("/vehicle/state")]
    assert positions[-1] >= 500.0 > positions[-2], positions[-3:]          # flat: finish at 500 m
    assert json.loads((drive / "sim.json").read_text())["step"] == steps[-1]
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

    # The next attempt shows the ghosts, both re-simulated from bags: the player's best run (this
    # one) and the eco reference driver's, which the first attempt had recorded meanwhile.
    reference = game.data / "reference" / "flat"
    wait(lambda: (reference / "reference.json").exists(), 180, "the reference drive's bag")

    def open_flat():        # the menu is rebuilt on every hello: find the button afresh
        from selenium.common.exceptions import StaleElementReferenceException
        try:
            browser.find_element(By.CSS_SELECTOR, "#levels button[data-level=flat]").click()
        except StaleElementReferenceException:
            return False
        return browser.execute_script("return window.eco.phase") == "lesson"
    wait(open_flat, 10, "the flat level's lesson")
    ActionChains(browser).send_keys("\ue007").perform()
    ghosts = wait(lambda: browser.execute_script(
        "return window.eco.ghosts && window.eco.ghosts.reference && window.eco.ghosts"), 60, "the ghosts")
    assert ghosts["best"] == json.loads((drive / "ghost.json").read_text())
    assert ghosts["best"][-1][1] >= 500.0 and ghosts["best"][-1][0] == round(results["time_s"], 3), ghosts["best"][-1]
    meta = json.loads((reference / "reference.json").read_text())
    assert meta["verdict"].startswith("identical") and meta["bag_fuel_l"] == results["par_fuel_l"], meta
    assert ghosts["reference"] == json.loads((reference / "ghost.json").read_text())
    assert ghosts["reference"][-1][1] >= 500.0
    wait(lambda: browser.execute_script("return window.eco.phase") == "driving", 60, "the second drive")
    ActionChains(browser).send_keys("\ue00c").perform()                  # Esc: abandon
    assert wait(lambda: browser.execute_script("return window.eco.results"), 60, "the abandon")["abandoned"]
