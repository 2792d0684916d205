r"""Deterministic road inputs: sine, sine sweep, bump and step."""

from __future__ import annotations

import math

import jax.numpy as jnp

from .._validation import check_positive, check_range
from .base import Road, _compiled, _float_dtype, _grid, _ramp


@_compiled
def sine(amplitude, frequency, duration, dt=1e-3, phase=0.0):
    r"""Harmonic road $z = A\sin(2\pi f t + \varphi)$, velocity analytic.

    Seed 004 uses $A$ = 75 mm at 20.8 rad/s (`frequency=20.8/(2*pi)`).

    **Arguments:** `amplitude` [m], `frequency` [Hz] (≥ 0), `duration`, `dt` [s],
    `phase` [rad].
    """
    check_range("frequency", frequency, 0.0, math.inf, high_open=True, unit="Hz")
    dtype = _float_dtype(amplitude, frequency, phase)
    t, dt = _grid(duration, dt, dtype)
    w = 2.0 * jnp.pi * jnp.asarray(frequency, dtype)
    arg = w * t + jnp.asarray(phase, dtype)
    amplitude = jnp.asarray(amplitude, dtype)
    return Road(t=t, height=amplitude * jnp.sin(arg), velocity=amplitude * w * jnp.cos(arg), dt=dt)


@_compiled
def sine_sweep(amplitude=0.02, f_start=0.0, f_end=10.0, duration=60.0, dt=1e-3):
    r"""Linear chirp $z = A\sin\theta(t)$, $\theta = 2\pi(f_0 t + (f_1-f_0)t^2/(2T))$.

    The instantaneous frequency $\dot\theta/2\pi$ rises linearly from `f_start` at $t = 0$
    to `f_end` at $t = T$ = `duration`; velocity $A\dot\theta\cos\theta$ is analytic. The
    defaults are seed 000's sweep: 20 mm, 0 → 10 Hz in 60 s.

    **Arguments:** `amplitude` [m], `f_start`, `f_end` [Hz] (≥ 0), `duration`, `dt` [s].

    ??? cite
        Seed 000, §4.2.1 (sweep).
    """
    check_range("f_start", f_start, 0.0, math.inf, high_open=True, unit="Hz")
    check_range("f_end", f_end, 0.0, math.inf, high_open=True, unit="Hz")
    dtype = _float_dtype(amplitude, f_start, f_end)
    t, dt = _grid(duration, dt, dtype)
    f0, f1 = jnp.asarray(f_start, dtype), jnp.asarray(f_end, dtype)
    rate = (f1 - f0) / float(duration)
    theta = 2.0 * jnp.pi * (f0 * t + 0.5 * rate * t * t)
    omega = 2.0 * jnp.pi * (f0 + rate * t)
    amplitude = jnp.asarray(amplitude, dtype)
    return Road(
        t=t, height=amplitude * jnp.sin(theta), velocity=amplitude * omega * jnp.cos(theta), dt=dt
    )


@_compiled
def bump(
    height=0.05, length=1.0, speed=10.0, duration=2.0, dt=1e-3, t_start=0.5, shape="haversine"
):
    r"""A single bump of `height` and `length` crossed at constant `speed`.

    With $s = (u(t - t_0))/L$ the fraction of the bump crossed, the profile is
    `"haversine"`: $z = \tfrac{h}{2}(1-\cos 2\pi s)$ ($C^1$: smooth edges) or
    `"half_sine"`: $z = h\sin\pi s$ (kinked edges), for $0 \le s \le 1$, zero elsewhere.
    Velocity analytic. Differentiable in `height`, `length`, `speed` and `t_start`.

    **Arguments:** `height` [m] (negative for a pothole), `length` [m] along the road,
    `speed` [m/s], `duration`, `dt` [s], `t_start` [s] (tyre reaches the bump), `shape`.
    """
    if shape not in ("haversine", "half_sine"):
        raise ValueError(f"shape must be 'haversine' or 'half_sine'; got {shape!r}")
    check_positive("length", length, unit="m")
    check_positive("speed", speed, unit="m/s")
    dtype = _float_dtype(height, length, speed, t_start)
    t, dt = _grid(duration, dt, dtype)
    h, length, speed, t0 = (jnp.asarray(x, dtype) for x in (height, length, speed, t_start))
    s = speed * (t - t0) / length
    inside = (s > 0.0) & (s < 1.0)
    sc = jnp.clip(s, 0.0, 1.0)
    rate = speed / length
    if shape == "haversine":
        z = jnp.where(inside, 0.5 * h * (1.0 - jnp.cos(2.0 * jnp.pi * sc)), 0.0)
        dz = jnp.where(inside, h * jnp.pi * jnp.sin(2.0 * jnp.pi * sc) * rate, 0.0)
    else:
        z = jnp.where(inside, h * jnp.sin(jnp.pi * sc), 0.0)
        dz = jnp.where(inside, h * jnp.pi * jnp.cos(jnp.pi * sc) * rate, 0.0)
    return Road(t=t, height=z, velocity=dz, dt=dt, speed=speed)


@_compiled
def step(height=0.075, duration=3.0, dt=1e-3, t_step=0.5, rise_time=0.01):
    r"""A road step of `height` (seed 004: 75 mm), smoothed by a raised-cosine rise.

    $z = h\cdot\tfrac12(1-\cos\pi s)$, $s = \mathrm{clip}((t-t_s)/t_r, 0, 1)$: exactly 0
    before `t_step`, exactly `height` after `t_step + rise_time` (the 0–100 % rise; the
    10–90 % rise is $0.59\,t_r$), $C^1$ so it is differentiable in `height`, `t_step` and
    `rise_time`. Seed 004's step is instantaneous: keep `rise_time` a few `dt` and well
    below the wheel-hop period (≈0.1 s).

    ??? cite
        Seed 004, §III-A (step input of 75 mm).
    """
    check_positive("rise_time", rise_time, unit="s")
    dtype = _float_dtype(height, t_step, rise_time)
    t, dt = _grid(duration, dt, dtype)
    h, ts, tr = (jnp.asarray(x, dtype) for x in (height, t_step, rise_time))
    value, slope = _ramp((t - ts) / tr)
    return Road(t=t, height=h * value, velocity=h * slope / tr, dt=dt)
