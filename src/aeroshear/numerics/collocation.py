"""Chebyshev collocation of the first-order BVP as CasADi graphs (multi-domain).

The first-order system of :mod:`aeroshear.physics.equations`,
``y' = (A0 + Qn A1) y + Qn g1`` with one homogeneous boundary condition per
state (root or tip), is collocated at the ``N + 1`` Chebyshev–Gauss–Lobatto
points of ``[0, 1]``: for state ``i`` the collocation equation at the end where
state ``i`` is prescribed is replaced by the boundary condition.  The result is
square and, since the system is affine in Qn,

``L(Qn) Y = Qn F``,  ``L(Qn) = L0 - Qn L1``.

A non-uniform wing (:mod:`aeroshear.physics.spanwise`) is collocated on one Chebyshev mesh
per sub-domain (:class:`Mesh`) with the coefficients evaluated at every node (variable
coefficients).  The sub-domains are joined exactly: for a state prescribed at the root the
dropped equation at the left end of a sub-domain becomes continuity with the right end of the
previous one, for a state prescribed at the tip the dropped equation at its right end becomes
continuity with the left end of the next one, and a store's inertia enters the continuity
rows of the shear force and the torque as a point load (docs/theory.md §13).  A uniform wing
is one sub-domain with one coefficient point: the seed's operator, bit for bit.

Collocating the first-order system (not fourth derivatives) keeps the operator
well conditioned (docs/design.md, "Collocation").  Graphs are built once per (structure, N) and
cached; parameters (the design parameters of the problem) are symbolic inputs,
so exact derivatives come from CasADi's algorithmic differentiation and, for the
divergence root, from the implicit function theorem inside ``rootfinder``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import casadi as ca
import numpy as np

from .finite import require_finite
from ..physics.equations import (COEFFICIENTS, DYNAMIC_COEFFICIENTS, Qn_harmonic, Structure,
                                 alpha_eff_row, coefficients, system_matrices)
from ..physics.spanwise import local_values

__all__ = ["chebyshev", "Mesh", "mesh_of", "Collocation", "collocation", "barycentric_matrix",
           "aero_rows", "assemble", "condense_numpy", "DynamicCollocation",
           "dynamic_collocation", "channel_rows", "load_nodes", "bordered_complex_residual", "pk_graph",
           "coefficient_function", "alpha_rows", "aero_load_rows", "nodewise", "nodewise_numpy", "root_coefficients"]


def chebyshev(N: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev–Gauss–Lobatto nodes on [0, 1] (ascending) and differentiation matrix.

    Parameters
    ----------
    N : int
        Polynomial degree (N + 1 nodes).

    Returns
    -------
    eta : (N+1,) nodes, ``eta[0] = 0``, ``eta[N] = 1``.
    D : (N+1, N+1) matrix with ``(D f)(eta_k) = f'(eta_k)`` for polynomials of degree ≤ N.

    Notes
    -----
    Trefethen, *Spectral Methods in MATLAB* (2000), ch. 6, with the diagonal by
    the negative-sum trick; mapped from [-1, 1] by ``eta = (1 - x)/2``.
    """
    k = np.arange(N + 1)
    x = np.cos(np.pi * k / N)                 # descending on [-1, 1]
    c = np.where((k == 0) | (k == N), 2.0, 1.0) * (-1.0) ** k
    X = x[:, None] - x[None, :]
    Dx = (c[:, None] / c[None, :]) / (X + np.eye(N + 1))
    Dx -= np.diag(Dx.sum(axis=1))
    eta = (1.0 - x) / 2.0                    # ascending on [0, 1]
    D = -2.0 * Dx                            # d/deta = -2 d/dx
    return eta, D


def barycentric_matrix(eta_nodes: np.ndarray, eta_out: np.ndarray) -> np.ndarray:
    """Interpolation matrix from values at Chebyshev–Lobatto nodes to ``eta_out``.

    Barycentric formula (Berrut & Trefethen, SIAM Rev. 46, 2004) with the
    Lobatto weights; exact for polynomials of degree ≤ N.
    """
    N = len(eta_nodes) - 1
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = eta_out[:, None] - eta_nodes[None, :]
    exact = np.isclose(diff, 0.0, atol=1e-15)
    diff[exact] = 1.0
    M = w[None, :] / diff
    M /= M.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    M[rows] = exact[rows].astype(float)
    return M


#: Smallest polynomial degree of a sub-domain of a multi-domain mesh.
MIN_DOMAIN_DEGREE = 4


