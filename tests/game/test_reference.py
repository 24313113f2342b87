"""The eco reference driver's drive, recorded through the ROS sim, and its ghost re-simulated from the bag.

``eco-game par --bags flat`` drives the flat level with the reference driver as a ROS node against
the lockstep sim, records it with eco-record, and re-simulates the bag (eco-bag verify's
re-simulation) for the ghost. The test checks that the bag verifies, that its fuel at the finish is
the par of the headless drive to the last printed digit, that the re-simulated ghost is the headless
drive's positions every 0.5 s, point for point, and that the sim ended the drive by itself at the
finish line (``sim --stop-at-position``): the bag's last state is the first one at or past it, the
sim's summary is of that step, and the recorder saw the sim gone when it was stopped. A second run
finds the cached drive fresh and records nothing.
"""

import json
import os
import subprocess
import sys

from .conftest import LEVELS, ROOT, game_domain


def test_reference_drive_is_recorded_verified_and_its_ghost_is_the_par_drive(tmp_path):
    from eco_driver.bag.reader import config_of, decoder, read_bag
    from eco_driver.game.levels import load_levels, load_pars
    from eco_driver.game.reference import drive_reference

    env = dict(os.environ, ROS_DOMAIN_ID=str(game_domain(3)))
    cmd = [sys.executable, "-m", "eco_driver.game.server", "par", "--bags", "flat", "--data", str(tmp_path)]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    folder = tmp_path / "reference" / "flat"
    meta = json.loads((folder / "reference.json").read_text())
    par = load_pars()["flat"]
    assert meta["verdict"].startswith("identical"), meta
    assert meta["bag_fuel_l"] == par["fuel_l"], (meta, par)

    level = {lv.name: lv for lv in load_levels(LEVELS)}["flat"]
    headless = drive_reference(level)
    ghost = json.loads((folder / "ghost.json").read_text())
    assert ghost[:-1] == [list(p) for p in headless.ghost], "the re-simulated ghost is not the par drive"
    assert ghost[-1][0] == round(headless.result["time_s"], 3) and ghost[-1][1] >= level.finish_m

    c = read_bag(folder / "bag")
    decode = decoder(c)
    states = [decode(t, d) for t, _, _, d in c.by_topic("/vehicle/state")]
    assert states[-1].position_m >= level.finish_m > states[-2].position_m
    summary = json.loads((folder / "sim.json").read_text())
    assert summary["step"] == int(states[-1].step)
    cfg, _ = config_of(c)
    assert cfg["executor"]["stop_at_position_m"] == level.finish_m
    end = c.mcap_metadata.get("eco_record.end") or {}
    assert end.get("sim_publishing_at_stop") == "False", end

    again = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and "fresh" in again.stdout, again.stdout + again.stderr
