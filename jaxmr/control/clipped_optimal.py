r"""Clipped-optimal control: the quarter-car LQR force (`quarter_car_lqr`), realised by the
MR damper only where it dissipates (`ClippedOptimal`).

The LQR gives the force an active suspension would apply; a semi-active damper can only
resist the motion, so the clipped-optimal law asks for the current of that force where its
power $F_d v$ is positive and for none elsewhere, switched on the power at the scale
$s_F s_v$ [W] of its force and velocity smoothings.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import jax.numpy as jnp

from .._fields import FloatLike, positive, quantity
from .._numerics import smooth_abs, smooth_step
from .._validation import check_nonnegative, concrete
from ..vehicles import Measurements
from ..vehicles.linear import quarter_car_state_space
from .laws import AbstractDemandLaw
from .riccati import _sym, lqr_gain

if TYPE_CHECKING:
    from ..vehicles import QuarterCar

__all__ = ["ClippedOptimal", "quarter_car_lqr"]


def quarter_car_lqr(
    car: QuarterCar,
    *,
    acceleration_weight=1.0,
    travel_weight=2.5e3,
    tyre_weight=4e4,
    force_weight=1e-6,
    passive_damping=0.0,
    **kwargs,
):
    r"""LQR gains of the active quarter car for the classical comfort / road-holding cost.

    The linear quarter car of `quarter_car_state_space` (state
    $y = [x, \dot z_s, z_u - z_r, \dot z_u]$, input the damper force $F$ against the
    motion) and the cost (Hrovat 1997)

    $$J = \int_0^\infty \rho_a \ddot z_s^2 + \rho_x x^2 + \rho_t (z_u - z_r)^2
          + r F^2 \,\mathrm{d}t.$$

    The body acceleration $\ddot z_s = C_a y - F/m_s$ depends on $F$, so with the outputs
    $z = C y + D F$ and $W = \operatorname{diag}(\rho_a, \rho_x, \rho_t)$ the weights are
    $Q = C^\top W C$, $N = C^\top W D$, $R = r + D^\top W D$ (positive even at $r = 0$).
    The optimal force is $F = -K y$; for white-noise road velocity it minimises the
    expected cost rate among all state feedbacks, passive dampers included
    ($F = c\,\dot x$ is $K = [0, -c, 0, c]$).

    The defaults follow Bryson's rule, each weight the inverse square of an acceptable
    value: 1 m/s² of body acceleration, 20 mm of travel, 5 mm of tyre deflection and
    1 kN of force. On the default `QuarterCar` they give
    $K \approx$ [4.5e3 N/m, −2.9e3 N·s/m, 2.1e3 N/m, 8.0e2 N·s/m]: mostly skyhook
    damping on $\dot z_s$. Under white-noise road velocity (covariance analysis) the active
    car has 32 % less RMS body acceleration than with a passive 1500 N·s/m damper, 4 % more
    RMS travel and 22 % more RMS tyre deflection. No seed paper gives LQR weights or gains;
    these are illustrative, not calibrated.

    **Arguments:**
    - `car`: a `jaxmr.vehicles.QuarterCar` (its linear part).
    - `acceleration_weight`: $\rho_a$ [s⁴/m²], ≥ 0.
    - `travel_weight`: $\rho_x$ [1/m²], ≥ 0.
    - `tyre_weight`: $\rho_t$ [1/m²] on the tyre deflection $z_u - z_r$, ≥ 0.
    - `force_weight`: $r$ [1/N²], ≥ 0 (with `acceleration_weight` = 0 it must be > 0).
    - `passive_damping`: $c_p$ [N·s/m] of a passive viscous damper in parallel with the
      controlled force (e.g. an MR damper's zero-field viscous part), ≥ 0. It is part of
      the plant; $F$ and its weight $r$ are then the controlled part only.
    - further keyword arguments go to `jaxmr.control.riccati.solve_care`.

    **Returns:** $K$ [N/m, N·s/m, N/m, N·s/m], shape `(4,)`, in the order of $y$, with
    $F = -K y$; differentiable (implicitly through the Riccati solve) in the weights and in
    the car's fields.

    **Raises:** `ValueError` naming the argument for negative weights, or when no weight
    makes $R$ positive.

    ??? cite
        D. Hrovat, "Survey of advanced suspension developments and related optimal control
        applications", Automatica 33(10) (1997) 1781–1817 (the quarter-car LQ design with
        the acceleration, travel and tyre-deflection cost).
        A. E. Bryson, Y.-C. Ho, "Applied Optimal Control" (1975) (the weight choice).
    """
    for name, value, unit in [
        ("acceleration_weight", acceleration_weight, "s⁴/m²"),
        ("travel_weight", travel_weight, "1/m²"),
        ("tyre_weight", tyre_weight, "1/m²"),
        ("force_weight", force_weight, "1/N²"),
    ]:
        check_nonnegative(name, value, unit=unit)
    a, r = concrete(acceleration_weight), concrete(force_weight)
    if a is not None and r is not None and float(a) == 0.0 and float(r) == 0.0:
        raise ValueError(
            "force_weight must be positive when acceleration_weight is 0 (R = 0 otherwise); got 0"
        )
    sys = quarter_car_state_space(car, passive_damping=passive_damping)
    dtype = sys.A.dtype
    weights = (acceleration_weight, travel_weight, tyre_weight)
    w = jnp.stack([jnp.asarray(v, dtype) for v in weights])
    Q = sys.C.T @ (w[:, None] * sys.C)
    N = sys.C.T @ (w[:, None] * sys.D)
    R = jnp.asarray(force_weight, dtype).reshape(1, 1) + sys.D.T @ (w[:, None] * sys.D)
    K, _ = lqr_gain(sys.A, sys.B, _sym(Q), R, N, **kwargs)
    return K[0]


class ClippedOptimal(AbstractDemandLaw):
    r"""Clipped-optimal control: an optimal (LQR) force demand, realised only where the
    semi-active damper can produce it (Dyke et al. 1996; Hrovat 1997).

    The desired damper force is the full-state feedback $F_d = -K y$ on
    $y = [x, \dot z_s, z_u - z_r, \dot z_u]$ (travel, sprung velocity, tyre deflection,
    unsprung velocity); like the damper force, $F_d$ is the force against the motion
    ($F_d v > 0$ is dissipative). A semi-active damper can only dissipate, so the demand
    is realised only where $F_d v > 0$; there the current is $|F_d|/k_F$ for a
    force-per-current slope $k_F$ [N/A], elsewhere zero:

    $$i = \frac{|F_d|_{s_F}}{k_F}\,\sigma\!\left(\frac{F_d v}{s_F s_v}\right),\qquad
      \sigma(u) = \tfrac12(1 + \tanh u),$$

    with $|\cdot|_{s_F}$ the smooth absolute value of width $s_F$ (`force_smoothing`
    [N]) and the switch on the power $F_d v$ [W] at the scale $s_F s_v$ (`velocity_smoothing`
    $s_v$ [m/s]). The tyre deflection is not measured on a real car: the law assumes an
    ideal observer (`jaxmr.vehicles.Measurements.tyre_deflection`). `ClippedOptimal.lqr`
    computes $K$ for a quarter car (`quarter_car_lqr`). The maximum current is the
    saturating `jaxmr.control.Controller`'s.

    **Fields:**
    - `gains`: $K$ [N/m, N·s/m, N/m, N·s/m], shape `(4,)`, finite, a differentiable field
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

    ??? cite
        S. J. Dyke, B. F. Spencer, M. K. Sain, J. D. Carlson, "Modeling and control of
        magnetorheological dampers for seismic response reduction", Smart Mater. Struct.
        5 (1996) 565–575 (clipped-optimal control).
        D. Hrovat, "Survey of advanced suspension developments and related optimal
        control applications", Automatica 33(10) (1997) 1781–1817.
    """

    gains: FloatLike = quantity(unit="N/m, N·s/m, N/m, N·s/m")
    force_per_current: FloatLike = positive(500.0, "N/A")
    force_smoothing: FloatLike = positive(10.0, "N")
    velocity_smoothing: FloatLike = positive(0.01, "m/s")

    def __check_init__(self):
        if self.gains.shape != (4,):
            raise ValueError(
                "gains must have shape (4,) (travel, sprung velocity, tyre deflection, "
                f"unsprung velocity); got shape {self.gains.shape}"
            )

    @classmethod
    def lqr(
        cls,
        car: QuarterCar,
        *,
        force_per_current=500.0,
        force_smoothing=10.0,
        velocity_smoothing=0.01,
        **weights,
    ) -> ClippedOptimal:
        r"""The clipped-optimal law with the LQR gains of the quarter car `car`.

        **Arguments:**
        - `car`: a `jaxmr.vehicles.QuarterCar`.
        - `force_per_current` [N/A], `force_smoothing` [N], `velocity_smoothing` [m/s]:
          the fields of `ClippedOptimal`.
        - `**weights`: passed to `quarter_car_lqr`: `acceleration_weight` $\rho_a$
          [s⁴/m²], `travel_weight` $\rho_x$ [1/m²], `tyre_weight` $\rho_t$ [1/m²],
          `force_weight` $r$ [1/N²], `passive_damping` [N·s/m] (see there for the cost
          and the defaults).

        **Returns:** a `ClippedOptimal` whose `gains` stay differentiable in the weights
        and the car's fields (implicitly through the Riccati solve); saturate it with
        `jaxmr.control.Controller(law, max_current=...)`.

        **Raises:** `TypeError` for `max_current` or `current_smoothing`, which belong to
        the `Controller`.
        """
        for name in ("max_current", "current_smoothing"):
            if name in weights:
                raise TypeError(
                    f"ClippedOptimal.lqr takes no {name}: the saturation is the Controller's, "
                    f"Controller(ClippedOptimal.lqr(car, ...), {name}=...)"
                )
        return cls(
            gains=quarter_car_lqr(car, **weights),
            force_per_current=force_per_current,
            force_smoothing=force_smoothing,
            velocity_smoothing=velocity_smoothing,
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
