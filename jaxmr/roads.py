r"""Road inputs sampled on the simulation grid (DESIGN.md §6).

A road is a `Road`: the time grid `t` [s], the road height `height` [m] under the tyre and
its time derivative `velocity` [m/s] (needed by vehicle models with tyre damping), all of
shape `(N,)`, and the step `dt` [s]. A batch of roads is a `Road` whose arrays have a
leading batch axis, so `jax.vmap` over keys, speeds or heights is free.

`duration` and `dt` set the number of samples `N = round(duration/dt) + 1` and must be
concrete Python numbers; every other float parameter (heights, speeds, roughness, lengths,
times) may be traced, and each generator is differentiable with respect to it.

| generator | what | source |
|---|---|---|
| `iso8608` | random road of an ISO 8608 class, inverse FFT with random phases | ISO 8608 |
| `filtered_white_noise` | first-order filtered white noise | seed 001 eq. 45 |
| `sine`, `sine_sweep` | harmonic input; linear chirp (0–10 Hz, 20 mm, 60 s) | seeds 000, 004 |
| `bump` | haversine or half-sine bump of given height and length | — |
| `step` | 75 mm step with a raised-cosine rise | seed 004 §III-A |
| `uniform_random`, `mixed` | held uniform random values (±75 mm, 0.1 s); + sine | seed 004 §III |
"""

from __future__ import annotations

import functools
import inspect
import math

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from ._numerics import safe_sqrt, sampled_hermite
from ._validation import check_less, check_positive, check_range, concrete

__all__ = [
    "ISO8608_CLASSES",
    "ISO8608_N0",
    "Road",
    "bump",
    "filtered_white_noise",
    "iso8608",
    "iso8608_psd",
    "iso8608_roughness",
    "mixed",
    "sine",
    "sine_sweep",
    "step",
    "uniform_random",
]

ISO8608_N0 = 0.1
"""Reference spatial frequency of ISO 8608, $n_0 = 0.1$ cycles/m."""

ISO8608_CLASSES = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}
r"""Geometric-mean displacement PSD $G_d(n_0)$ [m³] of the ISO 8608 classes A…H,
$16\times10^{-6}\cdot 4^k$ (the class *means*; the class upper limits are twice these)."""


class Road(eqx.Module):
    r"""A road input sampled on the simulation grid.

    **Fields:**
    - `t`: sample times [s], shape `(N,)` (or `(..., N)` for a batch).
    - `height`: road height under the tyre [m].
    - `velocity`: $\mathrm{d}\,\mathrm{height}/\mathrm{d}t$ [m/s] on the same grid.
    - `dt`: the time step [s] (static).
    - `speed`: the vehicle speed [m/s] the road was generated for (`None` for inputs
      defined in time, such as `sine`); a `HalfCar` reads its rear-wheel delay from it.
    """

    t: Float[Array, "... N"]
    height: Float[Array, "... N"]
    velocity: Float[Array, "... N"]
    dt: float = eqx.field(static=True)
    speed: jnp.ndarray | float | None = None

    def __check_init__(self):
        shapes = {jnp.shape(self.t), jnp.shape(self.height), jnp.shape(self.velocity)}
        if len(shapes) != 1:
            raise ValueError(f"t, height and velocity must have one shape; got {sorted(shapes)}")

    def at(self, time):
        r"""Height [m] and velocity [m/s] at `time` [s] between samples (for adaptive solvers).

        Cubic Hermite interpolation through the samples of `height` and `velocity`, so the
        interpolated velocity is the derivative of the interpolated height. Clamped to the
        grid at both ends. Use on an unbatched road (inside `vmap` for a batch).
        """
        return sampled_hermite(self.t, self.height, self.velocity, time, self.dt)


# --------------------------------------------------------------------------- helpers

_GRID_ARGUMENTS = ("duration", "dt", "sample_time")


