"""Guards against non-finite intermediate results (overflow, 0/0) in the numerics."""

from __future__ import annotations

import numpy as np

from ..errors import NumericalError

__all__ = ["require_finite"]


def require_finite(what: str, diagnostics: dict | None = None, **arrays) -> None:
    """Raise NumericalError unless every array is finite.

    Parameters
    ----------
    what : str
        What was being computed, for the message (e.g. "divergence: the coefficients").
    diagnostics : dict, optional
        Extra diagnostics (parameter values, ...).
    **arrays : array_like or dict of numbers
        The intermediate results to check, by name; a dict is checked value by value.

    Raises
    ------
    NumericalError
        Naming the non-finite quantities (and, for a dict, the non-finite entries).
    """
    bad = {}
    for name, a in arrays.items():
        if isinstance(a, dict):
            keys = [k for k, v in a.items() if not _finite(v)]
            if keys:
                bad[name] = ", ".join(keys)
        elif not _finite(a):
            bad[name] = "non-finite entries"
    if bad:
        raise NumericalError(f"{what}: not finite (overflow or an undefined value; the input "
                             "is outside the range in which the equations can be evaluated)",
                             {**bad, **(diagnostics or {})})


def _finite(a) -> bool:
    a = np.asarray(a)
    if a.dtype.kind not in "biufc":
        a = a.astype(complex)
    return bool(np.isfinite(a).all())
