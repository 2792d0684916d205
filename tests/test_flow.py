"""Bingham gap flow (`jaxmr.flow`) against independent oracles."""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import flow

from .flow_oracles import N, assert_grad_fd, phi_oracle, slot_scales

RNG = np.random.default_rng(20240611)

# Seed 003 (§3) annular valve, used as a typical slot throughout.
SLOT = dict(gap=5e-4, width=0.094, length=0.012, viscosity=0.4, yield_stress=5e4)


def _log_uniform(lo, hi, n):
    return np.exp(RNG.uniform(np.log(lo), np.log(hi), n))


def _random_slots(n):
    return dict(
        gap=_log_uniform(5e-5, 5e-3, n),
        width=_log_uniform(1e-3, 1.0, n),
        length=_log_uniform(1e-3, 0.2, n),
        viscosity=_log_uniform(1e-3, 10.0, n),
        yield_stress=_log_uniform(10.0, 2e5, n),
    )


# ---------------------------------------------------------------------------------------
# exact plate flow


def test_plate_matches_cubic_oracle_over_many_decades():
    g = _random_slots(N)
    k, t, q_star = slot_scales(**g)
    r = _log_uniform(1e-9, 1e9, N)  # P0/T
    q = r * q_star
    # A smoothing scale far below q, so the whole range is outside the band.
    dp = np.asarray(flow.plate_pressure_drop(q, **g, smoothing=q / 20))
    phi = np.array([phi_oracle(ri) for ri in r])
    want = t / phi
    np.testing.assert_allclose(dp, want, rtol=1e-10, atol=0)
    c = np.asarray(flow.plate_yield_coefficient(q, **g, smoothing=q / 20))
    np.testing.assert_allclose(c, 3 - phi * phi, rtol=1e-14)
    low = r < 100  # the definition c = 2(1/φ − r) cancels at large r
    np.testing.assert_allclose(c[low], 2 * (1 / phi[low] - r[low]), rtol=1e-10)
    np.testing.assert_allclose(
        np.asarray(flow.plate_plug_fraction(q, **g, smoothing=q / 20)), phi, rtol=1e-12
    )
    # Negative flows: odd.
    dpm = np.asarray(flow.plate_pressure_drop(-q, **g, smoothing=q / 20))
    np.testing.assert_allclose(dpm, -want, rtol=1e-10)


def test_plate_default_smoothing_is_exact_outside_band():
    # Default q_s = 1e-3 Q*: outside |q| ≥ 12 q_s (P0/T ≥ 0.012) exact to 1e-10.
    g = _random_slots(N)
    k, t, q_star = slot_scales(**g)
    r = _log_uniform(0.012, 1e6, N)
    q = r * q_star
    phi = np.array([phi_oracle(ri) for ri in r])
    np.testing.assert_allclose(
        np.asarray(flow.plate_pressure_drop(q, **g)), t / phi, rtol=1e-10, atol=0
    )
    # Inside the band it is within 1 % of the exact value for P0/T ≥ 0.003.
    r = np.array([0.003, 0.005, 0.01])
    q = r * q_star[0]
    g0 = {key: val[0] for key, val in g.items()}
    phi = np.array([phi_oracle(ri) for ri in r])
    got = np.asarray(flow.plate_pressure_drop(q, **g0))
    np.testing.assert_allclose(got, t[0] / phi, rtol=1e-2)


def test_plate_closed_form_spot_values():
    # r = 1: φ³ − 5φ + 2 = (φ − 2)(φ² + 2φ − 1), so φ = √2 − 1 exactly.
    k, t, q_star = slot_scales(**SLOT)
    phi = float(flow.plate_plug_fraction(q_star, **SLOT))
    assert phi == pytest.approx(np.sqrt(2) - 1, rel=1e-15, abs=0)
    # numpy.roots as a second oracle at a few ratios.
    for r in [1e-6, 0.1, 7.0, 1e5]:
        roots = np.roots([1.0, 0.0, -(3 + 2 * r), 2.0])
        root = roots[(abs(roots.imag) < 1e-12) & (roots.real > 0) & (roots.real < 1)].real
        got = float(flow.plate_plug_fraction(r * q_star, **SLOT, smoothing=r * q_star / 20))
        assert got == pytest.approx(float(root[0]), rel=1e-9)


