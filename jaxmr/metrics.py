r"""Comfort, road-holding and damper-characterisation metrics.

Every metric is a differentiable function of sampled arrays (time along the last axis).

- Comfort: `rms`, `weighted_rms`, `vdv` (ISO 2631-1 frequency weightings from
  `jaxmr.weighting`, which a simulation also integrates as extra ODE states next to the
  vehicle), and `rms_from_integral` / `vdv_from_integral` of the accumulated
  $\int a_w^2$, $\int a_w^4$.
- Road holding and packaging: `travel_rms`, `travel_peak`, `stroke_usage`,
  `dynamic_tyre_load`; transmission: `isolation_rate` (seed 001 eq. 44).
- Transients (seed 004): `overshoot`, `settling_time`, `log_decrement`, `damping_ratio`.
- Damper loops over whole cycles: `dynamic_range` (seed 001), `complex_stiffness` and
  `equivalent_damping` (seed 001 eqs. 9–15), `effective_stiffness`, `effective_damping`
  and `loop_energy` (seed 002 eqs. 13–14), `force_asymmetry` (seed 002), `response_time`
  (90 % of a force step, seeds 002, 003).

Ratios (overshoot, asymmetry) are returned as fractions, not percent. The metrics that
process whole records are compiled with `equinox.filter_jit` (arrays traced, Python
numbers and strings static), so eager calls cost one compilation per shape and option.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from ._numerics import safe_divide, safe_sqrt
from ._validation import check_positive, check_range
from .weighting import apply_weighting

__all__ = [
    "complex_stiffness",
    "damping_ratio",
    "dynamic_range",
    "dynamic_tyre_load",
    "effective_damping",
    "effective_stiffness",
    "equivalent_damping",
    "force_asymmetry",
    "fourier_coefficients",
    "isolation_rate",
    "log_decrement",
    "loop_energy",
    "overshoot",
    "response_time",
    "rms",
    "rms_from_integral",
    "settling_time",
    "stroke_usage",
    "travel_peak",
    "travel_rms",
    "vdv",
    "vdv_from_integral",
    "weighted_rms",
]


def _check_signal(signal):
    """At least 2 samples along the last (time) axis, else `ValueError` (an empty or
    one-sample signal has no mean over time)."""
    n = jnp.shape(signal)[-1] if jnp.ndim(signal) else 0
    if n < 2:
        raise ValueError(
            f"signal must have at least 2 samples along its last (time) axis; got shape "
            f"{jnp.shape(signal)}"
        )


def _window(n_samples, dt, skip, dtype):
    """Weights 1 for samples at t >= skip, else 0 (works with traced dt, skip)."""
    t = jnp.arange(n_samples, dtype=dtype) * dt
    return (t >= skip - 1e-9 * dt).astype(dtype)


# ----------------------------------------------------------------------- comfort


def rms(signal, axis=-1):
    r"""Root mean square $\sqrt{\overline{x^2}}$ along `axis` (gradient 0 at a zero signal)."""
    x = jnp.asarray(signal)
    return safe_sqrt(jnp.mean(x * x, axis=axis))


@eqx.filter_jit
def weighted_rms(signal, dt, weighting="Wk", skip=0.0, method="foh"):
    r"""Frequency-weighted RMS $a_w = \sqrt{\overline{a_w(t)^2}}$ [m/s²] (ISO 2631-1 §6.1).

    `signal` `(..., N)` [m/s²] sampled at `dt` [s]; `weighting` and `method` as in
    `jaxmr.weighting.apply_weighting` (default Wk, vertical seated comfort/health; `None`
    for plain RMS); samples before `skip` [s] are left out (the filter's start-up
    transient: ≈6 s for the 0.4 Hz high pass to settle to 1e-4).
    """
    check_range("skip", skip, 0.0, unit="s")
    _check_signal(signal)
    y = apply_weighting(signal, dt, weighting, method)
    wts = jnp.broadcast_to(_window(y.shape[-1], dt, skip, y.dtype), y.shape)
    return safe_sqrt(jnp.sum(wts * y * y, axis=-1) / jnp.sum(wts, axis=-1))


@eqx.filter_jit
def vdv(signal, dt, weighting="Wk", skip=0.0, method="foh"):
    r"""Vibration dose value $\left(\int a_w^4\,\mathrm{d}t\right)^{1/4}$ [m/s^1.75].

    Trapezoidal quadrature over the samples at $t \ge$ `skip`; other arguments as
    `weighted_rms`. For a sine of amplitude $A$ over whole cycles of total length $T$,
    $\mathrm{VDV} = (3/8)^{1/4} A T^{1/4}$.

    ??? cite
        ISO 2631-1:1997 §6.3 (fourth power vibration dose method).
    """
    check_range("skip", skip, 0.0, unit="s")
    _check_signal(signal)
    y = apply_weighting(signal, dt, weighting, method)
    n = y.shape[-1]
    trap = jnp.ones((n,), y.dtype).at[0].set(0.5).at[-1].set(0.5)
    wts = jnp.broadcast_to(_window(n, dt, skip, y.dtype) * trap, y.shape)
    return vdv_from_integral(jnp.sum(wts * y**4, axis=-1) * dt)


def rms_from_integral(integral, duration):
    r"""$\sqrt{\int_0^T a^2\,\mathrm{d}t / T}$ from an accumulated $\int a^2$ and $T$ [s]."""
    return safe_sqrt(integral / duration)


def vdv_from_integral(integral):
    r"""$(\int a^4\,\mathrm{d}t)^{1/4}$ from an accumulated $\int a^4$ (gradient-safe at 0)."""
    positive = integral > 0
    return jnp.where(positive, jnp.where(positive, integral, 1.0) ** 0.25, 0.0)


# ----------------------------------------------------------------------- road holding


def travel_rms(travel):
    """RMS of the suspension travel [m] about the static position (last axis)."""
    return rms(travel)


def travel_peak(travel):
    """Largest |travel| [m] (last axis)."""
    return jnp.max(jnp.abs(jnp.asarray(travel)), axis=-1)


def stroke_usage(travel, stroke):
    """`travel_peak / stroke`: the share of the available travel used (1 = on the stops).

    `stroke` [m] is the travel available from the static position in each direction.
    """
    check_positive("stroke", stroke, unit="m")
    return travel_peak(travel) / stroke


def dynamic_tyre_load(tyre_force, static_load, includes_static=True):
    r"""RMS dynamic tyre load over static load, $\mathrm{rms}(F_t - F_{st})/F_{st}$.

    `tyre_force` [N] is the total vertical tyre force (or, with `includes_static=False`,
    its dynamic part only); `static_load` [N] the static wheel load $(m_s + m_u)g$.
    Values near 1/3 mean the tyre leaves the road about 0.1 % of the time (Gaussian).
    """
    check_positive("static_load", static_load, unit="N")
    f = jnp.asarray(tyre_force)
    dynamic = f - static_load if includes_static else f
    return rms(dynamic) / static_load


def isolation_rate(input_signal, output_signal):
    r"""Vibration isolation rate $20\log_{10}(a_\mathrm{in}/a_\mathrm{out})$ [dB] (seed 001 eq. 44).

    $a$ is the RMS of each signal (last axis), or its magnitude if it is a scalar
    amplitude. Positive when the output is smaller than the input.
    """

    def level(x):
        x = jnp.asarray(x)
        return jnp.abs(x) if x.ndim == 0 else rms(x)

    return 20.0 * jnp.log10(level(input_signal) / level(output_signal))


# ----------------------------------------------------------------------- transients


def _step_levels(response, initial, final):
    r = jnp.asarray(response)
    initial = r[0] if initial is None else jnp.asarray(initial, r.dtype)
    final = r[-1] if final is None else jnp.asarray(final, r.dtype)
    return r, initial, final


@eqx.filter_jit
def overshoot(response, final=None, initial=None):
    r"""Overshoot of a step response, $\max(\pm(x - x_f))/|x_f - x_0|$ (a fraction).

    `final` and `initial` default to the last and first samples; the sign follows the
    direction of the step. 0 when the response never passes its final value. For
    $\ddot x + 2\zeta\omega\dot x + \omega^2 x = \omega^2$ it is
    $e^{-\pi\zeta/\sqrt{1-\zeta^2}}$. 1-D `response`.
    """
    r, x0, xf = _step_levels(response, initial, final)
    direction = jnp.sign(xf - x0)
    peak = jnp.max(direction * (r - xf))
    return jnp.maximum(peak, 0.0) / jnp.abs(xf - x0)


@eqx.filter_jit
def settling_time(t, response, final=None, initial=None, tolerance=0.02, t_step=None):
    r"""Time [s] after `t_step` from which the response stays within ±`tolerance`·|step|.

    The last exit from the band $|x - x_f| \le \mathrm{tol}\,|x_f - x_0|$ is located by
    linear interpolation between samples (so the result moves continuously with the
    parameters). `t_step` defaults to `t[0]`; 0 if it never leaves the band, `inf` if it
    has not settled by the end. 1-D arrays.
    """
    check_range("tolerance", tolerance, 0.0, 1.0, low_open=True, high_open=True)
    t = jnp.asarray(t)
    r, x0, xf = _step_levels(response, initial, final)
    t0 = t[0] if t_step is None else t_step
    e = jnp.abs(r - xf) - tolerance * jnp.abs(xf - x0)
    outside = (e > 0) & (t >= t0)
    n = r.shape[0]
    last = n - 1 - jnp.argmax(outside[::-1])
    i = jnp.clip(last, 0, n - 2)
    frac = jnp.clip(safe_divide(e[i], e[i] - e[i + 1]), 0.0, 1.0)
    crossing = t[i] + frac * (t[i + 1] - t[i])
    settled = jnp.where(jnp.any(outside), crossing - t0, jnp.zeros_like(crossing))
    return jnp.where(outside[-1], jnp.inf, settled)


def _local_peaks(d):
    """Interior local maxima of `d` and their parabolically refined values."""
    dm, d0, dp = d[:-2], d[1:-1], d[2:]
    is_peak = (d0 > dm) & (d0 >= dp)
    curv = dm - 2.0 * d0 + dp
    delta = jnp.clip(safe_divide(0.5 * (dm - dp), curv), -0.5, 0.5)
    value = d0 - 0.25 * (dm - dp) * delta
    return is_peak, value


@eqx.filter_jit
def log_decrement(response, final=None, floor=1e-3):
    r"""Logarithmic decrement $\delta = \ln(x_i/x_{i+1})$ of a decaying oscillation (seed 004).

    Positive peaks of $d = x - x_f$ (`final` defaults to the last sample) are found,
    refined by a parabola through three samples, and $\delta$ is minus the slope of a
    least-squares line through $\ln d_i$ against peak number $i$, using the peaks above
    `floor` × the largest one. For $e^{-\zeta\omega t}\sin\omega_d t$ it is
    $2\pi\zeta/\sqrt{1-\zeta^2}$. NaN with fewer than two peaks. 1-D `response`.
    """
    r = jnp.asarray(response)
    xf = r[-1] if final is None else jnp.asarray(final, r.dtype)
    is_peak, value = _local_peaks(r - xf)
    is_peak = is_peak & (value > 0)
    largest = jnp.max(jnp.where(is_peak, value, 0.0))
    use = is_peak & (value > floor * largest)
    w = use.astype(r.dtype)
    number = jnp.cumsum(w) - 1.0
    logv = jnp.log(jnp.where(use, value, 1.0))
    count = jnp.sum(w)
    mean_n = safe_divide(jnp.sum(w * number), count)
    mean_l = safe_divide(jnp.sum(w * logv), count)
    sxx = jnp.sum(w * (number - mean_n) ** 2)
    sxy = jnp.sum(w * (number - mean_n) * (logv - mean_l))
    return -safe_divide(sxy, sxx, fallback=jnp.nan)


def damping_ratio(log_dec):
    r"""Damping ratio $\zeta = \delta/\sqrt{4\pi^2 + \delta^2}$ from a logarithmic decrement."""
    return log_dec / jnp.sqrt(4.0 * jnp.pi**2 + log_dec * log_dec)


@eqx.filter_jit
def response_time(t, force, t_step=None, level=0.9, initial=None, final=None):
    r"""Time [s] from `t_step` until `force` first completes `level` (90 %) of its change.

    The change runs from `initial` (default `force[0]`) to `final` (default `force[-1]`);
    the crossing is interpolated linearly between samples. For a first-order response
    $1 - e^{-t/\tau}$ it is $\tau\ln 10$. `level=0.1` gives the dead time of seed 003.
    `inf` if the level is never reached. 1-D arrays.

    ??? cite
        Seed 002 (response time: the time to a 90 % change in force, 0.342 s rising and
        0.29 s falling); seed 003 (delay 3–4 ms, then 5–7 ms to $0.9F_{max}$, Fig. 14).
    """
    check_range("level", level, 0.0, 1.0, low_open=True, high_open=True)
    t = jnp.asarray(t)
    f, f0, ff = _step_levels(force, initial, final)
    t0 = t[0] if t_step is None else t_step
    p = safe_divide(f - f0, ff - f0)
    reached = (p >= level) & (t >= t0)
    j = jnp.clip(jnp.argmax(reached), 1, f.shape[0] - 1)
    frac = jnp.clip(safe_divide(level - p[j - 1], p[j] - p[j - 1]), 0.0, 1.0)
    crossing = t[j - 1] + frac * (t[j] - t[j - 1])
    return jnp.where(jnp.any(reached), jnp.maximum(crossing, t0) - t0, jnp.inf)


# ----------------------------------------------------------------------- damper loops


def dynamic_range(force_on, force_off):
    r"""Dynamic range $D_r = F_\mathrm{on}/F_\mathrm{off}$ of peak |force| (seed 001 §3).

    Each argument is a force history [N] (its peak |F| is used) or a peak force.
    """
    peak = lambda f: jnp.max(jnp.abs(jnp.atleast_1d(jnp.asarray(f))), axis=-1)
    return peak(force_on) / peak(force_off)


def force_asymmetry(force):
    r"""Level of asymmetry $\varepsilon = |(F_\mathrm{reb} - F_\mathrm{com})/(F_\mathrm{reb} +
    F_\mathrm{com})|$ (seed 002, a fraction).

    With jaxmr's sign convention (extension positive, $Fv \ge 0$), the rebound peak is
    $\max F$ and the compression peak $\max(-F)$, over a record of whole cycles.
    """
    f = jnp.asarray(force)
    rebound, compression = jnp.max(f, axis=-1), jnp.max(-f, axis=-1)
    return jnp.abs((rebound - compression) / (rebound + compression))


@eqx.filter_jit
def fourier_coefficients(t, signal, frequency):
    r"""First harmonic $(x_c, x_s)$ of $x \approx x_0 + x_c\cos\omega t + x_s\sin\omega t$.

    Least-squares fit at $\omega = 2\pi f$ (`frequency` [Hz]) over the samples: equal to
    the Fourier coefficients over whole cycles, whether or not the last sample repeats the
    first. `signal` may be batched `(..., N)`.
    """
    t = jnp.asarray(t)
    w = 2.0 * jnp.pi * frequency
    basis = jnp.stack([jnp.ones_like(t), jnp.cos(w * t), jnp.sin(w * t)], axis=-1)
    gram = basis.T @ basis
    coef = (jnp.asarray(signal) @ basis) @ jnp.linalg.inv(gram)
    return coef[..., 1], coef[..., 2]


@eqx.filter_jit
def complex_stiffness(t, displacement, force, frequency):
    r"""In-phase (storage) and loss stiffness $(k', k'')$ [N/m] (seed 001 eqs. 9–14).

    From the first harmonics of displacement $X = X_c\cos\omega t + X_s\sin\omega t$ and
    force $F = F_c\cos\omega t + F_s\sin\omega t$ (`fourier_coefficients`):
    $k' = (F_cX_c + F_sX_s)/(X_c^2+X_s^2)$, $k'' = (F_cX_s - F_sX_c)/(X_c^2+X_s^2)$, so
    that $F \approx k'X + (k''/\omega)\dot X$ (a Kelvin–Voigt $kx + c\dot x$ gives
    $k' = k$, $k'' = c\omega$). The seed's print lost the minus sign of $k''$.
    """
    xc, xs = fourier_coefficients(t, displacement, frequency)
    fc, fs = fourier_coefficients(t, force, frequency)
    x2 = xc * xc + xs * xs
    return (fc * xc + fs * xs) / x2, (fc * xs - fs * xc) / x2


@eqx.filter_jit
def equivalent_damping(t, displacement, force, frequency):
    r"""Equivalent damping $C_{eq} = k''/(2\pi f)$ [N·s/m] (seed 001 eq. 15)."""
    return complex_stiffness(t, displacement, force, frequency)[1] / (2.0 * jnp.pi * frequency)


@eqx.filter_jit
def loop_energy(displacement, force):
    r"""Work $\oint F\,\mathrm{d}x$ [J] over the record (all its cycles), trapezoidal.

    The loop is closed from the last sample back to the first, so a record of whole
    cycles gives the same result whether or not its last sample repeats the first.
    Positive for a dissipative element ($Fv \ge 0$). For $F = kx + c\dot x$,
    $x = A\sin\omega t$: $\pi c\omega A^2$ per cycle (error $\approx(\omega\,dt)^2/6$).
    """
    x, f = jnp.asarray(displacement), jnp.asarray(force)
    x_next, f_next = jnp.roll(x, -1, axis=-1), jnp.roll(f, -1, axis=-1)
    return jnp.sum(0.5 * (f + f_next) * (x_next - x), axis=-1)


def _extreme(x, y, sign):
    """(x, y) at the max (sign=+1) or min (sign=-1) of x, refined by a parabola in x."""
    s = sign * x
    i = jnp.clip(jnp.argmax(s), 1, x.shape[0] - 2)
    sm, s0, sp = s[i - 1], s[i], s[i + 1]
    delta = jnp.clip(safe_divide(0.5 * (sm - sp), sm - 2.0 * s0 + sp), -1.0, 1.0)
    xe = sign * (s0 - 0.25 * (sm - sp) * delta)
    ym, y0, yp = y[i - 1], y[i], y[i + 1]
    ye = y0 + 0.5 * delta * (yp - ym) + 0.5 * delta * delta * (yp - 2.0 * y0 + ym)
    return xe, ye


@eqx.filter_jit
def effective_stiffness(displacement, force):
    r"""Effective stiffness $k_\mathrm{eff}$ [N/m] (seed 002 eq. 13): the slope of the line
    through the loop's points of largest and smallest displacement.

    The extremes are refined between samples by a parabola. For $kx + c\dot x$ it is $k$
    ($\dot x = 0$ there). 1-D arrays over whole cycles.
    """
    x, f = jnp.asarray(displacement), jnp.asarray(force)
    x_hi, f_hi = _extreme(x, f, 1.0)
    x_lo, f_lo = _extreme(x, f, -1.0)
    return (f_hi - f_lo) / (x_hi - x_lo)


@eqx.filter_jit
def effective_damping(t, displacement, force, frequency):
    r"""Effective damping $c_\mathrm{eff} = E_\mathrm{loop}/(\pi\omega A^2)$ [N·s/m] (seed 002).

    $E_\mathrm{loop}$ is the `loop_energy` per cycle (the record's cycles counted as
    $f\,T$ rounded, $T$ its length), $A$ half the peak-to-peak displacement and
    $\omega = 2\pi f$. Equals $c$ for $kx + c\dot x$. 1-D arrays over whole cycles.

    ??? cite
        Seed 002, eqs. 13–14 (equivalent linear model).
    """
    t = jnp.asarray(t)
    x, f = jnp.asarray(displacement), jnp.asarray(force)
    dt = t[1] - t[0]
    cycles = jnp.maximum(jnp.round(jax.lax.stop_gradient(frequency * (t[-1] - t[0] + dt))), 1.0)
    x_hi, _ = _extreme(x, f, 1.0)
    x_lo, _ = _extreme(x, f, -1.0)
    amplitude = 0.5 * (x_hi - x_lo)
    omega = 2.0 * jnp.pi * frequency
    return loop_energy(x, f) / cycles / (jnp.pi * omega * amplitude**2)
