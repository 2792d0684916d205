r"""Calibrated gap-field laws: the flux density $B(i)$ [T] in a valve's gap as a function of
the coil current [A], for valves whose iron circuit is not modelled (the circuit-based
alternative is `jaxmr.magnetics.circuit`)."""

from __future__ import annotations

from .._fields import AbstractModel, FloatLike, positive


class SaturatingFieldLaw(AbstractModel):
    r"""Calibrated gap field $B(i)$ [T] of a valve whose iron circuit is not modelled.

    $$B = \frac{\kappa i}{\big(1 + (\kappa i / B_s)^4\big)^{1/4}}:$$

    linear ($B = \kappa i$) while the iron is far from saturation, odd in $i$, smooth, and
    flat at $\pm B_s$ for large currents; within 1 % of $\kappa i$ up to
    $|\kappa i| = 0.53 B_s$.

    **Fields:** `gain` κ [T/A], `saturation` $B_s$ [T].
    """

    gain: FloatLike = positive(unit="T/A")
    saturation: FloatLike = positive(2.0, "T")

    def __call__(self, current):
        """Flux density [T] in the gap at current `current` [A]."""
        b = self.gain * current
        return b / (1.0 + (b / self.saturation) ** 4) ** 0.25