def test_plate_limits():
    k, t, q_star = slot_scales(**SLOT)
    tl = SLOT["yield_stress"] * SLOT["length"] / SLOT["gap"]
    # Q → 0⁺: c → 2 (Δp → T) as 2 + 2√(2r/3).
    for r in [1e-8, 1e-12, 1e-16]:
        q = r * q_star
        c = float(flow.plate_yield_coefficient(q, **SLOT, smoothing=q / 20))
        assert c == pytest.approx(2 + 2 * np.sqrt(2 * r / 3), rel=1e-7)
    q = 1e-16 * q_star
    assert float(flow.plate_pressure_drop(q, **SLOT, smoothing=q / 20)) == pytest.approx(t, 1e-7)
    # Large Q: c → 3 as 3 − (2/(3+2r))², Δp → P0 + 1.5 T.
    for r in [1e3, 1e6, 1e12]:
        c = float(flow.plate_yield_coefficient(r * q_star, **SLOT))
        assert 3 - c == pytest.approx((2 / (3 + 2 * r)) ** 2, rel=1e-2)
        dp = float(flow.plate_pressure_drop(r * q_star, **SLOT))
        phi = 2 / (3 + 2 * r)  # to O(φ³)
        assert dp == pytest.approx(k * r * q_star + 1.5 * t - 0.5 * phi * phi * t, rel=1e-13)
    assert float(flow.plate_yield_coefficient(1e12 * q_star, **SLOT)) * tl == pytest.approx(1.5 * t)


def test_plate_is_odd_including_band():
    k, t, q_star = slot_scales(**SLOT)
    q = q_star * np.concatenate([np.linspace(0, 3e-2, 41), np.logspace(-1, 4, 30)])
    dp = np.asarray(flow.plate_pressure_drop(q, **SLOT))
    np.testing.assert_array_equal(np.asarray(flow.plate_pressure_drop(-q, **SLOT)), -dp)
    assert dp[0] == 0.0
    assert np.all(np.diff(dp) > 0)  # monotone through the band


def test_plate_newtonian_limit_is_exact():
    g = dict(SLOT, yield_stress=0.0)
    k, _, _ = slot_scales(**g)
    q = np.array([-1e-3, -1e-9, 0.0, 1e-12, 2e-4, 1.0])
    np.testing.assert_allclose(np.asarray(flow.plate_pressure_drop(q, **g)), k * q, rtol=1e-15)
    np.testing.assert_allclose(np.asarray(flow.gavin_pressure_drop(q, **g)), k * q, rtol=1e-15)
    with_scale = flow.plate_pressure_drop(q, **g, smoothing=1e-6)
    np.testing.assert_allclose(np.asarray(with_scale), k * q, rtol=1e-15)


_PLATE_ARGS = ("q", "gap", "width", "length", "viscosity", "yield_stress")


@functools.cache
def _as_vector_fn(fn):
    """f(x) with x = (q, gap, width, length, viscosity, yield_stress[, smoothing])."""

    def f(x):
        extra = {"smoothing": x[6]} if x.shape[0] == 7 else {}
        return fn(*(x[i] for i in range(6)), **extra)

    return f


@pytest.mark.parametrize("fn", [flow.plate_pressure_drop, flow.gavin_pressure_drop])
@pytest.mark.parametrize("ratio", [3e-3, 0.05, 1.0, 40.0, 1e4])
def test_plate_and_gavin_gradients_match_fd(fn, ratio):
    k, t, q_star = slot_scales(**SLOT)
    x = np.array([ratio * q_star] + [SLOT[a] for a in _PLATE_ARGS[1:]])
    assert_grad_fd(_as_vector_fn(fn), x)
    # and with an explicit smoothing scale (also a float argument), inside the band
    assert_grad_fd(_as_vector_fn(fn), np.append(x, ratio * q_star / 2))
    # at q = 0, the band's pre-yield slope
    assert_grad_fd(_as_vector_fn(fn), np.append(0.0, x[1:]), zero_scale=1e-3 * q_star)


@pytest.mark.parametrize("fn", [flow.plate_pressure_drop, flow.gavin_pressure_drop])
def test_plate_finite_at_zero_flow_and_zero_yield(fn):
    grad = jax.grad(fn, argnums=tuple(range(6)))
    k, t, q_star = slot_scales(**SLOT)
    for q, tau in [(0.0, SLOT["yield_stress"]), (1e-4, 0.0), (0.0, 0.0), (-1e-4, 0.0)]:
        args = (q, *(SLOT[a] for a in _PLATE_ARGS[1:5]), tau)
        assert np.isfinite(float(fn(*args)))
        g = np.array(grad(*args))
        assert np.all(np.isfinite(g)), g
        assert g[0] > 0
    # Analytic slopes: at q = 0, k + T c(0)/q_s with c = 2 (plate) or 2.07 (Gavin);
    # at τ_y = 0, ∂Δp/∂τ_y = c L/h sgn q with c = 3 (plate) or 3.07 (Gavin).
    c0, cinf = (2.0, 3.0) if fn is flow.plate_pressure_drop else (2.07, 3.07)
    qs = flow.DEFAULT_RELATIVE_SMOOTHING * q_star
    g = grad(0.0, *(SLOT[a] for a in _PLATE_ARGS[1:]))
    assert float(g[0]) == pytest.approx(k + c0 * 0.5 * t / qs, rel=1e-12)
    for q in [1e-4, -1e-4]:
        g = grad(q, *(SLOT[a] for a in _PLATE_ARGS[1:5]), 0.0)
        assert float(g[5]) == pytest.approx(np.sign(q) * cinf * SLOT["length"] / SLOT["gap"])


