"""Copper coils of MR dampers: turns, resistance, inductance, time constant and power
from the coil window and the wire (seed 003 eq. 7)."""

from __future__ import annotations

import math

import numpy as np

from .._fields import AbstractModel, FloatLike, check_fields, nonnegative, positive, quantity
from .._validation import check_positive, check_range, concrete

COPPER_RESISTIVITY = 1.72e-8
"""Resistivity of annealed copper at 20 °C [Ω·m] (IEC 60028: 1/58 Ω·mm²/m)."""

COPPER_TEMPERATURE_COEFFICIENT = 3.93e-3
"""Temperature coefficient of copper's resistivity at 20 °C [1/K]."""

MAX_FILL_FACTOR = 0.9
"""Largest copper fill factor accepted [-] (close packing of round wire is π/(2√3) ≈ 0.907)."""


class Coil(AbstractModel):
    r"""A copper coil wound in a rectangular window, from its size and wire (seed 003 eq. 7).

    With window area $A_w = L_w d_w$, bare wire area $a = \pi d^2/4$ and copper fill factor
    $k$ (copper area / window area),

    - turns $N = k A_w / a$ (continuous, so gradients reach it);
    - mean turn length $\ell_t = 2\pi(r_i + d_w/2)$, wire length $\ell = N\ell_t$;
    - resistance $R = \rho(T)\,\ell/a$, $\rho(T) = \rho_{20}[1 + \alpha(T - 20\,°C)]$;
    - inductance $L = N^2/\mathcal{R}$ for circuit reluctance $\mathcal{R}$, electrical
      time constant $T_e = L/R$ (seed 003 eq. 7), power $I^2R$, voltage $IR + L\,\dot I$.

    **Arguments:**
    - `inner_radius`: radius of the winding's inner surface (the core) [m], ≥ 0.
    - `window_length`: axial length of the coil window $L_w$ [m], > 0.
    - `window_depth`: radial depth of the window $d_w$ [m], > 0.
    - `wire_diameter`: bare copper diameter $d$ [m]; must fit the window.
    - `fill_factor`: $k \in (0, 0.9]$ [-]; default 0.6 (random-wound enamelled wire).
    - `temperature`: winding temperature [°C], default 20.
    - `resistivity`: $\rho_{20}$ [Ω·m], default `COPPER_RESISTIVITY`.
    - `temperature_coefficient`: $\alpha$ [1/K], default `COPPER_TEMPERATURE_COEFFICIENT`.

    **Raises:** `ValueError` naming the parameter when the window is empty or negative,
    the fill factor is outside $(0, 0.9]$, the wire is wider than the window, or the
    window holds less than one turn. `Coil.from_turns` builds a coil from a turn count.
    """

    inner_radius: FloatLike = nonnegative(unit="m")
    window_length: FloatLike = positive(unit="m")
    window_depth: FloatLike = positive(unit="m")
    wire_diameter: FloatLike = positive(unit="m")
    fill_factor: FloatLike = quantity(0.6, "", low=0.0, high=MAX_FILL_FACTOR, low_open=True)
    temperature: FloatLike = quantity(20.0, "°C", low=-273.15, low_open=True)
    resistivity: FloatLike = positive(COPPER_RESISTIVITY, "Ω·m")
    temperature_coefficient: FloatLike = nonnegative(COPPER_TEMPERATURE_COEFFICIENT, "1/K")

    def __check_init__(self):
        check_fields(self)  # declared ranges first (equinox runs this before AbstractModel)
        vals = [concrete(v) for v in (self.window_length, self.window_depth, self.wire_diameter)]
        vals.append(concrete(self.fill_factor))
        if any(v is None for v in vals):
            return
        length, depth, d, k = vals
        if not np.all(d <= np.minimum(length, depth)):
            raise ValueError(
                f"wire_diameter must fit the coil window (window_length "
                f"{float(np.min(length)):.6g} m, window_depth {float(np.min(depth)):.6g} m); "
                f"got {float(np.max(d)):.6g} m"
            )
        turns = k * length * depth / (0.25 * math.pi * d**2)
        if not np.all(turns >= 1.0):
            raise ValueError(
                f"the coil window holds less than one turn of wire_diameter "
                f"{float(np.max(d)):.6g} m at fill_factor {float(np.min(k)):.6g}; "
                f"turns would be {float(np.min(turns)):.6g}"
            )

    @classmethod
    def from_turns(
        cls, turns, *, wire_diameter, inner_radius, window_length, window_depth, **kwargs
    ) -> Coil:
        r"""A coil of `turns` $N \ge 1$ of `wire_diameter` [m] in the given window.

        The fill factor is $N\pi d^2/(4 L_w d_w)$; `ValueError` if it exceeds
        `MAX_FILL_FACTOR` (the turns do not fit the window). Other keyword arguments go
        to `Coil` (temperature, resistivity, ...).
        """
        check_range("turns", turns, 1.0, math.inf, high_open=True)
        check_positive("wire_diameter", wire_diameter, unit="m")
        check_positive("window_length", window_length, unit="m")
        check_positive("window_depth", window_depth, unit="m")
        fill = turns * 0.25 * math.pi * wire_diameter**2 / (window_length * window_depth)
        k = concrete(fill)
        if k is not None and not np.all(k <= MAX_FILL_FACTOR):
            raise ValueError(
                f"turns = {float(np.max(concrete(turns))):.6g} of wire_diameter "
                f"{float(np.max(concrete(wire_diameter))):.6g} m do not fit the coil window "
                f"({float(np.min(concrete(window_length))):.6g} m × "
                f"{float(np.min(concrete(window_depth))):.6g} m): fill factor "
                f"{float(np.max(k)):.6g} > {MAX_FILL_FACTOR}"
            )
        return cls(inner_radius, window_length, window_depth, wire_diameter, fill, **kwargs)

    @property
    def window_area(self):
        """$L_w d_w$ [m²]."""
        return self.window_length * self.window_depth

    @property
    def wire_area(self):
        """Bare copper cross-section $\\pi d^2/4$ [m²]."""
        return 0.25 * math.pi * self.wire_diameter**2

    @property
    def turns(self):
        """$N = k A_w / a$ [-] (continuous)."""
        return self.fill_factor * self.window_area / self.wire_area

    @property
    def mean_turn_length(self):
        """$2\\pi(r_i + d_w/2)$ [m]."""
        return 2.0 * math.pi * (self.inner_radius + 0.5 * self.window_depth)

    @property
    def wire_length(self):
        """$N \\ell_t$ [m]."""
        return self.turns * self.mean_turn_length

    @property
    def resistance(self):
        """$\\rho_{20}[1 + \\alpha(T - 20)]\\,\\ell/a$ [Ω]."""
        rho = self.resistivity * (1.0 + self.temperature_coefficient * (self.temperature - 20.0))
        return rho * self.wire_length / self.wire_area

    def mmf(self, current):
        """Magnetomotive force $N I$ [A] at `current` [A]."""
        return self.turns * current

    def inductance(self, reluctance):
        """$N^2/\\mathcal{R}$ [H] for the circuit `reluctance` [A/Wb]
        (e.g. `SeriesCircuit.reluctance()`; see also `incremental_inductance`)."""
        return self.turns**2 / reluctance

    def time_constant(self, reluctance):
        """Electrical time constant $T_e = L/R$ [s] (seed 003 eq. 7)."""
        return self.inductance(reluctance) / self.resistance

    def power(self, current):
        """Ohmic power $I^2 R$ [W] at `current` [A]."""
        return current**2 * self.resistance

    def voltage(self, current, current_rate=0.0, reluctance=None):
        """Supply voltage [V]: $I R$, plus $L\\,\\mathrm{d}I/\\mathrm{d}t$ when `reluctance`
        [A/Wb] is given with `current_rate` [A/s]."""
        v = current * self.resistance
        if reluctance is not None:
            v = v + self.inductance(reluctance) * current_rate
        return v
