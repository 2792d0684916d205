r"""Smooth, NaN-safe primitives shared by every physics layer.

Regime changes (sign of the velocity, pre-/post-yield, laminar/turbulent, end stops,
saturation) are regularised with an explicit scale so that gradients exist everywhere.
Each function takes the scale as an argument; models expose it as a field
the user can tighten. The "double-where" trick keeps gradients finite where the raw
expression (sqrt, division) is singular, also under `vmap`.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np


@jax.custom_jvp
def ratio(num, den):
    r"""`num / den` whose derivative is written $(\mathrm{d}n - (n/d)\,\mathrm{d}d)/d$: the
    default rule's $n/d^2$ underflows ($d^2 = 0$ for $|d| < 10^{-154}$ in float64) and
    gives an infinite gradient where the true one is finite."""
    return num / den


@ratio.defjvp
def _ratio_jvp(primals, tangents):
    (num, den), (dnum, dden) = primals, tangents
    value = num / den
    return value, (dnum - value * dden) / den


def safe_sqrt(x):
    r"""$\sqrt{x}$ for $x > 0$, 0 otherwise, with a finite (zero) gradient at and below 0."""
    positive = x > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, x, 1.0)), 0.0)


def safe_divide(num, den, fallback=0.0):
    """`num / den` where `den != 0`, `fallback` elsewhere; finite gradients everywhere."""
    nonzero = den != 0
    return jnp.where(nonzero, num / jnp.where(nonzero, den, 1.0), fallback)


def smooth_sign(x, scale):
    r"""$\tanh(x/s)$: a smooth sign with transition width `scale` (same unit as `x`)."""
    return jnp.tanh(x / scale)


def smooth_abs(x, scale):
    r"""$x \tanh(x/s)$: a smooth, even $|x|$, 0 with zero slope at 0; its relative error
    $1 - \tanh(|x|/s)$ falls below 1e-8 beyond $|x| = 10 s$."""
    return x * jnp.tanh(x / scale)


def softplus(x, scale):
    r"""$s \log(1 + e^{x/s})$: a smooth $\max(x, 0)$ with transition width `scale`."""
    return scale * jnp.logaddexp(x / scale, 0.0)


def smooth_ramp(x, scale):
    r"""A $C^1$ `max(x, 0)` without transcendental functions: 0 for $x \le -s$,
    $(x + s)^2/(4s)$ for $|x| < s$, $x$ for $x \ge s$ (`scale` $s > 0$). Exact outside the
    band, which a softplus never is. For the terms evaluated at every integration stage
    (bump stops, the controller's saturation): on XLA's CPU backend a softplus (an
    exponential and a `log1p`) inside the scan cost as much as the rest of a linear
    quarter car."""
    inner = (x + scale) ** 2 / (4.0 * scale)
    return jnp.where(x >= scale, x, jnp.where(x <= -scale, 0.0 * x, inner))


def smooth_max(a, b, scale):
    """A smooth `max(a, b)` (softplus of the difference)."""
    return b + softplus(a - b, scale)


def smooth_min(a, b, scale):
    """A smooth `min(a, b)`."""
    return a - softplus(a - b, scale)


def smooth_clip(x, low, high, scale):
    """`x` clipped smoothly to `[low, high]`; exact well inside, saturating at the ends."""
    return smooth_min(smooth_max(x, low, scale), high, scale)


def smooth_step(x, scale):
    r"""$\tfrac12(1 + \tanh(x/s))$: a smooth Heaviside step."""
    return 0.5 * (1.0 + jnp.tanh(x / scale))


def cubic_hermite(p0, m0, p1, m1, s):
    r"""The cubic Hermite segment through $p_0$ (slope $m_0$) at $s = 0$ and $p_1$ (slope
    $m_1$) at $s = 1$, at the local coordinate $s \in [0, 1]$, and its derivative
    $\mathrm{d}/\mathrm{d}s$. Slopes are per unit of $s$ (multiply a slope per unit time by
    the segment length). The one interpolation kernel of the package: roads, prescribed
    rig motion, field tables and the current laws of hysteresis models differ only in
    how they choose the slopes.

    **Returns:** `(value, derivative)`, broadcast over the inputs.
    """
    s2 = s * s
    s3 = s2 * s
    value = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0
    value = value + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1
    slope = (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0
    slope = slope + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1
    return value, slope


HERMITE_MONOMIALS = np.array([[1.0, 0.0, -3.0, 2.0], [0.0, 1.0, -2.0, 1.0],
                              [0.0, 0.0, 3.0, -2.0], [0.0, 0.0, -1.0, 1.0]])  # fmt: skip
"""`cubic_hermite` in monomial form: row k holds the coefficients of $s^0 … s^3$ that
multiply its k-th input ($p_0, m_0, p_1, m_1$)."""

# row k: the share of sample y_k in (p_0, m_0, p_1, m_1) of the Catmull–Rom segment
_CENTRAL_SLOPES = np.array([[0.0, -0.5, 0.0, 0.0], [1.0, 0.0, 0.0, -0.5],
                            [0.0, 0.5, 1.0, 0.0], [0.0, 0.0, 0.0, 0.5]])  # fmt: skip
CATMULL_ROM_MONOMIALS = _CENTRAL_SLOPES @ HERMITE_MONOMIALS
r"""The Catmull–Rom segment between the middle two of four uniform samples $y_0 … y_3$ in
monomial form (row k: the coefficients of $s^0 … s^3$ multiplying $y_k$): `cubic_hermite`
from $y_1$ to $y_2$ with the central slopes $\tfrac12(y_2 - y_0)$, $\tfrac12(y_3 - y_1)$."""


def cubic_monomial(c, s):
    r"""The cubic $\sum_k c_k s^k$ of the coefficients `c[..., 0:4]` at `s` (Horner), and
    its derivative $\mathrm{d}/\mathrm{d}s$. **Returns:** `(value, derivative)`."""
    value = ((c[..., 3] * s + c[..., 2]) * s + c[..., 1]) * s + c[..., 0]
    return value, (3.0 * c[..., 3] * s + 2.0 * c[..., 2]) * s + c[..., 1]


def _tricubic_weighted(c, sx, sw, su):
    """`tricubic_monomial` as a weighted sum: the weights $s_x^p s_u^r$ of `c[p, q, r]`,
    then the cubic in $s_w$ and its derivative."""
    powers = lambda s: jnp.stack([jnp.ones_like(s), s, s * s, s * s * s])
    weights = powers(sx)[:, None, None] * powers(su)[None, None, :]
    return cubic_monomial(jnp.sum(c * weights, axis=(0, 2)), sw)


@jax.custom_jvp
def tricubic_monomial(c, sx, sw, su):
    r"""The tricubic $\sum_{pqr} c_{pqr}\, s_x^p s_w^q s_u^r$ of the coefficients
    `c[p, q, r]` (shape `(4, 4, 4)`) and its derivative in $s_w$, by Horner in each axis.

    Differentiated (either mode), it is the same polynomial as a weighted sum of `c`
    (`_tricubic_weighted`): there the weights $s_x^p s_u^r$ are materialised for the
    forward sum, and the cotangent of `c` is their product with the cotangent of the
    cubic in $s_w$. Differentiating the Horner steps instead builds that cotangent from
    slices and pads, which XLA fuses into a kernel that recomputes the coordinates for
    each of the 64 coefficients: the gradient of the comfort metric of the design problem
    of `benchmarks/gradients.py` took 1.3–1.5× as long. Undifferentiated, the weighted sum
    took about 2× as long as Horner's steps (the NDS-MRD quarter car, batch 64), hence
    Horner there. **Returns:** `(value, derivative in s_w)`."""
    along_u = cubic_monomial(c, su)[0]  # (x power, w power)
    return cubic_monomial(cubic_monomial(along_u.T, sx)[0], sw)


tricubic_monomial.defjvp(lambda primals, tangents: jax.jvp(_tricubic_weighted, primals, tangents))


def grid_location(ts, time, step=None):
    r"""Where `time` [s] falls on the increasing sample times `ts`: the interval index
    $k$ (0 … N − 2) and the fraction $s \in [0, 1]$ within it, clamped at both ends.

    With `step` (a static Python float: a uniform grid) the index is computed directly;
    without it `ts` may be non-uniform and is searched. The clamp uses `where`, not
    `clip`: at a sample exactly (where RK4 stages of a delayed input land) `clip`'s tie
    rule would halve the derivative with respect to `time`.
    """
    n = ts.shape[0]
    if step is not None:
        u = (time - ts[0]) / step
        u = jnp.where(u < 0, 0.0, jnp.where(u > n - 1, n - 1.0, u))
        k = jnp.minimum(jnp.floor(u), n - 2).astype(jnp.int32)
        return k, u - k.astype(u.dtype)
    k = jnp.clip(jnp.searchsorted(ts, time, side="right") - 1, 0, n - 2)
    s = (time - ts[k]) / (ts[k + 1] - ts[k])
    return k, jnp.where(s < 0, 0.0, jnp.where(s > 1, 1.0, s))


def sampled_hermite(ts, values, rates, time, step=None):
    r"""The $C^1$ cubic Hermite interpolant at `time` [s] of a signal sampled at `ts` with
    its values and time derivatives (`rates`, per second), and the interpolant's time
    derivative, so the two stay consistent between samples. Clamped to the grid at both
    ends; `step` as in `grid_location`. Serves road inputs and prescribed rig motions.

    **Returns:** `(value, rate)` at `time`.
    """
    k, s = grid_location(ts, time, step)
    dt = ts[k + 1] - ts[k] if step is None else step
    value, slope = cubic_hermite(values[k], rates[k] * dt, values[k + 1], rates[k + 1] * dt, s)
    return value, slope / dt


def catmull_rom(values, u):
    r"""Cubic (Catmull–Rom) interpolation of samples on a uniform grid, $C^1$.

    **Arguments:**
    - `values`: samples, shape `(n, ...)` (n ≥ 2) on the grid points 0, 1, …, n − 1.
    - `u`: the fractional grid coordinate (scalar), clamped to [0, n − 1].

    **Returns:** the interpolant at `u`, shape `values.shape[1:]`. Knot slopes are central
    differences, one-sided (linear extrapolation of the end pair) at the ends; the
    interpolant passes through every sample (`cubic_hermite` with these slopes).
    """
    n = values.shape[0]
    u = jnp.clip(u, 0.0, n - 1.0)
    i = jnp.clip(jnp.floor(u).astype(jnp.int32), 0, n - 2)
    s = u - i.astype(u.dtype)
    padded = jnp.concatenate(
        [2 * values[:1] - values[1:2], values, 2 * values[-1:] - values[-2:-1]]
    )
    slopes = 0.5 * (padded[2:] - padded[:-2])
    return cubic_hermite(values[i], slopes[i], values[i + 1], slopes[i + 1], s)[0]
