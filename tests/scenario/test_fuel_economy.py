"""Fuel economy conversions (L/100 km, US mpg, eq 25)."""

import math

import pytest

from eco_sim.fuel_economy import (instantaneous_l_per_100km, instantaneous_mpg_us, l_per_100km,
                                  mpg_us, mpg_us_from_l_per_100km)


def test_ten_litres_over_100_km():
    assert l_per_100km(10.0, 100_000.0) == pytest.approx(10.0, rel=1e-15)
    # 100 km = 62.1371 mi, 10 L = 2.64172 US gal: 23.5215 mpg
    assert mpg_us(10.0, 100_000.0) == pytest.approx(23.5215, rel=1e-5)
    assert mpg_us_from_l_per_100km(10.0) == pytest.approx(mpg_us(10.0, 100_000.0), rel=1e-14)


def test_edges_no_distance_or_no_fuel():
    assert l_per_100km(1.0, 0.0) == math.inf and math.isnan(l_per_100km(0.0, 0.0))
    assert mpg_us(0.0, 5.0) == math.inf and math.isnan(mpg_us(0.0, 0.0))
    assert mpg_us_from_l_per_100km(0.0) == math.inf
    assert math.isnan(mpg_us_from_l_per_100km(math.nan))


def test_instantaneous_is_eq_25():
    """η = ẋ ρ_f / ḟ: 20 m/s on 1.5 g/s of petrol (0.7489 kg/L) is 9.985 km/L = 10.015 L/100 km."""
    eta_m_per_l = 20.0 * 0.7489 / 1.5e-3
    assert instantaneous_l_per_100km(20.0, 1.5e-3, 0.7489) == pytest.approx(1e5 / eta_m_per_l)
    assert instantaneous_mpg_us(-20.0, 1.5e-3, 0.7489) == pytest.approx(
        eta_m_per_l / 1609.344 * 3.785411784)
