r"""The Bouc–Wen evolution law shared by the hysteresis models and the elastomer mount.

$$\dot z = -\gamma\lvert w\rvert z\lvert z\rvert^{n-1} - \beta w\lvert z\rvert^n + A w$$

for the hysteretic variable $z$ driven by the rate $w$ (the piston velocity, or the
velocity across the Bouc–Wen element of Spencer's model). $\lvert w\rvert$ is smoothed as
$\sqrt{w^2 + v_s^2}$, never below $\lvert w\rvert$, so $z$ stays inside its bound
$\lvert z\rvert^n < A/(\gamma+\beta)$, and the powers $\lvert z\rvert^n$ use the
double-`where` form, so gradients (also with respect to $n$) are finite at $z = 0$, where
every model starts. With $A \ge 0$ and $\gamma \ge 0$ the loop is bounded whenever
$\gamma + \beta > 0$ (then $\lvert z\rvert^n < A/(\gamma+\beta)$; identified sets in the
literature often have β > γ), and it is also passive (dissipative) when
$\gamma \ge \lvert\beta\rvert$ (Ikhouane & Rodellar 2007): `check_loop_shape` refuses
only unbounded loops, `passive_loop` is the passivity query.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .._validation import concrete


def abs_pow(a, n):
    r"""$a^n$ for $a \ge 0$, with finite gradients (in $a$ and $n$) at $a = 0$."""
    positive = a > 0
    return jnp.where(positive, jnp.exp(n * jnp.log(jnp.where(positive, a, 1.0))), 0.0)


def smooth_speed(v, scale):
    r"""$\sqrt{v^2 + s^2}$: a smooth $\lvert v\rvert$ that is never below $\lvert v\rvert$
    (`v` and `scale` [m/s])."""
    return jnp.sqrt(v * v + scale * scale)


def bouc_wen_rate(z, w, gamma, beta, a, n, scale):
    r"""$\dot z$ (module docstring) at $z$ [m] and rate `w` [m/s]; `gamma`, `beta`
    [m⁻ⁿ], `a` [-], `n` [-], `scale` $v_s$ [m/s] of the smooth $\lvert w\rvert$."""
    za = jnp.abs(z)
    return (
        -gamma * smooth_speed(w, scale) * z * abs_pow(za, n - 1.0)
        - beta * w * abs_pow(za, n)
        + a * w
    )


def check_loop_shape(gamma, beta) -> None:
    """`ValueError` unless gamma + beta > 0 (a bounded loop; `gamma`, `beta` [m⁻ⁿ]);
    tracers pass. A bounded loop need not be passive: see `passive_loop`."""
    g, b = concrete(gamma), concrete(beta)
    if g is None or b is None:
        return
    if not np.all(g + b > 0):
        raise ValueError(
            f"beta must be greater than -gamma (a bounded Bouc–Wen loop) with gamma = "
            f"{float(np.min(g)):.6g} m^-n; got beta = {float(np.min(b)):.6g} m^-n"
        )


def passive_loop(gamma, beta):
    """Whether the Bouc–Wen element of loop shape `gamma`, `beta` [m⁻ⁿ] is passive
    (dissipative over every closed cycle): γ ≥ |β| (Ikhouane & Rodellar 2007). A Python
    `bool` for concrete values, a JAX boolean array under tracing."""
    g, b = concrete(gamma), concrete(beta)
    if g is None or b is None:
        return jnp.all(gamma >= jnp.abs(beta))
    return bool(np.all(g >= np.abs(b)))
