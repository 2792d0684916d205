"""Shared current dynamics (seed 003 eq. 7) and seal friction (seed 003 eq. 9)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import integrate, signal

from jaxmr.dampers.current import CurrentDynamics
from jaxmr.dampers.friction import SealFriction

from .helpers import assert_grad_matches_fd


def _integrate(driver, command, t_end, dt=1e-5):
    """RK4 of the driver's own derivative (the function under test) on a fine grid."""
    f = lambda s: driver.derivative(command, s)

    def step(s, _):
        k1 = f(s)
        k2 = f(s + 0.5 * dt * k1)
        k3 = f(s + 0.5 * dt * k2)
        k4 = f(s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return s, s

    n = int(round(t_end / dt))
    _, hist = jax.lax.scan(step, driver.init_state(), None, length=n)
    return dt * np.arange(1, n + 1), np.asarray(hist)


def test_voltage_drive_matches_linear_transfer_function():
    # G = 0 and no clipping: i_eff(s)/i_cmd(s) = 1/((T_e s+1)(T_m s+1)(T_d/2 s+1)^2).
    d = CurrentDynamics(resistance=4.0, inductance=0.02, max_voltage=1e3, regulator_gain=0.0)
    t, hist = _integrate(d, 1.0, 0.05)
    te, tm, h = 0.02 / 4.0, d.fluid_time_constant, 0.5 * d.chain_delay
    den = np.polymul(np.polymul([te, 1], [tm, 1]), np.polymul([h, 1], [h, 1]))
    _, y = signal.step(signal.lti([1.0], den), T=np.concatenate([[0.0], t]))
    y = y[1:]
    np.testing.assert_allclose(hist[:, 3], y, atol=1e-8)
    np.testing.assert_allclose(hist[:, 0], 1 - np.exp(-t / te), atol=1e-9)


def test_current_driver_is_faster_and_voltage_limited():
    slow = CurrentDynamics(regulator_gain=0.0, max_voltage=24.0)
    fast = CurrentDynamics(regulator_gain=200.0, max_voltage=24.0)
    # Initial slope of the coil current: V/L, with V clipped at V_max for the fast driver.
    s0 = fast.init_state()
    di0 = float(fast.derivative(2.0, s0)[0])
    assert di0 == pytest.approx(24.0 / fast.inductance, rel=1e-3)
    t, hs = _integrate(slow, 2.0, 0.03)
    _, hf = _integrate(fast, 2.0, 0.03)
    t90 = lambda h, k: t[np.argmax(h[:, k] >= 0.9 * 2.0)]
    # Coil current: the voltage drive needs T_e ln 10; the driver about L·ΔI/V_max.
    assert t90(hs, 0) == pytest.approx(slow.electrical_time_constant * np.log(10), rel=1e-2)
    assert t90(hf, 0) < 0.3 * t90(hs, 0)
    assert t90(hf, 3) < t90(hs, 3)


def test_current_dynamics_gradients_and_errors():
    # The integrand is smooth; the gradient of the RK4 result matches FD.
    assert_grad_matches_fd(_scan_final, jnp.array([0.02, 1.5e-3]), rtol=1e-5)
    with pytest.raises(ValueError, match="inductance"):
        CurrentDynamics(inductance=0.0)
    with pytest.raises(ValueError, match="chain_delay"):
        CurrentDynamics(chain_delay=-1e-3)


def _scan_final(params):
    d = CurrentDynamics(inductance=params[0], fluid_time_constant=params[1])
    dt = 1e-4
    f = lambda s: d.derivative(1.0, s)

    def step(s, _):
        k1 = f(s)
        k2 = f(s + 0.5 * dt * k1)
        k3 = f(s + 0.5 * dt * k2)
        k4 = f(s + dt * k3)
        return s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), None

    s, _ = jax.lax.scan(step, d.init_state(), None, length=100)
    return s[3]


def test_friction_is_stribeck_law_and_dissipative():
    fr = SealFriction(coulomb=0.0, static=60.0, viscous=100.0, stribeck_decay=20.0)
    v = jnp.linspace(0.02, 1.0, 50)
    expected = 100.0 * v + 60.0 * np.exp(-20.0 * np.asarray(v))  # seed 003 eq. 9
    np.testing.assert_allclose(fr(v), expected, rtol=1e-9)
    vv = jnp.linspace(-1, 1, 401)
    np.testing.assert_allclose(fr(-vv), -fr(vv), atol=1e-12)
    assert np.all(np.asarray(fr(vv) * vv) >= 0)
    fc = SealFriction(coulomb=40.0, static=60.0)
    assert float(fc(2.0)) == pytest.approx(40.0, rel=1e-6)
    # slope at rest: k_f + max(F_tm, F_c)/v_s (the steepest point of the law)
    assert float(jax.grad(fr)(0.0)) == pytest.approx(100.0 + 60.0 / 1e-3, rel=1e-9)
    assert_grad_matches_fd(fr, 0.03, rtol=1e-6)
    with pytest.raises(ValueError, match="velocity_scale"):
        SealFriction(velocity_scale=0.0)


def test_solve_ivp_cross_check_of_driver_with_clipping():
    d = CurrentDynamics(regulator_gain=100.0, max_voltage=12.0)
    rhs = lambda t, s: np.asarray(d.derivative(1.5, jnp.asarray(s)))
    sol = integrate.solve_ivp(
        rhs, (0, 0.02), np.zeros(4), method="LSODA", rtol=1e-10, atol=1e-12, t_eval=[0.02]
    )
    _, hist = _integrate(d, 1.5, 0.02)
    np.testing.assert_allclose(hist[-1], sol.y[:, -1], rtol=1e-6, atol=1e-9)
