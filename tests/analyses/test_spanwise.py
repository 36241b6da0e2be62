"""Spanwise-varying wings against the exact multi-segment transfer matrix.

A Goland-type beam with steps in EI, GJ, m, I_θ and the chord, the bending–torsion
coupling K and a store is solved by the multi-domain collocation (every analysis) and,
independently, by :mod:`aeroshear.oracles.piecewise` (matrix exponentials on each
piecewise-constant piece, the store as a jump of the shear force and the torque; the pieces
come from :mod:`aeroshear.oracles.spanwise`).  Only the small per-point matrices of
:mod:`aeroshear.physics.equations` are shared.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from aeroshear import api
from aeroshear.model import Distribution, Store
from aeroshear.oracles import piecewise
from aeroshear.oracles.spanwise import dynamic_pieces, reference_time, static_pieces
from aeroshear.physics import equations as eq

ROOT = Path(__file__).resolve().parents[2]
STEPS = (0.0, 0.4, 0.7, 1.0)


def stepped(store=True, coupling=0.0, sweep=0.0):
    """Goland wing with three piecewise-constant bays (and a store at the middle step)."""
    pb = api.load_problem(ROOT / "problems" / "goland.toml")
    c = lambda *v: Distribution(STEPS, v, "constant")  # noqa: E731
    spanwise = (("EI", c(1.0, 0.7, 0.45)), ("GJ", c(1.0, 0.8, 0.55)),
                ("mass_per_length", c(1.0, 0.8, 0.6)), ("I_theta", c(1.0, 0.75, 0.5)),
                ("chord", c(1.0, 0.85, 0.7)), ("elastic_offset", c(0.0, 0.01, 0.02)))
    stores = (Store(0.4, mass=60.0, offset=0.25, inertia=4.0),) if store else ()
    sec = replace(pb.wing.section, K=coupling)
    wing = replace(pb.wing, spanwise=spanwise, stores=stores, section=sec, sweep=sweep)
    return replace(pb, wing=wing)


@pytest.mark.parametrize("coupling", [0.0, -3.0e5])
def test_stepped_divergence_matches_exact(coupling):
    pb = stepped(coupling=coupling, sweep=math.radians(-15.0))
    res = api.divergence(pb)
    st, system = static_pieces(pb)
    exact = piecewise.real_roots(system, 50.0, 1, root_states=st.root_states,
                                 tip_states=st.tip_states)
    assert res.roots and exact
    Q, Qx = res.roots[0].Qn, exact[0][0]
    assert abs(Q - Qx) <= 1e-9 * Qx
    # the error estimate is honest: it bounds the true error
    assert abs(Q - Qx) <= max(res.roots[0].error_estimate, 1e-13 * Qx)


def test_stepped_modes_with_store_match_exact():
    pb = stepped()
    res = api.natural_modes(pb, 4)
    st, system = dynamic_pieces(pb)
    lam_x = [x for x, _ in piecewise.real_roots(lambda lam: system(None, lam), 1000.0, 4,
                                                root_states=st.root_states,
                                                tip_states=st.tip_states)]
    omega_x = np.sqrt(lam_x) / reference_time(pb)
    np.testing.assert_allclose(res.omega, omega_x, rtol=1e-9)
    assert np.all(np.abs(res.omega - omega_x) <= np.maximum(res.error_estimate, 1e-13) * res.omega)


@pytest.mark.parametrize("coupling", [0.0, 2.0e5])
def test_stepped_flutter_with_store_matches_exact(coupling):
    pb = stepped(coupling=coupling)
    res = api.flutter(pb)
    assert res.found, res.message
    st, system = dynamic_pieces(pb)
    kn, lam, resid, _ = piecewise.complex_root(system, res.k_normal, res.lam,
                                               root_states=st.root_states,
                                               tip_states=st.tip_states)
    assert abs(kn - res.k_normal) <= 1e-8 * kn
    assert abs(lam - res.lam) <= 1e-8 * lam


def test_uniform_is_one_domain_with_one_point():
    pb = api.load_problem(ROOT / "problems" / "goland.toml")
    st = eq.structure_of(pb)
    assert st.layout.uniform and st.layout.n_domains == 1


def test_five_bay_error_estimates_bound_the_exact_error():
    """Five equal bays: the second mesh is finer (theory §13.6) and the estimates are honest."""
    from aeroshear.oracles import spanwise as exact_spanwise

    pb = api.load_problem(ROOT / "problems" / "goland.toml")
    st = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
    f = (1.0, 0.9, 0.8, 0.7, 0.6)
    wing = replace(pb.wing, spanwise=(("EI", Distribution(st, f, "constant")),
                                      ("GJ", Distribution(st, f, "constant"))))
    pb = replace(pb, wing=wing)
    res = api.natural_modes(pb, 4)
    lam = exact_spanwise.mode_lambdas(pb, 4)
    omega_x = np.sqrt(lam) / exact_spanwise.reference_time(pb)
    err = np.abs(res.omega - omega_x) / omega_x
    assert np.all(res.error_estimate > 0.0)
    assert np.all(err <= np.maximum(res.error_estimate, 1e-13))
    np.testing.assert_allclose(res.omega, omega_x, rtol=1e-9)


def test_multi_domain_flutter_newton_reports_non_convergence():
    """The bordered (k_n, λ) Newton of a multi-domain wing says why it stopped, and never
    returns a point it did not converge to."""
    from aeroshear.errors import NumericalError
    from aeroshear.numerics.dynamic import dynamic_operator

    pb = api.load_problem(ROOT / "problems" / "goland_stepped_store.toml")
    r = api.flutter(pb)
    op = dynamic_operator(pb)
    f0 = np.asarray(r.f, complex)
    c = f0 / np.vdot(f0, f0).real
    kn, lam, f, it, res = op.flutter_newton(r.k_normal * 1.02, r.lam * 0.98, f0, c)
    assert abs(kn - r.k_normal) <= 1e-10 * r.k_normal and res < 1e-12 and it >= 2
    with pytest.raises(NumericalError) as exc:
        op.flutter_newton(r.k_normal * 1.02, r.lam * 0.98, f0, c, max_iter=1)
    assert "no convergence in 1 iterations" in str(exc.value.diagnostics["reason"])


def test_tip_store_mode_estimates_are_floored_at_roundoff_and_bound_the_exact_error():
    """The tip-store wing's two meshes agree to the last bit for its first two modes; the
    estimate is then the roundoff floor, never 0.  It bounds the difference from the exact
    transfer matrix with the allowance of 1e-13 used throughout this file: below that the
    comparison cannot tell the collocation's rounding from the oracle's (matrix
    exponentials and a bracketed root; the five-bay wing above differs from it by up to
    8.7e-14)."""
    from aeroshear.numerics.refinement import ROUNDOFF_RTOL
    from aeroshear.oracles import spanwise as exact_spanwise

    pb = api.load_problem(ROOT / "problems" / "goland_tip_store.toml")
    res = api.natural_modes(pb, 4)
    lam = exact_spanwise.mode_lambdas(pb, 4)
    omega_x = np.sqrt(lam) / exact_spanwise.reference_time(pb)
    err = np.abs(res.omega - omega_x) / omega_x
    assert np.all(res.error_estimate >= ROUNDOFF_RTOL)
    assert np.all(err <= np.maximum(res.error_estimate, 1e-13))
