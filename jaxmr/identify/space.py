r"""The bounded parameter space of an identification and its unconstrained coordinates.

`ParameterSpace` names a subset of a model's numeric fields (scalar or array fields, in a
flat vector $\theta$ of all their elements) with a box $\ell \le \theta \le h$ and maps an
unconstrained vector $u \in \mathbb{R}^P$ into the box elementwise by the logistic
function $\sigma(u) = 1/(1 + e^{-u})$:

$$\theta = \ell + (h - \ell)\,\sigma(u)$$

or, for a positive range spanning at least a factor `LOG_RATIO` ($\ell > 0$,
$h/\ell \ge 20$), the same in $\log\theta$, so that a parameter known only to its order of
magnitude is searched evenly in its decades. Every $u$ gives parameters inside the box
(to rounding); the optimiser never sees a bound. The box need not be the model's declared range:
`fit` sets fields with `eqx.tree_at`, which skips a model's cross-field checks (so, for
instance, a Bouc–Wen $\beta$ outside the passive region $\gamma \ge \lvert\beta\rvert$ is
searched unless the bounds exclude it).
"""

from __future__ import annotations

import dataclasses
import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

LOG_RATIO = 20.0
"""A positive bound ratio $h/\\ell$ at or above which a parameter is searched in log scale."""

_EDGE = 1e-9  # the logistic coordinate of a value on a bound


def _declared_range(model, name):
    for f in dataclasses.fields(model):
        if f.name == name:
            spec = f.metadata.get("jaxmr_range")
            return (-math.inf, math.inf) if spec is None else (spec[0], spec[1])
    raise ValueError(f"{type(model).__name__} has no field {name!r}")


def _default_bounds(name, value, declared):
    """A factor of 10 either side of a nonzero value, inside the declared range."""
    if np.any(value == 0):
        raise ValueError(
            f"{name} = {value} has no default bounds (a zero value); give bounds={{'{name}': "
            f"(low, high)}}"
        )
    a, b = np.minimum(value / 10, value * 10), np.maximum(value / 10, value * 10)
    return np.maximum(a, declared[0]), np.minimum(b, declared[1])


class ParameterSpace(eqx.Module):
    """The fitted fields of a model, their box and the logistic map (module docstring).

    **Fields:**
    - `names`, `shapes`: the fields and their shapes (static).
    - `low`, `high`: the box, flat arrays of `size` elements in the fields' units.
    - `log`: 1.0 where an element is searched in log scale, else 0.0.
    """

    names: tuple[str, ...] = eqx.field(static=True)
    shapes: tuple[tuple[int, ...], ...] = eqx.field(static=True)
    low: np.ndarray
    high: np.ndarray
    log: np.ndarray

    @classmethod
    def build(cls, model, names, bounds=None) -> ParameterSpace:
        """The space of fields `names` of `model` with `bounds` (dict name → (low, high),
        scalars or arrays of the field's shape, in the field's unit); fields without bounds
        get a factor of 10 about their current value, clipped to their declared range.

        **Raises:** `ValueError` for an unknown or non-numeric field, a bound for a field
        not fitted, `low >= high` or a non-finite bound, or a zero value without bounds."""
        names = tuple(names)
        bounds = dict(bounds or {})
        if not names:
            raise ValueError("params must name at least one field")
        extra = set(bounds) - set(names)
        if extra:
            raise ValueError(f"bounds given for fields not in params: {sorted(extra)}")
        lows, highs, shapes = [], [], []
        for name in names:
            declared = _declared_range(model, name)
            value = getattr(model, name)
            numeric = isinstance(value, np.ndarray | np.generic | jax.Array | float | int)
            if not numeric or isinstance(value, bool) or not np.issubdtype(
                np.asarray(value).dtype, np.number
            ):
                raise ValueError(f"{name} is not a numeric field of {type(model).__name__}")
            value = np.asarray(value, dtype=np.float64)
            if name in bounds:
                lo, hi = (np.broadcast_to(np.asarray(b, np.float64), value.shape)
                          for b in bounds[name])  # fmt: skip
            else:
                lo, hi = _default_bounds(name, value, declared)
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
                raise ValueError(f"bounds of {name} must be finite with low < high; got "
                                 f"({lo}, {hi})")  # fmt: skip
            lows.append(np.ravel(lo))
            highs.append(np.ravel(hi))
            shapes.append(value.shape)
        low, high = np.concatenate(lows), np.concatenate(highs)
        log = ((low > 0) & (high >= LOG_RATIO * low)).astype(np.float64)
        return cls(names=names, shapes=tuple(shapes), low=low, high=high, log=log)

    @property
    def size(self) -> int:
        """The number P of fitted scalars."""
        return int(sum(math.prod(s) for s in self.shapes))

    def labels(self) -> list[str]:
        """One label per fitted scalar: `name`, or `name[k]` for array fields."""
        out = []
        for name, shape in zip(self.names, self.shapes, strict=True):
            n = math.prod(shape)
            out += [name] if shape == () else [f"{name}[{k}]" for k in range(n)]
        return out

    def _ends(self):
        """The log mask and the box ends in the searched coordinate (log or linear)."""
        lg = jnp.asarray(self.log) > 0
        a = jnp.where(lg, jnp.log(jnp.where(lg, self.low, 1.0)), self.low)
        b = jnp.where(lg, jnp.log(jnp.where(lg, self.high, 1.0)), self.high)
        return lg, a, b

    def to_physical(self, u):
        """$\\theta(u)$: the physical parameters [field units] of unconstrained `u`, `(P,)`."""
        lg, a, b = self._ends()
        w = a + (b - a) * jax.nn.sigmoid(u)
        return jnp.where(lg, jnp.exp(jnp.where(lg, w, 0.0)), w)

    def to_unconstrained(self, theta):
        """$u(\\theta)$, the inverse map; `theta` is clipped just inside the box."""
        lg, a, b = (np.asarray(e) for e in self._ends())
        theta = np.asarray(theta, dtype=np.float64)
        w = np.where(lg, np.log(np.where(lg, np.maximum(theta, self.low), 1.0)), theta)
        s = np.clip((w - a) / (b - a), _EDGE, 1 - _EDGE)
        return np.log(s) - np.log1p(-s)

    def get(self, model):
        """The fitted fields of `model` as a flat vector `(P,)`."""
        return jnp.concatenate([jnp.ravel(jnp.asarray(getattr(model, n))) for n in self.names])

    def split(self, theta) -> dict:
        """Flat `theta` as a dict name → array of the field's shape."""
        out, k = {}, 0
        for name, shape in zip(self.names, self.shapes, strict=True):
            n = math.prod(shape)
            out[name] = jnp.reshape(theta[k : k + n], shape)
            k += n
        return out

    def set(self, model, theta):
        """`model` with its fitted fields set to flat `theta` (by `eqx.tree_at`)."""
        values = self.split(theta)
        return eqx.tree_at(lambda m: [getattr(m, n) for n in self.names], model,
                           [values[n] for n in self.names])  # fmt: skip
