"""Accuracy of the collocation solver against the exact transfer matrix over a grid.

Grid (issue #2): E/G' ∈ {0, 1, 10, 30, 100}, sweep ∈ {-40, -30, -20, -10, 0, 10, 20} deg,
incompressible and compressible (M = 0.7), t/c ∈ {0.04, 0.08, 0.12}; AR = 6.67, ē = 0.1,
ν = 0.25, α0 = 5°, Table A.1 lift slope, default mesh (N = 24).

Prints the maximum relative error of the lowest divergence root Qn_D and of the tip
effective angle of attack (relative to its elastic part α_eff - α0, at 0.8 Qn_D or at
Qn = 5 for swept-back wings without divergence), and the largest ratio of true error
to the reported error estimate.

Run:  python benchmarks/accuracy.py
"""

from __future__ import annotations

import itertools
import math
import time

from aeroshear.analyses.divergence import divergence
from aeroshear.analyses.static import static_response
from aeroshear.model import Aero, Analysis, Flow, Plate, Problem, Wing


def plate(E1, sweep, tbar, comp):
    wing = Wing(semi_span=6.67 / 2, chord=1.0, sweep=math.radians(sweep), elastic_offset=0.1,
                section=Plate(1.0, E1, 0.25, tbar), dimensional=False)
    return Problem(wing=wing, aero=Aero(compressible=comp),
                   flow=Flow(mach=0.7 if comp else None, angle_of_attack=math.radians(5.0)),
                   analysis=Analysis(Qn_max=2e3))


def main() -> None:
    t0 = time.perf_counter()
    worst_q = worst_a = worst_ratio = 0.0
    n_div = n_none = 0
    for E1, sweep, comp, tbar in itertools.product((0.0, 1.0, 10.0, 30.0, 100.0),
                                                   (-40, -30, -20, -10, 0, 10, 20),
                                                   (False, True), (0.04, 0.08, 0.12)):
        pr = plate(E1, sweep, tbar, comp)
        col = divergence(pr)
        if col.found:
            q = col.roots[0].Qn
            ex = divergence(pr, backend="exact", Qn_max=1.5 * q).roots[0].Qn
            err = abs(q - ex) / ex
            worst_q = max(worst_q, err)
            worst_ratio = max(worst_ratio, abs(q - ex) / col.roots[0].error_estimate)
            Qs = 0.8 * q
            n_div += 1
        else:
            assert not divergence(pr, backend="exact").found
            Qs = 5.0
            n_none += 1
        a = static_response(pr, Qn=Qs).tip_alpha_eff
        b = static_response(pr, Qn=Qs, backend="exact").tip_alpha_eff
        worst_a = max(worst_a, abs(a - b) / abs(b - pr.flow.angle_of_attack))
    print(f"cases: {n_div + n_none} ({n_div} with divergence, {n_none} without below Qn_max)")
    print(f"max relative error of Qn_D vs exact transfer matrix:      {worst_q:.2e}")
    print(f"max relative error of tip alpha_eff - alpha0 vs exact:    {worst_a:.2e}")
    print(f"max |true error| / error estimate (Qn_D):                 {worst_ratio:.2f}")
    print(f"time: {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
