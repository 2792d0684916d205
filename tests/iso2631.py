"""ISO 2631-1 oracles shared by the weighting and metrics tests: the Wk table, the ISO
8041-1 design-goal factors and the Annex A transfer functions (NumPy)."""

from __future__ import annotations

import math

import jax.numpy as jnp
import numpy as np

# ISO 2631-1:1997 Table 3, Wk weighting factors (the table's milli-units / 1000) at the
# nominal one-third-octave centres 0.5 … 80 Hz.
TABLE_F = np.array([0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0,
                    10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0])  # fmt: skip
TABLE_WK = np.array([0.418, 0.459, 0.477, 0.482, 0.484, 0.494, 0.531, 0.631, 0.804, 0.967,
                     1.039, 1.054, 1.036, 0.988, 0.902, 0.768, 0.636, 0.513, 0.405, 0.314,
                     0.246, 0.186, 0.132])  # fmt: skip

# ISO 8041-1:2017 Annex B design-goal factors (4 significant figures) at true band
# centres 10^(n/10) Hz: (weighting, band number n, factor).
ISO8041_B = [
    ("Wk", 8, 1.054),
    ("Wb", 8, 1.054),
    ("Wb", 0, 0.3853),
    ("Wb", 20, 0.1154),
    ("Wd", 0, 1.011),
    ("We", 9, 0.1263),
    ("Wf", -8, 1.004),
    ("Wf", -10, 0.6951),
    ("Wj", 8, 0.947),
    ("Wj", 9, 1.016),
    ("Wm", 2, 0.9342),
]


def iso_transfer(f, f1, q1, f2, q2, f3, f4, q4, f5, q5, f6, q6, k):
    """ISO 2631-1 Annex A weighting W(j2πf) as the product of its factors (numpy)."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w = lambda x: 2 * np.pi * x
    h = s**2 / (s**2 + w(f1) * s / q1 + w(f1) ** 2)
    h = h * w(f2) ** 2 / (s**2 + w(f2) * s / q2 + w(f2) ** 2)
    if math.isfinite(f4):
        num = 1 + s / w(f3) if math.isfinite(f3) else 1.0
        h = h * num / (1 + s / (w(f4) * q4) + s**2 / w(f4) ** 2)
    if math.isfinite(f5):
        h = h * (s**2 + w(f5) * s / q5 + w(f5) ** 2) / (s**2 + w(f6) * s / q6 + w(f6) ** 2)
    return k * h


def time_grid(duration, dt):
    return jnp.arange(int(round(duration / dt)) + 1, dtype=float) * dt
