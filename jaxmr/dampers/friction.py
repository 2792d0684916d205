r"""Seal and guide friction (seed 003 eq. 9), smoothed.

Seed 003 eq. 9 (a Stribeck curve): $F_f = k_f v + \mathrm{sgn}(v)\, F_{tm}\, e^{-\beta|v|}$
with the static force $F_{tm}$ at $v \approx 0$. A pure Stribeck term vanishes at high
speed; real seals keep a Coulomb level $F_c$ as well, so `SealFriction` writes

$$F_f = k_f v + \tanh(v/v_s)\,\big(F_c + (F_{tm} - F_c)\, e^{-\beta |v|}\big),$$

which is seed 003 eq. 9 for $F_c = 0$ and the usual Coulomb–Stribeck law otherwise. The
$\tanh$ with scale $v_s$ regularises the sign, so that gradients exist at $v = 0$: below
$v_s$ the friction is viscous-like with slope $k_f + \max(F_{tm}, F_c)/v_s$, which an
explicit integrator's step must resolve. At the seeds' low test speeds (0.016 m/s)
friction dominates the 0 A force of an MR damper, so every MR damper carries one.
"""

from __future__ import annotations

import jax.numpy as jnp

from .._fields import AbstractModel, FloatLike, nonnegative, positive
from .._numerics import smooth_abs, smooth_sign


class SealFriction(AbstractModel):
    """Coulomb–Stribeck seal friction (module docstring).

    **Fields:** `coulomb` F_c [N], `static` F_tm [N] (≥ F_c gives a Stribeck peak),
    `viscous` k_f [N·s/m], `stribeck_decay` β [s/m], `velocity_scale` v_s [m/s].
    """

    coulomb: FloatLike = nonnegative(0.0, "N")
    static: FloatLike = nonnegative(0.0, "N")
    viscous: FloatLike = nonnegative(0.0, "N·s/m")
    stribeck_decay: FloatLike = nonnegative(10.0, "s/m")
    velocity_scale: FloatLike = positive(1e-3, "m/s")

    def __call__(self, v):
        """Friction force [N] against the motion at velocity `v` [m/s]."""
        speed = smooth_abs(v, self.velocity_scale)
        level = self.coulomb + (self.static - self.coulomb) * jnp.exp(-self.stribeck_decay * speed)
        return self.viscous * v + smooth_sign(v, self.velocity_scale) * level
