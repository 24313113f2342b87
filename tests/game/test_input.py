"""The page's other input paths in a real browser (headless Chromium, selenium): the mouse single
pedal and a gamepad through the Gamepad API, each checked at the sim.

The report's single pedal (figure 25): a bar brake | dead zone | throttle; pressing on it takes
the mouse as the pedal (pointer lock, as headless Chromium grants it: the lever moves by the
mouse's movement, 250 px from the middle to full) or, without pointer lock, dragging along it sets
the lever λ = 2·(x − left)/width − 1; the pedals are throttle (λ − d)/(1 − d) for λ > d, brake
(−λ − d)/(1 − d) for λ < −d, d = 0.1 (rounded to 4 decimals as the page sends them). The test
drags on the bar and waits until the sim's published *applied* pedals (/dashboard, as the page
receives them) are exactly those of the lever the page holds, and that lever is where the mouse
put it (within a pixel).

The gamepad: ``navigator.getGamepads`` is replaced in the page by a fake standard pad (axes,
buttons) and ``gamepadconnected`` is dispatched, as a browser does when a pad is plugged in. The
right trigger drives the throttle, the left the brake, the right bumper shifts up, the left stick
is a single pedal; each is checked at the sim (applied throttle, brake and gear).
"""

import pytest

from .conftest import GameServer, browser_or_skip, game_domain, wait

DEAD_ZONE = 0.1
LEVER_PX = 250          # the page's mouse pedal under pointer lock: pixels from the middle to full


def _pedals(lever: float) -> tuple[float, float]:
    r4 = lambda v: round(v * 1e4) / 1e4     # noqa: E731  (the page's round4)
    if lever > DEAD_ZONE:
        return r4((lever - DEAD_ZONE) / (1 - DEAD_ZONE)), 0.0
    if lever < -DEAD_ZONE:
        return 0.0, r4((-lever - DEAD_ZONE) / (1 - DEAD_ZONE))
    return 0.0, 0.0


@pytest.fixture
def game(tmp_path):
    browser_or_skip()
    server = GameServer(tmp_path, domain=game_domain(2))
    try:
        yield server
    finally:
        assert server.stop() == 0, server.log_text()


def _applied(browser, throttle, brake, gear=None, timeout_s=20.0):
    """Wait until the sim's published applied pedals are (throttle, brake) [and gear]: the state."""
    def ok():
        s = browser.execute_script("return window.eco.state")
        if s and abs(s["throttle"] - throttle) < 1e-12 and abs(s["brake"] - brake) < 1e-12 and \
                (gear is None or s["gear"] == gear):
            return s
        return None
    try:
        return wait(ok, timeout_s, f"the sim to apply throttle {throttle}, brake {brake}, gear {gear}")
    except AssertionError:
        s = browser.execute_script("return [window.eco.state, window.eco.input]")
        raise AssertionError(f"not applied: throttle {throttle}, brake {brake}, gear {gear}; "
                             f"last state and page input: {s}")


def test_mouse_pedal_and_gamepad_drive_the_sim(browser, game):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    browser.get(game.urls[0])
    wait(lambda: browser.execute_script("return window.eco && window.eco.hello !== null"), 20, "the hello")
    browser.find_element(By.CSS_SELECTOR, "#levels button[data-level=flat]").click()
    ActionChains(browser).send_keys("\ue007").perform()                      # Enter: start
    wait(lambda: browser.execute_script("return window.eco.phase") == "driving", 60, "the drive to start")

    # -- the mouse single pedal: press on the bar, drag to the throttle side, then to the brake side
    pedal = browser.find_element(By.ID, "pedal")
    rect = browser.execute_script("arguments[0].scrollIntoView({block: 'center'}); "
                                  "const r = arguments[0].getBoundingClientRect(); "
                                  "return {left: r.left, top: r.top, width: r.width, height: r.height};", pedal)
    assert rect["width"] > 100, rect
    w = rect["width"]
    chain = ActionChains(browser)
    chain.move_to_element_with_offset(pedal, 0, 0).click_and_hold().perform()   # the centre: dead zone
    _applied(browser, 0.0, 0.0)
    locked = browser.execute_script("return document.pointerLockElement === arguments[0]", pedal)
    x_px, lever_was = 0, browser.execute_script("return window.eco.input.lever")
    assert lever_was == 0.0
    for fraction in (0.3, -0.35, 0.2):                     # λ ≈ 0.6 (throttle), −0.7 (brake), 0.4
        ActionChains(browser).move_to_element_with_offset(pedal, int(fraction * w), 0).perform()
        lever = browser.execute_script("return window.eco.input.lever")
        assert browser.execute_script("return window.eco.inputSource") == "mouse pedal"
        if locked:      # the mouse is the pedal: the lever moves by the mouse's movement
            expected = max(-1.0, min(1.0, lever_was + (int(fraction * w) - x_px) / LEVER_PX))
        else:           # the lever is where the pointer is on the bar
            expected = 2 * int(fraction * w) / w
        assert abs(lever - expected) <= 2.5 / min(w, LEVER_PX), (lever, expected, locked)
        x_px, lever_was = int(fraction * w), lever   # where the pointer is
        throttle, brake = _pedals(lever)
        assert (throttle > 0.2) if fraction > 0 else (brake > 0.5)
        _applied(browser, throttle, brake)
    ActionChains(browser).release().perform()

    # -- a gamepad: a fake standard pad behind navigator.getGamepads, announced by gamepadconnected
    browser.execute_script("""
        const buttons = Array.from({length: 17}, () => ({pressed: false, touched: false, value: 0}));
        window.fakePad = {id: "Eco test pad (STANDARD GAMEPAD)", index: 0, connected: true, mapping: "standard",
                          timestamp: performance.now(), axes: [0, 0, 0, 0], buttons: buttons};
        navigator.getGamepads = () => [window.fakePad, null, null, null];
        const ev = new Event("gamepadconnected");
        Object.defineProperty(ev, "gamepad", {value: window.fakePad});
        window.dispatchEvent(ev);""")
    assert browser.execute_script("return window.eco.gamepad") == "Eco test pad (STANDARD GAMEPAD)"
    pad = lambda js: browser.execute_script("const p = window.fakePad; " + js + "; p.timestamp = performance.now();")  # noqa: E731
    pad("p.buttons[7].value = 0.6; p.buttons[7].pressed = true")             # right trigger: throttle
    s = _applied(browser, 0.6, 0.0)
    assert browser.execute_script("return window.eco.inputSource") == "gamepad"
    gear = s["gear"]
    assert gear >= 1
    pad("p.buttons[5].pressed = true; p.buttons[5].value = 1")               # right bumper: shift up
    wait(lambda: browser.execute_script("return window.eco.input.gear") == gear + 1, 5, "the shift")
    pad("p.buttons[5].pressed = false; p.buttons[5].value = 0")
    _applied(browser, 0.6, 0.0, gear + 1)
    pad("p.buttons[7].value = 0; p.buttons[7].pressed = false; p.buttons[6].value = 0.8; p.buttons[6].pressed = true")
    _applied(browser, 0.0, 0.8, gear + 1)                                    # left trigger: brake
    pad("p.buttons[6].value = 0; p.buttons[6].pressed = false; p.axes[1] = -0.75")
    _applied(browser, *_pedals(0.75))                                        # stick forward: single pedal
    pad("p.axes[1] = 0.5")
    _applied(browser, *_pedals(-0.5))                                        # stick back: brake

    ActionChains(browser).send_keys("\ue00c").perform()                       # Esc: abandon
    assert wait(lambda: browser.execute_script("return window.eco.results"), 60, "the abandon")["abandoned"]
