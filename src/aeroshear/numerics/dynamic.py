r"""Numeric evaluation of the collocated dynamic operator (NumPy side of the graphs).

For one problem and mesh, :class:`DynamicOperator` holds the flexibility
``G = C L0⁻¹ P`` (load channels → outputs H, θ, H' at the nodes), the inertia block
``Mi`` and a function for the aerodynamic block ``T(k)`` (pressure form, complex), all
evaluated from the same CasADi graphs that the Newton solver uses
(:func:`~aeroshear.numerics.collocation.dynamic_collocation`).  The dynamic problem is

    f + (λ Mi ⊗ I + Qn T(k) ⊗ I) G f = 0,     λ = ω² m l⁴/EI,   Qn = ρU²b l³/EI,

and its special cases are eigenproblems solved here:

* free vibration (Qn = 0): ``(Mi ⊗ I) G f = -(1/λ) f``;
* k-method (fixed k, loads ∝ ω²): ``[(Mi + T(k)/(π μ k² l/b)) ⊗ I] G f = -(1/λ) f``;
* p-k at fixed speed (λ = -p̂², p̂ = p t_ref): ``(I + Qn (T(k) ⊗ I) G) f = p̂² (Mi ⊗ I) G f``;
* divergence from the dynamic operator (p = 0): ``-(T(0) ⊗ I) G f = (1/Qn) f``.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from ..physics import equations as eq
from ..physics.aero_unsteady import aero_inputs
from .collocation import coefficient_function, dynamic_collocation, nodewise_numpy
from .finite import require_finite

__all__ = ["DynamicOperator", "Sections", "dynamic_operator", "sections_of"]


@dataclass(frozen=True)
class DynamicOperator:
    """Numeric collocated dynamic operator of one problem on one mesh.

    Attributes
    ----------
    dynamics : Dynamics
    N : int
    k : ndarray
        Static coefficient vector (:data:`~aeroshear.physics.equations.COEFFICIENTS` at every
        coefficient point, :func:`~aeroshear.numerics.collocation.coefficient_function`).
    dk : dict
        Dynamic coefficients at the root
        (:data:`~aeroshear.physics.equations.DYNAMIC_COEFFICIENTS`); the reference
        quantities ``mu``, ``b_over_l``, ``t_ref``, ``mach_normal`` hold along the span.
    G : ndarray (n_out NL × n_ch NL)
        Flexibility from the load channels to the outputs at the load nodes.
    Z : ndarray
        Full collocation state from the loads, ``Y = Z f``.
    Mi : ndarray
        Inertia blocks: (n_ch × n_out) for a uniform wing, else (n_ch × n_out × NL) node
        by node (stores included).
    dkvec : ndarray
        The whole dynamic coefficient vector (every point, then the stores).
    sections : Sections or None
        The distinct sections of the distributed load nodes (non-uniform wings).
    """

    dynamics: eq.Dynamics
    N: int
    k: np.ndarray
    dk: dict
    G: np.ndarray
    Z: np.ndarray
    Mi: np.ndarray
    dkvec: np.ndarray
    sections: "Sections | None" = None

    @property
    def graphs(self):
        return dynamic_collocation(self.dynamics, self.N)

    @property
    def eta(self) -> np.ndarray:
        return self.graphs.eta

    @property
    def mesh(self):
        return self.graphs.mesh

    @property
    def n_load(self) -> int:
        """Number of load nodes NL."""
        return self.G.shape[1] // len(self.dynamics.channels)

    @property
    def nf(self) -> int:
        return self.G.shape[1]

    @property
    def uniform(self) -> bool:
        return self.Mi.ndim == 2

    def T_dT(self, kn: float) -> tuple[np.ndarray, np.ndarray]:
        """The aerodynamic blocks at kn and their derivative with respect to kn (node by node
        for a non-uniform wing: (n_ch × n_out × NL), zero at the store nodes).

        Each distinct section (the coefficients of a load node; a piecewise-constant bay
        is one section) is evaluated once, at its local reduced frequency ``kn c/c_r``
        (:func:`~aeroshear.numerics.collocation.section_blocks`), and ``∂T/∂kn`` carries
        the chain factor ``c/c_r``.
        """
        if self.uniform:
            Tr, Ti, dTr, dTi = (np.array(v) for v in self.graphs.blocks_all_fn(
                self.k, self.dkvec, kn))
            T = (Tr + 1j * Ti).reshape(*self.Mi.shape[:2], -1)
            dT = (dTr + 1j * dTi).reshape(*self.Mi.shape[:2], -1)
            return T[:, :, 0], dT[:, :, 0]
        sec = self.sections
        _, Tr, Ti, dTr, dTi = sec.function(*sec.args, kn * sec.chord_ratio)
        nch, nout, NL = self.Mi.shape
        T = np.zeros((nch * nout, NL), complex)
        dT = np.zeros((nch * nout, NL), complex)
        n = len(sec.inverse)
        T[:, :n] = (Tr.full() + 1j * Ti.full())[:, sec.inverse]
        dT[:, :n] = (dTr.full() + 1j * dTi.full())[:, sec.inverse] * sec.node_ratio
        return T.reshape(nch, nout, NL), dT.reshape(nch, nout, NL)

    def flutter_newton(self, kn: float, lam: float, f: np.ndarray, c: np.ndarray, *,
                       abstol: float = 1e-12, max_iter: int = 40):
        r"""Newton on the bordered flutter system in (k_n, λ) (NumPy, exact derivatives).

        The flutter equations ``A(k_n, λ) f = 0``, ``cᴴ f = 1`` with
        ``A = I + (λ KM + Qn(k_n, λ) KT(k_n)) G`` (docs/theory.md §10) are solved by the
        bordered-matrix method (Govaerts, *Numerical Methods for Bifurcations of Dynamical
        Equilibria*, SIAM 2000, §3.2): with a border b,

            [A  b] [f]   [0]
            [cᴴ 0] [s] = [1],

        ``s(k_n, λ)`` vanishes exactly where A is singular, and then ``A f = 0``,
        ``cᴴ f = 1``.  Its derivatives are ``∂s/∂p = -ψᴴ (∂A/∂p) f`` with ψ from the
        adjoint bordered system ``[ψᴴ φ] M = [0 1]``: ``∂A/∂λ f = (KM + (Qn/λ) KT) G f``,
        ``∂A/∂k_n f = Qn (-2/k_n KT + ∂KT/∂k_n) G f``.  Newton on the two real
        equations ``Re s = Im s = 0`` in the two real unknowns (k_n, λ).  The border is
        b = c in the first iteration and the first adjoint vector ψ after it (an
        approximate left null vector, which keeps M well conditioned at the root); the
        bordered matrices of successive iterations are then close, and each is solved by
        refinement with the last LU factorization when that reaches rounding level
        (:class:`_BorderedSolver`), else factorized afresh.  Stops when the unbordered
        residual ``max |A f| = |s| max|b|`` is below ``abstol``.  The guess f enters
        through the normalization c only (the method needs no guess of the vector).

        Returns
        -------
        (kn, lam, f, iterations, residual)
            ``residual = ‖A f‖ / ‖f‖`` at the returned point (evaluated, not inferred).

        Raises
        ------
        NumericalError
            No convergence in ``max_iter`` steps, or a non-finite iterate.
        """
        from ..errors import NumericalError

        mu, bl = self.dk["mu"], self.dk["b_over_l"]
        c = np.asarray(c, complex)
        m = len(c)
        B = self._B
        G3 = self._G3
        border = c.copy()
        M = np.zeros((m + 1, m + 1), complex)
        M[m, :m] = c.conj()
        e = np.zeros(m + 1, complex)
        e[m] = 1.0
        solver = _BorderedSolver()
        why = f"no convergence in {max_iter} iterations"
        for it in range(1, max_iter + 1):
            T, dT = self.T_dT(kn)
            Qn = eq.Qn_harmonic(lam, kn, mu, bl)
            # B and G are finite (dynamic_operator checks them): A is finite iff these are
            if not (np.isfinite(Qn) and np.isfinite(T).all() and np.isfinite(dT).all()):
                why = f"non-finite operator at iteration {it}"
                break
            TG = self.kron_T_G(T)
            A = M[:m, :m]                     # A = I + λ B + Qn (T ⊗ I) G, in place in M
            np.multiply(TG, Qn, out=A)
            A += lam * B
            A[np.diag_indices(m)] += 1.0
            M[:m, m] = border
            solver.update(M, reuse=it != 2)       # iteration 2 has a new border
            z = solver.solve(e)
            x, s = z[:m], z[m]
            if abs(s) * np.max(np.abs(border)) <= abstol:
                res = float(np.linalg.norm(A @ x) / np.linalg.norm(x))
                return kn, lam, x, it - 1, res
            psi = solver.solve(e, adjoint=True)[:m]
            TGx = TG @ x
            spec = "co,ol->cl" if dT.ndim == 2 else "col,ol->cl"
            dTGx = np.einsum(spec, dT, G3 @ x).ravel()
            s_lam = -np.vdot(psi, B @ x + (Qn / lam) * TGx)
            s_kn = -np.vdot(psi, Qn * (-2.0 / kn * TGx + dTGx))
            J = np.array([[s_kn.real, s_lam.real], [s_kn.imag, s_lam.imag]])
            try:
                step = np.linalg.solve(J, [-s.real, -s.imag])
            except np.linalg.LinAlgError:
                why = f"singular (k_n, λ) Jacobian at iteration {it}"
                break
            if not np.all(np.isfinite(step)):
                why = f"non-finite Newton step at iteration {it}"
                break
            kn, lam = kn + step[0], lam + step[1]
            if it == 1:   # the first adjoint vector: a border that keeps M well conditioned
                border = psi / np.linalg.norm(psi)
        raise NumericalError("flutter Newton iteration did not converge",
                             {"k_normal": float(kn), "lambda": float(lam), "reason": why,
                              "nodes": self.N})

    def T(self, kn: float) -> np.ndarray:
        """Complex pressure-form aerodynamic blocks at the normal reduced frequency kn
        (of the root chord): one block for a uniform wing, else one per load node."""
        if self.uniform:   # the seed's path: numeric aerodynamic inputs, one block
            nd = len(eq.DYNAMIC_COEFFICIENTS)
            ua = aero_inputs(self.dynamics.unsteady, float(self.dk["mach_normal"]), kn)
            _, Tr, Ti = self.graphs.blocks_fn(self.k, self.dkvec[:nd], ua, kn)
            return np.array(Tr) + 1j * np.array(Ti)
        return self.T_dT(kn)[0]

    def kron(self, B: np.ndarray) -> np.ndarray:
        """Node-wise block operator: ``B ⊗ I_NL`` for one block, ``Σ E_ab ⊗ diag(B_ab)``
        for node-by-node blocks."""
        return nodewise_numpy(B, self.n_load)

    # --- eigenproblems ------------------------------------------------------------
    def modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Free vibration: ascending λ = ω² m l⁴/EI > 0 and load eigenvectors f (columns)."""
        lam, V = self._modes
        return lam.copy(), V.copy()

    @cached_property
    def _modes(self) -> tuple[np.ndarray, np.ndarray]:
        A = self.kron(self.Mi) @ self.G
        z, V = np.linalg.eig(A)
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = -1.0 / z
        keep = np.isfinite(lam) & (lam.real > 0) & (np.abs(lam.imag) <= 1e-8 * np.abs(lam))
        lam, V = lam[keep].real, V[:, keep].real
        order = np.argsort(lam)
        return lam[order], V[:, order]

    def k_method(self, kn: float) -> tuple[np.ndarray, np.ndarray]:
        """k-method eigenvalues at kn: complex λ (artificial damping) and eigenvectors."""
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            s = eq.Qn_harmonic(1.0, kn, self.dk["mu"], self.dk["b_over_l"])   # Qn per unit λ
            T = self.T(kn)
        require_finite("k-method: the aerodynamic operator", {"k_normal": kn},
                       Qn_per_lambda=s, T=T)
        A = self.kron(self.Mi + s * T) @ self.G
        z, V = np.linalg.eig(A)
        keep = np.abs(z) > 1e-12 * np.max(np.abs(z))   # z = 0: the inertia-free root loads
        return -1.0 / z[keep], V[:, keep]

    @cached_property
    def _B(self) -> np.ndarray:
        return self.kron_T_G(self.Mi)

    @cached_property
    def _G3(self) -> np.ndarray:
        """G as (n_out × NL × n_f): the rows of output o at the load nodes."""
        return self.G.reshape(-1, self.n_load, self.G.shape[1])

    @cached_property
    def _G_nodes(self) -> np.ndarray:
        """G as (NL × n_out × n_f), complex: the outputs of each load node together."""
        return np.ascontiguousarray(self._G3.transpose(1, 0, 2), dtype=complex)

    def kron_T_G(self, T: np.ndarray) -> np.ndarray:
        """``(T ⊗ I) G`` (node-wise T: ``Σ_o diag(T_co) G_o``) from the row blocks of G (no
        Kronecker product formed); T real or complex, one block or node by node."""
        if T.ndim == 2 or not np.iscomplexobj(T):
            spec = "co,olf->clf" if T.ndim == 2 else "col,olf->clf"
            out = np.einsum(spec, T, self._G3)
        else:   # node by node: one (n_ch × n_out) @ (n_out × n_f) product per load node
            out = np.matmul(T.transpose(2, 0, 1), self._G_nodes).transpose(1, 0, 2)
        return out.reshape(-1, out.shape[2])

    def pk_eig(self, Qn: float, kn: float) -> tuple[np.ndarray, np.ndarray]:
        """All finite p̂ (Im ≥ 0 branch) and eigenvectors of the p-k problem at (Qn, kn).

        ``A f = p̂² B f`` is solved as ``A⁻¹ B f = (1/p̂²) f``: B = (Mi ⊗ I) G is
        singular (the loads at the root node carry no inertia), so its zero
        eigenvalues (p̂ = ∞) are dropped.
        """
        T = self.T(kn)
        require_finite("p-k: the aerodynamic operator", {"Qn": Qn, "k_normal": kn}, Qn=Qn, T=T)
        A = np.eye(self.nf) + Qn * self.kron_T_G(T)
        mu, V = np.linalg.eig(np.linalg.solve(A, self._B))
        keep = np.abs(mu) > 1e-12 * np.max(np.abs(mu))
        nu, V = 1.0 / mu[keep], V[:, keep]
        p = np.sqrt(nu.astype(complex))
        p = np.where(p.imag < 0, -p, p)
        return p, V

    def divergence_Qn(self) -> np.ndarray:
        """Positive real Qn where the dynamic operator is singular at ω → 0 (ascending)."""
        z = np.linalg.eigvals(-self.kron(self.T(0.0)) @ self.G)
        real = np.abs(z.imag) <= 1e-9 * np.maximum(np.abs(z), 1e-300)
        # eigenvalues at rounding level (|z| ~ 1e-16 max|z|) are not roots: Qn ~ 1e15
        big = z.real > 1e-12 * np.max(np.abs(z))
        Q = 1.0 / z[real & big].real
        return np.sort(Q)

    # --- conversions ----------------------------------------------------------------
    def omega(self, lam) -> np.ndarray:
        """ω [rad/s] from λ."""
        return np.sqrt(np.asarray(lam)) / self.dk["t_ref"]

    def lam_of_omega(self, omega) -> np.ndarray:
        return (np.asarray(omega) * self.dk["t_ref"]) ** 2

    def state(self, f: np.ndarray) -> np.ndarray:
        """Collocation state (nodes × n) of load vector f (complex allowed)."""
        n = self.dynamics.structure.n_states
        return (self.Z @ f).reshape(n, self.mesh.size).T


