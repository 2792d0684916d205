r"""Declarative physical fields: unit, valid range and array conversion where a field is declared.

A model declares each number with its unit and range,

```python
class QuarterCar(AbstractModel):
    sprung_mass: FloatLike = positive(300.0, "kg")
    tyre_damping: FloatLike = nonnegative(0.0, "N·s/m")
    slope_angle: FloatLike = quantity(0.349, "rad", low=-math.pi / 2, high=math.pi / 2)
```

and `AbstractModel.__check_init__` validates every such field when the model is built
(`ValueError` naming the field, its value, the valid range and the unit). Cross-field
conditions (a rod thinner than its piston) stay in the model's own `__check_init__`, which
equinox runs as well.

**Arrays, not Python floats.** The converter turns numbers into floating arrays: a JAX
array (or tracer) is kept as it is (integers become floats), anything else becomes a NumPy
`float64` array. So every number is a leaf that `jax.grad`, `eqx.filter_grad` and
`eqx.filter_jit` trace (a new value does not recompile), and nothing touches a JAX backend
at import time. Inside a computation NumPy values follow JAX's dtype rules: float32 when
`jax_enable_x64` is off, float64 when it is on; to run a model in float32 with x64 on, cast
its leaves (`jax.tree.map(lambda a: a.astype("float32"), model)`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import equinox as eqx
import jax
import numpy as np

from ._validation import check_range

FloatLike = Any
"""Annotation of a converted numeric field: a floating NumPy or JAX array (0-d or not)."""

_RANGE = "jaxmr_range"


def as_float_array(value):
    """`value` as a floating array: JAX arrays (and tracers) stay JAX arrays, integer and
    boolean ones become floats; `None` stays `None` (an optional field left unset);
    anything else becomes a NumPy float64 array."""
    if value is None:
        return None
    if isinstance(value, jax.Array):
        if not _is_real(value.dtype):
            return value  # refused, with the field's name, by `check_fields`
        return value if np.issubdtype(value.dtype, np.floating) else value.astype(float)
    if isinstance(value, (str, bytes)):
        return value
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return value
    if not _is_real(arr.dtype):
        return value
    return arr if np.issubdtype(arr.dtype, np.floating) else arr.astype(np.float64)


def _is_real(dtype) -> bool:
    """Booleans, integers and floats (not complex numbers, strings or objects)."""
    return np.dtype(dtype).kind in "biuf"


def quantity(
    default=dataclasses.MISSING,
    unit: str = "",
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
):
    """A numeric model field of unit `unit` whose values must lie in the interval from
    `low` to `high` (`low_open` / `high_open` exclude the bounds; infinite bounds admit
    only finite values). Converted with `as_float_array`; checked by `AbstractModel`."""
    low_open = low_open or math.isinf(low)
    high_open = high_open or math.isinf(high)
    meta = {_RANGE: (low, high, low_open, high_open, unit)}
    return eqx.field(default=default, converter=as_float_array, metadata=meta)


def positive(default=dataclasses.MISSING, unit: str = ""):
    """A field that must be finite and > 0."""
    return quantity(default, unit, low=0.0, low_open=True)


def nonnegative(default=dataclasses.MISSING, unit: str = ""):
    """A field that must be finite and ≥ 0."""
    return quantity(default, unit, low=0.0)


def unit_interval(default=dataclasses.MISSING, unit: str = "", *, open_low=False, open_high=False):
    """A field in [0, 1] (a fraction or a blend; either end may be excluded)."""
    return quantity(default, unit, low=0.0, high=1.0, low_open=open_low, high_open=open_high)


def check_fields(model) -> None:
    """Check every `quantity` field of `model` against its declared range (tracers pass)."""
    for f in dataclasses.fields(model):
        spec = f.metadata.get(_RANGE)
        if spec is None:
            continue
        value = getattr(model, f.name)
        if value is None:
            continue
        low, high, low_open, high_open, unit = spec
        dtype = getattr(value, "dtype", None)
        if dtype is None or not np.issubdtype(dtype, np.floating):
            u = f" [{unit}]" if unit else ""
            raise ValueError(
                f"{f.name}{u} must be a real number or an array of real numbers; got "
                f"{value!r} ({type(value).__name__})"
            )
        check_range(f.name, value, low, high, low_open=low_open, high_open=high_open, unit=unit)


class AbstractModel(eqx.Module):
    """Base of every physical model: validates its declared `quantity` fields on
    construction. Subclasses add cross-field checks in their own `__check_init__`."""

    def __check_init__(self):
        check_fields(self)
