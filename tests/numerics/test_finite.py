"""require_finite: names every non-finite quantity, passes finite ones (real, complex, dicts)."""

from __future__ import annotations

import numpy as np
import pytest

from aeroshear.errors import NumericalError
from aeroshear.numerics.finite import require_finite


def test_finite_inputs_pass():
    require_finite("x", {"p": 1.0}, a=np.arange(4.0), b=np.array([1 + 2j]), c={"u": 1.0, "v": 2},
                   d=3.0, e={"w": np.ones(3)})


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, complex(1.0, np.nan)])
def test_a_non_finite_entry_is_named(bad):
    arr = np.array([1.0, 2.0, 3.0], dtype=complex if isinstance(bad, complex) else float)
    arr[1] = bad
    with pytest.raises(NumericalError) as exc:
        require_finite("the operator", {"nodes": 8}, ok=np.ones(2), G=arr,
                       coefficients={"EI": 1.0, "GJ": bad, "m": 2.0})
    diag = exc.value.diagnostics
    assert diag["G"] == "non-finite entries"
    assert diag["coefficients"] == "GJ"
    assert "ok" not in diag and diag["nodes"] == 8
    assert "the operator" in str(exc.value)


def test_dict_of_arrays_names_the_bad_key():
    with pytest.raises(NumericalError) as exc:
        require_finite("x", d={"a": np.ones(3), "b": np.array([1.0, np.inf])})
    assert exc.value.diagnostics["d"] == "b"