@dataclass(frozen=True)
class Mesh:
    """Multi-domain Chebyshev mesh: N + 1 Lobatto nodes on each sub-domain.

    Attributes
    ----------
    edges : tuple of float
        Sub-domain edges ``0 = η_0 < ... < η_S = 1``.
    N : int
        The requested polynomial degree (``analysis.nodes``): one domain has degree N;
        S > 1 sub-domains have degree :attr:`degree` each, ``max(4, 2 + ⌈3N/(S+2)⌉)``, so
        that the total number of nodes grows with N but not S times N, and the degree
        strictly grows when N grows by 8 (the finer mesh of every two-mesh error estimate)
        for up to 22 sub-domains.
    """

    edges: tuple[float, ...]
    N: int

    @property
    def degree(self) -> int:
        """Polynomial degree of every sub-domain."""
        S = len(self.edges) - 1
        return self.N if S == 1 else max(MIN_DOMAIN_DEGREE, 2 - (-3 * self.N // (S + 2)))

    @property
    def n_domains(self) -> int:
        return len(self.edges) - 1

    @property
    def size(self) -> int:
        """Number of nodes ``S (N + 1)``."""
        return self.n_domains * (self.degree + 1)

    def left(self, s: int) -> int:
        return s * (self.degree + 1)

    def right(self, s: int) -> int:
        return s * (self.degree + 1) + self.degree

    @cached_property
    def _grid(self):
        xi, D1 = chebyshev(self.degree)
        if self.n_domains == 1 and self.edges == (0.0, 1.0):
            return xi, D1, xi
        eta = np.concatenate([a + (b - a) * xi for a, b in zip(self.edges, self.edges[1:])])
        D = np.zeros((self.size, self.size))
        for s, (a, b) in enumerate(zip(self.edges, self.edges[1:])):
            i = self.left(s)
            D[i:i + self.degree + 1, i:i + self.degree + 1] = D1 / (b - a)
        return eta, D, xi

    @property
    def eta(self) -> np.ndarray:
        """All nodes, sub-domain after sub-domain (a breakpoint appears twice)."""
        return self._grid[0]

    @property
    def D(self) -> np.ndarray:
        """Block-diagonal differentiation matrix d/dη."""
        return self._grid[1]

    def domain(self, s: int) -> tuple[float, float]:
        return self.edges[s], self.edges[s + 1]

    def node_domains(self) -> list[tuple[float, float]]:
        """``(a, b)`` of the sub-domain of every node."""
        return [self.domain(s) for s in range(self.n_domains) for _ in range(self.degree + 1)]

    @property
    def load_nodes(self) -> np.ndarray:
        """Nodes that carry distributed loads: all but the right end of every sub-domain."""
        return np.array([self.left(s) + j for s in range(self.n_domains) for j in range(self.degree)])

    def resample(self, other: "Mesh") -> np.ndarray:
        """Matrix from values at these nodes to the nodes of ``other`` (same edges), sub-domain
        by sub-domain (exact for states that jump at a breakpoint)."""
        if other.edges != self.edges:
            raise ValueError("meshes with different sub-domains")
        xi_from, xi_to = self._grid[2], other._grid[2]
        B = barycentric_matrix(xi_from, xi_to)
        return np.kron(np.eye(self.n_domains), B)

    def interpolation(self, eta_out: np.ndarray) -> np.ndarray:
        """Matrix from values at the nodes to values at ``eta_out`` (len × size).

        Barycentric interpolation on the sub-domain that holds each point (the right one
        at a breakpoint, so that stepped quantities are right-continuous; the last one at
        η = 1).
        """
        eta_out = np.asarray(eta_out, dtype=float)
        if self.n_domains == 1:
            return barycentric_matrix(self.eta, eta_out)
        xi = self._grid[2]
        M = np.zeros((len(eta_out), self.size))
        for r, x in enumerate(eta_out):
            s = int(np.searchsorted(self.edges, x, side="right")) - 1
            s = min(max(s, 0), self.n_domains - 1)
            a, b = self.domain(s)
            i = self.left(s)
            M[r, i:i + self.degree + 1] = barycentric_matrix(xi, np.array([(x - a) / (b - a)]))[0]
        return M


@lru_cache(maxsize=128)
def mesh_of(structure: Structure, N: int) -> Mesh:
    """The mesh of a structure's layout with degree N per sub-domain."""
    return Mesh(structure.layout.edges, N)


def _points(structure: Structure, mesh: Mesh):
    """Coefficient points: ``[None]`` (one point, uniform wing) or ``(a, b, η)`` per node."""
    if structure.layout.uniform:
        return [None]
    return [(a, b, float(x)) for (a, b), x in zip(mesh.node_domains(), mesh.eta)]


def _local(structure: Structure, pd: dict, point):
    return None if point is None else local_values(structure.layout, pd, *point)


@lru_cache(maxsize=128)
def coefficient_function(structure: Structure, N: int) -> ca.Function:
    """p → k: the coefficients at every coefficient point of the mesh (SX, cached).

    ``k`` stacks :data:`~aeroshear.physics.equations.COEFFICIENTS` point after point: one
    point for a uniform wing, one per node otherwise (:func:`root_coefficients` reads the
    root's).
    """
    names = structure.parameter_names
    p_sx = ca.SX.sym("p", len(names))
    pd = {nm: p_sx[i] for i, nm in enumerate(names)}
    ks = []
    for pt in _points(structure, mesh_of(structure, N)):
        kd = coefficients(structure, pd, _local(structure, pd, pt))
        ks += [kd[c] for c in COEFFICIENTS]
    return ca.Function("coefficients", [p_sx], [ca.vertcat(*ks)], ["p"], ["k"])


def root_coefficients(k) -> dict:
    """The coefficients at the root (first point) of a coefficient vector, by name."""
    k = np.asarray(k, dtype=float).ravel()
    return dict(zip(COEFFICIENTS, k[:len(COEFFICIENTS)].tolist()))


def _node_columns(A, rows_cols, npts: int, n_cols: int):
    """Per-node values of the entries ``rows_cols`` of a horizontally stacked matrix."""
    return {(a, b): A[a, [b + n_cols * i for i in range(npts)]].T for a, b in rows_cols}


def nodewise(values: dict, shape: tuple[int, int], count: int, sel=None):
    """Node-wise block operator ``Σ E_ab ⊗ diag(v_ab)`` (CasADi).

    Parameters
    ----------
    values : dict
        ``{(a, b): column of the entry (a, b) at every node}`` (MX/SX, length ``count``).
    shape : (rows, cols) of the small blocks.
    count : number of nodes.
    sel : DM or None
        Optional (count × n) selection applied on the right of every diagonal block.
    """
    out = None
    for (a, b), v in values.items():
        E = np.zeros(shape)
        E[a, b] = 1.0
        blk = ca.diag(v) if sel is None else ca.mtimes(ca.diag(v), sel)
        term = ca.kron(ca.DM(E), blk)
        out = term if out is None else out + term
    return out


def nodewise_numpy(B: np.ndarray, count: int) -> np.ndarray:
    """NumPy node-wise block operator: ``B ⊗ I`` for one block, ``Σ E_ab ⊗ diag(B[a,b,:])``
    for blocks given node by node (``B.shape == (rows, cols, count)``)."""
    if B.ndim == 2:
        return np.kron(B, np.eye(count))
    r, c, n = B.shape
    out = np.zeros((r * n, c * n), dtype=B.dtype)
    idx = np.arange(n)
    for a in range(r):
        for b in range(c):
            out[a * n + idx, b * n + idx] = B[a, b, :]
    return out


@lru_cache(maxsize=64)
def _masks(structure: Structure, N: int):
    """Interior mask (size × n) and the constant constraint rows (BCs and continuity);
    cached: read-only arrays."""
    mesh = mesh_of(structure, N)
    n, nn, S = structure.n_states, mesh.size, mesh.n_domains
    interior = np.ones((nn, n))
    C = np.zeros((n * nn, n * nn))
    for i in structure.root_states:
        for s in range(S):
            r = i * nn + mesh.left(s)
            interior[mesh.left(s), i] = 0.0
            C[r, r] = 1.0
            if s > 0:
                C[r, i * nn + mesh.right(s - 1)] = -1.0
    for i in structure.tip_states:
        for s in range(S):
            r = i * nn + mesh.right(s)
            interior[mesh.right(s), i] = 0.0
            C[r, r] = 1.0
            if s < S - 1:
                C[r, i * nn + mesh.left(s + 1)] = -1.0
    interior.setflags(write=False)
    C.setflags(write=False)
    return interior, C


def aero_rows(structure: Structure, N: int) -> np.ndarray:
    """Rows of the collocated operator where the aerodynamic operator L1 can be nonzero.

    The loads enter the equations of the shear force q and the torque τ (eqs
    2.56-2.57) at every node but the right end of each sub-domain (which holds a boundary or
    continuity condition).
    """
    mesh = mesh_of(structure, N)
    tau = 7 if structure.warping else 5
    return np.array([i * mesh.size + j for i in (3, tau) for j in mesh.load_nodes])


def condense_numpy(structure: Structure, N: int, L0: np.ndarray,
                   L1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NumPy twin of ``condense_fn`` for operators assembled by :func:`assemble`.

    Returns ``K = C L0⁻¹ P`` and ``Z = L0⁻¹ P`` with P selecting :func:`aero_rows`.
    """
    from scipy.linalg import lu_factor, lu_solve

    rows = aero_rows(structure, N)
    P = np.zeros((L0.shape[0], len(rows)))
    P[rows, np.arange(len(rows))] = 1.0
    Z = lu_solve(lu_factor(L0), P)
    return L1[rows, :] @ Z, Z


@lru_cache(maxsize=64)
def _mapped(structure: Structure, npts: int) -> ca.Function:
    return _matrices_function(structure).map(npts)


@lru_cache(maxsize=64)
def _matrices_function(structure: Structure) -> ca.Function:
    k_in = ca.SX.sym("k", len(COEFFICIENTS))
    kd = {c: k_in[i] for i, c in enumerate(COEFFICIENTS)}
    A0, A1, g1 = system_matrices(structure, kd)
    r = alpha_eff_row(structure, kd)
    return ca.Function("matrices", [k_in], [A0, A1, g1, r], ["k"], ["A0", "A1", "g1", "r"])


@lru_cache(maxsize=64)
def _pattern(structure: Structure, N: int):
    """Triplet pattern of the collocated operators (cached, read-only arrays).

    Returns ``(D_rows, D_cols, D_vals, K_rows, K_cols, K_node, K_entry, C_rows, C_cols,
    C_vals, w)``: the interior differentiation entries ``(I ⊗ D)`` (constraint rows
    dropped), the node-wise coefficient entries ``(a, b)`` of every structurally nonzero
    entry of ``A0``/``A1`` at every interior row (``K_entry`` = a n + b, ``K_node`` the
    node), the constraint rows C and the interior mask w (column-major vec).
    """
    mesh = mesh_of(structure, N)
    n, nn = structure.n_states, mesh.size
    interior, C = _masks(structure, N)
    w = interior.reshape(-1, order="F")
    D = mesh.D
    dr, dc = np.nonzero(D)
    rows = np.concatenate([i * nn + dr for i in range(n)])
    cols = np.concatenate([i * nn + dc for i in range(n)])
    vals = np.tile(D[dr, dc], n)
    keep = w[rows] != 0.0
    mf = _matrices_function(structure)
    nz = set(zip(*mf.sparsity_out(0).get_triplet())) | set(zip(*mf.sparsity_out(1).get_triplet()))
    nodes = np.arange(nn)
    kr, kc, kn_, ke = [], [], [], []
    for a, b in sorted(nz):
        r = a * nn + nodes
        sel = w[r] != 0.0
        kr.append(r[sel])
        kc.append((b * nn + nodes)[sel])
        kn_.append(nodes[sel])
        ke.append(np.full(int(sel.sum()), a * n + b))
    cr, cc = np.nonzero(C)
    out = (rows[keep], cols[keep], vals[keep], np.concatenate(kr), np.concatenate(kc),
           np.concatenate(kn_), np.concatenate(ke), cr, cc, C[cr, cc], w)
    for a in out:
        a.setflags(write=False)
    return out


def assemble(structure: Structure, N: int, k: np.ndarray, *, sparse: bool = False):
    """Numeric collocated operators ``L0, L1, F`` with ``(L0 - Qn L1) vec(Y) = Qn F``.

    Parameters
    ----------
    structure : Structure
    N : int
        Polynomial degree per sub-domain.
    k : ndarray
        Coefficients on this mesh (:func:`coefficient_function`).
    sparse : bool
        Return ``L0`` and ``L1`` as ``scipy.sparse`` CSC matrices (the same entries).

    Returns
    -------
    L0, L1 : ndarray (n S(N+1) × n S(N+1))
        Column-major vec; constraint rows hold the boundary and continuity conditions:
        ``L0 = W (I ⊗ D - K0) + C``, ``L1 = W K1`` with the node-wise coefficient blocks
        ``K = Σ E_ab ⊗ diag(A_ab(η_j))`` and W the interior rows.
    F : ndarray (n S(N+1))
    """
    mesh = mesh_of(structure, N)
    n, nn = structure.n_states, mesh.size
    nc = len(COEFFICIENTS)
    k = np.asarray(k, dtype=float).ravel()
    npts = len(k) // nc
    if npts == 1:
        A0, A1, g1 = (np.array(v) for v in _matrices_function(structure)(k)[:3])
        A0n = np.repeat(A0.reshape(-1, 1), nn, axis=1)            # (n n × nodes)
        A1n = np.repeat(A1.reshape(-1, 1), nn, axis=1)
        g1n = np.repeat(g1.reshape(-1, 1), nn, axis=1)
    else:   # one mapped call: (A0, A1, g1) of every point side by side
        A0c, A1c, g1c = (np.array(v) for v in _mapped(structure, npts)(
            k.reshape(npts, nc).T)[:3])
        A0n = A0c.reshape(n, npts, n).transpose(0, 2, 1).reshape(n * n, npts)
        A1n = A1c.reshape(n, npts, n).transpose(0, 2, 1).reshape(n * n, npts)
        g1n = g1c
    dr, dc, dv, kr, kc, knode, ke, cr, cc, cv, w = _pattern(structure, N)
    size = n * nn
    r0 = np.concatenate([dr, kr, cr])
    c0 = np.concatenate([dc, kc, cc])
    v0 = np.concatenate([dv, -A0n[ke, knode], cv])
    v1 = A1n[ke, knode]
    F = w * g1n.reshape(-1)
    if sparse:
        from scipy.sparse import csc_matrix
        L0, L1 = (csc_matrix((np.bincount(slot, weights=v, minlength=len(indices)),
                              indices.copy(), indptr.copy()), shape=(size, size))
                  for v, (slot, indices, indptr) in ((v0, _csc_slots(structure, N, 0)),
                                                     (v1, _csc_slots(structure, N, 1))))
        L0.eliminate_zeros()     # structural entries that are zero for these coefficients
        L1.eliminate_zeros()
        return L0, L1, F
    L0 = np.zeros((size, size))
    np.add.at(L0, (r0, c0), v0)
    L1 = np.zeros((size, size))
    L1[kr, kc] = v1
    return L0, L1, F


@lru_cache(maxsize=64)
def _csc_slots(structure: Structure, N: int, which: int):
    """CSC layout of the triplets of ``L0`` (``which = 0``) or ``L1`` (``which = 1``) of
    :func:`_pattern` (cached, read-only): the slot of every triplet among the distinct
    (row, column) pairs in column-major order, and the CSC ``indices`` and ``indptr``.
    The values of a matrix are then ``bincount(slot, weights=values)``: duplicates summed
    in triplet order, as ``np.add.at`` sums them in the dense assembly."""
    dr, dc, _, kr, kc, _, _, cr, cc, _, _ = _pattern(structure, N)
    size = structure.n_states * mesh_of(structure, N).size
    rows, cols = ((np.concatenate([dr, kr, cr]), np.concatenate([dc, kc, cc])) if which == 0
                  else (kr, kc))
    key = cols.astype(np.int64) * size + rows
    distinct, slot = np.unique(key, return_inverse=True)
    indices = (distinct % size).astype(np.int32)
    indptr = np.searchsorted(distinct // size, np.arange(size + 1)).astype(np.int32)
    out = (slot.ravel(), indices, indptr)
    for a in out:
        a.setflags(write=False)
    return out


def alpha_rows(structure: Structure, N: int, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows r (nodes × n) with ``α_eff = α0(η) + r · y`` at every node (eq 2.69), and
    ``α0(η)`` at every node [rad]: the root angle of attack plus the built-in twist."""
    mesh = mesh_of(structure, N)
    mf = _matrices_function(structure)
    nc = len(COEFFICIENTS)
    k = np.asarray(k, dtype=float).ravel()
    npts = len(k) // nc
    ia = COEFFICIENTS.index("alpha0")
    rows = np.array([np.array(mf(k[i * nc:(i + 1) * nc])[3]).ravel() for i in range(npts)])
    alpha0 = k[ia::nc]
    if npts == 1:
        return np.tile(rows, (mesh.size, 1)), np.full(mesh.size, alpha0[0])
    return rows, alpha0


@dataclass(frozen=True)
class Collocation:
    """Collocated static aeroelastic operator for one structure and mesh.

    Attributes
    ----------
    structure : Structure
    N : int
        Polynomial degree per sub-domain (N + 1 nodes per state and sub-domain).
    eta : ndarray
        Nodes on [0, 1] (sub-domain after sub-domain).
    D : ndarray
        Differentiation matrix.
    coeff_fn : casadi.Function
        design parameters p → coefficient vector k (:func:`coefficient_function`).
    matrices_fn : casadi.Function
        k at ONE point → (A0, A1, g1, r) with r the α_eff row (eq 2.69).
    residual_fn : casadi.Function
        (Y, Qn, k) → homogeneous residual L(Qn) Y (vector, size n S(N+1)).
    divergence_fn : casadi.Function
        (k, x0 = [w0; Qn0], c) → (Qn, Y, w): bordered Newton (``casadi.rootfinder``)
        on the condensed eigenproblem ``w = Qn K(k) w, cᵀw = 1`` with
        ``K = C L0⁻¹ P`` (aerodynamic rows only), and the full eigenvector
        ``Y = Qn L0⁻¹ P w``.  Differentiable in k (implicit function theorem).
    rows : ndarray
        The rows of the collocated operator that carry aerodynamic loads (q and τ
        interior rows), see :func:`aero_rows`.
    condense_fn : casadi.Function
        k → (K, Z): condensed operator ``K = C L0⁻¹ P`` and ``Z = L0⁻¹ P``.
    divergence_solver : casadi.Function
        The rootfinder inside ``divergence_fn``: x = [w; Qn], p = [vec(K); c].
    static_fn : casadi.Function
        (Qn, k) → Y solving ``L(Qn) Y = Qn F``.
    mesh : Mesh
    """

    structure: Structure
    N: int
    eta: np.ndarray
    D: np.ndarray
    coeff_fn: ca.Function
    matrices_fn: ca.Function
    residual_fn: ca.Function
    static_fn: ca.Function
    rows: np.ndarray
    condense_fn: ca.Function
    mesh: Mesh

    @property
    def divergence_fn(self) -> ca.Function:
        return _divergence_graphs(self.structure, self.N)[1]

    @property
    def divergence_solver(self) -> ca.Function:
        return _divergence_graphs(self.structure, self.N)[0]

    @property
    def n(self) -> int:
        return self.structure.n_states

    def coefficients(self, p) -> np.ndarray:
        """Numeric coefficient vector k of the design parameters p (``coeff_fn``).

        Raises
        ------
        NumericalError
            A coefficient is not finite (e.g. γ = EI/GJ overflows for EI = 1e300,
            GJ = 1e-300).
        """
        k = np.array(self.coeff_fn(p)).ravel()
        require_finite("the coefficients of the equations",
                       {"parameters": dict(zip(self.structure.parameter_names,
                                               np.asarray(p, float).ravel().tolist()))},
                       coefficients=dict(zip(COEFFICIENTS, k[:len(COEFFICIENTS)].tolist())),
                       all_coefficients=k)
        return k

    def condense(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Numeric ``(K, Z)`` of the condensed eigenproblem (``condense_fn``)."""
        K, Z = self.condense_fn(k)
        return np.array(K), np.array(Z)

    def loads(self, k: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Condensed variable ``w = C Y`` (aerodynamic rows of ``L1 Y``) of a collocation vector."""
        _, L1, _ = self.operators(k)
        return (L1 @ np.asarray(Y).ravel())[self.rows]

    def operators(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Numeric ``L0, L1, F`` with ``(L0 - Qn L1) vec(Y) = Qn F`` (column-major vec)."""
        return assemble(self.structure, self.N, k)


def _stacked(matrices_fn: ca.Function, k, npts: int):
    """(A0, A1, g1, r) of every point, stacked horizontally (MX/SX)."""
    if npts == 1:
        return matrices_fn(k)
    kk = ca.reshape(k, len(COEFFICIENTS), npts)
    return matrices_fn.map(npts)(kk)


def _operator_graph(structure: Structure, N: int, matrices_fn: ca.Function, k, Qn=None):
    """``L0`` (or ``L(Qn) = L0 - Qn L1``), ``L1`` and ``F`` as CasADi expressions of k."""
    mesh = mesh_of(structure, N)
    n, nn = structure.n_states, mesh.size
    npts = len(_points(structure, mesh))
    interior, C = _masks(structure, N)
    W = ca.DM(ca.Sparsity.triplet(n * nn, n * nn, *(2 * [[int(i) for i in np.flatnonzero(
        interior.reshape(-1, order="F"))]])), 1.0)
    Cm = ca.DM(ca.Sparsity.triplet(n * nn, n * nn, *[list(map(int, v)) for v in
                                                      np.nonzero(C)]),
               C[np.nonzero(C)].tolist())
    A0, A1, g1, _ = _stacked(matrices_fn, k, npts)
    In = ca.DM.eye(nn)
    if npts == 1:
        K0, K1 = ca.kron(A0, In), ca.kron(A1, In)
        Fv = ca.kron(g1, ca.DM.ones(nn, 1))
    else:   # the triplets of assemble(): O(nonzeros) graph, no Kronecker products
        return _operator_graph_triplets(structure, N, A0, A1, g1, npts, W, Qn)
    Dm = ca.kron(ca.DM.eye(n), ca.DM(mesh.D))
    L1 = ca.mtimes(W, K1)
    K = K0 if Qn is None else K0 + Qn * K1
    L = ca.mtimes(W, Dm - K) + Cm
    return L, L1, ca.mtimes(W, Fv)


def _operator_graph_triplets(structure: Structure, N: int, A0, A1, g1, npts: int, W, Qn):
    """Multi-domain ``L``, ``L1``, ``F`` of :func:`_operator_graph` from the triplet pattern
    of :func:`assemble` (:func:`_pattern`): the constant part ``W (I ⊗ D) + C`` as a DM and
    the coefficient entries ``-A_ab(η_j)`` gathered from the mapped matrices into one
    sparse MX (the same entries as the dense assembly)."""
    n = structure.n_states
    dr, dc, dv, kr, kc, knode, ke, cr, cc, cv, w = _pattern(structure, N)
    size = len(w)
    const = _triplet_dm(size, np.concatenate([dr, cr]), np.concatenate([dc, cc]),
                        np.concatenate([dv, cv]))
    # entry (a, b) of the point j's matrix sits at vec index (j n + b) n + a of the mapped
    # (n × n npts) output; the K triplets are sorted column-major, so the gathered values
    # are the nonzeros of their sparsity in order
    order = np.lexsort((kr, kc))
    a, b = ke[order] // n, ke[order] % n
    idx = ((knode[order] * n + b) * n + a).tolist()
    sp = ca.Sparsity.triplet(size, size, kr[order].tolist(), kc[order].tolist())
    v0 = ca.vec(ca.densify(A0))[idx]
    v1 = ca.vec(ca.densify(A1))[idx]
    Sym = ca.MX if isinstance(v0, ca.MX) else ca.SX
    K1 = Sym(sp, v1)
    K = Sym(sp, v0 if Qn is None else v0 + Qn * v1)
    Fv = ca.vec(ca.reshape(g1, n, npts).T)
    return const - K, K1, ca.mtimes(W, Fv)


def _triplet_dm(size: int, rows, cols, vals) -> ca.DM:
    """Sparse DM from triplets (duplicates summed)."""
    from scipy.sparse import coo_matrix

    M = coo_matrix((vals, (rows, cols)), shape=(size, size)).tocsc()
    M.sum_duplicates()
    M.sort_indices()
    sp = ca.Sparsity(size, size, M.indptr.tolist(), M.indices.tolist())
    return ca.DM(sp, M.data.tolist())


def aero_load_rows(structure: Structure, N: int, matrices_fn: ca.Function, k):
    """The aerodynamic rows ``C = L1[rows, :]`` of the collocated operator (CasADi, of k)."""
    _, L1, _ = _operator_graph(structure, N, matrices_fn, k)
    return L1[aero_rows(structure, N).tolist(), :]


@lru_cache(maxsize=64)
def collocation(structure: Structure, N: int) -> Collocation:
    """Build (once, cached) the CasADi graphs of the collocated operator.

    Parameters
    ----------
    structure : Structure
        Shape of the equations (plate/beam, warping, lift-slope branch, layout).
    N : int
        Polynomial degree; N + 1 Chebyshev nodes per state and sub-domain.
    """
    mesh = mesh_of(structure, N)
    n, nn = structure.n_states, mesh.size
    coeff_fn = coefficient_function(structure, N)
    nk = coeff_fn.size1_out(0)
    matrices_fn = _matrices_function(structure)

    # --- homogeneous residual L(Qn) Y of the full collocated system (SX), used to
    #     check every Newton solution
    Ysym = ca.SX.sym("Y", n * nn)
    Q = ca.SX.sym("Qn")
    k = ca.SX.sym("k", nk)
    L, _, _ = _operator_graph(structure, N, matrices_fn, k, Q)
    residual_fn = ca.Function("residual", [Ysym, Q, k], [ca.mtimes(L, Ysym)],
                              ["Y", "Qn", "k"], ["r"])

    # --- condensed bordered divergence system.
    # L(Qn) = L0 - Qn L1 with L1 = P C nonzero only on the m load rows of q and τ
    # (the aerodynamic loads).  With w = C Y, L0 Y = Qn P w gives Y = Qn Z w,
    # Z = L0⁻¹ P, and the eigenproblem condenses exactly to  w = Qn K w,  K = C Z
    # (m unknowns instead of n S(N + 1)).  Newton (rootfinder) runs on the
    # bordered condensed system  [w - Qn K w = 0, cᵀ w = 1]; L0 is factorized once
    # per solve, inside the graph, so derivatives with respect to k stay exact.
    rows = aero_rows(structure, N)
    m = len(rows)
    Pm = np.zeros((n * nn, m))
    Pm[rows, np.arange(m)] = 1.0
    kr = ca.MX.sym("k", nk)
    L0, _, _ = _operator_graph(structure, N, matrices_fn, kr)
    Cm = aero_load_rows(structure, N, matrices_fn, kr)
    Zr = ca.solve(L0, ca.DM(Pm), "csparse", {})
    Kr = ca.mtimes(Cm, Zr)
    condense_fn = ca.Function("condense", [kr], [Kr, Zr], ["k"], ["K", "Z"])

    # --- static response  L(Qn) Y = Qn F  (sparse assembled operator; one linear solve)
    Qs = ca.MX.sym("Qn")
    ks = ca.MX.sym("k", nk)
    Lfull, _, F = _operator_graph(structure, N, matrices_fn, ks, Qs)
    Ystat = ca.solve(Lfull, Qs * F, "csparse", {})
    static_fn = ca.Function("static", [Qs, ks], [Ystat], ["Qn", "k"], ["Y"])
    return Collocation(structure, N, mesh.eta, mesh.D, coeff_fn, matrices_fn, residual_fn,
                       static_fn, rows, condense_fn, mesh)


@lru_cache(maxsize=64)
def _divergence_graphs(structure: Structure, N: int):
    """(rootfinder, composed function) of the bordered condensed divergence system, built on
    first use."""
    c = collocation(structure, N)
    m = len(c.rows)
    nk = c.coeff_fn.size1_out(0)
    Sym = _residual_type(structure)
    wq = Sym.sym("x", m + 1)
    Ks = Sym.sym("K", m, m)
    cw = Sym.sym("c", m)
    gx = ca.vertcat(wq[:m] - wq[m] * ca.mtimes(Ks, wq[:m]), ca.dot(cw, wq[:m]) - 1.0)
    g_fn = ca.Function("bordered", [wq, ca.vertcat(ca.vec(Ks), cw)], [gx])
    opts = {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": 30, "linear_solver": "csparse",
            "error_on_fail": True}
    divergence_solver = ca.rootfinder("divergence", "newton", g_fn, opts)
    kr = ca.MX.sym("k", nk)
    x0 = ca.MX.sym("x0", m + 1)
    c0 = ca.MX.sym("c", m)
    Kd, Zd = c.condense_fn(kr)
    xs = divergence_solver(x0, ca.vertcat(ca.vec(Kd), c0))
    Yd = xs[m] * ca.mtimes(Zd, xs[:m])
    divergence_fn = ca.Function("divergence", [kr, x0, c0], [xs[m], Yd, xs[:m]],
                                ["k", "x0", "c"], ["Qn", "Y", "w"])
    return divergence_solver, divergence_fn


# --------------------------------------------------------------------------------------
# Dynamic operator (modes, flutter): the same collocated structure L0, condensed onto
# the load channels.  With L0 Y = P f and u = C Y at the nodes η_0..η_{N-1} of the load
# rows, the flexibility is G = C L0⁻¹ P and the dynamic problem is
#     f + (λ Mi ⊗ I + Qn T(k) ⊗ I) G f = 0        (docs/theory.md §8).
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DynamicCollocation:
    """Collocated dynamic operator for one :class:`~aeroshear.physics.equations.Dynamics` and mesh.

    Attributes
    ----------
    dynamics : Dynamics
    N : int
    eta : ndarray
        Mesh nodes on [0, 1]; loads and outputs live on the load nodes :attr:`load_eta`
        (every node but the right end of each sub-domain, then the store stations).
    dcoeff_fn : casadi.Function
        (p, d) → dk, dynamic coefficients (:data:`DYNAMIC_COEFFICIENTS` at every
        coefficient point, then (M̂, ŝ, Î) of every store).
    blocks_fn : casadi.Function
        (k, dk, ua, kn) → (Mi, T_re, T_im) at ONE point: the inertia and pressure-form
        aerodynamic blocks at the (local) reduced frequency kn.
    flex_fn : casadi.Function
        (k) → (Gf, Z): flexibility ``Gf = C L0⁻¹ P`` (n_out NL × n_ch NL) and
        ``Z = L0⁻¹ P`` (full state from the loads).
    flutter_solver : casadi.Function
        (built on first use) ``rootfinder`` on x = [f_re; f_im; kn; λ] with parameters
        p = [vec(Gf); k; dk; c_re; c_im]: the bordered complex system
        ``f + (λ Mi + Qn(kn, λ) T(kn)) Gf f = 0``, ``cᴴ f = 1``, Qn = λ (b/l)/(π μ kn²).
    flutter_fn : casadi.Function
        (k, dk, x0, c_re, c_im) → (kn, lam, f_re, f_im): flex_fn and flutter_solver
        composed, differentiable in (k, dk) (implicit function theorem).
    flutter_residual : casadi.Function
        (x, p) → the bordered residual that ``flutter_solver`` zeroes (same x and p).
    nodewise_fn : casadi.Function
        (k, dk, kn) → (KM, KR, KI): the node-wise inertia and aerodynamic operators
        ``Σ E_co ⊗ diag(B_co)`` over the load nodes (stores included) at the reference
        reduced frequency kn.
    mesh : Mesh
    output_fn : casadi.Function
        k at one point → the output rows C (n_out × n) there.
    channel_signs : ndarray
        +1 on distributed load rows, -1 on store rows, channel after channel.
    blocks_all_fn : casadi.Function
        (k, dk, kn) → the aerodynamic blocks and their kn-derivative node after node, dense
        (n_ch n_out × NL), for the NumPy Newton.
    """

    dynamics: object
    N: int
    eta: np.ndarray
    dcoeff_fn: ca.Function
    blocks_fn: ca.Function
    flex_fn: ca.Function
    nodewise_fn: ca.Function
    mesh: Mesh
    output_fn: ca.Function
    channel_signs: np.ndarray
    blocks_all_fn: ca.Function

    @property
    def flutter_residual(self) -> ca.Function:
        return _flutter_graphs(self.dynamics, self.N)[0]

    @property
    def flutter_solver(self) -> ca.Function:
        return _flutter_graphs(self.dynamics, self.N)[1]

    @property
    def flutter_fn(self) -> ca.Function:
        return _flutter_graphs(self.dynamics, self.N)[2]

    @property
    def n_channels(self) -> int:
        return len(self.dynamics.channels)

    @property
    def n_outputs(self) -> int:
        return self.dynamics.n_outputs

    @property
    def n_load(self) -> int:
        """Number of load nodes NL (distributed nodes and stores)."""
        return len(load_nodes(self.dynamics.structure, self.N))

    @property
    def load_eta(self) -> np.ndarray:
        """η of every load node [-]."""
        return self.mesh.eta[load_nodes(self.dynamics.structure, self.N)]


@lru_cache(maxsize=128)
def load_nodes(structure: Structure, N: int) -> np.ndarray:
    """Mesh nodes of the load channels: the distributed load nodes, then one per store (the
    right end of the sub-domain the store closes).  Cached: a read-only array."""
    mesh = mesh_of(structure, N)
    stores = [mesh.right(s) for s in structure.layout.store_interfaces()]
    out = np.concatenate([mesh.load_nodes, np.array(stores, dtype=int)]).astype(int)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=128)
def channel_rows(dynamics, N: int) -> np.ndarray:
    """Collocation rows of the load channels, channel after channel over the load nodes.
    Cached: a read-only array."""
    nn = mesh_of(dynamics.structure, N).size
    nodes = load_nodes(dynamics.structure, N)
    out = np.array([i * nn + j for i in dynamics.channels for j in nodes])
    out.setflags(write=False)
    return out


def _channel_signs(dynamics, N: int) -> np.ndarray:
    """+1 on distributed load rows, -1 on store rows (``y(η⁻) - y(η⁺) = -F``)."""
    n_dist = len(mesh_of(dynamics.structure, N).load_nodes)
    n_st = len(dynamics.structure.layout.stores)
    one = np.concatenate([np.ones(n_dist), -np.ones(n_st)])
    return np.tile(one, len(dynamics.channels))


def _residual_type(structure: Structure):
    """CasADi symbol type of the bordered dynamic residuals: SX (expanded, fast to evaluate)
    for a uniform wing, MX (dense matrix products, fast to build) otherwise."""
    return ca.SX if structure.layout.uniform else ca.MX


def bordered_complex_residual(G, KM, KR, KI, f_re, f_im, lam_re, lam_im, Qn, c_re, c_im):
    """Residual of the bordered complex dynamic system, split into real and imaginary parts.

    ``f + (λ KM + Qn (KR + i KI)) G f = 0`` and ``cᴴ f = 1`` (docs/theory.md §10), with
    ``f = f_re + i f_im``, ``λ = lam_re + i lam_im`` (``lam_im = None``: λ real, the
    flutter system; complex λ = -p̂² is the p-k system).

    Parameters
    ----------
    G : casadi SX (n_out NL × m)
        Flexibility.
    KM, KR, KI : casadi SX (m × n_out NL)
        Node-wise inertia and aerodynamic operators (:func:`nodewise`; ``B ⊗ I`` for a
        uniform wing).
    f_re, f_im, lam_re, lam_im, Qn, c_re, c_im : casadi SX
        Unknowns and parameters.

    Returns
    -------
    casadi SX (2 m + 2)
        ``[Re R; Im R; Re(cᴴf) - 1; Im(cᴴf)]``.
    """
    ur, ui = ca.mtimes(G, f_re), ca.mtimes(G, f_im)
    if lam_im is None:
        Rr = f_re + lam_re * ca.mtimes(KM, ur) + Qn * (ca.mtimes(KR, ur) - ca.mtimes(KI, ui))
        Ri = f_im + lam_re * ca.mtimes(KM, ui) + Qn * (ca.mtimes(KR, ui) + ca.mtimes(KI, ur))
    else:
        Mur, Mui = ca.mtimes(KM, ur), ca.mtimes(KM, ui)
        Rr = f_re + lam_re * Mur - lam_im * Mui + Qn * (ca.mtimes(KR, ur) - ca.mtimes(KI, ui))
        Ri = f_im + lam_re * Mui + lam_im * Mur + Qn * (ca.mtimes(KR, ui) + ca.mtimes(KI, ur))
    # cᴴ f = 1: Re = cr·fr + ci·fi = 1, Im = cr·fi - ci·fr = 0
    return ca.vertcat(Rr, Ri, ca.dot(c_re, f_re) + ca.dot(c_im, f_im) - 1.0,
                      ca.dot(c_re, f_im) - ca.dot(c_im, f_re))


@lru_cache(maxsize=32)
def point_blocks(dynamics) -> ca.Function:
    """(k, dk, ua, kn) → (Mi, T_re, T_im) at ONE coefficient point (SX, cached): the inertia
    block (:func:`~aeroshear.physics.equations.inertia_matrix`) and the pressure-form
    aerodynamic block (:func:`~aeroshear.physics.equations.aero_matrix`) of the strip
    coefficients at the local reduced frequency kn with aerodynamic inputs ua."""
    from ..physics import equations as eq
    from ..physics.aero_unsteady import n_aero_inputs, strip_coefficients

    k_in = ca.SX.sym("k", len(COEFFICIENTS))
    dk_in = ca.SX.sym("dk", len(DYNAMIC_COEFFICIENTS))
    ua_in, kn_in = ca.SX.sym("ua", n_aero_inputs(dynamics.unsteady)), ca.SX.sym("kn")
    kd = {c: k_in[i] for i, c in enumerate(COEFFICIENTS)}
    dkd = {c: dk_in[i] for i, c in enumerate(DYNAMIC_COEFFICIENTS)}
    coeffs = strip_coefficients(dynamics.unsteady, kn_in, ua_in, kd["a"], dkd["a_ea"],
                                dkd["a_ac"], dkd["thickness_factor"], mach=dkd["mach_normal"])
    Mi = eq.inertia_matrix(dynamics, kd, dkd)
    Tr, Ti = eq.aero_matrix(dynamics, kd, dkd, coeffs)
    return ca.Function("blocks", [k_in, dk_in, ua_in, kn_in], [Mi, Tr, Ti],
                       ["k", "dk", "ua", "kn"], ["Mi", "T_re", "T_im"])


@lru_cache(maxsize=64)
def section_blocks(dynamics, count: int) -> ca.Function:
    """(k, dk, kn) of ``count`` sections side by side → their blocks, compact (cached).

    Inputs: k (COEFFICIENTS × count), dk (DYNAMIC_COEFFICIENTS × count), kn (1 × count)
    the local normal reduced frequency of each section.  Outputs (entries row-major, one
    column per section): Mi (n_ch n_out × count), T_re, T_im and dT_re/dkn, dT_im/dkn
    (the derivative in the section's own kn; the chain factor c/c_r is the caller's).
    The aerodynamic inputs are :func:`~aeroshear.physics.aero_unsteady.aero_input_function`
    of the section's normal Mach number and kn, as in :func:`dynamic_collocation`.
    """
    from ..physics.aero_unsteady import aero_input_function

    blocks = point_blocks(dynamics)
    ua_fn = aero_input_function(dynamics.unsteady)
    k_in = ca.SX.sym("k", len(COEFFICIENTS))
    dk_in = ca.SX.sym("dk", len(DYNAMIC_COEFFICIENTS))
    kn = ca.SX.sym("kn")
    ua = ua_fn(dk_in[DYNAMIC_COEFFICIENTS.index("mach_normal")], kn)
    Mi, Tr, Ti = (ca.vec(ca.densify(b).T) for b in blocks(k_in, dk_in, ua, kn))
    one = ca.Function("section_blocks", [k_in, dk_in, kn],
                      [Mi, Tr, Ti, ca.jacobian(Tr, kn), ca.jacobian(Ti, kn)])
    return one.map(count)


@lru_cache(maxsize=64)
def store_blocks(dynamics, count: int) -> ca.Function:
    """(k_root, sk) of ``count`` stores → their inertia blocks (n_ch n_out × count, entries
    row-major; cached): :func:`~aeroshear.physics.equations.store_inertia_matrix` with
    ``sk = (mass, s, inertia)`` per column (:func:`~aeroshear.physics.equations.store_coefficients`)."""
    from ..physics import equations as eq

    k_in = ca.SX.sym("k", len(COEFFICIENTS))
    sk = ca.SX.sym("sk", 3)
    kd = {c: k_in[i] for i, c in enumerate(COEFFICIENTS)}
    Mi = eq.store_inertia_matrix(dynamics, kd, {"mass": sk[0], "s": sk[1], "inertia": sk[2]})
    one = ca.Function("store_blocks", [k_in, sk], [ca.vec(ca.densify(Mi).T)])
    return one.map(count)


@lru_cache(maxsize=32)
def dynamic_collocation(dynamics, N: int) -> DynamicCollocation:
    """Build (once, cached) the CasADi graphs of the dynamic operator."""
    from ..physics import equations as eq
    from ..physics.aero_unsteady import aero_input_function, n_aero_inputs, strip_coefficients

    st = dynamics.structure
    n = st.n_states
    base = collocation(st, N)
    mesh = base.mesh
    nn = mesh.size
    names = st.parameter_names
    dnames = dynamics.parameter_names
    pts = _points(st, mesh)
    npts = len(pts)
    nodes = load_nodes(st, N)
    n_st = len(st.layout.stores)
    n_dist = len(nodes) - n_st
    NL = len(nodes)
    ncoef, ndc = len(COEFFICIENTS), len(DYNAMIC_COEFFICIENTS)
    # point of each load node (uniform: all point 0)
    lpt = [0] * n_dist if npts == 1 else [int(j) for j in nodes[:n_dist]]
    # --- (p, d) -> dk
    p_sx = ca.SX.sym("p", len(names))
    d_sx = ca.SX.sym("d", len(dnames))
    pd = {nm: p_sx[i] for i, nm in enumerate(names)}
    dd = {nm: d_sx[i] for i, nm in enumerate(dnames)}
    dks = []
    for pt in pts:
        dk = eq.dynamic_coefficients(dynamics, pd, dd, _local(st, pd, pt))
        dks += [dk[c] for c in eq.DYNAMIC_COEFFICIENTS]
    for j in range(n_st):
        sk = eq.store_coefficients(dynamics, pd, dd, j + 1)
        dks += [sk["mass"], sk["s"], sk["inertia"]]
    dcoeff_fn = ca.Function("dynamic_coefficients", [p_sx, d_sx], [ca.vertcat(*dks)],
                            ["p", "d"], ["dk"])
    nk, ndk = ncoef * npts, ndc * npts + 3 * n_st
    # --- blocks at one point
    k_in = ca.SX.sym("k", ncoef)
    kd = {c: k_in[i] for i, c in enumerate(COEFFICIENTS)}
    blocks_fn = point_blocks(dynamics)
    nch, nout = len(dynamics.channels), dynamics.n_outputs
    ua_fn = aero_input_function(dynamics.unsteady)
    sk_in = ca.SX.sym("sk", 3)
    store_fn = ca.Function("store_block", [k_in, sk_in], [eq.store_inertia_matrix(
        dynamics, kd, {"mass": sk_in[0], "s": sk_in[1], "inertia": sk_in[2]})])

    # --- node-wise operators (SX) at the reference reduced frequency
    kS = ca.SX.sym("k", nk)
    dkS = ca.SX.sym("dk", ndk)
    knS = ca.SX.sym("kn")

    def pick(v, i, size):
        return v[i * size:(i + 1) * size]

    if npts == 1:
        k0, dk0 = kS, dkS[:ndc]
        ua = ua_fn(dk0[DYNAMIC_COEFFICIENTS.index("mach_normal")], knS)
        B = blocks_fn(k0, dk0, ua, knS)
        blocks = [B] * n_dist
    else:
        blocks = []
        for i in lpt:
            ki, dki = pick(kS, i, ncoef), pick(dkS, i, ndc)
            kn_loc = knS * ki[COEFFICIENTS.index("chord_ratio")]
            ua = ua_fn(dki[DYNAMIC_COEFFICIENTS.index("mach_normal")], kn_loc)
            blocks.append(blocks_fn(ki, dki, ua, kn_loc))
    zero = ca.SX(nch, nout)
    for j in range(n_st):
        skj = dkS[ndc * npts + 3 * j: ndc * npts + 3 * (j + 1)]
        blocks.append((store_fn(pick(kS, 0, ncoef), skj), zero, zero))
    if npts == 1 and n_st == 0:
        IN = ca.SX.eye(NL)
        KM, KR, KI = (ca.kron(b, IN) for b in blocks[0])
    else:
        ops = []
        for part in range(3):
            vals = {}
            for a in range(nch):
                for b in range(nout):
                    col = ca.vertcat(*[blk[part][a, b] for blk in blocks])
                    if not all(ca.SX(col[i]).is_zero() for i in range(NL)):
                        vals[(a, b)] = col
            ops.append(nodewise(vals, (nch, nout), NL) if vals else ca.SX(nch * NL, nout * NL))
        KM, KR, KI = ops
    nodewise_fn = ca.Function("nodewise", [kS, dkS, knS], [KM, KR, KI],
                              ["k", "dk", "kn"], ["KM", "KR", "KI"])
    # the same blocks compactly, node after node: (n_ch n_out × NL), entry (c n_out + o, ℓ)
    def _stack(part):
        return ca.horzcat(*[ca.vec(ca.densify(blk[part]).T) for blk in blocks])

    TR, TI = _stack(1), _stack(2)
    dTR = ca.reshape(ca.jacobian(ca.vec(TR), knS), TR.size1(), TR.size2())
    dTI = ca.reshape(ca.jacobian(ca.vec(TI), knS), TI.size1(), TI.size2())
    blocks_all_fn = ca.Function("blocks_all", [kS, dkS, knS], [TR, TI, dTR, dTI],
                                ["k", "dk", "kn"], ["T_re", "T_im", "dT_re", "dT_im"])
    Cfun = ca.Function("C", [k_in], [eq.output_rows(dynamics, kd)])

    # --- flexibility Gf = C L0⁻¹ P
    rows = channel_rows(dynamics, N)
    signs = _channel_signs(dynamics, N)
    Pm = np.zeros((n * nn, nch * NL))
    Pm[rows, np.arange(nch * NL)] = signs
    kr = ca.MX.sym("k", nk)
    L0, _, _ = _operator_graph(st, N, base.matrices_fn, kr)
    Zr = ca.solve(L0, ca.DM(Pm), "csparse", {})
    Cfn = ca.Function("C", [k_in], [eq.output_rows(dynamics, kd)])
    sel = np.zeros((NL, nn))
    sel[np.arange(NL), nodes] = 1.0
    if npts == 1:
        Ck = ca.kron(Cfn(kr), ca.DM(sel))
    else:
        Cs = Cfn.map(npts)(ca.reshape(kr, ncoef, npts))
        nzC = list(zip(*Cfn.sparsity_out(0).get_triplet()))
        cols = _node_columns(Cs, nzC, npts, n)
        vals = {ab: v[[int(j) for j in nodes]] for ab, v in cols.items()}
        Ck = nodewise(vals, (nout, n), NL, ca.DM(sel))
    Gf = ca.mtimes(Ck, Zr)
    flex_fn = ca.Function("flexibility", [kr], [Gf, Zr], ["k"], ["G", "Z"])
    return DynamicCollocation(dynamics, N, mesh.eta, dcoeff_fn, blocks_fn, flex_fn,
                              nodewise_fn, mesh, Cfun, signs, blocks_all_fn)


@lru_cache(maxsize=32)
def _flutter_graphs(dynamics, N: int):
    """(residual, rootfinder, composed function) of the bordered complex flutter system,
    built on first use (the NumPy Newton of a multi-domain wing does not need them)."""
    g = dynamic_collocation(dynamics, N)
    st = dynamics.structure
    nch, nout, NL = g.n_channels, g.n_outputs, g.n_load
    nk, ndk = g.nodewise_fn.size1_in(0), g.nodewise_fn.size1_in(1)
    # SX for a uniform wing; MX for a multi-domain one, whose dense flexibility would make
    # the SX-expanded Newton slow to build
    Sym = _residual_type(st)
    m = nch * NL
    x = Sym.sym("x", 2 * m + 2)
    fr, fi, kn, lam = x[:m], x[m:2 * m], x[2 * m], x[2 * m + 1]
    Gs = Sym.sym("G", nout * NL, m)
    ks = Sym.sym("k", nk)
    dkss = Sym.sym("dk", ndk)
    cr, ci = Sym.sym("cr", m), Sym.sym("ci", m)
    KMs, KRs, KIs = g.nodewise_fn(ks, dkss, kn)
    Qn = Qn_harmonic(lam, kn, dkss[DYNAMIC_COEFFICIENTS.index("mu")],
                     dkss[DYNAMIC_COEFFICIENTS.index("b_over_l")])
    gx = bordered_complex_residual(Gs, KMs, KRs, KIs, fr, fi, lam, None, Qn, cr, ci)
    par = ca.vertcat(ca.vec(Gs), ks, dkss, cr, ci)
    g_fn = ca.Function("flutter_residual", [x, par], [gx])
    opts = {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": 40, "linear_solver": "lapackqr",
            "error_on_fail": True}
    flutter_solver = ca.rootfinder("flutter", "newton", g_fn, opts)
    # --- composed: (k, dk, x0, c) -> solution
    kr = ca.MX.sym("k", nk)
    x0 = ca.MX.sym("x0", 2 * m + 2)
    dkm = ca.MX.sym("dk", ndk)
    crm, cim = ca.MX.sym("cr", m), ca.MX.sym("ci", m)
    Gm, _ = g.flex_fn(kr)
    xs = flutter_solver(x0, ca.vertcat(ca.vec(Gm), kr, dkm, crm, cim))
    flutter_fn = ca.Function("flutter", [kr, dkm, x0, crm, cim],
                             [xs[2 * m], xs[2 * m + 1], xs[:m], xs[m:2 * m]],
                             ["k", "dk", "x0", "c_re", "c_im"], ["kn", "lam", "f_re", "f_im"])
    return g_fn, flutter_solver, flutter_fn


@lru_cache(maxsize=16)
def pk_graph(dynamics, N: int) -> ca.Function:
    """p-k root as a differentiable graph: (k, dk, s, x0, c_re, c_im) → (σ̂, ω̂, f_re, f_im).

    Unknowns x = [f_re; f_im; σ̂; ω̂] with p̂ = p t_ref = σ̂ + iω̂; parameter
    s = U t_ref / b (reduced normal speed).  Residual
    (:func:`bordered_complex_residual`, docs/theory.md §10)::

        f + λ KM G f + Qn (KR + i KI)(k_n) G f = 0,   cᴴ f = 1,
        λ = ω̂² - σ̂² - 2iσ̂ω̂,  k_n = ω̂/s,  Qn = s² (b/l)/(π μ),

    with the aerodynamic operator at the real reduced frequency k_n (the p-k
    approximation), solved by ``casadi.rootfinder('newton')`` (error_on_fail = True),
    composed with the flexibility ``G(k)`` of :func:`dynamic_collocation`.
    """
    g = dynamic_collocation(dynamics, N)
    m = g.n_channels * g.n_load
    nout = g.n_outputs
    nk, ndk = g.nodewise_fn.size1_in(0), g.nodewise_fn.size1_in(1)
    Sym = _residual_type(dynamics.structure)
    x = Sym.sym("x", 2 * m + 2)
    fr, fi, sg, om = x[:m], x[m:2 * m], x[2 * m], x[2 * m + 1]
    Gs = Sym.sym("G", nout * g.n_load, m)
    ks = Sym.sym("k", nk)
    dks = Sym.sym("dk", ndk)
    s = Sym.sym("s")
    cr, ci = Sym.sym("cr", m), Sym.sym("ci", m)
    kn = om / s
    KM, KR, KI = g.nodewise_fn(ks, dks, kn)
    Qn = Qn_harmonic(s**2, 1.0, dks[DYNAMIC_COEFFICIENTS.index("mu")],
                     dks[DYNAMIC_COEFFICIENTS.index("b_over_l")])
    gx = bordered_complex_residual(Gs, KM, KR, KI, fr, fi, om**2 - sg**2, -2.0 * sg * om,
                                   Qn, cr, ci)
    par = ca.vertcat(ca.vec(Gs), ks, dks, s, cr, ci)
    res = ca.Function("pk_residual", [x, par], [gx])
    opts = {"abstol": 1e-12, "abstolStep": 1e-14, "max_iter": 40, "linear_solver": "lapackqr",
            "error_on_fail": True}
    solver = ca.rootfinder("pk", "newton", res, opts)
    km = ca.MX.sym("k", nk)
    dkm = ca.MX.sym("dk", ndk)
    sm = ca.MX.sym("s")
    x0 = ca.MX.sym("x0", 2 * m + 2)
    crm, cim = ca.MX.sym("cr", m), ca.MX.sym("ci", m)
    Gm, _ = g.flex_fn(km)
    xs = solver(x0, ca.vertcat(ca.vec(Gm), km, dkm, sm, crm, cim))
    return ca.Function("pk_root", [km, dkm, sm, x0, crm, cim],
                       [xs[2 * m], xs[2 * m + 1], xs[:m], xs[m:2 * m]],
                       ["k", "dk", "s", "x0", "c_re", "c_im"],
                       ["sigma_hat", "omega_hat", "f_re", "f_im"])
