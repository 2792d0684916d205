"""LQR: the Riccati solve against SciPy, implicit gradients against finite differences, the
quarter-car design against the passive car (covariance analysis), and `ClippedOptimal.lqr`."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.linalg as sl
from helpers import assert_grad_matches_fd

from jaxmr import control, vehicles
from jaxmr.control import ClippedOptimal, Controller, quarter_car_lqr
from jaxmr.control.riccati import lqr_gain, solve_care
from jaxmr.vehicles import Measurements, QuarterCar, quarter_car_state_space

_solve = eqx.filter_jit(solve_care)
_qc_ss = eqx.filter_jit(quarter_car_state_space)
_qc_lqr_jit = eqx.filter_jit(quarter_car_lqr)


def _qc_lqr(car, **weights):
    """`quarter_car_lqr` under `filter_jit`, the weights as arrays (one compilation for
    every value; `filter_jit` would treat Python floats as static)."""
    return _qc_lqr_jit(car, **{k: jnp.asarray(float(v)) for k, v in weights.items()})


def _random_problem(seed, n, m, cross):
    """A random controllable (A, B) (A generally unstable) and a cost whose joint weight
    [[Q, N], [Nᵀ, R]] is positive definite."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    L = rng.normal(size=(n + m, n + m))
    M = L @ L.T / (n + m) + 1e-2 * np.eye(n + m)
    Q, N, R = M[:n, :n], M[:n, n:], M[n:, n:]
    return A, B, 0.5 * (Q + Q.T), 0.5 * (R + R.T), (N if cross else None)


def _residual(X, A, B, Q, R, N):
    N = np.zeros_like(B) if N is None else N
    S = X @ B + N
    res = A.T @ X + X @ A - S @ np.linalg.solve(R, S.T) + Q
    size = np.abs(A.T @ X) + np.abs(X @ A) + np.abs(S @ np.linalg.solve(R, S.T)) + np.abs(Q)
    return np.max(np.abs(res)) / np.max(size)


def _check_solution(X, A, B, Q, R, N):
    X = np.asarray(X)
    N0 = np.zeros_like(B) if N is None else N
    ref = sl.solve_continuous_are(A, B, Q, R, s=N)
    rel = np.linalg.norm(X - ref) / np.linalg.norm(ref)
    assert rel <= 1e-9, rel
    assert _residual(X, A, B, Q, R, N) <= 1e-13
    np.testing.assert_array_equal(X, X.T)
    assert np.min(np.linalg.eigvalsh(X)) >= -1e-12 * np.max(np.abs(X))
    K = np.linalg.solve(R, B.T @ X + N0.T)
    assert np.max(np.linalg.eigvals(A - B @ K).real) < 0
    return rel


# ---------------------------------------------------------------------------------------
# The Riccati equation against SciPy


@pytest.mark.parametrize(
    "seed, n, m, cross",
    [(0, 4, 1, False), (1, 4, 1, True), (2, 6, 2, False), (3, 6, 2, True), (4, 8, 3, True)],
)
def test_solve_care_matches_scipy_random(seed, n, m, cross):
    for k in range(3):  # three draws of the same shape share one compilation
        A, B, Q, R, N = _random_problem(100 * seed + k, n, m, cross)
        _check_solution(_solve(A, B, Q, R, N), A, B, Q, R, N)


