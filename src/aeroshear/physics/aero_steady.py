"""Steady strip aerodynamics: lift-curve slopes (report Table A.1) and loads (2.56-2.57).

The functions accept Python floats or CasADi ``SX``/``MX`` scalars (CasADi's math
functions return floats for float input), so the same formula serves the
numerical code and the symbolic graphs.  Which branch applies (subsonic or
supersonic normal Mach) is decided by :func:`lift_slope_branch` from numbers,
before any graph is built, so no square root of a negative number can occur.

References
----------
.. [1] M. Oliver, Trident Scholar report 313 (2003), Table A.1 and listing A.5.
.. [2] J. Ackeret, "Luftkräfte auf Flügel, die mit grösserer als
       Schallgeschwindigkeit bewegt werden", ZFM 16 (1925): c_l = 4α/sqrt(M²-1).
"""

from __future__ import annotations

import math

import casadi as ca

from ..errors import ValidityError
from ..model import Aero

__all__ = [
    "SUPERSONIC_MIN_NORMAL_MACH",
    "paper_incompressible_slope",
    "paper_compressible_slope",
    "ackeret_slope",
    "lift_slope_branch",
    "section_lift_slope",
]

#: Smallest normal Mach number at which Ackeret's linear supersonic theory is
#: used; 1 <= Mn < this value is transonic and rejected (the slope 4/sqrt(Mn²-1)
#: is unbounded at Mn = 1 and linear theory is invalid there).
SUPERSONIC_MIN_NORMAL_MACH = 1.1


def paper_incompressible_slope(aspect_ratio, sweep):
    """Report's incompressible lift-curve slope, Table A.1.

    ``a0 = 2π / (1 + 4 cosΛ / AR)``

    Parameters
    ----------
    aspect_ratio : float or casadi scalar
        Full-span aspect ratio AR = b/c [-].
    sweep : float or casadi scalar
        Λ [rad].

    Returns
    -------
    a0 : lift-curve slope [1/rad].
    """
    return 2.0 * math.pi / (1.0 + 4.0 * ca.cos(sweep) / aspect_ratio)


def paper_compressible_slope(a0, aspect_ratio, sweep, mach):
    """Report's compressible lift-curve slope, Table A.1 / listing A.5.

    ``dCl/dα = a0 cosΛ / ( sqrt(1 - M² cos²Λ + x²) + x ),  x = a0 cosΛ / (π AR)``

    Valid for subsonic normal Mach ``Mn = M cosΛ < 1``.  Note (docs/errata.md):
    at M = 0 this is *not* a0 but a0 cosΛ / (sqrt(1+x²)+x) < a0, because the
    finite-span (Helmbold) correction is applied to a0, which already contains
    one.

    Parameters
    ----------
    a0 : float or casadi scalar
        Incompressible slope [1/rad].
    aspect_ratio, sweep, mach : float or casadi scalar
        AR [-], Λ [rad], free-stream Mach number M [-].
    """
    x = a0 * ca.cos(sweep) / (math.pi * aspect_ratio)
    return a0 * ca.cos(sweep) / (ca.sqrt(1.0 - (mach * ca.cos(sweep)) ** 2 + x**2) + x)


def ackeret_slope(sweep, mach):
    """Ackeret's supersonic section slope on the normal flow: ``4 / sqrt(Mn² - 1)`` [1/rad]."""
    mn = mach * ca.cos(sweep)
    return 4.0 / ca.sqrt(mn**2 - 1.0)


def lift_slope_branch(aero: Aero, sweep: float, mach: float | None) -> str:
    """Which lift-slope formula applies: ``"fixed"``, ``"subsonic"`` or ``"supersonic"``.

    Raises
    ------
    ValidityError
        Compressible flow without a Mach number, or a transonic normal Mach
        number ``1 <= M cosΛ < SUPERSONIC_MIN_NORMAL_MACH``.
    """
    if not aero.compressible:
        return "fixed"
    if mach is None:
        raise ValidityError("compressible aerodynamics need a Mach number", key="flow.mach",
                            allowed="a Mach number >= 0, or aero.compressible = false")
    mn = mach * math.cos(sweep)
    if mn < 1.0:
        return "subsonic"
    if mn < SUPERSONIC_MIN_NORMAL_MACH:
        raise ValidityError(
            f"normal Mach number M cosΛ = {mn:.4g} is transonic: neither the subsonic slope "
            "(Table A.1) nor Ackeret's linear supersonic theory is valid there",
            key="flow.mach", value=mach,
            allowed=f"M cosΛ < 1 or M cosΛ >= {SUPERSONIC_MIN_NORMAL_MACH}")
    return "supersonic"


def section_lift_slope(a0, aspect_ratio, sweep, mach, branch: str):
    """Section lift-curve slope used in eq (2.56) [1/rad].

    Parameters
    ----------
    a0 : float or casadi scalar
        Incompressible slope [1/rad] (Table A.1's a0, or a user number).
    aspect_ratio, sweep, mach : float or casadi scalar
        AR [-], Λ [rad], M [-] (M unused for ``branch == "fixed"``).
    branch : str
        From :func:`lift_slope_branch` evaluated at the nominal numbers:
        "fixed" (a0 itself), "subsonic" (Table A.1 compressible slope) or
        "supersonic" (Ackeret).
    """
    if branch == "fixed":
        return a0
    if branch == "subsonic":
        return paper_compressible_slope(a0, aspect_ratio, sweep, mach)
    if branch == "supersonic":
        return ackeret_slope(sweep, mach)
    raise ValueError(f"unknown lift-slope branch {branch!r}")
