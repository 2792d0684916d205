"""Metrics (`jaxmr.metrics`) against closed forms."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import assert_grad_matches_fd
from scipy import optimize

from jaxmr import metrics, weighting

from .iso2631 import iso_transfer, time_grid

# --------------------------------------------------------------------------- comfort


def test_rms_and_vdv_of_sine():
    amp, f, dt, cycles = 1.7, 3.0, 1e-4, 6
    t = jnp.arange(int(cycles / f / dt), dtype=float) * dt  # whole cycles, no endpoint
    x = amp * jnp.sin(2 * jnp.pi * f * t)
    assert metrics.rms(x) == pytest.approx(amp / math.sqrt(2), rel=1e-12)
    t_end = time_grid(cycles / f, dt)  # with endpoint: the quadrature still spans T
    x_end = amp * jnp.sin(2 * jnp.pi * f * t_end)
    vdv = metrics.vdv(x_end, dt, weighting=None)
    assert vdv == pytest.approx((3 / 8) ** 0.25 * amp * (cycles / f) ** 0.25, rel=1e-10)
    assert metrics.rms(jnp.zeros(5)) == 0.0
    assert jax.grad(lambda a: metrics.rms(a * jnp.zeros(5)))(1.0) == 0.0
    assert metrics.vdv_from_integral(0.0) == 0.0
    assert metrics.rms_from_integral(8.0, 2.0) == pytest.approx(2.0)


def test_weighted_vdv_of_sine_in_steady_state():
    f, dt, duration, skip = 4.0, 5e-4, 10.0, 6.0
    t = time_grid(duration, dt)
    x = jnp.sin(2 * jnp.pi * f * t)
    w = abs(iso_transfer(f, *weighting.WEIGHTINGS["Wk"]))
    expected = (3 / 8) ** 0.25 * w * (duration - skip) ** 0.25
    assert metrics.vdv(x, dt, skip=skip) == pytest.approx(expected, rel=2e-3)


def test_comfort_metrics_grad():
    dt = 1e-3
    t = time_grid(8.0, dt)

    def comfort(p):
        x = p[0] * jnp.sin(2 * jnp.pi * p[1] * t)
        return metrics.weighted_rms(x, dt, skip=4.0) + 0.3 * metrics.vdv(x, dt)

    assert_grad_matches_fd(jax.jit(comfort), jnp.asarray([0.8, 3.3]), rtol=1e-6)


# --------------------------------------------------------------------------- road holding


def test_travel_tyre_load_isolation():
    t = time_grid(2.0, 1e-3)[:-1]
    x = 0.03 * jnp.sin(2 * jnp.pi * 2.0 * t)
    assert metrics.travel_rms(x) == pytest.approx(0.03 / math.sqrt(2), rel=1e-12)
    assert metrics.travel_peak(-2 * x) == pytest.approx(0.06, rel=1e-9)
    assert metrics.stroke_usage(x, 0.06) == pytest.approx(0.5, rel=1e-9)
    static = 3000.0
    force = static + 600.0 * jnp.sin(2 * jnp.pi * 5.0 * t)
    assert metrics.dynamic_tyre_load(force, static) == pytest.approx(0.2 / math.sqrt(2))
    assert metrics.dynamic_tyre_load(force - static, static, includes_static=False) == (
        pytest.approx(0.2 / math.sqrt(2))
    )
    a_in = jnp.sin(2 * jnp.pi * 35.0 * t)
    assert metrics.isolation_rate(a_in, a_in / 10.0) == pytest.approx(20.0)
    assert metrics.isolation_rate(2.0, 0.5) == pytest.approx(20 * math.log10(4))
    for fn, args, name in [
        (metrics.stroke_usage, (x, 0.0), "stroke"),
        (metrics.dynamic_tyre_load, (force, -1.0), "static_load"),
    ]:
        with pytest.raises(ValueError, match=name):
            fn(*args)


# --------------------------------------------------------------------------- transients


def second_order_step(t, zeta, omega):
    root = jnp.sqrt(1 - zeta**2)
    e = jnp.exp(-zeta * omega * t)
    return 1 - e * (jnp.cos(omega * root * t) + zeta / root * jnp.sin(omega * root * t))


@pytest.mark.parametrize("zeta", [0.05, 0.2, 0.45])
def test_overshoot_settling_of_second_order_step(zeta):
    omega, dt = 2 * np.pi * 1.5, 1e-4
    t = time_grid(12.0 / (zeta * omega), dt)
    x = second_order_step(t, zeta, omega)
    mp = metrics.overshoot(x, final=1.0, initial=0.0)
    assert mp == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-6)

    # oracle: last root of |x(t) - 1| = 0.02, bracketed on a fine grid and refined
    def g(tt):
        return abs(float(second_order_step(jnp.asarray(tt), zeta, omega)) - 1.0) - 0.02

    tt = np.asarray(t)
    gs = np.abs(np.asarray(x) - 1.0) - 0.02
    i = np.nonzero(gs > 0)[0][-1]
    exact = optimize.brentq(g, tt[i], tt[i + 1], xtol=1e-14)
    ts = metrics.settling_time(t, x, final=1.0, initial=0.0, tolerance=0.02)
    assert ts == pytest.approx(exact, abs=1e-7)
    assert ts == pytest.approx(4.0 / (zeta * omega), rel=0.25)  # the textbook estimate


def test_settling_time_edge_cases_and_t_step():
    t = time_grid(2.0, 1e-3)
    tau, t0 = 0.1, 0.5
    x = jnp.where(t >= t0, 1 - jnp.exp(-(t - t0) / tau), 0.0)
    ts = metrics.settling_time(t, x, final=1.0, initial=0.0, t_step=t0)
    assert ts == pytest.approx(tau * math.log(50.0), rel=1e-4)  # e^{-t/τ} = 0.02
    assert metrics.settling_time(t, jnp.ones_like(t), final=1.0, initial=0.0) == 0.0
    assert metrics.settling_time(t, t, final=3.0, initial=0.0) == jnp.inf
    with pytest.raises(ValueError, match="tolerance"):
        metrics.settling_time(t, x, tolerance=0.0)


@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.3])
def test_log_decrement_of_damped_sinusoid(zeta):
    omega, dt = 2 * np.pi * 2.0, 1e-3
    wd = omega * math.sqrt(1 - zeta**2)
    t = time_grid(24.0, dt)  # one length for every ζ: one compilation
    x = 0.02 * jnp.exp(-zeta * omega * t) * jnp.sin(wd * t + 0.3)
    delta = metrics.log_decrement(x, final=jnp.asarray(0.0))
    exact = 2 * math.pi * zeta / math.sqrt(1 - zeta**2)
    assert delta == pytest.approx(exact, rel=1e-5)
    assert metrics.damping_ratio(delta) == pytest.approx(zeta, rel=1e-5)
    # about a non-zero final value (a step response)
    step = second_order_step(t, zeta, omega)
    assert metrics.log_decrement(step, final=jnp.asarray(1.0)) == pytest.approx(exact, rel=1e-5)
    if zeta >= 0.1:  # settled by the end: the default final (last sample) is right
        assert metrics.log_decrement(step) == pytest.approx(exact, rel=1e-3)
    assert np.isnan(metrics.log_decrement(jnp.linspace(0.0, 1.0, 50)))


def test_response_time_of_first_order_step():
    tau, t_step, dt = 0.05, 0.2, 1e-4
    t = time_grid(1.0, dt)

    def force(tau):
        return 300.0 + 5140.0 * jnp.where(t >= t_step, -jnp.expm1(-(t - t_step) / tau), 0.0)

    f = force(tau)
    rt = metrics.response_time(t, f, t_step=t_step, final=jnp.asarray(5440.0))
    assert rt == pytest.approx(tau * math.log(10.0), rel=1e-6)
    fall = metrics.response_time(t, 5740.0 - f, t_step=t_step, final=jnp.asarray(300.0))
    assert fall == pytest.approx(tau * math.log(10.0), rel=1e-6)
    dead = metrics.response_time(t, f, t_step=t_step, level=0.1, final=5440.0)
    assert dead == pytest.approx(tau * math.log(10 / 9), rel=1e-4)
    assert metrics.response_time(t, jnp.zeros_like(t), final=1.0) == jnp.inf
    g, _ = assert_grad_matches_fd(
        jax.jit(lambda tau: metrics.response_time(t, force(tau), t_step=t_step, final=5440.0)),
        tau,
        rtol=1e-5,
    )
    assert g == pytest.approx(math.log(10.0), rel=1e-3)  # interpolation: O(dt/τ)
    with pytest.raises(ValueError, match="level"):
        metrics.response_time(t, f, level=1.5)


def test_transient_metrics_grad():
    omega, dt = 2 * np.pi * 1.5, 1e-4
    t = time_grid(8.0, dt)

    def transients(z):
        x = second_order_step(t, z, omega)
        over = metrics.overshoot(x, 1.0, 0.0)
        settle = metrics.settling_time(t, x, 1.0, 0.0)
        decr = metrics.log_decrement(jnp.exp(-z * omega * t) * jnp.sin(omega * t), 0.0)
        return jnp.stack([over, settle, decr])

    z = 0.3
    jac = jax.jit(jax.jacobian(transients))(z)
    f = jax.jit(transients)
    h = 1e-6
    fd = (f(z + h) - f(z - h)) / (2 * h)
    np.testing.assert_allclose(jac, fd, rtol=1e-4)
    over = -math.pi / (1 - z**2) ** 1.5 * math.exp(-math.pi * z / math.sqrt(1 - z**2))
    assert jac[0] == pytest.approx(over, rel=1e-4)  # d/dζ of e^{-πζ/√(1-ζ²)}
    assert jac[2] == pytest.approx(2 * math.pi, rel=1e-4)  # δ = 2πζ for e^{-ζωt} sin ωt


# --------------------------------------------------------------------------- damper loops


def kelvin_voigt(k, c, amp, f, cycles, dt, phase=0.4, endpoint=False, preload=0.0):
    n = int(round(cycles / f / dt))
    t = jnp.arange(n + 1 if endpoint else n, dtype=float) * dt
    w = 2 * jnp.pi * f
    x = amp * jnp.sin(w * t + phase)
    v = amp * w * jnp.cos(w * t + phase)
    return t, x, k * x + c * v + preload


@pytest.mark.parametrize("endpoint", [False, True])
def test_loop_metrics_of_kelvin_voigt(endpoint):
    k, c, amp, f, cycles, dt = 5.074e6, 1.36e5, 2e-3, 1.0, 3, 1e-4
    t, x, force = kelvin_voigt(k, c, amp, f, cycles, dt, endpoint=endpoint, preload=50.0)
    ks, kl = metrics.complex_stiffness(t, x, force, f)
    assert ks == pytest.approx(k, rel=1e-9)
    assert kl == pytest.approx(c * 2 * math.pi * f, rel=1e-9)
    assert metrics.equivalent_damping(t, x, force, f) == pytest.approx(c, rel=1e-9)
    theta = 2 * math.pi * f * dt
    energy = metrics.loop_energy(x, force)
    exact = cycles * math.pi * c * 2 * math.pi * f * amp**2
    assert energy == pytest.approx(exact * math.sin(theta) / theta, rel=1e-9)
    assert energy == pytest.approx(exact, rel=1e-6)
    assert metrics.effective_damping(t, x, force, f) == pytest.approx(c, rel=1e-6)
    assert metrics.effective_stiffness(x, force) == pytest.approx(k, rel=1e-6)


def test_loop_energy_of_ellipse_and_keff_cycle_start_at_peak():
    # ellipse F = F0 cos(θ), x = A sin(θ): area π A F0 per revolution
    theta = jnp.linspace(0.0, 2 * jnp.pi, 20001)
    energy = metrics.loop_energy(0.01 * jnp.sin(theta), 800.0 * jnp.cos(theta))
    assert energy == pytest.approx(math.pi * 0.01 * 800.0, rel=1e-7)
    t, x, force = kelvin_voigt(2e4, 1e3, 0.015, 1.0, 2, 1e-3, phase=math.pi / 2)  # x max at t=0
    assert metrics.effective_stiffness(x, force) == pytest.approx(2e4, rel=1e-4)


def test_dynamic_range_and_asymmetry():
    t = jnp.arange(2000, dtype=float) * 1e-3
    v = 0.1 * jnp.cos(2 * jnp.pi * t)
    off = 1000.0 * jnp.tanh(v / 0.01)
    on = 9000.0 * jnp.tanh(v / 0.01)
    assert metrics.dynamic_range(on, off) == pytest.approx(9.0)
    assert metrics.dynamic_range(9000.0, 1000.0) == pytest.approx(9.0)
    c_reb, c_com = 1040.0, 960.0
    force = jnp.where(v > 0, c_reb, c_com) * v  # F v ≥ 0: rebound (extension) positive
    eps = metrics.force_asymmetry(force)
    assert eps == pytest.approx((c_reb - c_com) / (c_reb + c_com), rel=1e-9)
    assert metrics.force_asymmetry(off) == pytest.approx(0.0, abs=1e-12)


def test_loop_metrics_grad_and_vmap():
    f, dt = 2.0, 1e-3

    def metrics_of(p):
        t, x, force = kelvin_voigt(p[0], p[1], 0.01, f, 2, dt)
        ks, kl = metrics.complex_stiffness(t, x, force, f)
        keff = metrics.effective_stiffness(x, force)
        ceff = metrics.effective_damping(t, x, force, f)
        return ks + 0.3 * kl + 0.7 * keff + 5.0 * ceff

    p = jnp.asarray([2e4, 1.5e3])
    g, _ = assert_grad_matches_fd(jax.jit(metrics_of), p, rtol=1e-6)
    # c_eff carries the trapezoid's sin θ/θ, θ = ω dt: 2.6e-5 here
    np.testing.assert_allclose(g, [1.7, 0.3 * 2 * np.pi * f + 5.0], rtol=1e-4)
    ks = jax.vmap(lambda k: metrics.complex_stiffness(*kelvin_voigt(k, 1e3, 0.01, f, 2, dt), f)[0])(
        jnp.asarray([1e4, 2e4, 3e4])
    )
    np.testing.assert_allclose(ks, [1e4, 2e4, 3e4], rtol=1e-9)


def test_bad_inputs():
    x = jnp.zeros(100)
    cases = [
        (lambda: metrics.weighted_rms(x, 1e-3, "Wz"), "weighting"),
        (lambda: metrics.weighted_rms(x, 0.0), "dt"),
        (lambda: metrics.weighted_rms(x, -1e-3), "dt"),
        (lambda: metrics.weighted_rms(x, 1e-3, skip=-1.0), "skip"),
        (lambda: metrics.vdv(x, 0.0), "dt"),
    ]
    for call, name in cases:
        with pytest.raises(ValueError, match=name):
            call()


@pytest.mark.parametrize("signal", [np.zeros(0), np.zeros(1), np.zeros((3, 1))])
def test_weighted_metrics_refuse_signals_without_a_time_axis(signal):
    for metric in (metrics.weighted_rms, metrics.vdv):
        with pytest.raises(ValueError, match="at least 2 samples"):
            metric(signal, 1e-3)
