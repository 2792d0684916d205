"""The models `jaxmr identify --model NAME` fits, with the fields fitted by default.

| name | model | default fields |
|---|---|---|
| `spencer` | `SpencerBoucWen.spencer1997()` [V] | `c0_a c0_b k0 c1_a c1_b k1 alpha_a alpha_b` |
| `bouc-wen` | `BoucWen()` | `c0_a alpha_a alpha_b gamma beta` |
| `dahl` | `Dahl()` | `c0_a f_d_a f_d_b rho` |
| `bingham` | `Bingham()` | `f_c_a f_c_b c0_a` |
| `mount` | `ElastomerMount()` (seed 001 Table 3) | `c2 alpha gamma` (one value per node current) |

The default starting values are the models' defaults; the default bounds a factor of 10
about them (`jaxmr.identify.ParameterSpace.build`). `A` of the Bouc–Wen models is left
fixed by default: with $n$ fixed, scaling $z$ by $c$ maps $(A, \\gamma, \\beta, \\alpha)$
to $(cA, \\gamma/c^{n-1}, \\beta/c^{n-1}, \\alpha/c)$ with the same force, so they are
not identifiable together.
"""

from __future__ import annotations

from ..dampers.elastomer_mount import ElastomerMount
from ..hysteresis import Bingham, BoucWen, Dahl, SpencerBoucWen

MODELS = {
    "spencer": (SpencerBoucWen.spencer1997,
                ("c0_a", "c0_b", "k0", "c1_a", "c1_b", "k1", "alpha_a", "alpha_b")),
    "bouc-wen": (BoucWen, ("c0_a", "alpha_a", "alpha_b", "gamma", "beta")),
    "dahl": (Dahl, ("c0_a", "f_d_a", "f_d_b", "rho")),
    "bingham": (Bingham, ("f_c_a", "f_c_b", "c0_a")),
    "mount": (ElastomerMount, ("c2", "alpha", "gamma")),
}  # fmt: skip
"""name → (constructor of the starting model, fields fitted by default)."""


def model_and_params(name: str, params=None):
    """The starting model for `name` and the fields to fit (`params`, or the defaults).

    **Raises:** `ValueError` for an unknown model name."""
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r}; choose from {', '.join(MODELS)}")
    make, default = MODELS[name]
    return make(), tuple(params) if params else default
