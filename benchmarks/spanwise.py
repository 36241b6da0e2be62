"""Warm flutter point of a 10-segment wing with 2 stores: collocation vs exact transfer matrix.

Run::

    OPENBLAS_NUM_THREADS=1 python benchmarks/spanwise.py            # 20 repetitions
    OPENBLAS_NUM_THREADS=1 python benchmarks/spanwise.py --reps 40

Exit status 0 when the collocation and the exact transfer-matrix Newton converge to the
same (kn, λ) within 1e-9 (relative), else 1.  The timing targets are printed as
PASS/FAIL but do not change the exit status.

Issue 12 target: "Warm flutter point of a 10-segment wing with 2 stores: <= 10 ms, and
<= 2x the exact multi-segment transfer-matrix Newton at equal accuracy."

What is measured (in one run)
-----------------------------
Problem: the Goland wing (``problems/goland.toml``: beam, six states, strip theory with
Theodorsen's C(k), sea level) with EI, GJ, mass_per_length, I_theta and the chord
piecewise constant on 10 equal bays, a linear taper 1 → 0.5 (tip/root 0.5) sampled in
10 steps (bay j has the factor 1 - 0.5 j/9), and 2 stores: 40 kg at η = 0.3 (centre of
gravity 0.25 m aft of the elastic axis, 3 kg m² own pitch inertia) and 25 kg at η = 0.7
(0.15 m aft, 1.5 kg m²).  Default mesh (``analysis.nodes`` = 20: 10 sub-domains of
degree 8).

1. Cold: ``aeroshear.api.flutter(problem)`` once, first call in the process, so the
   CasADi graphs of the 10-domain layout (N = 20 and the error-estimate mesh N + 8) are
   built inside the timing.
2. Start point: the converged flutter point (kn0, λ0, f0) of the same wing at air
   density × 1.01 (``flutter()``, untimed).
3. Warm, aeroshear: (a) ``dynamic_operator(problem, reuse_flexibility=False)``
   (coefficients, sparse assembly, flexibility G by a sparse LU, inertia blocks) and
   ``newton_flutter(op, kn0, λ0, f0)`` (the bordered-matrix Newton in (kn, λ) of
   ``DynamicOperator.flutter_newton``), timed separately and together: the cost when the
   structure is new.  (a') ``dynamic_operator(problem)`` and the same Newton: a new
   flight condition of a structure already evaluated (here the start point's), whose
   flexibility is reused.  Median of ``--reps`` repetitions, GC disabled.
4. Exact: the multi-segment transfer matrix of ``aeroshear.oracles.piecewise`` (matrix
   exponentials per piecewise-constant piece, the stores as jumps of shear force and
   torque), pieces built by ``aeroshear.oracles.spanwise.dynamic_pieces`` (the same
   construction that ``tests/analyses/test_spanwise.py`` uses), Newton by ``piecewise.complex_root`` from the same (kn0, λ0), default
   rtol 1e-12.  Timed: the piece construction, the Newton, and both together.
5. Equal accuracy: the relative differences of kn and λ between the two, printed with
   the collocation's error estimate (second mesh N + 8) from the cold run.
6. Where the time goes: the parts of the warm path timed one by one, beside the CasADi
   graphs that the IFT derivatives use (flexibility and rootfinder), the exact path's
   per-determinant cost, and the top entries of a cProfile of the warm path.

Timing: ``time.perf_counter``, GC disabled during the repetitions, median (and minimum)
of ``--reps`` repetitions after one untimed warm-up call.  The machine is shared:
compare the ratios (measured in the same run), not the absolute numbers.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import os
import pstats
import statistics
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import scipy.linalg as scipy_linalg
import scipy.sparse.linalg as sparse_linalg

ROOT = Path(__file__).resolve().parents[1]

from _common import machine_info  # noqa: E402  (benchmarks/ is on sys.path)
from aeroshear import api  # noqa: E402
from aeroshear.analyses.flutter import newton_flutter  # noqa: E402
from aeroshear.model import Distribution, Store  # noqa: E402
from aeroshear.numerics.collocation import assemble, coefficient_function  # noqa: E402
from aeroshear.numerics.dynamic import dynamic_operator  # noqa: E402
from aeroshear.oracles import piecewise  # noqa: E402
from aeroshear.oracles.spanwise import dynamic_pieces  # noqa: E402
from aeroshear.physics import equations as eq  # noqa: E402
from aeroshear.runtime import limit_blas_threads  # noqa: E402

limit_blas_threads()

PROBLEM = ROOT / "problems" / "goland.toml"
BAYS = 10
TAPER = 0.5                       # tip/root factor of EI, GJ, m, I_theta, chord
STORES = (Store(0.3, mass=40.0, offset=0.25, inertia=3.0, name="inboard store"),
          Store(0.7, mass=25.0, offset=0.15, inertia=1.5, name="outboard store"))
DENSITY_FACTOR = 1.01             # start point: converged point at density x 1.01
MATCH_RTOL = 1e-9                 # "equal accuracy"
TARGET_MS = 10.0
TARGET_RATIO = 2.0

warnings.simplefilter("ignore", RuntimeWarning)   # 1/0 of rank-deficient eigenproblems


def ten_segment_wing():
    """Goland wing, 10 piecewise-constant tapered bays, 2 stores at bay edges."""
    base = api.load_problem(PROBLEM)
    stations = tuple(j / BAYS for j in range(BAYS + 1))       # 0.3, 0.7 exactly as stores
    factors = tuple(1.0 - (1.0 - TAPER) * j / (BAYS - 1) for j in range(BAYS))
    dist = Distribution(stations, factors, "constant")
    spanwise = tuple((nm, dist) for nm in ("EI", "GJ", "mass_per_length", "I_theta", "chord"))
    wing = replace(base.wing, spanwise=spanwise, stores=STORES)
    return replace(base, wing=wing)


def repeat(fn, reps: int) -> tuple[float, float, object]:
    """Median and minimum wall time [s] of ``reps`` calls (one untimed warm-up), last value."""
    out = fn()
    times = []
    gc.disable()
    try:
        for _ in range(reps):
            t = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t)
    finally:
        gc.enable()
    return statistics.median(times), min(times), out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=20, help="timed repetitions (default 20)")
    args = ap.parse_args(argv)
    reps = max(args.reps, 1)
    t_start = time.perf_counter()
    info = machine_info()
    print("aeroshear spanwise benchmark: warm flutter point, 10-segment wing, 2 stores")
    for k, v in info.items():
        print(f"  {k:9s} {v}")

    problem = ten_segment_wing()
    st = eq.structure_of(problem)
    print(f"  problem   Goland wing, {BAYS} bays (taper {TAPER} in EI, GJ, m, I_theta, chord), "
          f"stores {[(s.station, s.mass, s.offset, s.inertia) for s in STORES]} "
          f"(eta, kg, m aft, kg m^2); {st.layout.n_domains} sub-domains")

    # --- 1. cold: graphs built inside the timing
    t = time.perf_counter()
    cold = api.flutter(problem)
    t_cold = time.perf_counter() - t
    if not cold.found:
        print(f"cold flutter(): {cold.message}")
        return 1
    print(f"\n1. cold flutter(problem) (graphs built in the call): {t_cold:.2f} s")
    print(f"   V_F = {cold.speed:.6f} m/s, omega_F = {cold.omega:.6f} rad/s, "
          f"k_n = {cold.k_normal:.9f}, lambda = {cold.lam:.9f}")
    print(f"   error estimate {cold.error_estimate:.1e}, nodes N = {cold.nodes} "
          f"(mesh of {dynamic_operator(problem).mesh.size} nodes)")
    t = time.perf_counter()
    api.flutter(problem)
    t_cold2 = time.perf_counter() - t
    print(f"   the same call again (graphs cached): {t_cold2:.3f} s")

    # --- 2. start point: the converged point of a slightly different flight state
    perturbed = problem.with_changes(**{"flow.density": problem.flow.density * DENSITY_FACTOR})
    start = api.flutter(perturbed)
    kn0, lam0, f0 = start.k_normal, start.lam, start.f
    print(f"\n2. start: converged point at density x {DENSITY_FACTOR}: V_F = {start.speed:.6f} m/s, "
          f"k_n0 = {kn0:.9f}, lambda0 = {lam0:.9f}")

    # --- 3. warm aeroshear
    def rebuilt():
        return dynamic_operator(problem, reuse_flexibility=False)

    t_op, t_op_min, op = repeat(rebuilt, reps)
    t_nw, t_nw_min, sol = repeat(lambda: newton_flutter(op, kn0, lam0, f0), reps)
    t_wa, t_wa_min, sol2 = repeat(lambda: newton_flutter(rebuilt(), kn0, lam0, f0), reps)
    kn_c, lam_c = sol2[0], sol2[1]
    same_structure = bool(np.array_equal(dynamic_operator(perturbed).k, op.k))
    t_of, t_of_min, _ = repeat(lambda: dynamic_operator(problem), reps)
    t_wf, t_wf_min, sol3 = repeat(
        lambda: newton_flutter(dynamic_operator(problem), kn0, lam0, f0), reps)
    same_point = sol3[0] == kn_c and sol3[1] == lam_c
    print(f"\n3. warm aeroshear (median / min of {reps}):")
    print("   (a) the structure evaluated afresh (a new structure, e.g. a continuation step in a "
          "ply angle or a store):")
    print(f"   dynamic_operator(problem, reuse_flexibility=False) "
          f"{t_op * 1e3:9.2f} / {t_op_min * 1e3:9.2f} ms")
    print(f"   newton_flutter(op, kn0, lam0, f0)    {t_nw * 1e3:9.2f} / {t_nw_min * 1e3:9.2f} ms")
    print(f"   together                             {t_wa * 1e3:9.2f} / {t_wa_min * 1e3:9.2f} ms")
    print("   (a') a new flight condition of the same structure (the start point's structure: "
          f"same static coefficients {same_structure}), so the flexibility G is reused:")
    print(f"   dynamic_operator(problem)            {t_of * 1e3:9.2f} / {t_of_min * 1e3:9.2f} ms")
    print(f"   together with newton_flutter         {t_wf * 1e3:9.2f} / {t_wf_min * 1e3:9.2f} ms"
          f"   (the same (kn, lambda) bit for bit: {same_point})")

    # --- 4. exact transfer-matrix Newton
    roots, tips = st.root_states, st.tip_states
    t_pc, t_pc_min, (_, system) = repeat(lambda: dynamic_pieces(problem), reps)

    def exact_newton():
        return piecewise.complex_root(system, kn0, lam0, root_states=roots, tip_states=tips)

    def exact_all():
        _, sysm = dynamic_pieces(problem)
        return piecewise.complex_root(sysm, kn0, lam0, root_states=roots, tip_states=tips)

    t_xn, t_xn_min, _ = repeat(exact_newton, reps)
    t_xa, t_xa_min, ex = repeat(exact_all, reps)
    kn_x, lam_x, res_x, it_x = ex
    print(f"\n4. exact transfer-matrix Newton, same start (median / min of {reps}):")
    print(f"   dynamic_pieces(problem)              {t_pc * 1e3:9.2f} / {t_pc_min * 1e3:9.2f} ms")
    print(f"   piecewise.complex_root               {t_xn * 1e3:9.2f} / {t_xn_min * 1e3:9.2f} ms "
          f"({it_x} Newton it., residual {res_x:.1e})")
    print(f"   together                             {t_xa * 1e3:9.2f} / {t_xa_min * 1e3:9.2f} ms")

    # --- 5. equal accuracy
    d_kn, d_lam = abs(kn_c - kn_x) / kn_x, abs(lam_c - lam_x) / lam_x
    d_cold = max(abs(cold.k_normal - kn_x) / kn_x, abs(cold.lam - lam_x) / lam_x)
    matched = max(d_kn, d_lam) <= MATCH_RTOL
    b = problem.wing.chord / 2.0
    om_x = float(op.omega(lam_x))
    V_x = eq.airspeed_of_reduced_frequency(om_x, b, kn_x, problem.wing.sweep)
    print(f"\n5. accuracy: collocation warm vs exact: |d kn|/kn = {d_kn:.1e}, "
          f"|d lambda|/lambda = {d_lam:.1e} (cold flutter() vs exact {d_cold:.1e}); "
          f"collocation error estimate {cold.error_estimate:.1e}")
    print(f"   exact point: V_F = {V_x:.6f} m/s, omega_F = {om_x:.6f} rad/s")

    # --- 6. where the time goes
    g = op.graphs
    pv = [eq.design_parameters(problem)[nm] for nm in st.parameter_names]
    coeff = coefficient_function(st, op.N)
    c = f0 / np.vdot(f0, f0).real
    x0 = np.concatenate([f0.real, f0.imag, [kn0, lam0]])
    par = np.concatenate([op.G.ravel(order="F"), op.k, op.dkvec, c.real, c.imag])
    jac = g.flutter_residual.jacobian()
    g.flutter_solver(x0, par)
    iters_rf = int(g.flutter_solver.stats()["iter_count"])
    iters = int(op.flutter_newton(kn0, lam0, f0, c)[3])     # the warm path's own Newton
    L0s = assemble(st, op.N, op.k, sparse=True)[0]
    rhs = np.zeros((L0s.shape[0], op.G.shape[1]), order="F")
    rhs[np.arange(op.G.shape[1]) % L0s.shape[0], np.arange(op.G.shape[1])] = 1.0
    m = op.G.shape[1]
    Mb = np.eye(m + 1, dtype=complex) + 1e-3 * (np.ones((m + 1, m + 1)) + 1j)
    parts = [
        ("warm path: coefficient_function(structure, N)(p)", lambda: coeff(pv)),
        ("warm path: assemble(structure, N, k, sparse=True)",
         lambda: assemble(st, op.N, op.k, sparse=True)),
        (f"warm path: splu(L0) + solve, {op.G.shape[1]} right-hand sides",
         lambda: sparse_linalg.splu(L0s).solve(rhs)),
        ("warm path: T_dT(kn): aerodynamic blocks of the distinct sections",
         lambda: op.T_dT(kn0)),
        (f"warm path: LU of the {m + 1} x {m + 1} complex bordered matrix",
         lambda: scipy_linalg.lu_factor(Mb)),
        ("graphs (IFT derivatives): flex_fn(k), casadi csparse", lambda: g.flex_fn(op.k)),
        ("graphs: flutter_solver(x0, [G; k; dk; c]), rootfinder", lambda: g.flutter_solver(x0, par)),
        ("graphs:   its residual Jacobian (one evaluation)", lambda: jac(x0, par, 0)),
        ("exact: system(kn, lam) of dynamic_pieces (one)", lambda: system(kn0, lam0)),
    ]
    n_inner = max(reps // 2, 5)
    print(f"\n6. where the time goes (median of {n_inner}):")
    breakdown = []
    for label, fn in parts:
        tm, _, _ = repeat(fn, n_inner)
        breakdown.append((label, tm))
        print(f"   {label:68s} {tm * 1e3:9.2f} ms")
    print(f"   warm path: {iters} bordered Newton iterations in (kn, lambda) on the "
          f"{m}-unknown complex operator; the rootfinder of the graphs takes {iters_rf} "
          f"iterations on {len(x0)} real unknowns (parameter vector {len(par)} entries, "
          f"{op.G.size} of them G)")
    print(f"   L0: {L0s.shape[0]} x {L0s.shape[1]}, {L0s.nnz} nonzeros; "
          f"{op.sections.k.shape[1]} distinct sections")
    n_det = 5 * it_x + 2
    print(f"   exact: {n_det} system() calls and shooting determinants (start scaling, {it_x} it. "
          f"x (residual + 4 central differences), final residual), each a system() call + "
          f"shooting matrix + slogdet")

    prof = cProfile.Profile()
    prof.enable()
    for _ in range(5):
        newton_flutter(rebuilt(), kn0, lam0, f0)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(8)
    top = [ln for ln in buf.getvalue().splitlines() if ln.strip()]
    print("\n   cProfile of 5 warm flutter points (dynamic_operator + newton_flutter), top by tottime:")
    for ln in top[top.index(next(x for x in top if x.lstrip().startswith("ncalls"))):]:
        print("   " + ln)

    # --- targets
    ratio = t_wa / t_xa
    targets = [
        (f"warm flutter point, structure afresh (a) <= {TARGET_MS:g} ms",
         f"{t_wa * 1e3:.1f} ms", t_wa * 1e3 <= TARGET_MS),
        (f"warm flutter point, new flight condition (a') <= {TARGET_MS:g} ms",
         f"{t_wf * 1e3:.1f} ms", t_wf * 1e3 <= TARGET_MS),
        (f"collocation warm / exact Newton <= {TARGET_RATIO:g}", f"{ratio:.2f}x",
         ratio <= TARGET_RATIO),
        (f"same (kn, lambda) as the exact Newton within {MATCH_RTOL:g}",
         f"{max(d_kn, d_lam):.1e}", matched),
    ]
    load_end = "%.2f %.2f %.2f" % os.getloadavg()
    print("\ntargets:")
    for label, value, ok in targets:
        print(f"  {'PASS' if ok else 'FAIL'}  {label:62s} {value}")
    if t_wa * 1e3 > TARGET_MS:
        print(f"  10 ms target missed by a factor {t_wa * 1e3 / TARGET_MS:.1f}")
    if ratio > TARGET_RATIO:
        print(f"  2x target missed: ratio {ratio:.2f} (collocation {t_wa * 1e3:.1f} ms, "
              f"exact {t_xa * 1e3:.1f} ms)")
    print(f"load average at start {info['load']}, at end {load_end}")

    cmd = "OPENBLAS_NUM_THREADS=1 python benchmarks/spanwise.py" + (
        f" --reps {reps}" if reps != 20 else "")
    md = [f"Measured {info['date']} with `{cmd}` on {info['cpu']} ({info['cores']} cores, "
          f"shared; load average {info['load']} at start, {load_end} at end), Python "
          f"{info['python']}, NumPy {info['numpy']}, SciPy {info['scipy']}, CasADi "
          f"{info['casadi']}, BLAS 1 thread.  Median (min) of {reps} repetitions.",
          "",
          "| quantity | median [ms] | min [ms] | notes |",
          "|---|---:|---:|---|",
          f"| cold `flutter(problem)`, graphs built in the call | {t_cold * 1e3:.0f} | — | "
          f"V_F = {cold.speed:.4f} m/s, ω_F = {cold.omega:.4f} rad/s, error estimate "
          f"{cold.error_estimate:.1e}, N = {cold.nodes} |",
          f"| `flutter(problem)` again, graphs cached | {t_cold2 * 1e3:.0f} | — | one call |",
          f"| (a) `dynamic_operator(problem, reuse_flexibility=False)` | {t_op * 1e3:.2f} | {t_op_min * 1e3:.2f} | |",
          f"| (a) `newton_flutter(op, kn0, λ0, f0)` | {t_nw * 1e3:.2f} | {t_nw_min * 1e3:.2f} | "
          f"{iters} Newton it. |",
          f"| **(a) warm flutter point, together** | **{t_wa * 1e3:.2f}** | {t_wa_min * 1e3:.2f} | |",
          f"| (a') `dynamic_operator(problem)`, flexibility reused | {t_of * 1e3:.2f} | "
          f"{t_of_min * 1e3:.2f} | same structure as the start point |",
          f"| **(a') warm point at a new flight condition, together** | **{t_wf * 1e3:.2f}** | "
          f"{t_wf_min * 1e3:.2f} | same (kn, λ) bit for bit: {same_point} |",
          f"| (b) `dynamic_pieces(problem)` | {t_pc * 1e3:.2f} | {t_pc_min * 1e3:.2f} | |",
          f"| (b) `piecewise.complex_root` | {t_xn * 1e3:.2f} | {t_xn_min * 1e3:.2f} | "
          f"{it_x} Newton it., {n_det} determinants |",
          f"| **(b) exact Newton, together** | **{t_xa * 1e3:.2f}** | {t_xa_min * 1e3:.2f} | |",
          "",
          f"(a) vs (b): |Δkn|/kn = {d_kn:.1e}, |Δλ|/λ = {d_lam:.1e}; collocation error "
          f"estimate {cold.error_estimate:.1e}.  Ratio (a)/(b) = {ratio:.2f}.",
          "",
          "| part of the warm path | median [ms] |",
          "|---|---:|"]
    md += [f"| {label.strip()} | {tm * 1e3:.2f} |" for label, tm in breakdown]
    md += ["", "| target | measured | result |", "|---|---:|---|"]
    md += [f"| {label} | {value} | {'PASS' if ok else 'FAIL'} |" for label, value, ok in targets]
    print("\n--- markdown ---\n" + "\n".join(md) + "\n--- end markdown ---")
    print(f"\ntotal run time {time.perf_counter() - t_start:.1f} s")
    return 0 if matched else 1


if __name__ == "__main__":
    sys.exit(main())
