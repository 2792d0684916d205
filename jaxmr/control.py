r"""Semi-active controllers as differentiable PyTrees (DESIGN.md §7).

A controller maps `jaxmr.vehicles.Measurements` to a current command [A]. Gains are float
fields (so `jax.grad` reaches them); every switching law is smoothed with an explicit,
tightenable scale; the command is saturated smoothly to $[0, I_{max}]$ and then passes
through the damper's coil dynamics (`jaxmr.dampers.current`) where the damper has them.

The semi-active condition. An MR damper can only resist the relative motion
($F v \ge 0$). Skyhook asks for $F = c_{sky}\dot z_s$, which it can deliver only when
$\dot z_s v > 0$; the smoothed switch is $\sigma(\dot z_s v / s^2)$ with
$\sigma(u) = \tfrac12(1 + \tanh u)$ and the product scale $s^2$ [m²/s²]. Clipped-optimal
control (`ClippedOptimal`) switches on the power $F_d v$ of its LQR force demand, at the scale
$s_F s_v$ [W] of its force and velocity smoothings.
"""

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ._numerics import smooth_abs, smooth_min, smooth_step
from ._validation import (
    check_less,
    check_nonnegative,
    check_positive,
    check_range,
    concrete,
    float_array,
)
from .lqr import quarter_car_lqr
from .vehicles import Measurements


class AbstractController(eqx.Module):
    """Maps measurements to a current command [A] in [0, `max_current`]."""

    max_current: eqx.AbstractVar[float]
    current_smoothing: eqx.AbstractVar[float]

    @abc.abstractmethod
    def demand(self, m: Measurements):
        """The unsaturated current demand [A]."""

    def __call__(self, m: Measurements):
        # Smooth at the top (the command approaches I_max within s·ln 2 at a demand of
        # exactly I_max), exact at the bottom: demands are ≥ 0 by construction and the
        # final clip only guards the bounds against rounding.
        capped = smooth_min(self.demand(m), self.max_current, self.current_smoothing)
        return jnp.clip(capped, 0.0, self.max_current)


def _check_common(c):
    check_positive("max_current", c.max_current, unit="A")
    check_positive("current_smoothing", c.current_smoothing, unit="A")
    check_less("current_smoothing", c.current_smoothing, "max_current / 10", 0.1 * c.max_current,
               unit="A")  # fmt: skip


class Passive(AbstractController):
    """A fixed current (passive-on / passive-off MR damper)."""

    current: float = 0.0
    max_current: float = 3.0
    current_smoothing: float = 1e-3

    def __check_init__(self):
        _check_common(self)
        check_nonnegative("current", self.current, unit="A")
        check_less("current", self.current, "max_current + current_smoothing",
                   self.max_current + self.current_smoothing, unit="A")  # fmt: skip

    def demand(self, m):
        return self.current + 0.0 * m.relative_velocity

    def __call__(self, m):
        # A fixed current is exact (no smoothing of a constant command).
        return jnp.minimum(self.current, self.max_current) + 0.0 * m.relative_velocity


class Skyhook(AbstractController):
    r"""Continuous skyhook: $i = g\,|\dot z_s|\,\sigma(\dot z_s v / s^2)$ (+ a base current).

    **Fields:** `gain` g [A·s/m], `base_current` [A] applied always, `max_current` [A],
    `switch_scale` s [m/s] of the semi-active condition, `current_smoothing` [A].
    With `on_off=True` the demand is $I_{max}\,\sigma(\dot z_s v / s^2)$ (on/off skyhook).
    """

    gain: float = 20.0
    base_current: float = 0.0
    max_current: float = 3.0
    switch_scale: float = 0.01
    current_smoothing: float = 0.02
    on_off: bool = eqx.field(static=True, default=False)

    def __check_init__(self):
        _check_common(self)
        check_nonnegative("gain", self.gain, unit="A·s/m")
        check_nonnegative("base_current", self.base_current, unit="A")
        check_positive("switch_scale", self.switch_scale, unit="m/s")

    def demand(self, m):
        on = smooth_step(m.sprung_velocity * m.relative_velocity / self.switch_scale**2, 1.0)
        if self.on_off:
            return self.base_current + self.max_current * on
        return self.base_current + self.gain * smooth_abs(m.sprung_velocity, self.switch_scale) * on


class Groundhook(AbstractController):
    r"""Groundhook: $i = g\,|\dot z_u|\,\sigma(-\dot z_u v / s^2)$ (road-holding control)."""

    gain: float = 20.0
    base_current: float = 0.0
    max_current: float = 3.0
    switch_scale: float = 0.01
    current_smoothing: float = 0.02

    def __check_init__(self):
        _check_common(self)
        check_nonnegative("gain", self.gain, unit="A·s/m")
        check_positive("switch_scale", self.switch_scale, unit="m/s")

    def demand(self, m):
        on = smooth_step(-m.unsprung_velocity * m.relative_velocity / self.switch_scale**2, 1.0)
        return (
            self.base_current + self.gain * smooth_abs(m.unsprung_velocity, self.switch_scale) * on
        )


