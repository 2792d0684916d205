"""ISO 2631-1 frequency weightings (`jaxmr.weighting`) against the standard's table, its
transfer functions and an independent matrix exponential."""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import metrics, weighting

from .iso2631 import ISO8041_B, TABLE_F, TABLE_WK, iso_transfer, time_grid

WK = weighting.weighting_filter("Wk")


def test_wk_gain_matches_iso2631_table():
    wk = weighting.weighting_filter("Wk")
    assert wk.A.shape == (8, 8) and wk.B.shape == (8,) and wk.C.shape == (8,)
    gain = np.asarray(wk.gain(jnp.asarray(TABLE_F)))
    error = np.abs(gain / TABLE_WK - 1)
    assert error.max() < 0.01, error.max()  # table is rounded to 3 digits: 0.28 % worst


@pytest.mark.parametrize("name", sorted(weighting.WEIGHTINGS))
def test_state_space_equals_iso_transfer_functions(name):
    filt = weighting.weighting_filter(name)
    f = np.geomspace(0.01, 2000.0, 97)
    expected = iso_transfer(f, *weighting.WEIGHTINGS[name])
    np.testing.assert_allclose(filt.frequency_response(jnp.asarray(f)), expected, rtol=1e-9)
    assert np.all(np.linalg.eigvals(np.asarray(filt.A)).real < 0)  # stable


def test_iso8041_annex_b_factors():
    for name, band, factor in ISO8041_B:
        gain = float(weighting.weighting_filter(name).gain(10.0 ** (band / 10)))
        assert gain == pytest.approx(factor, rel=1e-3), (name, band)


@pytest.mark.parametrize("method", ["foh", "zoh"])
def test_weighted_rms_of_sines_matches_table(method):
    """A sine through `weighted_rms` (steady state, whole cycles) has the table's gain."""
    dt, duration = 2.5e-4, 10.0
    t = time_grid(duration, dt)

    def gain(f):
        cycles = jnp.floor(4.0 * f)
        skip = duration - cycles / f  # last whole cycles, after the 6 s start-up
        x = jnp.sin(2 * jnp.pi * f * t)
        return metrics.weighted_rms(x, dt, "Wk", skip=skip, method=method) * math.sqrt(2)

    gains = np.asarray(jax.jit(jax.vmap(gain))(jnp.asarray(TABLE_F)))
    error = np.abs(gains / TABLE_WK - 1)
    assert error.max() < 0.02, error.max()
    analytic = np.abs(iso_transfer(TABLE_F, *weighting.WEIGHTINGS["Wk"]))
    np.testing.assert_allclose(gains, analytic, rtol=3e-3)


def test_filter_as_ode_states_matches_apply_weighting():
    """Integrating `derivative` with RK4 (as a simulation would) gives the same a_w."""
    wk = weighting.weighting_filter("Wk")
    dt, f = 2e-4, 5.0
    t = time_grid(4.0, dt)
    a = lambda tt: jnp.sin(2 * jnp.pi * f * tt) + 0.3 * jnp.cos(2 * jnp.pi * 17.0 * tt)

    def rk4(x, tk):
        k1 = wk.derivative(x, a(tk))
        k2 = wk.derivative(x + 0.5 * dt * k1, a(tk + 0.5 * dt))
        k3 = wk.derivative(x + 0.5 * dt * k2, a(tk + 0.5 * dt))
        k4 = wk.derivative(x + dt * k3, a(tk + dt))
        x_next = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x_next, wk.output(x, a(tk))

    _, y_ode = jax.lax.scan(rk4, wk.init_state(), t)
    y = weighting.apply_weighting(a(t), dt, "Wk")
    np.testing.assert_allclose(y_ode, y, atol=2e-4 * float(jnp.max(jnp.abs(y))))


def test_weighted_rms_batch_jit_none_and_filter_object():
    dt = 1e-3
    t = time_grid(8.0, dt)
    x = jnp.stack([jnp.sin(2 * jnp.pi * f * t) for f in (1.0, 4.0, 16.0)])
    batched = metrics.weighted_rms(x, dt, "Wk", skip=6.0)
    single = jax.vmap(lambda xi: metrics.weighted_rms(xi, dt, "Wk", skip=6.0))(x)
    np.testing.assert_allclose(batched, single, rtol=1e-12)
    # jit with traced dt and skip, and the filter passed as an object
    traced = jax.jit(lambda x, dt, skip: metrics.weighted_rms(x, dt, WK, skip=skip))
    np.testing.assert_allclose(traced(x, dt, 6.0), batched, rtol=1e-12)
    gains = np.abs(iso_transfer(np.asarray([1.0, 4.0, 16.0]), *weighting.WEIGHTINGS["Wk"]))
    np.testing.assert_allclose(batched * math.sqrt(2), gains, rtol=5e-3)
    nested = jnp.stack([x, 2 * x])
    y = weighting.apply_weighting(nested, dt)
    assert y.shape == nested.shape
    np.testing.assert_allclose(y[1], 2 * y[0], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(weighting.apply_weighting(x, dt, None), x)


@pytest.mark.parametrize("dt", [1e-5, 1e-3, 0.1])
def test_discretisation_matches_scipy_expm(dt):
    from scipy.linalg import expm

    for name in ("Wk", "Wf", "Wh"):
        filt = weighting.weighting_filter(name)
        n = filt.A.shape[0]
        m = np.zeros((n + 2, n + 2))
        m[:n, :n], m[:n, n], m[n, n + 1] = np.asarray(filt.A) * dt, np.asarray(filt.B) * dt, 1.0
        e = expm(m)
        phi_m1, g0, g1 = eqx.filter_jit(weighting._discretise)(filt, dt, jnp.float64, "foh")
        np.testing.assert_allclose(phi_m1, e[:n, :n] - np.eye(n), rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(g0, e[:n, n], rtol=1e-9, atol=1e-15 * np.abs(e[:n, n]).max())
        np.testing.assert_allclose(
            g1, e[:n, n + 1], rtol=1e-9, atol=1e-15 * np.abs(e[:n, n + 1]).max()
        )


def test_weighting_float32_follows_input():
    x = jnp.sin(2 * jnp.pi * 4.0 * jnp.arange(4000, dtype=jnp.float32) * 1e-3)
    y = weighting.apply_weighting(x, 1e-3, "Wk")
    assert y.dtype == jnp.float32
    ref = weighting.apply_weighting(x.astype(jnp.float64), 1e-3, "Wk")
    np.testing.assert_allclose(y, ref, atol=1e-5)


def test_bad_weighting_inputs():
    x = jnp.zeros(100)
    cases = [
        (lambda: weighting.apply_weighting(x, 1e-3, method="tustin"), "method"),
        (lambda: weighting.weighting_filter("A"), "weighting"),
        (lambda: weighting.apply_weighting(x, 0.0), "dt"),
    ]
    for call, name in cases:
        with pytest.raises(ValueError, match=name):
            call()