class _BorderedSolver:
    """Solves with a sequence of nearby matrices, refactoring only when needed.

    :meth:`update` sets the current matrix M.  If the last LU factorization is of another
    (nearby) matrix, :meth:`solve` refines with it, ``z ← z + LU⁻¹ (b - M z)``, and accepts
    z once the residual is at rounding level, ``‖b - M z‖∞ <= 8 ε ‖M‖∞ ‖z‖∞`` (a
    backward-stable solution with M itself, as accurate as a fresh LU); otherwise (no
    contraction within four corrections) it factorizes M (LAPACK getrf).  ``update(M,
    reuse=False)`` factorizes at once (a matrix far from the last one).  ``adjoint=True``
    solves with ``Mᴴ``.
    """

    def __init__(self):
        self.lu = None
        self.M = None
        self.exact = False      # the stored LU is of the current M

    def update(self, M: np.ndarray, reuse: bool = True) -> None:
        self.M = M
        self.tol = {}
        if self.lu is None or not reuse:
            self._factor()
        else:
            self.exact = False

    def _factor(self) -> None:
        from scipy.linalg import lapack

        getrf, self._getrs = lapack.get_lapack_funcs(("getrf", "getrs"), (self.M,))
        lu, piv, info = getrf(self.M)
        if info < 0:
            raise ValueError(f"LAPACK getrf: illegal argument {-info}")
        self.lu = (lu, piv)      # info > 0 (an exactly singular U) gives non-finite solves
        self.exact = True

    def _lu_solve(self, b: np.ndarray, trans: int) -> np.ndarray:
        x, info = self._getrs(*self.lu, b, trans=trans)
        if info != 0:
            raise ValueError(f"LAPACK getrs: illegal argument {-info}")
        return x

    def solve(self, b: np.ndarray, adjoint: bool = False) -> np.ndarray:
        trans = 2 if adjoint else 0
        if not self.exact:
            op = self.M.conj().T if adjoint else self.M
            if adjoint not in self.tol:    # 8 ε ‖op‖∞ (‖Mᴴ‖∞ is the largest column sum of M)
                self.tol[adjoint] = 8.0 * np.finfo(float).eps * np.max(
                    np.sum(np.abs(self.M), axis=0 if adjoint else 1))
            tol = self.tol[adjoint]
            z = self._lu_solve(b, trans)
            for _ in range(4):
                r = b - op @ z
                if np.max(np.abs(r)) <= tol * np.max(np.abs(z)):
                    return z
                z = z + self._lu_solve(r, trans)
            self._factor()
        return self._lu_solve(b, trans)


