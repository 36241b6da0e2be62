"""ICAO / U.S. 1976 standard atmosphere against published table values."""

from __future__ import annotations

import dataclasses
import math

import pytest

from aeroshear.errors import InputError
from aeroshear.physics.atmosphere import (
    ALTITUDE_MAX,
    ALTITUDE_MIN,
    GAMMA_AIR,
    R_AIR,
    Atmosphere,
    isa,
    speed_of_sound,
)


def _close(value: float, published: float, decimals: int) -> bool:
    """``value`` rounds to ``published`` at the number of decimals the table gives."""
    return abs(value - published) <= 0.5 * 10.0 ** (-decimals) * (1 + 1e-9)


# (geopotential altitude [m], T [K], p [Pa], rho [kg/m^3], a [m/s]) with the
# number of decimals the table prints for each; None = not checked.
TABLE = [
    (0.0, (288.15, 2), (101325.0, 0), (1.2250, 4), (340.294, 3)),
    (11000.0, (216.65, 2), (22632.0, 0), (0.36392, 5), (295.07, 2)),
    (15240.0, (216.65, 2), (11597.0, 0), (0.18648, 5), (295.07, 2)),  # 50 000 ft
    (20000.0, (216.65, 2), (5474.9, 1), (0.088035, 6), (295.07, 2)),
    (32000.0, (228.65, 2), (868.02, 2), (0.013225, 6), (303.13, 2)),
    (47000.0, (270.65, 2), (110.91, 2), (0.0014275, 7), (329.80, 2)),
]


@pytest.mark.parametrize(("h", "t", "p", "rho", "a"), TABLE)
def test_published_values(h, t, p, rho, a):
    atm = isa(h)
    assert atm.altitude == h
    assert _close(atm.temperature, *t), atm
    assert _close(atm.pressure, *p), atm
    assert _close(atm.density, *rho), atm
    assert _close(atm.speed_of_sound, *a), atm


def test_sea_level_exact():
    atm = isa(0.0)
    assert atm.temperature == 288.15
    assert atm.pressure == 101325.0
    assert atm.density == pytest.approx(1.225, abs=5e-7)
    assert atm.speed_of_sound == pytest.approx(340.294, abs=5e-4)


def test_below_sea_level():
    atm = isa(-610.0)
    assert atm.temperature == pytest.approx(288.15 + 0.0065 * 610)
    assert atm.pressure > 101325.0 and atm.density > 1.225


def test_continuous_at_layer_boundaries():
    for h in (11000.0, 20000.0, 32000.0):
        below, above = isa(h - 1e-6), isa(h + 1e-6)
        assert below.temperature == pytest.approx(above.temperature, rel=1e-9)
        assert below.pressure == pytest.approx(above.pressure, rel=1e-9)


def test_monotonic_pressure_and_ideal_gas():
    previous = math.inf
    for h in range(-600, 47001, 250):
        atm = isa(float(h))
        assert atm.pressure < previous
        previous = atm.pressure
        assert atm.density == pytest.approx(atm.pressure / (R_AIR * atm.temperature))
        assert atm.speed_of_sound == pytest.approx(math.sqrt(GAMMA_AIR * R_AIR * atm.temperature))


def test_integer_altitude_accepted():
    assert isa(0) == isa(0.0)


@pytest.mark.parametrize("h", [ALTITUDE_MIN - 1.0, ALTITUDE_MAX + 1.0, 1e9, -1e4])
def test_out_of_table(h):
    with pytest.raises(InputError, match="outside"):
        isa(h)


@pytest.mark.parametrize("h", [math.nan, math.inf, -math.inf, "1000", None, True])
def test_not_a_finite_number(h):
    with pytest.raises(InputError):
        isa(h)  # type: ignore[arg-type]


def test_speed_of_sound():
    assert speed_of_sound(288.15) == pytest.approx(340.294, abs=5e-4)
    assert speed_of_sound(216.65) == pytest.approx(295.069, abs=5e-4)


@pytest.mark.parametrize("t", [0.0, -1.0, math.nan, math.inf, True])
def test_speed_of_sound_invalid(t):
    with pytest.raises(InputError):
        speed_of_sound(t)


def test_atmosphere_is_frozen():
    atm = isa(0.0)
    assert isinstance(atm, Atmosphere)
    with pytest.raises(dataclasses.FrozenInstanceError):
        atm.density = 1.0  # type: ignore[misc]
