r"""The linear quarter car as a state space: the plant of the quarter-car LQR design
(`jaxmr.control.quarter_car_lqr`).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from .._validation import check_nonnegative
from .quarter_car import QuarterCar

__all__ = ["QuarterCarStateSpace", "quarter_car_state_space"]


class QuarterCarStateSpace(eqx.Module):
    r"""The linear quarter car $\dot y = A y + B F + E \dot z_r$,
    $z = C y + D F$ (`quarter_car_state_space`).

    - `A` (4, 4), `B` (4, 1), `E` (4, 1): state, damper-force and road-velocity matrices
      on $y = [x, \dot z_s, z_u - z_r, \dot z_u]$ [m, m/s, m, m/s].
    - `C` (3, 4), `D` (3, 1): the outputs $z = [\ddot z_s, x, z_u - z_r]$
      [m/s², m, m] (body acceleration, suspension travel, tyre deflection).
    """

    A: jax.Array
    B: jax.Array
    E: jax.Array
    C: jax.Array
    D: jax.Array


def quarter_car_state_space(car: QuarterCar, *, passive_damping=0.0) -> QuarterCarStateSpace:
    r"""The quarter car (a `jaxmr.vehicles.QuarterCar`, linear: no bump stops) as a state space
    with the controlled damper force $F$ [N] as input and the road velocity $\dot z_r$
    [m/s] as disturbance.

    With $x = z_s - z_u$, $x_t = z_u - z_r$ and a passive viscous damper $c_p$
    (`passive_damping`) in parallel with $F$, both against the motion ($F \dot x > 0$
    dissipates),

    $$m_s \ddot z_s = -k_s x - c_p \dot x - F,\qquad
      m_u \ddot z_u = k_s x + c_p \dot x + F - k_t x_t - c_t(\dot z_u - \dot z_r),$$

    on the state $y = [x, \dot z_s, x_t, \dot z_u]$ (the usual choice in the LQ
    suspension literature surveyed by Hrovat 1997, with the road velocity as the white-noise
    input).

    **Arguments:**
    - `car`: its `sprung_mass` $m_s$ [kg], `unsprung_mass` $m_u$ [kg],
      `spring_stiffness` $k_s$ [N/m], `tyre_stiffness` $k_t$ [N/m] and `tyre_damping`
      $c_t$ [N·s/m] are used; bump stops are ignored (linear model).
    - `passive_damping`: $c_p$ [N·s/m], ≥ 0.

    **Returns:** a `QuarterCarStateSpace`, differentiable in the car's fields.
    """
    check_nonnegative("passive_damping", passive_damping, unit="N·s/m")
    ms, mu = car.sprung_mass, car.unsprung_mass
    ks, kt, ct = car.spring_stiffness, car.tyre_stiffness, car.tyre_damping
    cp = passive_damping
    dtype = jnp.result_type(*(jnp.asarray(v) for v in (ms, mu, ks, kt, ct, cp)), float)
    z = jnp.zeros((), dtype)
    one = jnp.ones((), dtype)
    f = lambda v: jnp.asarray(v, dtype)
    ms, mu, ks, kt, ct, cp = (f(v) for v in (ms, mu, ks, kt, ct, cp))
    accel = jnp.stack([-ks / ms, -cp / ms, z, cp / ms])  # z̈_s = accel·y − F/m_s
    A = jnp.stack(
        [
            jnp.stack([z, one, z, -one]),
            accel,
            jnp.stack([z, z, z, one]),
            jnp.stack([ks / mu, cp / mu, -kt / mu, -(cp + ct) / mu]),
        ]
    )
    B = jnp.stack([z, -one / ms, z, one / mu])[:, None]
    E = jnp.stack([z, z, -one, ct / mu])[:, None]
    C = jnp.stack([accel, jnp.stack([one, z, z, z]), jnp.stack([z, z, one, z])])
    D = jnp.stack([-one / ms, z, z])[:, None]
    return QuarterCarStateSpace(A=A, B=B, E=E, C=C, D=D)
