"""Construction-time checks of physical parameters.

Every model validates its numbers when it is built. A check that fails raises
`ValueError` naming the parameter, the value it got and the valid range. Values that are
JAX tracers (a model built inside `jit`, `grad` or `vmap`) cannot be inspected and are
passed through unchecked: validate before tracing, or use `eqx.error_if` for conditions
that are only known inside a trace.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np


def concrete(value) -> np.ndarray | None:
    """`value` as a NumPy array, or `None` when it is a tracer (unknown until run time)."""
    try:
        return np.asarray(value, dtype=float)
    except (jax.errors.TracerArrayConversionError, jax.errors.ConcretizationTypeError):
        return None
    except TypeError:
        return None


def float_array(value):
    """`value` as a JAX array of a floating dtype (integers and booleans become the default
    float; floating inputs keep their precision)."""
    arr = jnp.asarray(value)
    return arr if jnp.issubdtype(arr.dtype, jnp.floating) else arr.astype(float)


def _describe(arr: np.ndarray) -> str:
    if arr.ndim == 0:
        return f"{float(arr):.6g}"
    return np.array2string(arr, precision=6, threshold=8)


def check_range(
    name: str,
    value,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> None:
    """Raise `ValueError` unless every element of `value` lies in the given interval.

    **Arguments:**
    - `name`: the parameter's name as the user wrote it.
    - `value`: a number or array (tracers are passed through).
    - `low`, `high`: the bounds; `low_open` / `high_open` exclude them.
    - `unit`: the unit printed with the range.

    **Raises:** `ValueError` with the parameter, the offending value and the valid range.
    """
    arr = concrete(value)
    if arr is None:
        return
    ok = np.isfinite(arr) | (np.isinf(arr) & ~np.isfinite(low + high))
    ok &= (arr > low) if low_open else (arr >= low)
    ok &= (arr < high) if high_open else (arr <= high)
    if not np.all(ok):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        u = f" {unit}" if unit else ""
        raise ValueError(
            f"{name} must lie in {lb}{low:g}, {high:g}{rb}{u}; got {_describe(arr)}{u}"
        )


def check_positive_int(name: str, value, what: str = "") -> None:
    """Raise `ValueError` unless `value` is an integer ≥ 1 (Python or NumPy; not a bool),
    naming `name`, `what` it counts (e.g. "roads") and the value."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        counted = f" ({what})" if what else ""
        raise ValueError(f"{name} must be a positive integer{counted}; got {value!r}")


def check_positive(name: str, value, *, unit: str = "") -> None:
    """`value > 0` (finite), else `ValueError`."""
    check_range(name, value, 0.0, math.inf, low_open=True, high_open=True, unit=unit)


def check_finite(name: str, value, *, unit: str = "") -> None:
    """Every element of `value` a finite number (not NaN, not infinite), else `ValueError`
    naming the first bad element and its index; tracers are passed through."""
    arr = concrete(value)
    if arr is None or np.all(np.isfinite(arr)):
        return
    bad = np.flatnonzero(~np.isfinite(arr.ravel()))
    where = ""
    if arr.ndim:
        index = tuple(int(i) for i in np.unravel_index(bad[0], arr.shape))
        where = f" at index {index[0] if arr.ndim == 1 else index}"
    if bad.size > 1:
        where += f" ({bad.size} of {arr.size} values are not finite)"
    unit_ = f" [{unit}]" if unit else ""
    raise ValueError(f"{name}{unit_} must be a finite number; got {arr.ravel()[bad[0]]:g}{where}")


def check_nonnegative(name: str, value, *, unit: str = "") -> None:
    """`value >= 0` (finite), else `ValueError`."""
    check_range(name, value, 0.0, math.inf, high_open=True, unit=unit)


def check_less(name: str, value, bound_name: str, bound, *, unit: str = "") -> None:
    """`value < bound` elementwise, else `ValueError` naming both parameters."""
    a, b = concrete(value), concrete(bound)
    if a is None or b is None:
        return
    if not np.all(a < b):
        u = f" {unit}" if unit else ""
        raise ValueError(
            f"{name} must be smaller than {bound_name} ({_describe(b)}{u}); got {_describe(a)}{u}"
        )