@pytest.mark.parametrize(
    "weights, passive_damping, tyre_damping",
    [
        ({}, 0.0, 0.0),
        ({"force_weight": 0.0}, 0.0, 0.0),
        ({"travel_weight": 1e4, "tyre_weight": 1e6, "force_weight": 1e-7}, 0.0, 0.0),
        ({"acceleration_weight": 0.1, "force_weight": 1e-4}, 800.0, 150.0),
        ({"acceleration_weight": 0.0, "force_weight": 1e-6}, 0.0, 0.0),
    ],
)
def test_quarter_car_matches_scipy(weights, passive_damping, tyre_damping):
    car = QuarterCar(tyre_damping=tyre_damping)
    full = {
        "acceleration_weight": 1.0,
        "travel_weight": 2.5e3,
        "tyre_weight": 4e4,
        "force_weight": 1e-6,
        **weights,
    }
    sys = _qc_ss(car, passive_damping=passive_damping)
    A, B, C, D = (np.asarray(a) for a in (sys.A, sys.B, sys.C, sys.D))
    W = np.diag([full["acceleration_weight"], full["travel_weight"], full["tyre_weight"]])
    Q, N = C.T @ W @ C, C.T @ W @ D
    R = full["force_weight"] * np.eye(1) + D.T @ W @ D
    X = _solve(A, B, 0.5 * (Q + Q.T), R, N)
    _check_solution(X, A, B, 0.5 * (Q + Q.T), R, N)
    # the gain of quarter_car_lqr is K = R⁻¹(BᵀX + Nᵀ) in the order of y
    ref = sl.solve_continuous_are(A, B, Q, R, s=N)
    K_ref = np.linalg.solve(R, B.T @ ref + N.T)[0]
    K = np.asarray(_qc_lqr(car, passive_damping=passive_damping, **weights))
    assert K.shape == (4,)
    np.testing.assert_allclose(K, K_ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(K_ref)))


def test_quarter_car_state_space_is_the_vehicle_model():
    """The linear model's ẏ and outputs agree with `QuarterCar.derivative` / `outputs`."""
    car = QuarterCar(tyre_damping=120.0, bump_stop_stiffness=0.0)
    cp = 700.0
    sys = _qc_ss(car, passive_damping=cp)
    rng = np.random.default_rng(5)
    for _ in range(5):
        zs, vs, zu, vu, zr, vr, F = rng.normal(size=7) * [0.02, 0.3, 0.01, 0.5, 0.01, 0.2, 300]
        state = jnp.array([zs, vs, zu, vu])
        v = vs - vu
        damper = F + cp * v  # the controlled force plus the passive part
        ds = car.derivative(state, damper, zr, vr)
        out = car.outputs(state, ds, damper, zr, vr)
        y = np.array([zs - zu, vs, zu - zr, vu])
        dy = np.asarray(sys.A) @ y + np.asarray(sys.B)[:, 0] * F + np.asarray(sys.E)[:, 0] * vr
        expected = np.array([ds[0] - ds[2], ds[1], ds[2] - vr, ds[3]])  # ẏ from the ODE
        np.testing.assert_allclose(dy, expected, rtol=1e-12, atol=1e-9)
        z = np.asarray(sys.C) @ y + np.asarray(sys.D)[:, 0] * F
        np.testing.assert_allclose(
            z, [out.acceleration, out.travel, zu - zr], rtol=1e-12, atol=1e-12
        )


# ---------------------------------------------------------------------------------------
# Implicit gradients against finite differences


def test_care_gradient_random_matches_fd():
    """Forward mode (a JVP through the implicit solve) along a direction in (A, R)."""
    A, B, Q, R, N = _random_problem(7, 5, 2, True)
    weights = np.random.default_rng(8).normal(size=(5, 5))
    direction = np.random.default_rng(9).normal(size=(5, 5))

    @eqx.filter_jit
    def f(t):
        K, X = lqr_gain(A + t * direction, B, Q, R + t * jnp.eye(2), N)
        return jnp.sum(X * weights) + jnp.sum(K)

    _, g = jax.jvp(f, (jnp.asarray(0.0),), (jnp.asarray(1.0),))
    h = 1e-6
    fd = (float(f(jnp.asarray(h))) - float(f(jnp.asarray(-h)))) / (2 * h)
    assert float(g) == pytest.approx(fd, rel=1e-7)


def test_quarter_car_gain_gradient_matches_fd():
    car = QuarterCar()
    # K·y at a typical state: a force [N]
    y = jnp.array([0.01, 0.2, 0.002, -0.3])

    @eqx.filter_jit
    def force(p):
        c = eqx.tree_at(lambda c: c.sprung_mass, car, p[0])
        K = quarter_car_lqr(c, travel_weight=p[1], force_weight=p[2], tyre_weight=p[3])
        return jnp.dot(K, y)

    p = jnp.array([300.0, 2.5e3, 1e-6, 4e4])
    g, fd = assert_grad_matches_fd(force, p, rtol=1e-6, rel_step=1e-6)  # reverse mode
    assert np.all(g != 0.0)


# ---------------------------------------------------------------------------------------
# Physics of the quarter-car design


