"""Shear, mixed-mode, radial-disk and valve-force laws of `jaxmr.flow` against the seeds'
formulas and independent oracles."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import integrate

from jaxmr import flow

from .flow_oracles import N, assert_grad_fd, phi_oracle

# ---------------------------------------------------------------------------------------
# shear mode and mixed mode


def test_couette_shear_force():
    h, area, eta, tau = 1e-3, 5e-3, 0.8, 2e4
    vs = flow.COUETTE_SMOOTHING
    v = np.array([12 * vs, 0.016, 0.5, 3.0])
    got = np.asarray(flow.couette_shear_force(v, h, area, eta, tau))
    np.testing.assert_allclose(got, area * (tau + eta * v / h), rtol=1e-10)
    np.testing.assert_array_equal(np.asarray(flow.couette_shear_force(-v, h, area, eta, tau)), -got)
    assert float(flow.couette_shear_force(0.0, h, area, eta, tau)) == 0.0
    newton = np.asarray(flow.couette_shear_force(v, h, area, eta, 0.0))
    np.testing.assert_allclose(newton, area * eta * v / h, rtol=1e-15)
    f = lambda x: flow.couette_shear_force(*x[:5], smoothing=x[5])
    for v0 in [0.0, vs, 0.3]:
        assert_grad_fd(f, np.array([v0, h, area, eta, tau, vs]), zero_scale=vs)
    assert_grad_fd(lambda x: flow.couette_shear_force(*x), np.array([vs, h, area, eta, tau]))
    g = jax.grad(flow.couette_shear_force, argnums=(0, 4))(0.0, h, area, eta, 0.0)
    assert np.all(np.isfinite(np.array(g)))


# Seed 001 Table 2 (L = L2 − L1 = 20 mm, D = 50 mm, d = 10 mm, h = 0.6 mm, η0 = 0.8 Pa·s).
MIXED = dict(gap=0.6e-3, piston_diameter=0.05, rod_diameter=0.01, length=0.02, viscosity=0.8)


def _seed001_eq2(v, tau, gap, piston_diameter, rod_diameter, length, viscosity):
    d2 = piston_diameter**2 - rod_diameter**2
    damping = 3 * np.pi * viscosity * length * d2**2 / (4 * piston_diameter * gap**3)
    damping += viscosity * np.pi * piston_diameter * length / gap
    yield_part = 3 * np.pi * length * d2 / (4 * gap) + np.pi * piston_diameter * length
    return damping * v + yield_part * tau * np.sign(v)


def test_mixed_mode_matches_seed001_eq2():
    tau = 3e4
    v = np.array([-0.2, -0.016, 0.016, 0.1, 0.5])
    got = np.asarray(flow.mixed_mode_force(v, **MIXED, yield_stress=tau))
    np.testing.assert_allclose(got, _seed001_eq2(v, tau, **MIXED), rtol=1e-10)
    assert np.all(got * v > 0)
    # Newtonian: linear in v, exactly.
    got0 = np.asarray(flow.mixed_mode_force(v, **MIXED, yield_stress=0.0))
    np.testing.assert_allclose(got0, _seed001_eq2(v, 0.0, **MIXED), rtol=1e-14)


def test_mixed_mode_exact_valve_part():
    tau = 3e4
    area = np.pi * (MIXED["piston_diameter"] ** 2 - MIXED["rod_diameter"] ** 2) / 4
    width = np.pi * MIXED["piston_diameter"]
    v = np.logspace(-3, 2, N)
    vs = 2e-5
    exact = np.asarray(
        flow.mixed_mode_force(v, **MIXED, yield_stress=tau, exact=True, smoothing=vs)
    )
    seed = np.asarray(flow.mixed_mode_force(v, **MIXED, yield_stress=tau, smoothing=vs))
    gap, length, eta = MIXED["gap"], MIXED["length"], MIXED["viscosity"]
    plate = np.asarray(
        flow.plate_pressure_drop(area * v, gap, width, length, eta, tau, smoothing=area * vs)
    )
    shear = np.asarray(flow.couette_shear_force(v, gap, width * length, eta, tau, smoothing=vs))
    np.testing.assert_allclose(exact, area * plate + shear, rtol=1e-10)
    assert np.all(exact < seed)  # c = 3 − φ² < 3
    assert exact[-1] == pytest.approx(seed[-1], rel=1e-6)  # high speed: c → 3
    v = np.linspace(-0.3, 0.3, N)
    f = np.asarray(flow.mixed_mode_force(v, **MIXED, yield_stress=tau, exact=True))
    assert np.all(f * v >= 0) and np.all(np.diff(f) > 0)


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("v", [0.0, 2e-5, 0.016, 0.3])
def test_mixed_mode_gradients(exact, v):
    def f(x):
        return flow.mixed_mode_force(*x[:7], smoothing=x[7], exact=exact)

    x = np.array([v, 0.6e-3, 0.05, 0.01, 0.02, 0.8, 3e4, 1e-5])
    assert_grad_fd(f, x, zero_scale=1e-5)
    g = jax.grad(lambda x: flow.mixed_mode_force(*x, exact=exact))(jnp.asarray(x[:7]))
    assert np.all(np.isfinite(np.asarray(g)))
    x0 = jnp.asarray(x[:7]).at[6].set(0.0)
    g = jax.grad(lambda x: flow.mixed_mode_force(*x, exact=exact))(x0)
    assert np.all(np.isfinite(np.asarray(g)))


# ---------------------------------------------------------------------------------------
# radial disk (seed 002)

DISK = dict(gap=1e-3, inner_radius=5e-3, outer_radius=3e-2, viscosity=0.7, yield_stress=3e4)


def test_radial_disk_seed_form():
    q = np.array([-1e-4, 1e-5, 2e-4])
    g = DISK
    viscous = 6 * g["viscosity"] * q / (np.pi * g["gap"] ** 3) * np.log(6.0)
    yield_part = 2.85 * g["yield_stress"] / g["gap"] * (g["outer_radius"] - g["inner_radius"])
    got = np.asarray(flow.radial_disk_pressure_drop(q, **g))
    np.testing.assert_allclose(got, viscous + np.sign(q) * yield_part, rtol=1e-10)


def _disk_oracle(q, gap, inner_radius, outer_radius, viscosity, yield_stress):
    """∫ exact plate gradient (width 2πr) dr by adaptive quadrature with brentq roots."""

    def gradient(r):
        k = 12 * viscosity / (2 * np.pi * r * gap**3)
        t = 2 * yield_stress / gap
        return t / phi_oracle(k * q / t)

    val, err = integrate.quad(gradient, inner_radius, outer_radius, epsabs=0, epsrel=1e-13)
    return val


@pytest.mark.parametrize("q", [1e-7, 1e-5, 3e-4, 1e-2])
@pytest.mark.parametrize("outer", [1e-2, 3e-2, 1e-1])
def test_radial_disk_exact_matches_quadrature(q, outer):
    g = dict(DISK, outer_radius=outer)
    got = float(flow.radial_disk_pressure_drop(q, **g, exact=True, smoothing=q / 20))
    assert got == pytest.approx(_disk_oracle(q, **g), rel=1e-10)
    got_m = float(flow.radial_disk_pressure_drop(-q, **g, exact=True, smoothing=q / 20))
    assert got_m == -got


def test_radial_disk_exact_limits():
    g = DISK
    span = g["outer_radius"] - g["inner_radius"]
    viscous = lambda q: 6 * g["viscosity"] * q / (np.pi * g["gap"] ** 3) * np.log(6.0)
    tl = g["yield_stress"] * span / g["gap"]
    low = float(flow.radial_disk_pressure_drop(1e-14, **g, exact=True, smoothing=1e-16))
    assert low == pytest.approx(2 * tl, rel=1e-4)
    high = float(flow.radial_disk_pressure_drop(10.0, **g, exact=True))
    assert high == pytest.approx(viscous(10.0) + 3 * tl, rel=1e-8)
    newton = float(flow.radial_disk_pressure_drop(1e-4, **dict(g, yield_stress=0.0), exact=True))
    assert newton == pytest.approx(viscous(1e-4), rel=1e-14)
    f32 = [jnp.float32(v) for v in (1e-4, *g.values())]
    disk = jax.jit(lambda *a: flow.radial_disk_pressure_drop(*a, exact=True))
    assert disk(*f32).dtype == jnp.float32


@pytest.mark.parametrize("exact", [False, True])
def test_radial_disk_gradients(exact):
    def f(x):
        return flow.radial_disk_pressure_drop(
            *x[:6], yield_coefficient=x[6], smoothing=x[7], exact=exact
        )

    f = jax.jit(f) if exact else f  # compiled once beats op-by-op through the vmap
    for q in [0.0, 2e-7, 1e-4]:
        assert_grad_fd(f, np.array([q, *DISK.values(), 2.85, 1e-7]), zero_scale=1e-7)
    grad = jax.jit(jax.grad(lambda x: flow.radial_disk_pressure_drop(*x, exact=exact)))
    for x in [[0.0, *DISK.values()], [1e-4, *list(DISK.values())[:4], 0.0]]:
        assert np.all(np.isfinite(np.asarray(grad(jnp.asarray(x)))))


# ---------------------------------------------------------------------------------------
# seed 003 check numbers


def test_seed003_yield_force_numbers():
    ap, l_tau, tau = 0.24e-3, 0.012, 50e3
    for gap, (lo, hi) in [(0.5e-3, (576.0, 864.0)), (0.25e-3, (1152.0, 1728.0))]:
        f2 = float(flow.valve_yield_force(ap, gap, l_tau, tau, coefficient=2.0))
        f3 = float(flow.valve_yield_force(ap, gap, l_tau, tau, coefficient=3.0))
        assert f2 == pytest.approx(lo, rel=1e-2) and f3 == pytest.approx(hi, rel=1e-2)
        # The exact plate solution spans the same range: c → 2 (creep) … 3 (fast flow).
        q = 1e-12
        c0 = float(flow.plate_yield_coefficient(q, gap, 0.094, l_tau, 0.4, tau, smoothing=q / 20))
        assert c0 == pytest.approx(2.0, rel=1e-4)
    assert_grad_fd(
        lambda x: flow.valve_yield_force(*x[:4], coefficient=x[4]),
        np.array([ap, 0.5e-3, l_tau, tau, 2.5]),
    )


def test_seed003_viscous_force_numbers():
    # Seed 003 eq. 8, F_μ = 12 μ A_p² l v/(h³ w), with its printed inputs at v_p = 1 m/s.
    ap, length, w, mu = 0.24e-3, 0.036, 0.094, 0.4
    f1 = float(flow.valve_viscous_force(1.0, ap, 0.5e-3, w, length, mu))
    f2 = float(flow.valve_viscous_force(1.0, ap, 0.25e-3, w, length, mu))
    assert f1 == pytest.approx(847.0, rel=1e-2) and f2 == pytest.approx(6777.0, rel=1e-2)
    assert f2 / f1 == pytest.approx(8.0, rel=1e-14)
    # The paper prints 864 N and 6924 N: about 2 % above eq. 8 with the printed inputs
    # (and 6924/864 = 8.01, not 8, so the printed values used unstated, unrounded inputs).
    assert 864.0 / f1 == pytest.approx(1.020, abs=2e-3)
    assert 6924.0 / f2 == pytest.approx(1.022, abs=2e-3)
    # Same number from the plate law: A_p · P0 at Q = A_p v.
    p0 = float(flow.plate_pressure_drop(ap * 1.0, 0.5e-3, w, length, mu, 0.0))
    assert ap * p0 == pytest.approx(f1, rel=1e-14)
    assert_grad_fd(
        lambda x: flow.valve_viscous_force(*x), np.array([0.3, ap, 0.5e-3, w, length, mu])
    )


def test_other_laws_under_jit_and_vmap():
    def laws(v):
        return jnp.stack(
            [
                flow.couette_shear_force(v, 1e-3, 5e-3, 0.8, 2e4),
                flow.mixed_mode_force(v, **MIXED, yield_stress=3e4, exact=True),
                flow.radial_disk_pressure_drop(1e-3 * v, **DISK),
            ]
        )

    v = jnp.array([-0.5, 0.0, 0.016, 0.3])
    batched = jax.jit(jax.vmap(laws))(v)
    for i in range(4):
        np.testing.assert_allclose(np.asarray(batched[i]), np.asarray(laws(v[i])), rtol=1e-13)
