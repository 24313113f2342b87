"""The eco-driving lessons on the realistic preset: sign and magnitude against published ranges.

Each test runs one lesson of eco_sim.validation.lessons (short drives at the default step) and
asserts the direction of the effect and that its size lies inside the range its source publishes.
"""

import math

import pytest

from eco_sim.validation import lessons as L

PRESET = "hatchback"


@pytest.fixture(scope="module")
def run():
    cache = {}

    def get(key):
        if key not in cache:
            cache[key] = dict(L.LESSONS)[key](PRESET)
        return cache[key]
    return get


def test_aggressive_town_driving_costs_10_to_40_percent_more(run):
    """Aggressive driving (rapid acceleration and braking) "can lower gas mileage by roughly 10 % to
    40 % in stop-and-go traffic" (US DOE / EPA, fueleconomy.gov "Driving More Efficiently", after
    Thomas et al., ORNL, SAE Int. J. Fuels Lubr. 10(3), 2017). Same distance and time per block."""
    les = run("town")
    smooth, aggressive = les.drives
    assert aggressive.distance_m == pytest.approx(smooth.distance_m, rel=0.02)
    assert 10.0 <= les.change_percent(1) <= 40.0


def test_late_upshifts_cost_more_than_early_ones(run):
    """Eco-driving advice: change up between 2000 and 2500 rev/min; the difference in fuel
    consumption due to engine speed "can be up to 20-25 %" (UDRIVE naturalistic driving study,
    results.udrive.eu, 2018). Same acceleration and cruise."""
    les = run("shifts")
    assert 3.0 <= les.change_percent(1) <= 25.0


def test_coasting_in_gear_uses_no_fuel_neutral_burns_idle_fuel(run):
    """Deceleration fuel cut-off: coasting in gear with the pedal released uses no fuel; in neutral
    the engine idles and burns fuel (fueleconomy.gov; ECU behaviour of fuel-injected engines). The
    idle fuel in neutral is the preset's idle rate, 0.5-1.0 L/h."""
    les = run("coasting")
    in_gear, neutral = les.drives
    assert in_gear.extra["cut_s"] >= 0.9 * L.COAST_S
    assert in_gear.extra["fuel_rate_when_cut_kg_s"] == 0.0
    assert in_gear.fuel_l < 1e-6            # one 5 ms step of idle air before the unit cuts
    idle_l_h = neutral.fuel_l / L.COAST_S * 3600.0
    assert 0.5 <= idle_l_h <= 1.0


def test_120_kmh_costs_more_per_km_than_90(run):
    """"At 120 km/h, a vehicle uses about 20 % more fuel than at 100 km/h" (Natural Resources
    Canada, fuel-efficient driving techniques); "every 10 km/h above 90 km/h burns about 10 % more
    fuel" (Alberta Transportation): 90 -> 120 km/h about +30 %. Asserted: +20 % to +50 %."""
    les = run("speed")
    print(f"90 km/h {les.drives[0].l_per_100km:.2f}, 120 km/h {les.drives[1].l_per_100km:.2f} L/100 km")
    assert 20.0 <= les.change_percent(1) <= 50.0


def test_stop_start_saves_most_of_a_minute_of_idling(run):
    """Idling "for more than 10 seconds uses more fuel than restarting the engine" (Natural
    Resources Canada): over 60 s stopped, stop-start must save more than the 50 s of idling beyond
    that break-even, i.e. well over half of the idle fuel."""
    les = run("idling")
    idle, ss = les.drives
    assert ss.fuel_l < idle.fuel_l
    assert -100.0 < les.change_percent(1) <= -60.0


def test_roof_box_and_soft_tyres_cost_fuel_on_the_highway(run):
    """A large roof-top cargo box "can reduce fuel economy by around 6 %-17 % on the highway"
    (fueleconomy.gov, after Chen & Meier, Energy Policy 2016); tyres 25 % under-inflated cost
    2-3 % (Oak Ridge National Laboratory, as reported by fueleconomy.gov's 0.2 % per psi of the
    four tyres). Asserted: roof box +6 % to +17 %, tyres +0.5 % to +5 %."""
    les = run("setup")
    assert 6.0 <= les.change_percent(1) <= 17.0
    assert 0.5 <= les.change_percent(2) <= 5.0


def test_anticipating_a_red_light_saves_fuel(run):
    """"Anticipate traffic ... coast to decelerate" (Natural Resources Canada); avoiding hard stops
    and quick starts saves "up to 39 %" (NRCan, via its fuel-efficient driving tips). Both variants
    cover the same 800 m and pass the light when it turns green; asserted: anticipating saves 5 %
    to 39 %."""
    les = run("red_light")
    early, late = les.drives
    assert early.distance_m == pytest.approx(late.distance_m, rel=0.02)
    assert 5.0 <= -les.change_percent(0, base=1) <= 39.0


def test_lessons_command_writes_table_and_one_figure_per_lesson(tmp_path):
    done = L.run_all(tmp_path, PRESET, only=("coasting", "idling"))
    assert [d.key for d in done] == ["coasting", "idling"]
    text = (tmp_path / "lessons.md").read_text()
    assert "| lesson | variant |" in text and "stop-start" in text
    for key in ("coasting", "idling"):
        png = tmp_path / f"{key}.png"
        assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert all(math.isfinite(d.fuel_ml) for les in done for d in les.drives)