def _compiled(fn):
    """Compile a generator with `equinox.filter_jit` (arrays traced, Python numbers static).

    The grid-setting arguments are turned into Python floats first, so concrete JAX or
    NumPy scalars work too; traced ones reach `_grid`, which says they must be concrete.
    """
    jitted = eqx.filter_jit(fn)
    signature = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        bound = signature.bind(*args, **kwargs)
        for name in _GRID_ARGUMENTS:
            if name in bound.arguments:
                value = concrete(bound.arguments[name])
                if value is not None and value.ndim == 0:
                    bound.arguments[name] = float(value)
        return jitted(*bound.args, **bound.kwargs)

    return wrapper


def _float_dtype(*values):
    return jnp.result_type(float, *values)


def _grid(duration, dt, dtype):
    """Sample times `0, dt, …, N·dt` with `N = round(duration/dt)`."""
    for name, value in (("duration", duration), ("dt", dt)):
        if concrete(value) is None:
            raise ValueError(
                f"{name} must be a concrete number (it sets the number of samples); "
                "got a traced value"
            )
        check_positive(name, value, unit="s")
    steps = int(round(float(duration) / float(dt)))
    if steps < 1:
        raise ValueError(f"duration must be at least dt ({float(dt):g} s); got {duration:g} s")
    return jnp.arange(steps + 1, dtype=dtype) * jnp.asarray(dt, dtype), float(dt)


def _ramp(s):
    r"""Raised-cosine ramp $\tfrac12(1-\cos\pi s)$ on $[0, 1]$ (0 below, 1 above) and its slope.

    $C^1$: value and slope are continuous at both ends, so gradients with respect to the
    ramp's position and length exist everywhere.
    """
    inside = (s > 0.0) & (s < 1.0)
    sc = jnp.clip(s, 0.0, 1.0)
    value = 0.5 * (1.0 - jnp.cos(jnp.pi * sc))
    slope = jnp.where(inside, 0.5 * jnp.pi * jnp.sin(jnp.pi * sc), 0.0)
    return value, slope


def iso8608_roughness(road_class):
    r"""$G_d(n_0)$ [m³] of `road_class`.

    `road_class` is a class letter `"A"`…`"H"` (case-insensitive), a class index `0`…`7`
    (Python int), or a number taken as $G_d(n_0)$ itself [m³] (may be traced).

    **Raises:** `ValueError` for an unknown class or a non-positive $G_d(n_0)$.
    """
    if isinstance(road_class, str):
        key = road_class.strip().upper()
        if key not in ISO8608_CLASSES:
            raise ValueError(
                f"road_class must be one of 'A'…'H', an index 0…7 or a positive "
                f"G_d(n0) in m^3; got {road_class!r}"
            )
        return ISO8608_CLASSES[key]
    if isinstance(road_class, bool):
        raise ValueError(f"road_class must be a class letter, index or G_d(n0); got {road_class}")
    if isinstance(road_class, int):
        check_range("road_class", road_class, 0, 7)
        return 16e-6 * 4.0**road_class
    check_positive("road_class", road_class, unit="m^3")
    return road_class


def iso8608_psd(n, road_class="C", waviness=2.0):
    r"""One-sided ISO 8608 displacement PSD $G_d(n) = G_d(n_0)(n/n_0)^{-w}$ [m³].

    **Arguments:**
    - `n`: spatial frequency [cycles/m] (not rad/m), positive.
    - `road_class`: see `iso8608_roughness`.
    - `waviness`: the exponent $w$ (2 in ISO 8608).
    """
    g0 = iso8608_roughness(road_class)
    return g0 * (n / ISO8608_N0) ** (-waviness)


def _power_law_integral(lo, hi, exponent):
    r"""$\int_{lo}^{hi} f^{-w}\,df$ for $0 < lo \le hi$, stable at $w = 1$ and for empty bins."""
    ok = hi > lo
    lo_s = jnp.where(ok, lo, 1.0)
    hi_s = jnp.where(ok, hi, 2.0)
    log_r = jnp.log(hi_s / lo_s)
    u = (1.0 - exponent) * log_r
    small = jnp.abs(u) < 1e-8
    u_s = jnp.where(small, 1.0, u)
    ratio = jnp.where(small, 1.0 + 0.5 * u, jnp.expm1(u_s) / u_s)
    return jnp.where(ok, lo_s ** (1.0 - exponent) * log_r * ratio, 0.0)


