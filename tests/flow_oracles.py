"""Oracles shared by the flow tests (`test_flow*.py`, `test_hydraulics.py`)."""

import jax.numpy as jnp
import numpy as np
from scipy import optimize

from .helpers import assert_grad_matches_fd

N = 300  # one batch size for the random tests (shared compiled shapes keep the files fast)


def phi_oracle(r):
    """Plug fraction by bracketing (brentq) of the cubic, independent of the closed form.

    For r < 1 the cubic is solved for ε = 1 − φ in the form ε²(3 − ε) = 2r(1 − ε), which
    has no cancellation near the double root; for r ≥ 1 in φ itself.
    """
    kw = dict(xtol=1e-300, rtol=8.9e-16, maxiter=500)
    if r < 1.0:
        eps = optimize.brentq(lambda e: e * e * (3 - e) - 2 * r * (1 - e), 0.0, 1.0, **kw)
        return 1.0 - eps
    return optimize.brentq(lambda p: p**3 - (3 + 2 * r) * p + 2, 0.0, 1.0, **kw)


def slot_scales(gap, width, length, viscosity, yield_stress):
    """(k = P0/q [Pa·s/m³], T [Pa], Q* [m³/s] where P0 = T)."""
    k = 12 * viscosity * length / (width * gap**3)
    t = 2 * yield_stress * length / gap
    return k, t, t / k


def assert_grad_fd(f, x, zero_scale=1.0, rtol=1e-6, rel_step=1e-5):
    """`jax.grad(f)` against central differences at `x`, every component.

    The helper steps relative to |x|; components that are 0 are stepped relative to
    `zero_scale` instead (f is evaluated at x + (y − 1)·scale around y = 1). The step
    1e-5 keeps the rounding error of functions dominated by another term small.
    """
    x = np.asarray(x, dtype=np.float64)
    scale = jnp.asarray(np.where(x != 0, x, zero_scale))
    x0 = jnp.asarray(x)
    g = lambda y: f(x0 + (y - 1.0) * scale)
    assert_grad_matches_fd(g, np.ones_like(x), rtol=rtol, rel_step=rel_step)
