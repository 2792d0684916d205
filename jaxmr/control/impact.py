r"""The gain of seed 003's position-proportional impact control (`impact_gain`)."""

from __future__ import annotations

import jax.numpy as jnp

from .._validation import check_nonnegative, check_positive

__all__ = ["impact_gain"]

_IMPACT_CRITERIA = ("end_force", "work")


def impact_gain(
    kinetic_energy,
    mean_velocity,
    *,
    stroke=0.07,
    static_friction=250.0,
    friction_coefficient=0.0,
    viscous_coefficient=830.0,
    mr_coefficient=500.0,
    order=1,
    criterion="end_force",
):
    r"""Gain $K_p$ of the position-proportional impact control (seed 003 §6, eqs. 12–14).

    Seed 003 eq. 12 models the absorber force as
    $F_b = F_{fs} + (k_f + k_\mu) v_p + k_\tau\sqrt{i}$ and controls the current by the
    piston position, $i = K_p x$ (`jaxmr.control.PositionProportional`). Eq. 13 asks the
    braking force to dissipate the energy $E_k$ over the stroke $x_{max}$, taking the force
    at $x = x_{max}$ and the mean piston velocity $v_p$ (the seed uses half the impact
    velocity, $v_p = v_s/2$): $E_k = (F_{fs} + (k_f + k_\mu) v_p
    + k_\tau\sqrt{K_p x_{max}})\,x_{max}$. Solved for $K_p$ this is eq. 14,

    $$K_p = \frac{\big(E_k - (F_{fs} + k_f v_p + k_\mu v_p)\,x_{max}\big)^2}
                 {k_\tau^2\, x_{max}^3}\quad[\mathrm{A/m}],$$

    which checks: the units are J²/((N/√A)² m³) = A/m, and the seed's own case
    (gap 0.5 mm: $F_{fs}$ = 250 N, $k_f + k_\mu$ = 830 N·s/m, $k_\tau$ = 500 N/√A;
    $E_k$ = 45 J at $v_s$ = 0.35 m/s, Fig. 17) gives 3.5 A/m, against the 4 A/m used there.

    - The excess $E_k - F_r x_{max}$ is clipped at zero (eq. 14 squares it, so a mass
      that friction and viscous force alone would stop got a spurious positive gain).
    - `order=2`, the quadratic law $i = K_p x^2$ of seed 003 §6, follows the same way:
      $F_\tau = k_\tau\sqrt{K_p}\,x$ and $K_p = (\ldots)^2/(k_\tau^2 x_{max}^4)$ [A/m²].
    - `criterion="end_force"` is eq. 14: the force *at the end of the stroke* times the
      stroke equals the excess energy. But with $i = K_p x^n$ the MR force grows as
      $x^{n/2}$, so over the stroke it does only $1/(1 + n/2)$ of that work (2/3 for the
      linear law, 1/2 for the quadratic), and the mass reaches the end stop unless the
      friction makes up the difference, as seed 003 observed with the linear law.
      `criterion="work"` asks $\int_0^{x_{max}} F_\tau\,\mathrm{d}x$ to equal the excess
      instead, a gain $(1 + n/2)^2$ times larger.

    **Arguments:**
    - `kinetic_energy`: $E_k$ [J] to dissipate (with gravity on an incline, include its
      work over the stroke: `ImpactRig.energy_to_absorb` of the impact rig), ≥ 0.
    - `mean_velocity`: $v_p$ [m/s], ≥ 0.
    - `stroke`: $x_{max}$ [m] (seed 003: 0.07 m), > 0.
    - `static_friction` $F_{fs}$ [N], `friction_coefficient` $k_f$ [N·s/m],
      `viscous_coefficient` $k_\mu$ [N·s/m]: ≥ 0; defaults are seed 003 §6 for the
      0.5 mm gap (the 0.25 mm gap: 400 N, 0, 7500 N·s/m, $k_\tau$ = 1000 N/√A).
    - `mr_coefficient`: $k_\tau$ [N/√A], > 0.
    - `order`: 1 ($i = K_p x$) or 2 ($i = K_p x^2$).
    - `criterion`: `"end_force"` (eq. 14) or `"work"`.

    **Returns:** $K_p$ [A/m] (order 1) or [A/m²] (order 2); differentiable in every
    numeric argument.

    **Raises:** `ValueError` naming the argument, for values outside the ranges above.
    """
    check_nonnegative("kinetic_energy", kinetic_energy, unit="J")
    check_nonnegative("mean_velocity", mean_velocity, unit="m/s")
    check_positive("stroke", stroke, unit="m")
    check_nonnegative("static_friction", static_friction, unit="N")
    check_nonnegative("friction_coefficient", friction_coefficient, unit="N·s/m")
    check_nonnegative("viscous_coefficient", viscous_coefficient, unit="N·s/m")
    check_positive("mr_coefficient", mr_coefficient, unit="N/√A")
    if order not in (1, 2):
        raise ValueError(f"order must be 1 or 2; got {order!r}")
    if criterion not in _IMPACT_CRITERIA:
        raise ValueError(f"criterion must be one of {_IMPACT_CRITERIA}; got {criterion!r}")
    resistance = static_friction + (friction_coefficient + viscous_coefficient) * mean_velocity
    excess = jnp.maximum(kinetic_energy - resistance * stroke, 0.0)
    factor = 1.0 if criterion == "end_force" else 1.0 + order / 2
    return (factor * excess) ** 2 / (mr_coefficient**2 * stroke ** (order + 2))