# --------------------------------------------------------------------------- generators


@_compiled
def iso8608(road_class, speed, duration, dt, key, band=(0.011, 2.83), waviness=2.0):
    r"""Random road of an ISO 8608 class driven at constant `speed`.

    The displacement PSD is one-sided in cycles/m, $G_d(n) = G_d(n_0)(n/n_0)^{-w}$ with
    $n_0 = 0.1$ cycles/m and the class geometric means $G_d(n_0) = 16\times10^{-6}\cdot4^k$
    m³ (A: k = 0 … H: k = 7), inside `band` and zero outside. At speed $u$ the temporal
    one-sided PSD is $G(f) = G_d(f/u)/u$ [m²/Hz].

    Synthesis is an inverse real FFT with random phases (O(N log N)): with $N$ samples
    and $\Delta f = 1/(N\,\mathrm{d}t)$, bin $k$ carries the power
    $P_k = \int G(f)\,\mathrm{d}f$ over the part of $[f_k-\Delta f/2, f_k+\Delta f/2]$ that
    lies in the band (integrated in closed form), as a cosine of amplitude $\sqrt{2P_k}$
    and uniform random phase. The mean square over the record therefore
    equals $\int_\mathrm{band} G_d(n)\,\mathrm{d}n$ to rounding (Parseval), up to the part
    of the band above the Nyquist frequency $1/(2\,\mathrm{d}t)$ or below $\Delta f/2$,
    which a record of that step and length cannot carry. The road is periodic over
    $N\,\mathrm{d}t$ and its `velocity` is the exact derivative of the trigonometric
    series (spectral differentiation). Partial bins at the band edges make the road a
    continuous, piecewise-smooth function of `speed`.

    Note $z(0) \ne 0$: start the vehicle on the road, or discard the first seconds.

    **Arguments:**
    - `road_class`: `"A"`…`"H"`, an index `0`…`7`, or $G_d(n_0)$ [m³] (may be traced).
    - `speed`: vehicle speed [m/s] (may be traced, e.g. vmapped).
    - `duration`, `dt`: record length and step [s] (concrete).
    - `key`: a `jax.random` key (one per realisation; vmap over keys for a batch).
    - `band`: `(n_min, n_max)` [cycles/m], default ISO 8608's 0.011 … 2.83.
    - `waviness`: PSD exponent $w$ (default 2).

    **Returns:** a `Road`.

    **Raises:** `ValueError` for an unknown class, non-positive speed, duration, dt or
    waviness, or band limits that are non-positive or out of order.

    ??? cite
        ISO 8608:2016, Mechanical vibration — Road surface profiles — Reporting of measured
        data (classes by $G_d(n_0)$ at $n_0 = 0.1$ cycles/m, $w = 2$).
    """
    g0 = iso8608_roughness(road_class)
    check_positive("speed", speed, unit="m/s")
    check_positive("waviness", waviness)
    n_lo, n_hi = band
    check_positive("band[0]", n_lo, unit="cycles/m")
    check_positive("band[1]", n_hi, unit="cycles/m")
    check_less("band[0]", n_lo, "band[1]", n_hi, unit="cycles/m")
    dtype = _float_dtype(g0, speed, waviness, n_lo, n_hi)
    t, dt = _grid(duration, dt, dtype)
    g0, speed, waviness, n_lo, n_hi = (
        jnp.asarray(x, dtype) for x in (g0, speed, waviness, n_lo, n_hi)
    )
    n = t.shape[0]
    df = 1.0 / (n * dt)
    k = jnp.arange(n // 2 + 1, dtype=dtype)
    f = k * df
    f_lo, f_hi = speed * n_lo, speed * n_hi
    a = jnp.maximum(f - 0.5 * df, f_lo)
    b = jnp.minimum(f + 0.5 * df, f_hi)
    # G(f) = G_d(n0) (f / (u n0))^-w / u, integrated over [a, b] in closed form.
    scale = g0 * (speed * ISO8608_N0) ** waviness / speed
    power = scale * _power_law_integral(a, b, waviness)
    keep = (k > 0) & (2 * k < n)  # no DC, no (real-only) Nyquist bin
    power = jnp.where(keep, power, 0.0)
    phase = jax.random.uniform(key, f.shape, dtype, 0.0, 2.0 * jnp.pi)
    amplitude = safe_sqrt(2.0 * power)  # zero-gradient at empty bins
    re, im = 0.5 * n * amplitude * jnp.cos(phase), 0.5 * n * amplitude * jnp.sin(phase)
    omega = 2.0 * jnp.pi * f
    height = jnp.fft.irfft(jax.lax.complex(re, im), n=n)
    velocity = jnp.fft.irfft(jax.lax.complex(-omega * im, omega * re), n=n)
    return Road(
        t=t, height=height.astype(dtype), velocity=velocity.astype(dtype), dt=dt, speed=speed
    )


@_compiled
def filtered_white_noise(road_class, speed, duration, dt, key, n_cutoff=0.01):
    r"""Filtered white noise road (seed 001 eq. 45).

    $\dot z_r = -2\pi n_1 u\, z_r + 2\pi n_0\sqrt{G_q(n_0)\,u}\;w(t)$ with $n_0 = 0.1$
    cycles/m, cut-off $n_1$ = `n_cutoff` (0.01 cycles/m in seed 001), speed $u$ and
    $G_q(n_0)$ the ISO 8608 roughness of `road_class`. Its one-sided spatial PSD is

    $$G_d(n) = \frac{G_q(n_0)\,n_0^2}{n^2 + n_1^2}\quad[\mathrm{m^3}],$$

    which equals ISO 8608's $G_q(n_0)(n_0/n)^2$ for $n \gg n_1$ — provided $w(t)$ has unit
    *one-sided* PSD ($E[w(t)w(s)] = \tfrac12\delta(t-s)$); with a unit two-sided PSD the
    road would be twice as rough as its class, a common slip. The temporal one-sided PSD is
    $G(f) = G_d(f/u)/u$; the variance is $\pi G_q(n_0) n_0^2/(2 n_1)$.

    The equation is integrated exactly on the grid (an Ornstein–Uhlenbeck process sampled
    at `dt`: $z_{k+1} = e^{-a\,\mathrm{d}t} z_k + \sigma\varepsilon_k$,
    $\sigma^2 = b^2(1-e^{-2a\,\mathrm{d}t})/(4a)$), started from its stationary
    distribution so there is no start-up transient. The process has no derivative (white
    noise drives it): `velocity` is the central finite difference of `height`, the rate
    a fixed-step simulation on this grid sees.

    **Arguments:** as `iso8608`, plus `n_cutoff` [cycles/m].

    **Returns:** a `Road`.

    ??? cite
        Seed 001, eq. 45 and §5 (grade C, u = 6 m/s, n1 = 0.01, n0 = 0.1 m⁻¹).
    """
    g0 = iso8608_roughness(road_class)
    check_positive("speed", speed, unit="m/s")
    check_positive("n_cutoff", n_cutoff, unit="cycles/m")
    dtype = _float_dtype(g0, speed, n_cutoff)
    t, dt = _grid(duration, dt, dtype)
    g0, speed, n_cutoff = (jnp.asarray(x, dtype) for x in (g0, speed, n_cutoff))
    a = 2.0 * jnp.pi * n_cutoff * speed
    b = 2.0 * jnp.pi * ISO8608_N0 * jnp.sqrt(g0 * speed)
    phi = jnp.exp(-a * dt)
    sigma = b * jnp.sqrt(-jnp.expm1(-2.0 * a * dt) / (4.0 * a))
    stationary = b / jnp.sqrt(4.0 * a)
    eps = jax.random.normal(key, t.shape, dtype)

    def advance(z, e):
        z_next = phi * z + sigma * e
        return z_next, z_next

    z0 = stationary * eps[0]
    _, rest = jax.lax.scan(advance, z0, eps[1:])
    height = jnp.concatenate([z0[None], rest])
    velocity = jnp.gradient(height, dt)
    return Road(t=t, height=height, velocity=velocity, dt=dt, speed=speed)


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