class Hybrid(AbstractController):
    r"""Hybrid skyhook–groundhook: $i = \alpha\, i_{sky} + (1-\alpha)\, i_{ground}$."""

    skyhook: Skyhook
    groundhook: Groundhook
    blend: float = 0.5
    max_current: float = 3.0
    current_smoothing: float = 0.02

    def __check_init__(self):
        _check_common(self)
        check_range("blend", self.blend, 0.0, 1.0)

    def demand(self, m):
        return self.blend * self.skyhook.demand(m) + (1 - self.blend) * self.groundhook.demand(m)


class PositionSkyhook(AbstractController):
    r"""Position-aware skyhook for the NDS-MRD (seed 000 §4.2, "improved ceiling control").

    Seed 000 drives its NDS-MRD with an improved skyhook ("ceiling") law whose current
    also depends on the piston position, through a 2-D lookup of damping against
    displacement and current. Here the skyhook demand is scaled by the position:
    $i = i_{sky}(1 + k_x (x/x_{ref})^2)$, raising the current as the piston leaves the
    cylindrical zone ($|x| > x_{ref}$), where the narrowing gap already stiffens the damper.
    `position_gain` $k_x$ [-] = 0 gives plain skyhook.
    """

    skyhook: Skyhook
    position_gain: float = 0.0
    reference_travel: float = 0.03
    max_current: float = 3.0
    current_smoothing: float = 0.02

    def __check_init__(self):
        _check_common(self)
        check_positive("reference_travel", self.reference_travel, unit="m")

    def demand(self, m):
        scale = 1.0 + self.position_gain * (m.travel / self.reference_travel) ** 2
        return self.skyhook.demand(m) * scale


class PositionProportional(AbstractController):
    r"""Position-proportional current, seed 003 §6: $i = K_p |x|$ or $i = K_p x^2$.

    Seed 003 controls its impact absorber by the piston position, with the linear law
    $i = K_p x$ or the quadratic $i = K_p x^2$ (`order` 1 or 2), $x$ measured from where
    braking starts.
    """

    gain: float = 10.0
    order: int = eqx.field(static=True, default=1)
    position_smoothing: float = 1e-4
    max_current: float = 3.0
    current_smoothing: float = 0.02

    def __check_init__(self):
        _check_common(self)
        check_nonnegative("gain", self.gain)
        if self.order not in (1, 2):
            raise ValueError(f"order must be 1 or 2; got {self.order}")

    def demand(self, m):
        if self.order == 1:
            return self.gain * smooth_abs(m.travel, self.position_smoothing)
        return self.gain * m.travel**2


