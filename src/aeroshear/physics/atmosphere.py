"""ICAO / U.S. Standard Atmosphere 1976, geopotential altitude -610 m to 47 km.

The atmosphere is a stack of layers with a linear temperature profile in
geopotential altitude ``h``; in each layer the hydrostatic equation with a
constant gravity ``g0`` and the ideal-gas law give

* lapse rate ``L != 0``:  ``p = p_b (T_b / T)^(g0 / (R L))``,
* isothermal layer:       ``p = p_b exp(-g0 (h - h_b) / (R T_b))``,

with ``T = T_b + L (h - h_b)`` and ``rho = p / (R T)``.  The base pressures of
the upper layers are computed from the sea-level values, so the profile is
continuous (22632.0 Pa at 11 km, 5474.9 Pa at 20 km, 868.02 Pa at 32 km,
110.91 Pa at 47 km).

============  ==========  ===============
base h [m]    T_b [K]     L [K/m]
============  ==========  ===============
0 (-610)      288.15      -0.0065
11 000        216.65       0
20 000        216.65      +0.0010
32 000        228.65      +0.0028
47 000        270.65      (top of table)
============  ==========  ===============

The first layer is extended down to -610 m (-2000 ft), as in the ICAO tables.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from aeroshear.errors import InputError

__all__ = [
    "Atmosphere",
    "isa",
    "speed_of_sound",
    "R_AIR",
    "GAMMA_AIR",
    "G0",
    "SEA_LEVEL_TEMPERATURE",
    "SEA_LEVEL_PRESSURE",
    "SEA_LEVEL_DENSITY",
    "ALTITUDE_MIN",
    "ALTITUDE_MAX",
]

#: Specific gas constant of dry air R [J/(kg K)] (U.S. 1976: R* / M0).
R_AIR = 287.05287
#: Ratio of specific heats of air gamma [-].
GAMMA_AIR = 1.4
#: Standard acceleration of gravity g0 [m/s^2].
G0 = 9.80665
#: Sea-level standard temperature T0 [K].
SEA_LEVEL_TEMPERATURE = 288.15
#: Sea-level standard pressure p0 [Pa].
SEA_LEVEL_PRESSURE = 101325.0
#: Sea-level standard density rho0 = p0 / (R T0) [kg/m^3] (1.2250 kg/m^3).
SEA_LEVEL_DENSITY = SEA_LEVEL_PRESSURE / (R_AIR * SEA_LEVEL_TEMPERATURE)
#: Lowest geopotential altitude of the table [m] (-2000 ft).
ALTITUDE_MIN = -610.0
#: Highest geopotential altitude of the table [m] (stratopause base).
ALTITUDE_MAX = 47000.0

# (base geopotential altitude [m], lapse rate [K/m]) of each layer; the last
# entry only closes the table.
_LAYERS: tuple[tuple[float, float], ...] = (
    (0.0, -0.0065),
    (11000.0, 0.0),
    (20000.0, 0.0010),
    (32000.0, 0.0028),
    (47000.0, 0.0),
)


@dataclass(frozen=True)
class Atmosphere:
    """State of the standard atmosphere at one altitude.

    Attributes
    ----------
    altitude : float
        Geopotential altitude h [m].
    temperature : float
        Static temperature T [K].
    pressure : float
        Static pressure p [Pa].
    density : float
        Density rho [kg/m^3].
    speed_of_sound : float
        a = sqrt(gamma R T) [m/s].
    """

    altitude: float
    temperature: float
    pressure: float
    density: float
    speed_of_sound: float


def _layer_state(h: float, h_b: float, t_b: float, p_b: float, lapse: float) -> tuple[float, float]:
    """Temperature [K] and pressure [Pa] at ``h`` [m] inside one layer."""
    if lapse == 0.0:
        return t_b, p_b * math.exp(-G0 * (h - h_b) / (R_AIR * t_b))
    t = t_b + lapse * (h - h_b)
    return t, p_b * (t_b / t) ** (G0 / (R_AIR * lapse))


def _layer_bases() -> tuple[tuple[float, float, float, float], ...]:
    """(h_b [m], T_b [K], p_b [Pa], L [K/m]) of every layer, from sea level up."""
    bases = []
    t_b, p_b = SEA_LEVEL_TEMPERATURE, SEA_LEVEL_PRESSURE
    for (h_b, lapse), (h_top, _) in zip(_LAYERS[:-1], _LAYERS[1:]):
        bases.append((h_b, t_b, p_b, lapse))
        t_b, p_b = _layer_state(h_top, h_b, t_b, p_b, lapse)
    return tuple(bases)


_BASES = _layer_bases()


def speed_of_sound(temperature: float) -> float:
    """Speed of sound of air, ``a = sqrt(gamma R T)``.

    Parameters
    ----------
    temperature : float
        Static temperature T [K], finite and > 0.

    Returns
    -------
    float
        a [m/s] with gamma = 1.4 and R = 287.05287 J/(kg K).

    Raises
    ------
    InputError
        If the temperature is not a finite positive number.
    """
    if not _is_real(temperature) or not math.isfinite(temperature) or temperature <= 0.0:
        raise InputError("temperature must be a finite number > 0 K", value=temperature,
                         allowed="T > 0 [K]")
    return math.sqrt(GAMMA_AIR * R_AIR * float(temperature))


def isa(altitude_m: float) -> Atmosphere:
    """International Standard Atmosphere at a geopotential altitude.

    Parameters
    ----------
    altitude_m : float
        Geopotential altitude h [m], ``ALTITUDE_MIN <= h <= ALTITUDE_MAX``
        (-610 m to 47 000 m).

    Returns
    -------
    Atmosphere
        Temperature [K], pressure [Pa], density [kg/m^3] and speed of sound
        [m/s] at ``altitude_m``.

    Raises
    ------
    InputError
        If the altitude is not a finite number inside the table.

    Examples
    --------
    >>> a = isa(11000.0)
    >>> round(a.temperature, 2), round(a.pressure), round(a.density, 5)
    (216.65, 22632, 0.36392)
    """
    if not _is_real(altitude_m) or not math.isfinite(altitude_m):
        raise InputError("altitude must be a finite number [m]", value=altitude_m,
                         allowed=f"{ALTITUDE_MIN:g} m <= h <= {ALTITUDE_MAX:g} m")
    h = float(altitude_m)
    if not ALTITUDE_MIN <= h <= ALTITUDE_MAX:
        raise InputError("altitude is outside the standard-atmosphere table", value=altitude_m,
                         allowed=f"{ALTITUDE_MIN:g} m <= h <= {ALTITUDE_MAX:g} m "
                                 "(geopotential)")
    base = _BASES[0]
    for candidate in _BASES:
        if h >= candidate[0]:
            base = candidate
    h_b, t_b, p_b, lapse = base
    t, p = _layer_state(h, h_b, t_b, p_b, lapse)
    return Atmosphere(altitude=h, temperature=t, pressure=p, density=p / (R_AIR * t),
                      speed_of_sound=speed_of_sound(t))


def _is_real(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)