@dataclass(frozen=True)
class Sections:
    """The distinct sections of the distributed load nodes of a non-uniform wing.

    Attributes
    ----------
    k, dk : ndarray (COEFFICIENTS × n), (DYNAMIC_COEFFICIENTS × n)
        Coefficients of each distinct section.
    chord_ratio : ndarray (n)
        c/c_r of each section: its reduced frequency is kn c/c_r.
    inverse : ndarray (n_dist)
        Section of every distributed load node.
    node_ratio : ndarray (n_dist)
        c/c_r at every distributed load node.
    function : casadi.Function
        :func:`~aeroshear.numerics.collocation.section_blocks` for n sections.
    """

    k: np.ndarray
    dk: np.ndarray
    chord_ratio: np.ndarray
    inverse: np.ndarray
    node_ratio: np.ndarray
    function: object

    @cached_property
    def args(self) -> tuple:
        """``k`` and ``dk`` as CasADi matrices, converted once (``function`` is called at
        every Newton iteration)."""
        import casadi as ca

        return ca.DM(self.k), ca.DM(self.dk)


def sections_of(dyn, N: int, kvec: np.ndarray, dkvec: np.ndarray) -> Sections:
    """Group the distributed load nodes by identical coefficients (one section per
    piecewise-constant bay, one per node where the wing varies continuously)."""
    from .collocation import COEFFICIENTS, load_nodes, section_blocks

    st = dyn.structure
    nc, nd = len(COEFFICIENTS), len(eq.DYNAMIC_COEFFICIENTS)
    nodes = load_nodes(st, N)
    nodes = nodes[:len(nodes) - len(st.layout.stores)]   # the distributed load nodes
    npts = len(kvec) // nc
    K = kvec.reshape(npts, nc)[nodes]
    DK = dkvec[:nd * npts].reshape(npts, nd)[nodes]
    first, inverse = _distinct_rows(np.hstack([K, DK]))
    icr = COEFFICIENTS.index("chord_ratio")
    return Sections(K[first].T.copy(), DK[first].T.copy(), K[first, icr].copy(), inverse,
                    K[:, icr].copy(), section_blocks(dyn, len(first)))


