"""Fuel economy figures a driver reads: litres per 100 km and US miles per gallon.

Instantaneous efficiency is the report's eq 25, η = ẋ ρ_f / ḟ (distance per volume of fuel), here
with the real fuel density; the averages divide the distance driven by the fuel used.
"""

from __future__ import annotations

import math

METRES_PER_MILE = 1609.344
LITRES_PER_US_GALLON = 3.785411784
MPG_US_TIMES_L_PER_100KM = 100_000.0 / METRES_PER_MILE * LITRES_PER_US_GALLON
"""US mpg = this / (L/100 km), about 235.2."""


def l_per_100km(fuel_l: float, distance_m: float) -> float:
    """Fuel used per 100 km; ``inf`` when fuel was used without moving, ``nan`` for neither."""
    if distance_m > 0.0:
        return 100.0 * fuel_l / (distance_m * 1e-3)
    return math.inf if fuel_l > 0.0 else math.nan


def mpg_us(fuel_l: float, distance_m: float) -> float:
    """US miles per gallon; 0 when fuel was used without moving, ``nan`` for neither."""
    if fuel_l > 0.0:
        return (distance_m / METRES_PER_MILE) / (fuel_l / LITRES_PER_US_GALLON)
    return math.inf if distance_m > 0.0 else math.nan


def instantaneous_l_per_100km(speed_m_s: float, fuel_rate_kg_s: float, fuel_density_kg_l: float) -> float:
    """Fuel per distance now: the reciprocal of eq 25's η = ẋ ρ_f / ḟ, in L/100 km."""
    return l_per_100km(fuel_rate_kg_s / fuel_density_kg_l, abs(speed_m_s))


def instantaneous_mpg_us(speed_m_s: float, fuel_rate_kg_s: float, fuel_density_kg_l: float) -> float:
    """Eq 25's η = ẋ ρ_f / ḟ in US miles per gallon."""
    return mpg_us(fuel_rate_kg_s / fuel_density_kg_l, abs(speed_m_s))


def mpg_us_from_l_per_100km(l_100km: float) -> float:
    """The same economy in US mpg; ``inf`` for no fuel, ``nan`` stays ``nan``."""
    if math.isnan(l_100km):
        return math.nan
    return math.inf if l_100km == 0.0 else MPG_US_TIMES_L_PER_100KM / l_100km