def test_huge_force_weight_tends_to_zero_gain():
    # With passive damping the open loop is stable: K ∝ 1/r as r → ∞.
    car = QuarterCar()
    gains = [np.asarray(_qc_lqr(car, force_weight=r, passive_damping=1500.0)) for r in
             (1e2, 1e4, 1e6)]  # fmt: skip
    assert np.max(np.abs(gains[-1])) < 1e-5
    np.testing.assert_allclose(gains[1] * 1e4, gains[0] * 1e2, rtol=1e-3)
    np.testing.assert_allclose(gains[2] * 1e6, gains[1] * 1e4, rtol=1e-5)
    # Undamped (marginally stable) car: the gain still vanishes, more slowly (∝ 1/√r).
    undamped = [np.max(np.abs(_qc_lqr(car, force_weight=r))) for r in (1e2, 1e4, 1e6)]
    assert undamped[0] > undamped[1] > undamped[2]
    assert undamped[2] < 0.05  # N·s/m (against 2.9e3 at the default weights)


def _covariance_stats(sys, K, weights, force_weight):
    """White-noise road velocity (unit intensity): RMS outputs and the expected cost rate
    of the linear feedback F = −K y (Lyapunov equation of the closed loop)."""
    A, B, E, C, D = (np.asarray(a) for a in (sys.A, sys.B, sys.E, sys.C, sys.D))
    K = np.asarray(K).reshape(1, 4)
    Acl, Ccl = A - B @ K, C - D @ K
    assert np.max(np.linalg.eigvals(Acl).real) < 0
    P = sl.solve_continuous_lyapunov(Acl, -E @ E.T)
    rms = np.sqrt(np.diag(Ccl @ P @ Ccl.T))
    W = np.diag(weights)
    cost = np.trace((Ccl.T @ W @ Ccl + force_weight * K.T @ K) @ P)
    return rms, cost


def test_lqr_beats_passive_dampers():
    """The physical oracle: for white-noise road velocity the LQR force has the least
    expected cost of all linear state feedbacks, passive dampers F = c v included; with the
    comfort-oriented default weights it also gives less RMS body acceleration."""
    car = QuarterCar()
    weights = (1.0, 2.5e3, 4e4)
    r = 1e-6
    sys = _qc_ss(car)
    K = _qc_lqr(car, acceleration_weight=weights[0], travel_weight=weights[1],
                tyre_weight=weights[2], force_weight=r)  # fmt: skip
    rms_lqr, cost_lqr = _covariance_stats(sys, K, weights, r)
    # the Riccati solution predicts the same cost: E[cost rate] = Eᵀ X E
    A, B, C, D, E = (np.asarray(a) for a in (sys.A, sys.B, sys.C, sys.D, sys.E))
    Wm = np.diag(weights)
    X = sl.solve_continuous_are(A, B, C.T @ Wm @ C, r + D.T @ Wm @ D, s=C.T @ Wm @ D)
    assert cost_lqr == pytest.approx(float((E.T @ X @ E)[0, 0]), rel=1e-8)
    for c in (300.0, 800.0, 1200.0, 1500.0, 2500.0, 4000.0, 8000.0):
        passive = np.array([0.0, -c, 0.0, c])  # F = c v = −K y
        rms_p, cost_p = _covariance_stats(sys, passive, weights, r)
        assert cost_lqr < cost_p
        assert rms_lqr[0] < 0.8 * rms_p[0], (c, rms_lqr, rms_p)


def test_passive_damping_plant_gives_the_same_total_force_at_cheap_control():
    """With r → 0 the controlled part absorbs the passive damper: K_total is unchanged."""
    car = QuarterCar()
    base = np.asarray(_qc_lqr(car, force_weight=0.0))
    with_cp = np.asarray(_qc_lqr(car, force_weight=0.0, passive_damping=1000.0))
    # total force −K y + c_p v = −(K − c_p [0, 1, 0, −1]) y
    total = with_cp - 1000.0 * np.array([0.0, 1.0, 0.0, -1.0])
    np.testing.assert_allclose(total, base, rtol=1e-8, atol=1e-8 * np.max(np.abs(base)))


# ---------------------------------------------------------------------------------------
# ClippedOptimal.lqr