def test_plate_jit_vmap_and_dtype():
    k, t, q_star = slot_scales(**SLOT)
    args = [SLOT[a] for a in _PLATE_ARGS[1:]]
    jitted = jax.jit(flow.plate_pressure_drop)
    for q in [0.0, 0.5 * q_star, -2 * q_star]:
        assert float(jitted(q, *args)) == pytest.approx(float(flow.plate_pressure_drop(q, *args)))
    # vmap over a geometry argument, and gradients under vmap with q = 0 and τ_y = 0 lanes
    gaps = jnp.array([2e-4, 5e-4, 1e-3])
    vm = jax.jit(jax.vmap(lambda h: flow.plate_pressure_drop(q_star, h, *args[1:])))(gaps)
    one = [float(flow.plate_pressure_drop(q_star, float(h), *args[1:])) for h in gaps]
    np.testing.assert_allclose(np.asarray(vm), one, rtol=1e-14)
    grad = jax.grad(flow.plate_pressure_drop, argnums=(0, 5))
    batched = jax.jit(jax.vmap(grad, (0, None, None, None, None, 0)))
    qv, tv = jnp.array([0.0, 1e-4, 0.0]), jnp.array([5e4, 0.0, 0.0])
    gq, gt = batched(qv, *args[:4], tv)
    for i in range(3):
        want = grad(float(qv[i]), *args[:4], float(tv[i]))
        assert float(gq[i]) == pytest.approx(float(want[0]), rel=1e-12)
        assert float(gt[i]) == pytest.approx(float(want[1]), rel=1e-12)
    # follows the input dtype
    f32 = [jnp.float32(v) for v in (1e-4, *args)]
    assert jitted(*f32).dtype == jnp.float32


def test_annulus_is_plate_with_mean_circumference():
    q, h, radius = 2e-4, 8e-4, 0.02
    want = flow.plate_pressure_drop(q, h, 2 * np.pi * radius, 0.03, 0.5, 3e4)
    got = flow.annulus_pressure_drop(q, h, radius, 0.03, 0.5, 3e4)
    assert float(got) == pytest.approx(float(want), rel=1e-14)
    with pytest.raises(ValueError, match="gap"):
        flow.annulus_pressure_drop(q, 0.03, radius, 0.03, 0.5, 3e4)
    assert_grad_fd(
        lambda x: flow.annulus_pressure_drop(*x), np.array([q, h, radius, 0.03, 0.5, 3e4])
    )


# ---------------------------------------------------------------------------------------
# Gavin approximation


def test_gavin_error_against_exact_solution():
    k, t, q_star = slot_scales(**SLOT)
    r = np.logspace(-10, 10, N)
    q = r * q_star
    exact = np.asarray(flow.plate_pressure_drop(q, **SLOT, smoothing=q / 20))
    gavin = np.asarray(flow.gavin_pressure_drop(q, **SLOT, smoothing=q / 20))
    err = gavin / exact - 1
    # Stated in the docstring: at most 3.5 % high (Q → 0⁺) and 2.2 % low (P0/T ≈ 0.026).
    assert err.max() == pytest.approx(0.035, abs=2e-4)
    assert r[np.argmax(err)] < 1e-8
    assert err.min() == pytest.approx(-0.0221, abs=2e-4)
    assert 0.015 < r[np.argmin(err)] < 0.04
    assert np.abs(err).max() <= 0.0351
    # The correction is dimensionless (w h², not seed 004's printed w g³): c − 2.07 = 5r/(1+5r)
    # whatever the geometry.
    g = _random_slots(N)
    k, t, q_star = slot_scales(**g)
    rr = _log_uniform(1e-3, 1e3, N)
    dp = np.asarray(flow.gavin_pressure_drop(rr * q_star, **g, smoothing=rr * q_star / 20))
    c = (dp - k * rr * q_star) / (g["yield_stress"] * g["length"] / g["gap"])
    np.testing.assert_allclose(c, 2.07 + 5 * rr / (1 + 5 * rr), rtol=1e-12)


# ---------------------------------------------------------------------------------------
# validation


