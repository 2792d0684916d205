r"""The passive linear reference damper $F = c\,v + k\,x$.

The baseline every MR design is compared with. It has no internal state and ignores the
current.
"""

from __future__ import annotations

from .._fields import FloatLike, nonnegative
from .base import AbstractDamper, no_state


class Linear(AbstractDamper):
    r"""Passive viscous damper with an optional parallel spring, $F = c\,v + k\,x$.

    $F$ [N] is the force against the motion (positive $F$ resists extension), so
    $F v = c v^2 \ge 0$ for the viscous part.

    The default $c = 1500$ N·s/m is a typical passenger-car quarter damper: a damping ratio
    of about 0.3 on 300 kg sprung mass and a 20 kN/m spring ($c = 2\zeta\sqrt{k m}$).

    **Arguments:**
    - `damping`: $c$ [N·s/m], $\ge 0$.
    - `stiffness`: $k$ [N/m], $\ge 0$ (default 0).

    **Raises:** `ValueError` if either is negative or not finite.
    """

    damping: FloatLike = nonnegative(1500.0, "N·s/m")
    stiffness: FloatLike = nonnegative(0.0, "N/m")

    def force(self, x, v, current, state):
        """Force [N] at displacement `x` [m] and velocity `v` [m/s]; `current` is ignored."""
        return self.damping * v + self.stiffness * x, state

    def init_state(self):
        """No internal state: shape `(0,)`."""
        return no_state()

    def prepare(self):
        """Nothing to prepare: this damper itself."""
        return self
