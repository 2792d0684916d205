"""Hydraulic losses (`jaxmr.hydraulics`): passages, orifices, minor losses and Darcy
friction against independent oracles."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import optimize

from jaxmr import flow, hydraulics

from .flow_oracles import assert_grad_fd

# ---------------------------------------------------------------------------------------
# passages, minor losses and orifices


def test_passage_is_hagen_poiseuille_and_darcy_laminar_pipe():
    q, diameter, length, eta = 3e-5, 4e-3, 0.05, 0.7
    got = float(hydraulics.passage_pressure_drop(q, diameter, length, eta))
    assert got == pytest.approx(128 * eta * length * q / (np.pi * diameter**4), rel=1e-14)
    # Independent route: Darcy–Weisbach with f = 64/Re at the mean velocity.
    v = q / (np.pi * diameter**2 / 4)
    dw = hydraulics.darcy_weisbach_pressure_drop(
        v, diameter, length, 3000.0, eta, laminar_constant=64.0
    )
    assert float(dw) == pytest.approx(got, rel=1e-12)
    assert_grad_fd(
        lambda x: hydraulics.passage_pressure_drop(*x), np.array([q, diameter, length, eta])
    )


def test_minor_loss_and_orifice():
    rho, kl = 3000.0, 1.5
    v = np.array([-2.0, -0.1, 0.0, 0.3, 4.0])
    got = np.asarray(hydraulics.minor_loss_pressure_drop(v, kl, rho))
    np.testing.assert_allclose(got, kl * rho * v * np.abs(v) / 2, rtol=1e-15)
    # smoothing: |v| → √(v² + s²), relative change ≈ s²/(2v²)
    s = 1e-2
    sm = np.asarray(hydraulics.minor_loss_pressure_drop(v, kl, rho, smoothing=s))
    np.testing.assert_allclose(sm, kl * rho * v * np.sqrt(v * v + s * s) / 2, rtol=1e-14)
    assert sm[-1] / got[-1] - 1 == pytest.approx(s**2 / (2 * 4.0**2), rel=1e-3)
    # orifice: seed 003 eq. 3, F_b = A_p Δp = A_p³ ρ v²/(2 α² A_f²) with Q = A_p v
    ap, af, alpha, vp = 0.24e-3, 2e-6, 0.5, 0.8
    dp = float(hydraulics.orifice_pressure_drop(ap * vp, af, alpha, 870.0))
    assert ap * dp == pytest.approx(ap**3 * 870.0 * vp**2 / (2 * alpha**2 * af**2), rel=1e-14)
    assert float(hydraulics.orifice_pressure_drop(-ap * vp, af, alpha, 870.0)) == -dp
    # exact law (the v|v| has a second-derivative jump at 0: FD only away from it)
    fo = lambda x: hydraulics.orifice_pressure_drop(*x)
    fm = lambda x: hydraulics.minor_loss_pressure_drop(*x)
    for q0 in [1e-6, -2e-4]:
        assert_grad_fd(fo, np.array([q0, af, alpha, 870.0]))
    assert_grad_fd(fm, np.array([0.4, kl, rho]))
    go = jax.grad(fo)(jnp.array([0.0, af, alpha, 870.0]))
    gm = jax.grad(fm)(jnp.array([0.0, kl, rho]))
    assert np.all(np.asarray(go) == 0.0) and np.all(np.asarray(gm) == 0.0)  # 2|v| = 0 at 0
    # smoothed law, smoothing scale included as an argument
    fo = lambda x: hydraulics.orifice_pressure_drop(*x[:4], smoothing=x[4])
    fm = lambda x: hydraulics.minor_loss_pressure_drop(*x[:3], smoothing=x[3])
    for q0 in [0.0, 1e-6, 2e-4]:
        assert_grad_fd(fo, np.array([q0, af, alpha, 870.0, 1e-6]), zero_scale=1e-6)
    for v0 in [0.0, 0.4]:
        assert_grad_fd(fm, np.array([v0, kl, rho, 1e-2]), zero_scale=1e-2)
    # smoothing gives a linear slope at zero flow: ρ s/(2 C_d² A²)
    slope = jax.grad(
        lambda q: hydraulics.orifice_pressure_drop(q, af, alpha, 870.0, smoothing=1e-6)
    )(0.0)
    assert float(slope) == pytest.approx(870.0 * 1e-6 / (2 * (alpha * af) ** 2), rel=1e-12)


# ---------------------------------------------------------------------------------------
# Darcy friction


def _colebrook(re, rel_rough):
    g = lambda x: x + 2 * np.log10(rel_rough / 3.7 + 2.51 * x / re)  # x = 1/√f
    return 1 / optimize.brentq(g, 1e-3, 1e3, xtol=1e-14) ** 2


def test_darcy_friction_regimes():
    re = np.linspace(1.0, 2000.0, 400)
    f = np.asarray(hydraulics.darcy_friction_factor(re))
    np.testing.assert_allclose(f, 96 / re, rtol=1e-15)
    assert np.all(np.diff(f) < 0)  # monotone in the laminar regime
    f64 = np.asarray(hydraulics.darcy_friction_factor(re, laminar_constant=64.0))
    np.testing.assert_allclose(f64, 64 / re, rtol=1e-15)
    # Blasius, far from the transition
    re = np.logspace(np.log10(4001.0), 5, 50)
    fb = np.asarray(hydraulics.darcy_friction_factor(re, turbulent="blasius"))
    np.testing.assert_allclose(fb, 0.3164 * re**-0.25, rtol=1e-14)
    # Haaland (seed 000) agrees with Blasius to 3.5 % for smooth walls at 1e4 ≤ Re ≤ 1e5
    # (Blasius itself is ~3 % above Colebrook near Re = 2e4) …
    re = np.logspace(4, 5, 20)
    fh = np.asarray(hydraulics.darcy_friction_factor(re))
    np.testing.assert_allclose(fh, 0.3164 * re**-0.25, rtol=0.035)
    # … and with Colebrook–White to 1.5 % over smooth and rough walls.
    for rough in [0.0, 1e-4, 1e-2]:
        re = np.logspace(np.log10(4001.0), 8, 20)
        fh = np.asarray(hydraulics.darcy_friction_factor(re, relative_roughness=rough))
        fc = np.array([_colebrook(x, rough) for x in re])
        np.testing.assert_allclose(fh, fc, rtol=0.015)


def test_darcy_friction_is_smooth_across_transition():
    f = lambda re: hydraulics.darcy_friction_factor(re, relative_roughness=1e-3)
    df = jax.grad(f)
    for edge in [2000.0, 4000.0]:
        lo, hi = float(f(edge - 1e-6)), float(f(edge + 1e-6))
        assert hi == pytest.approx(lo, rel=1e-8)
        assert float(df(edge + 1e-6)) == pytest.approx(float(df(edge - 1e-6)), rel=1e-5)
    # within the transition f lies between the two laws
    lam, turb = 96 / 3000, 1 / (1.8 * np.log10((1e-3 / 3.7) ** 1.11 + 6.9 / 3000)) ** 2
    assert min(lam, turb) < float(f(3000.0)) < max(lam, turb)
    fn = lambda x: hydraulics.darcy_friction_factor(
        x[0], relative_roughness=x[1], laminar_constant=x[2]
    )
    for re0 in [500.0, 2500.0, 3500.0, 2e4]:
        assert_grad_fd(fn, np.array([re0, 1e-3, 96.0]))
    smooth_wall = jax.grad(lambda e: hydraulics.darcy_friction_factor(2e4, relative_roughness=e))
    assert np.isfinite(float(smooth_wall(0.0)))


def test_darcy_weisbach_pressure_drop():
    h, w, length, rho, eta = 5e-4, 0.094, 0.02, 3000.0, 0.1
    dh = 2 * h
    # Laminar with the slot constant: the plate law 12 η L v/h² (= P0 at q = v w h).
    v = np.array([-0.3, 0.0, 0.01, 0.3])
    dw = np.asarray(hydraulics.darcy_weisbach_pressure_drop(v, dh, length, rho, eta))
    np.testing.assert_allclose(dw, 12 * eta * length * v / h**2, rtol=1e-13)
    p0 = np.asarray(flow.plate_pressure_drop(v * w * h, h, w, length, eta, 0.0))
    np.testing.assert_allclose(dw, p0, rtol=1e-13)
    # Turbulent: f (L/D) ρ v|v|/2 (a thin, low-viscosity film: Re ≈ 1e4).
    eta = 0.01
    v = np.array([-40.0, 30.0])
    re = rho * np.abs(v) * dh / eta
    assert np.all(re > 4000)
    f = np.asarray(hydraulics.darcy_friction_factor(re))
    dw = np.asarray(hydraulics.darcy_weisbach_pressure_drop(v, dh, length, rho, eta))
    np.testing.assert_allclose(dw, f * length / dh * rho * v * np.abs(v) / 2, rtol=1e-13)
    fn = lambda x: hydraulics.darcy_weisbach_pressure_drop(*x[:5], relative_roughness=x[5])
    for v0 in [0.0, 1.0, 10.0, 30.0]:  # laminar, laminar, transition, turbulent
        assert_grad_fd(fn, np.array([v0, dh, length, rho, eta, 1e-3]), zero_scale=1e-3)
    slope = jax.grad(fn)(jnp.array([0.0, dh, length, rho, eta, 0.0]))[0]
    assert float(slope) == pytest.approx(12 * eta * length / h**2)


# ---------------------------------------------------------------------------------------
# validation


_BAD = [
    (hydraulics.passage_pressure_drop, (1e-4, 0.0, 0.05, 0.7), {}, "diameter"),
    (hydraulics.minor_loss_pressure_drop, (1.0, -0.5, 3000.0), {}, "loss_coefficient"),
    (hydraulics.minor_loss_pressure_drop, (1.0, 0.5, 0.0), {}, "density"),
    (hydraulics.orifice_pressure_drop, (1e-4, 1e-6, 1.2, 870.0), {}, "discharge_coefficient"),
    (hydraulics.orifice_pressure_drop, (1e-4, 0.0, 0.6, 870.0), {}, "area"),
    (hydraulics.darcy_friction_factor, (-10.0,), {}, "reynolds"),
    (
        hydraulics.darcy_friction_factor,
        (100.0,),
        {"relative_roughness": -1e-3},
        "relative_roughness",
    ),
    (hydraulics.darcy_friction_factor, (100.0,), {"transition": (4000.0, 2000.0)}, "transition"),
    (hydraulics.darcy_friction_factor, (100.0,), {"turbulent": "moody"}, "turbulent"),
    (
        hydraulics.darcy_weisbach_pressure_drop,
        (1.0, 0.0, 0.02, 3000.0, 0.1),
        {},
        "hydraulic_diameter",
    ),
    (hydraulics.darcy_weisbach_pressure_drop, (1.0, 1e-3, 0.02, 3000.0, 0.0), {}, "viscosity"),
    (hydraulics.reynolds_number, (1.0, 1e-3, -1.0, 0.1), {}, "density"),
]


@pytest.mark.parametrize(("fn", "args", "kwargs", "name"), _BAD)
def test_bad_inputs_raise(fn, args, kwargs, name):
    with pytest.raises(ValueError, match=name):
        fn(*args, **kwargs)


def test_losses_under_jit_and_vmap():
    def laws(v):
        return jnp.stack(
            [
                hydraulics.orifice_pressure_drop(1e-3 * v, 2e-6, 0.6, 870.0),
                hydraulics.darcy_weisbach_pressure_drop(100 * v, 2e-3, 0.02, 3000.0, 0.01),
            ]
        )

    v = jnp.array([-0.5, 0.0, 0.016, 0.3])
    batched = jax.jit(jax.vmap(laws))(v)
    for i in range(4):
        np.testing.assert_allclose(np.asarray(batched[i]), np.asarray(laws(v[i])), rtol=1e-13)