def _distinct_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the first occurrence of each distinct row (bit for bit equal), in order of
    appearance, and the distinct row of every row."""
    seen: dict[bytes, int] = {}
    first, inverse = [], np.empty(len(rows), dtype=np.intp)
    for i, r in enumerate(np.ascontiguousarray(rows)):
        j = seen.setdefault(r.tobytes(), len(first))
        if j == len(first):
            first.append(i)
        inverse[i] = j
    return np.array(first, dtype=np.intp), inverse


def _inertia_blocks(dyn, kvec: np.ndarray, dkvec: np.ndarray, sections: Sections) -> np.ndarray:
    """Node-by-node inertia blocks (n_ch × n_out × NL) of a non-uniform wing: each distinct
    section's block at its nodes, then the stores' blocks."""
    from .collocation import COEFFICIENTS, store_blocks

    nch, nout = len(dyn.channels), dyn.n_outputs
    Ms = sections.function(*sections.args, 0.0 * sections.chord_ratio)[0].full()
    cols = [Ms[:, sections.inverse]]
    n_st = len(dyn.structure.layout.stores)
    if n_st:
        sk = dkvec[len(dkvec) - 3 * n_st:].reshape(n_st, 3).T
        cols.append(np.array(store_blocks(dyn, n_st)(kvec[:len(COEFFICIENTS)], sk)))
    return np.hstack(cols).reshape(nch, nout, -1)


@lru_cache(maxsize=64)
def _mapped_outputs(output_fn, count: int):
    return output_fn.map(count)


def _flexibility(g, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NumPy twin of ``flex_fn`` for a multi-domain wing: ``G = C L0⁻¹ P`` and ``Z = L0⁻¹ P``
    with a sparse LU of the assembled ``L0`` (:func:`~aeroshear.numerics.collocation.assemble`)."""
    from scipy.sparse.linalg import splu

    from .collocation import COEFFICIENTS, assemble, channel_rows, load_nodes

    dyn = g.dynamics
    st = dyn.structure
    L0, _, _ = assemble(st, g.N, k, sparse=True)
    rows = channel_rows(dyn, g.N)
    P = np.zeros((L0.shape[0], len(rows)), order="F")
    P[rows, np.arange(len(rows))] = g.channel_signs
    Z = splu(L0).solve(P)
    nodes = load_nodes(st, g.N)
    nn, n, nc = g.mesh.size, st.n_states, len(COEFFICIENTS)
    NL, nout = len(nodes), dyn.n_outputs
    K = k.reshape(-1, nc)[nodes].T                       # (nc × NL): the load nodes' points
    Cs = np.array(_mapped_outputs(g.output_fn, NL)(K)).reshape(nout, NL, n)   # C at each node
    # G[o NL + ℓ, :] = Σ_j C_ℓ[o, j] Z[j nn + node_ℓ, :]  (C is sparse: gather, not a product)
    G = np.zeros((nout * NL, Z.shape[1]))
    for j in range(n):
        w = Cs[:, :, j]                                  # (nout × NL)
        if np.any(w):
            G += (w[:, :, None] * Z[j * nn + nodes][None, :, :]).reshape(nout * NL, -1)
    return G, Z