def test_clipped_optimal_lqr_gains_and_gradient():
    car = QuarterCar()
    law = ClippedOptimal.lqr(car, travel_weight=5e3, force_per_current=400.0)
    ctrl = Controller(law, max_current=2.5)
    np.testing.assert_array_equal(law.gains, quarter_car_lqr(car, travel_weight=5e3))
    assert law.force_per_current == 400.0 and ctrl.max_current == 2.5
    # skyhook-like: the largest velocity gain is a negative gain on ż_s (F_d ∝ +ż_s)
    assert float(law.gains[1]) < 0.0
    # a state where the demand is realisable (F_d v > 0) and within (0, I_max)
    m = Measurements(*(jnp.asarray(v) for v in (0.15, 0.05, 0.004, 0.1, -0.001)))
    fd = float(law.desired_force(m))
    assert fd * 0.1 > 0
    assert float(ctrl(m)) == pytest.approx(abs(fd) / 400.0, rel=1e-8)
    # the saturation is the controller's, not the law's
    for name in ("max_current", "current_smoothing"):
        with pytest.raises(TypeError, match=name):
            ClippedOptimal.lqr(car, **{name: 2.5})

    @eqx.filter_jit
    def current(w):
        return Controller(ClippedOptimal.lqr(car, travel_weight=w, force_per_current=400.0))(m)

    assert_grad_matches_fd(current, 5e3, rtol=1e-6, rel_step=1e-6)


def test_quarter_car_lqr_vmaps_over_cars():
    masses = jnp.linspace(250.0, 400.0, 4)
    cars = jax.vmap(lambda ms: QuarterCar(sprung_mass=ms))(masses)
    batched = eqx.filter_jit(eqx.filter_vmap(quarter_car_lqr))(cars)
    for i, ms in enumerate(np.asarray(masses)):
        one = _qc_lqr(QuarterCar(sprung_mass=jnp.asarray(ms)))
        np.testing.assert_allclose(batched[i], one, rtol=1e-10, atol=1e-7)


# ---------------------------------------------------------------------------------------
# Errors


def test_unstabilisable_system_is_reported():
    A = np.diag([1.0, -1.0])  # the unstable mode is not reached by B
    B = np.array([[0.0], [1.0]])
    Q, R = np.eye(2), np.eye(1)
    with pytest.raises(Exception, match="no stabilising solution"):
        jax.block_until_ready(_solve(A, B, Q, R))
    X = _solve(A, B, Q, R, throw=False)
    assert np.all(np.isnan(np.asarray(X)))


@pytest.mark.parametrize(
    "args, name",
    [
        ((np.eye(3)[:2], np.ones((2, 1)), np.eye(2), np.eye(1)), "A"),
        ((np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(1)), "B"),
        ((np.eye(2), np.ones((2, 1)), np.eye(3), np.eye(1)), "Q"),
        ((np.eye(2), np.ones((2, 1)), np.eye(2), np.eye(2)), "R"),
        ((np.eye(2), np.ones((2, 1)), np.eye(2), np.eye(1), np.ones((2, 2))), "N"),
        ((np.eye(2), np.ones((2, 1)), np.array([[1.0, 0.5], [0.0, 1.0]]), np.eye(1)), "Q"),
        ((np.eye(2), np.ones((2, 1)), np.eye(2), -np.eye(1)), "R"),
        ((np.array([[0.0, np.nan], [0.0, 0.0]]), np.ones((2, 1)), np.eye(2), np.eye(1)), "A"),
    ],
)
def test_bad_arguments_raise(args, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        solve_care(*args)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"acceleration_weight": -1.0}, "acceleration_weight"),
        ({"travel_weight": -1.0}, "travel_weight"),
        ({"tyre_weight": float("nan")}, "tyre_weight"),
        ({"force_weight": -1e-6}, "force_weight"),
        ({"acceleration_weight": 0.0, "force_weight": 0.0}, "force_weight"),
        ({"passive_damping": -10.0}, "passive_damping"),
    ],
)
def test_bad_weights_raise(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        quarter_car_lqr(QuarterCar(), **kwargs)


def test_exported():
    assert control.riccati.solve_care is solve_care
    assert control.solve_care is solve_care and control.lqr_gain is lqr_gain
    assert vehicles.linear.quarter_car_state_space is quarter_car_state_space