_P = (1e-4, 5e-4, 0.094, 0.012, 0.4, 5e4)
_BAD = [
    (flow.plate_pressure_drop, (1e-4, -5e-4, 0.094, 0.012, 0.4, 5e4), {}, "gap"),
    (flow.plate_pressure_drop, (1e-4, 5e-4, 0.0, 0.012, 0.4, 5e4), {}, "width"),
    (flow.plate_pressure_drop, (1e-4, 5e-4, 0.094, -1.0, 0.4, 5e4), {}, "length"),
    (flow.plate_pressure_drop, (1e-4, 5e-4, 0.094, 0.012, 0.0, 5e4), {}, "viscosity"),
    (flow.plate_pressure_drop, (1e-4, 5e-4, 0.094, 0.012, 0.4, -1.0), {}, "yield_stress"),
    (flow.plate_pressure_drop, _P, {"smoothing": 0.0}, "smoothing"),
    (flow.plate_yield_coefficient, (1e-4, 5e-4, 0.094, 0.012, 0.4, -1.0), {}, "yield_stress"),
    (flow.plate_plug_fraction, (1e-4, 0.0, 0.094, 0.012, 0.4, 1.0), {}, "gap"),
    (flow.gavin_pressure_drop, (1e-4, 5e-4, 0.094, 0.012, -0.4, 5e4), {}, "viscosity"),
    (flow.annulus_pressure_drop, (1e-4, 5e-4, -0.02, 0.012, 0.4, 5e4), {}, "mean_radius"),
    (flow.annulus_pressure_drop, (1e-4, 0.03, 0.02, 0.012, 0.4, 5e4), {}, "gap"),
    (flow.couette_shear_force, (0.1, 1e-3, 0.0, 0.8, 2e4), {}, "area"),
    (flow.couette_shear_force, (0.1, 1e-3, 1e-3, 0.8, -2e4), {}, "yield_stress"),
    (flow.couette_shear_force, (0.1, 1e-3, 1e-3, 0.8, 2e4), {"smoothing": -1.0}, "smoothing"),
    (flow.mixed_mode_force, (0.1, 6e-4, 0.05, 0.06, 0.02, 0.8, 3e4), {}, "rod_diameter"),
    (flow.mixed_mode_force, (0.1, 6e-4, 0.05, -0.01, 0.02, 0.8, 3e4), {}, "rod_diameter"),
    (flow.mixed_mode_force, (0.1, 0.03, 0.05, 0.01, 0.02, 0.8, 3e4), {}, "gap"),
    (flow.mixed_mode_force, (0.1, 6e-4, -0.05, 0.01, 0.02, 0.8, 3e4), {}, "piston_diameter"),
    (flow.mixed_mode_force, (0.1, 6e-4, 0.05, 0.01, 0.0, 0.8, 3e4), {}, "length"),
    (flow.radial_disk_pressure_drop, (1e-4, 1e-3, 0.03, 0.005, 0.7, 3e4), {}, "inner_radius"),
    (flow.radial_disk_pressure_drop, (1e-4, 0.03, 0.005, 0.03, 0.7, 3e4), {}, "gap"),
    (flow.radial_disk_pressure_drop, (1e-4, 1e-3, 0.005, 0.03, 0.7, -1.0), {}, "yield_stress"),
    (
        flow.radial_disk_pressure_drop,
        (1e-4, 1e-3, 0.005, 0.03, 0.7, 3e4),
        {"yield_coefficient": 0.0},
        "yield_coefficient",
    ),
    (flow.valve_yield_force, (0.24e-3, 5e-4, 0.012, 5e4), {"coefficient": -2.0}, "coefficient"),
    (flow.valve_yield_force, (0.24e-3, 5e-4, 0.0, 5e4), {"coefficient": 2.0}, "active_length"),
    (flow.valve_viscous_force, (1.0, 0.24e-3, 5e-4, 0.094, 0.036, -0.4), {}, "viscosity"),
    (flow.valve_viscous_force, (1.0, -0.24e-3, 5e-4, 0.094, 0.036, 0.4), {}, "piston_area"),
]


@pytest.mark.parametrize(("fn", "args", "kwargs", "name"), _BAD)
def test_bad_inputs_raise(fn, args, kwargs, name):
    with pytest.raises(ValueError, match=name):
        fn(*args, **kwargs)


def test_tracers_pass_validation():
    # Inside jit the values are unknown: no error is raised (and none is needed here).
    out = jax.jit(flow.mixed_mode_force)(0.1, 6e-4, 0.05, 0.01, 0.02, 0.8, 3e4)
    assert np.isfinite(float(out))
    ok = jax.jit(flow.plate_pressure_drop)(*_P)
    assert float(ok) == pytest.approx(float(flow.plate_pressure_drop(*_P)), rel=1e-14)
