r"""Held uniform random inputs and their mix with a sine (seed 004 §III)."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from .._validation import check_less, check_positive, check_range, concrete
from .base import Road, _compiled, _float_dtype, _grid, _ramp
from .deterministic import sine


def _held_random(values, sample_time, transition, t):
    """Values held for `sample_time` each, the jumps smoothed by a raised-cosine ramp."""
    j = jnp.floor(t / sample_time).astype(jnp.int32)
    j = jnp.clip(j, 0, values.shape[0] - 1)
    previous = jnp.where(j > 0, values[jnp.maximum(j - 1, 0)], 0.0)
    current = values[j]
    since = t - j.astype(t.dtype) * sample_time
    ramp, slope = _ramp(since / transition)
    height = previous * (1.0 - ramp) + current * ramp  # exact at both ends
    velocity = (current - previous) * slope / transition
    return height, velocity


@_compiled
def uniform_random(
    low=-0.075, high=0.075, duration=10.0, dt=1e-3, key=None, sample_time=0.1, transition=0.01
):
    r"""Uniform random numbers held for `sample_time` (seed 004 §III-D: ±75 mm, 0.1 s).

    A new value $z_j \sim U(\mathrm{low}, \mathrm{high})$ starts at $t_j = j\,T_s$; the
    jump from the previous value is smoothed by a raised-cosine ramp of duration
    `transition` (≤ `sample_time`; `transition=sample_time` gives a cosine interpolation
    between the values). The road starts from 0 at $t = 0$ (vehicle at equilibrium) and
    ramps to $z_0$. Height is linear in `low` and `high` (differentiable); velocity
    analytic. Seed 004's Simulink block jumps instantaneously: a short transition keeps
    that character at finite velocity.

    ??? cite
        Seed 004, §III-D (uniform random number, bounds ±75 mm, sample time 0.1 s).
    """
    if key is None:
        raise ValueError("key must be a jax.random key; got None")
    check_less("low", low, "high", high, unit="m")
    if concrete(sample_time) is None:
        raise ValueError("sample_time must be a concrete number (it sets how many values)")
    check_positive("sample_time", sample_time, unit="s")
    check_range("transition", transition, 0.0, float(sample_time), low_open=True, unit="s")
    dtype = _float_dtype(low, high, transition)
    t, dt = _grid(duration, dt, dtype)
    count = int(math.floor(float(duration) / float(sample_time))) + 1
    u = jax.random.uniform(key, (count,), dtype)
    low, high = jnp.asarray(low, dtype), jnp.asarray(high, dtype)
    values = low + (high - low) * u
    height, velocity = _held_random(
        values, jnp.asarray(sample_time, dtype), jnp.asarray(transition, dtype), t
    )
    return Road(t=t, height=height, velocity=velocity, dt=dt)


@_compiled
def mixed(
    amplitude=0.075,
    frequency=20.8 / (2.0 * math.pi),
    low=-0.075,
    high=0.075,
    duration=10.0,
    dt=1e-3,
    key=None,
    sample_time=0.1,
    transition=0.01,
):
    r"""Sine plus held uniform random numbers (seed 004 §III-E, "off-road").

    `sine(amplitude, frequency)` + `uniform_random(low, high, sample_time)`; the seed's
    values are 75 mm at 20.8 rad/s (3.31 Hz) and ±75 mm held 0.1 s (the defaults).

    ??? cite
        Seed 004, §III-E (mixed sine wave and uniform random number input).
    """
    wave = sine(amplitude, frequency, duration, dt)
    rough = uniform_random(low, high, duration, dt, key, sample_time, transition)
    return Road(
        t=wave.t,
        height=wave.height + rough.height,
        velocity=wave.velocity + rough.velocity,
        dt=wave.dt,
    )