_FLEXIBILITY: "OrderedDict[tuple, tuple[np.ndarray, np.ndarray]]" = OrderedDict()
_FLEXIBILITY_SIZE = 16


def _structural_flexibility(g, kvec: np.ndarray, reuse: bool = True
                            ) -> tuple[np.ndarray, np.ndarray]:
    """``(G, Z)`` of the structure with coefficients ``kvec`` on the mesh of ``g``
    (read-only arrays).

    The flexibility depends on the static coefficients only, not on the flight condition
    (density, speed, Mach) nor on the inertia, so a change of flight condition (a V-h or
    Mach sweep, a continuation in density) reuses it: the last ``_FLEXIBILITY_SIZE``
    results are kept, keyed on the exact bytes of ``kvec`` (a changed structure is a new
    key).  A uniform wing evaluates the graph ``flex_fn``, a multi-domain wing the sparse
    LU of :func:`_flexibility`.
    """
    key = (g.dynamics, g.N, kvec.tobytes())
    hit = _FLEXIBILITY.get(key) if reuse else None
    if hit is not None:
        _FLEXIBILITY.move_to_end(key)
        return hit
    if g.dynamics.structure.layout.uniform:
        G, Z = (np.array(v) for v in g.flex_fn(kvec))
    else:
        G, Z = _flexibility(g, kvec)
    for a in (G, Z):
        a.setflags(write=False)
    _FLEXIBILITY[key] = (G, Z)
    while len(_FLEXIBILITY) > _FLEXIBILITY_SIZE:
        _FLEXIBILITY.popitem(last=False)
    return G, Z


