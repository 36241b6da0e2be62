"""Static response: exact transfer matrix, Timoshenko closed form, α_eff definition."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from aeroshear.analyses.divergence import divergence
from aeroshear.analyses.static import static_response

GRID = list(itertools.product((0.0, 10.0, 100.0), (-40.0, 0.0, 20.0), (False, True),
                              (0.04, 0.12)))


@pytest.mark.parametrize("E1,sweep,comp,tbar", GRID)
def test_tip_alpha_eff_matches_exact(make_plate, E1, sweep, comp, tbar):
    pr = make_plate(E1=E1, sweep_deg=sweep, tbar=tbar, compressible=comp,
                    mach=0.7 if comp else None)
    d = divergence(pr)
    Qn = 0.8 * d.roots[0].Qn if d.found else 5.0
    a = static_response(pr, Qn=Qn)
    b = static_response(pr, Qn=Qn, backend="exact")
    alpha0 = pr.flow.angle_of_attack
    # relative to the elastic part α_eff - α0 (what the aeroelastic solution adds)
    rel = abs(a.tip_alpha_eff - b.tip_alpha_eff) / abs(b.tip_alpha_eff - alpha0)
    assert rel <= 1e-9
    np.testing.assert_allclose(a.h_over_c, b.h_over_c, rtol=0, atol=1e-10 * np.max(np.abs(b.h_over_c)))
    assert a.error_estimate < 1e-9


def test_timoshenko_cantilever_uniform_load(make_beam):
    """Tip deflection q l⁴/8EI + q l²/2GA under uniform lift (unswept, e = 0)."""
    l, c, EI, GA = 6.0, 1.5, 2.0e6, 3.0e5
    V, rho, a, alpha0 = 50.0, 1.2, 2 * math.pi, math.radians(3.0)
    pr = make_beam(l=l, c=c, EI=EI, GJ=1e6, GA=GA, ebar=0.0, a=a, airspeed=V, density=rho,
                   alpha0_deg=3.0)
    s = static_response(pr)
    w = 0.5 * rho * V**2 * a * c * alpha0
    assert s.h_over_c[-1] * c == pytest.approx(w * l**4 / (8 * EI) + w * l**2 / (2 * GA), rel=1e-12)
    # root bending moment w l²/2 (lift up: tension on the lower side; M = EI ψ̄' < 0)
    assert abs(s.bending_moment[0]) == pytest.approx(w * l**2 / 2, rel=1e-12)
    assert abs(s.shear_force[0]) == pytest.approx(w * l, rel=1e-12)
    assert np.allclose(s.theta, 0.0, atol=1e-15)


def test_alpha_eff_definition(make_plate):
    """α_eff = α0 + θ - (tanΛ/AR1) dh̄/dη (eq 2.69), checked by differentiating h/c."""
    pr = make_plate(E1=30.0, sweep_deg=-25.0, Qn=1.0)
    pr = pr.with_changes(**{"analysis.output_points": 2001})
    s = static_response(pr)
    AR1 = pr.wing.semi_aspect_ratio
    dh = np.gradient(s.h_over_c, s.eta, edge_order=2)
    alpha = pr.flow.angle_of_attack + s.theta - math.tan(pr.wing.sweep) / AR1 * dh
    # finite-difference derivative: O(Δη²) agreement
    assert np.max(np.abs(alpha - s.alpha_eff)) < 1e-6


def test_forward_sweep_raises_tip_alpha(make_plate):
    fwd = static_response(make_plate(sweep_deg=-20.0, Qn=2.0)).tip_alpha_eff
    back = static_response(make_plate(sweep_deg=20.0, Qn=2.0)).tip_alpha_eff
    alpha0 = math.radians(5.0)
    assert fwd > alpha0 > back