class ClippedOptimal(AbstractController):
    r"""Clipped-optimal control: an optimal (LQR) force demand, realised only where the
    semi-active damper can produce it (Dyke et al. 1996; Hrovat 1997).

    The desired damper force is the full-state feedback $F_d = -K y$ on
    $y = [x, \dot z_s, z_u - z_r, \dot z_u]$ (travel, sprung velocity, tyre deflection,
    unsprung velocity); like the damper force, $F_d$ is the force against the motion
    (DESIGN.md §3: $F_d v > 0$ is dissipative). A semi-active damper can only dissipate,
    so the demand is realised only where $F_d v > 0$; there the current is $|F_d|/k_F$ for
    a force-per-current slope $k_F$ [N/A], elsewhere zero:

    $$i = \frac{|F_d|_{s_F}}{k_F}\,\sigma\!\left(\frac{F_d v}{s_F s_v}\right),\qquad
      \sigma(u) = \tfrac12(1 + \tanh u),$$

    with $|\cdot|_{s_F}$ the smooth absolute value of width $s_F$ (`force_smoothing`
    [N]) and the switch on the power $F_d v$ [W] at the scale $s_F s_v$ (`velocity_smoothing`
    $s_v$ [m/s]). The tyre deflection is not measured on a real car: the law assumes an
    ideal observer (`jaxmr.vehicles.Measurements.tyre_deflection`). `ClippedOptimal.lqr`
    computes $K$ for a quarter car (`jaxmr.lqr.quarter_car_lqr`).

    **Fields:**
    - `gains`: $K$ [N/m, N·s/m, N/m, N·s/m], shape `(4,)`, a differentiable field
      (a passive damper $c$ would be $K = [0, -c, 0, c]$).
    - `force_per_current`: $k_F$ [N/A], > 0: the MR force per ampere about the operating
      point (the field-dependent force only; a zero-field viscous part belongs in the
      plant, `passive_damping` of `lqr`).
    - `force_smoothing`: $s_F$ [N], > 0 (default 10 N: the current follows $|F_d|$
      within 0.5 % beyond 3 $s_F$).
    - `velocity_smoothing`: $s_v$ [m/s], > 0 (default 0.01 m/s, the switch scale of
      `Skyhook`; with $s_F$ the switch turns on over $|F_d v| \lesssim 0.1$ W, e.g.
      within 1 mm/s of $v = 0$ at $F_d$ = 100 N). The switch's slope
      $\partial i/\partial v \approx F_d^2/(2 k_F s_F s_v)$ bounds the explicit step where
      the current acts on the force without coil lag: tighten both scales with care.
    - `max_current` [A], `current_smoothing` [A]: the saturation (`AbstractController`).

    ??? cite
        S. J. Dyke, B. F. Spencer, M. K. Sain, J. D. Carlson, "Modeling and control of
        magnetorheological dampers for seismic response reduction", Smart Mater. Struct.
        5 (1996) 565–575 (clipped-optimal control).
        D. Hrovat, "Survey of advanced suspension developments and related optimal
        control applications", Automatica 33(10) (1997) 1781–1817.
    """

    gains: jnp.ndarray = eqx.field(converter=float_array)
    force_per_current: float = 500.0
    force_smoothing: float = 10.0
    velocity_smoothing: float = 0.01
    max_current: float = 3.0
    current_smoothing: float = 0.02

    def __check_init__(self):
        _check_common(self)
        if self.gains.shape != (4,):
            raise ValueError(
                "gains must have shape (4,) (travel, sprung velocity, tyre deflection, "
                f"unsprung velocity); got shape {self.gains.shape}"
            )
        gains = concrete(self.gains)
        if gains is not None and not np.all(np.isfinite(gains)):
            raise ValueError(f"gains must be finite [N/m, N·s/m, N/m, N·s/m]; got {gains}")
        check_positive("force_per_current", self.force_per_current, unit="N/A")
        check_positive("force_smoothing", self.force_smoothing, unit="N")
        check_positive("velocity_smoothing", self.velocity_smoothing, unit="m/s")

    @classmethod
    def lqr(
        cls,
        car,
        *,
        force_per_current=500.0,
        max_current=3.0,
        force_smoothing=10.0,
        velocity_smoothing=0.01,
        current_smoothing=0.02,
        **weights,
    ):
        r"""Clipped-optimal control with the LQR gains of the quarter car `car`.

        **Arguments:**
        - `car`: a `jaxmr.vehicles.QuarterCar`.
        - `force_per_current`, `max_current`, `force_smoothing`, `velocity_smoothing`,
          `current_smoothing`: the fields of `ClippedOptimal`.
        - `**weights`: passed to `jaxmr.lqr.quarter_car_lqr`: `acceleration_weight`
          $\rho_a$ [s⁴/m²], `travel_weight` $\rho_x$ [1/m²], `tyre_weight` $\rho_t$
          [1/m²], `force_weight` $r$ [1/N²], `passive_damping` [N·s/m] (see there for
          the cost and the defaults).

        **Returns:** a `ClippedOptimal` whose `gains` stay differentiable in the weights
        and the car's fields (implicitly through the Riccati solve).
        """
        return cls(
            gains=quarter_car_lqr(car, **weights),
            force_per_current=force_per_current,
            force_smoothing=force_smoothing,
            velocity_smoothing=velocity_smoothing,
            max_current=max_current,
            current_smoothing=current_smoothing,
        )

    def desired_force(self, m: Measurements):
        """The LQR force demand $F_d = -K y$ [N] (against the motion)."""
        if m.tyre_deflection is None:
            raise ValueError(
                "ClippedOptimal needs Measurements.tyre_deflection (full-state feedback); "
                "got None: the vehicle or the caller provides no tyre deflection"
            )
        y = jnp.stack(
            jnp.broadcast_arrays(
                m.travel, m.sprung_velocity, m.tyre_deflection, m.unsprung_velocity
            ),
            axis=-1,
        )
        return -(y @ self.gains)

    def demand(self, m):
        fd = self.desired_force(m)
        power_scale = self.force_smoothing * self.velocity_smoothing
        on = smooth_step(fd * m.relative_velocity / power_scale, 1.0)
        return smooth_abs(fd, self.force_smoothing) / self.force_per_current * on


class NeuralPolicy(AbstractController):
    """A small MLP policy (equinox) from the four measurements to a current demand [A].

    Inputs are scaled by `input_scale` (m/s, m/s, m, m/s) before the network; the output is
    passed through a softplus and saturated to [0, `max_current`].
    """

    mlp: eqx.nn.MLP
    input_scale: jnp.ndarray
    max_current: float = 3.0
    current_smoothing: float = 0.02

    def __init__(self, key, width=16, depth=2, max_current=3.0, current_smoothing=0.02):
        self.mlp = eqx.nn.MLP(4, "scalar", width, depth, activation=jnp.tanh, key=key)
        self.input_scale = jnp.array([0.3, 1.0, 0.03, 0.3])
        self.max_current = max_current
        self.current_smoothing = current_smoothing

    def __check_init__(self):
        _check_common(self)

    def demand(self, m):
        u = (
            jnp.stack([m.sprung_velocity, m.unsprung_velocity, m.travel, m.relative_velocity])
            / self.input_scale
        )
        return jax.nn.softplus(self.mlp(u))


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
    piston position, $i = K_p x$ (`PositionProportional`). Eq. 13 asks the braking force
    to dissipate the energy $E_k$ over the stroke $x_{max}$, taking the force at
    $x = x_{max}$ and the mean piston velocity $v_p$ (the seed uses half the impact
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
      work over the stroke: `jaxmr.systems.ImpactRig.energy_to_absorb`), ≥ 0.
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