def dynamic_operator(problem, N: int | None = None, *,
                     reuse_flexibility: bool = True) -> DynamicOperator:
    """Evaluate the dynamic operator of ``problem`` on a mesh of degree N.

    ``reuse_flexibility=False`` recomputes the flexibility even when the structure is one
    of the last ones evaluated (:func:`_structural_flexibility`; the results are the same).
    """
    dyn = eq.dynamics_of(problem)
    N = N or problem.analysis.nodes
    g = dynamic_collocation(dyn, N)
    st = dyn.structure
    p = eq.design_parameters(problem)
    d = eq.dynamic_parameters(problem)
    pv = [p[nm] for nm in st.parameter_names]
    kvec = np.array(coefficient_function(st, N)(pv)).ravel()
    dkvec = np.array(g.dcoeff_fn(pv, [d[nm] for nm in dyn.parameter_names])).ravel()
    nd = len(eq.DYNAMIC_COEFFICIENTS)
    dk = {c: float(v) for c, v in zip(eq.DYNAMIC_COEFFICIENTS, dkvec[:nd])}
    diag = {"nodes": N, "parameters": p, "dynamic_parameters": d}
    nc = len(eq.COEFFICIENTS)
    require_finite("dynamic operator: the coefficients of the equations", diag,
                   coefficients=dict(zip(eq.COEFFICIENTS, kvec[:nc].tolist())),
                   dynamic_coefficients=dk, all_coefficients=kvec, all_dynamic=dkvec)
    G, Z = _structural_flexibility(g, kvec, reuse_flexibility)
    if st.layout.uniform:
        KM = np.array(g.nodewise_fn(kvec, dkvec, 0.0)[0])
        Mi = KM[::g.n_load, ::g.n_load]
        sections = None
    else:
        sections = sections_of(dyn, N, kvec, dkvec)
        Mi = _inertia_blocks(dyn, kvec, dkvec, sections)
    require_finite("dynamic operator: the flexibility and inertia blocks", diag,
                   flexibility=G, inertia=Mi)
    return DynamicOperator(dyn, N, kvec, dk, G, Z, Mi, dkvec, sections)
