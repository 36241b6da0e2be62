"""Chebyshev collocation: exactness, interpolation, and spectral convergence rate."""

from __future__ import annotations


import numpy as np
import pytest

from aeroshear.analyses.divergence import divergence
from aeroshear.numerics.collocation import barycentric_matrix, chebyshev


@pytest.mark.parametrize("N", [4, 12, 24])
def test_differentiation_exact_for_polynomials(N):
    eta, D = chebyshev(N)
    assert eta[0] == 0.0 and eta[-1] == pytest.approx(1.0)
    p = np.polynomial.Polynomial(np.random.default_rng(N).normal(size=N + 1))
    assert np.max(np.abs(D @ p(eta) - p.deriv()(eta))) < 1e-10 * N**2


def test_barycentric_interpolation_exact():
    eta, _ = chebyshev(10)
    x = np.linspace(0, 1, 37)
    p = np.polynomial.Polynomial([1.0, -2.0, 0.5, 3.0, 0.0, 1.0])
    np.testing.assert_allclose(barycentric_matrix(eta, x) @ p(eta), p(x), atol=1e-13)


def test_spectral_convergence_rate(make_plate):
    """Error of Qn_D vs N decays exponentially: log(err) linear in N with slope < -1.

    The solution is a sum of exponentials (entire), so Chebyshev collocation
    converges faster than any power of 1/N.  A wrong operator (e.g. a
    mis-placed boundary row) would converge algebraically or not at all.
    """
    pr = make_plate(E1=50.0, sweep_deg=-30.0, tbar=0.12)
    exact = divergence(pr, backend="exact", Qn_max=30.0).roots[0].Qn
    Ns = [6, 8, 10, 12, 14]
    errs = []
    for N in Ns:
        # bypass the second-mesh check: measure the raw mesh-N error
        from aeroshear.numerics.refinement import eigen_roots
        from aeroshear.numerics.collocation import collocation
        from aeroshear.physics.equations import design_parameters, structure_of

        coll = collocation(structure_of(pr), N)
        k = np.array(coll.coeff_fn(list(design_parameters(pr).values()))).ravel()
        q = min((r.real for r, _ in eigen_roots(coll, k, 1e4)
                 if abs(r.imag) < 1e-8 * abs(r) and r.real > 0), key=lambda v: abs(v - exact))
        errs.append(abs(q - exact) / exact)
    slope = np.polyfit(Ns, np.log(errs), 1)[0]
    assert slope < -1.0, (Ns, errs)
    assert errs[-1] < 1e-6


@pytest.mark.parametrize("name", ["goland_stepped_store", "design_thickness_bspline"])
def test_multi_domain_graph_operator_equals_the_numeric_assembly(name):
    """The CasADi graph of a multi-domain operator (built from the triplet pattern) and the
    sparse assembly hold exactly the entries of the dense NumPy assembly, and ``(L0 - Qn L1)`` of the graph equals the
    assembled one."""
    from pathlib import Path

    import casadi as ca

    from aeroshear import api
    from aeroshear.numerics.collocation import (_matrices_function, _operator_graph, assemble,
                                                coefficient_function)
    from aeroshear.physics import equations as eq

    problem = api.load_problem(Path(__file__).parents[2] / "problems" / f"{name}.toml")
    st = eq.structure_of(problem)
    N = problem.analysis.nodes
    p = eq.design_parameters(problem)
    k = np.array(coefficient_function(st, N)([p[n] for n in st.parameter_names])).ravel()
    kr = ca.MX.sym("k", len(k))
    Q = ca.MX.sym("Q")
    L, L1, F = _operator_graph(st, N, _matrices_function(st), kr, Q)
    L0g, L1g, Fg = _operator_graph(st, N, _matrices_function(st), kr)
    fn = ca.Function("ops", [kr, Q], [L0g, L1g, Fg, L])
    L0n, L1n, Fn, Ln = (np.array(v) for v in fn(k, 0.37))
    L0, L1_, F_ = assemble(st, N, k)
    np.testing.assert_array_equal(L0n, L0)
    np.testing.assert_array_equal(L1n, L1_)
    np.testing.assert_array_equal(Fn.ravel(), F_)
    np.testing.assert_allclose(Ln, L0 - 0.37 * L1_, rtol=0, atol=1e-15 * np.max(np.abs(L0)))
    # the sparse (CSC) assembly holds the same entries, and no explicit zeros
    S0, S1, SF = assemble(st, N, k, sparse=True)
    np.testing.assert_array_equal(S0.toarray(), L0)
    np.testing.assert_array_equal(S1.toarray(), L1_)
    np.testing.assert_array_equal(SF, F_)
    assert np.all(S0.data != 0) and np.all(S1.data != 0)
    assert S0.has_sorted_indices and S1.has_sorted_indices
    again = assemble(st, N, 2.0 * k, sparse=True)[0]      # the cached layout is not altered
    np.testing.assert_array_equal(again.toarray(), assemble(st, N, 2.0 * k)[0])
