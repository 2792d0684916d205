"""Bingham gap flow (`jaxmr.flow`) against independent oracles."""

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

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


def _numpy_cubic_phi(r):
    """The root in (0, 1) of φ³ − (3 + 2r)φ + 2 by numpy.roots, refined by two Newton
    steps in ε = 1 − φ (ε²(3 − ε) = 2r(1 − ε), no cancellation near the double root)."""
    roots = np.roots([1.0, 0.0, -(3 + 2 * r), 2.0])
    phi = roots[(abs(roots.imag) < 1e-6) & (roots.real > 0) & (roots.real <= 1 + 1e-6)].real
    eps = 1.0 - min(float(phi.min()), 1.0)
    for _ in range(3):
        f = eps * eps * (3 - eps) - 2 * r * (1 - eps)
        eps -= f / (6 * eps - 3 * eps * eps + 2 * r)
    return 1.0 - eps


def test_plate_default_is_exact_at_creep_flow():
    # The default used to regularise the sign with q_s = 1e-3 Q*: 21 % low at P0/T = 1e-3.
    k, t, q_star = slot_scales(**SLOT)
    for r in [1e-6, 1e-3, 1e-2, 1.0, 1e3, 1e6]:
        want = t / _numpy_cubic_phi(r)
        got = float(flow.plate_pressure_drop(r * q_star, **SLOT))
        assert got == pytest.approx(want, rel=1e-10, abs=0), r
        assert float(flow.plate_pressure_drop(-r * q_star, **SLOT)) == -got
    # over random slots and P0/T from 1e-6 to 1e6, against the bracketing oracle
    g = _random_slots(N)
    k, t, q_star = slot_scales(**g)
    r = _log_uniform(1e-6, 1e6, N)
    phi = np.array([phi_oracle(ri) for ri in r])
    got = np.asarray(flow.plate_pressure_drop(r * q_star, **g))
    np.testing.assert_allclose(got, t / phi, rtol=1e-10, atol=0)
    np.testing.assert_allclose(np.asarray(flow.plate_plug_fraction(r * q_star, **g)), phi,
                               rtol=1e-10)  # fmt: skip


def test_plate_relative_smoothing_is_exact_outside_band():
    # q_s = 1e-3 Q* (the dampers' kind of scale): outside |q| ≥ 12 q_s (P0/T ≥ 0.012)
    # exact to 1e-10.
    g = _random_slots(N)
    k, t, q_star = slot_scales(**g)
    qs = flow.relative_smoothing(g["gap"], g["width"], g["viscosity"], g["yield_stress"])
    np.testing.assert_allclose(qs, 1e-3 * q_star, rtol=1e-13)
    r = _log_uniform(0.012, 1e6, N)
    q = r * q_star
    phi = np.array([phi_oracle(ri) for ri in r])
    np.testing.assert_allclose(
        np.asarray(flow.plate_pressure_drop(q, **g, smoothing=qs)), t / phi, rtol=1e-10, atol=0
    )
    # Inside the band it is within 1 % of the exact value for P0/T ≥ 0.003.
    r = np.array([0.003, 0.005, 0.01])
    q = r * q_star[0]
    g0 = {key: val[0] for key, val in g.items()}
    phi = np.array([phi_oracle(ri) for ri in r])
    got = np.asarray(flow.plate_pressure_drop(q, **g0, smoothing=qs[0]))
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


@pytest.mark.parametrize("relative", [None, 1e-3])
def test_plate_is_odd_including_band(relative):
    k, t, q_star = slot_scales(**SLOT)
    qs = None if relative is None else relative * q_star
    q = q_star * np.concatenate([np.linspace(0, 3e-2, 41), np.logspace(-1, 4, 30)])
    dp = np.asarray(flow.plate_pressure_drop(q, **SLOT, smoothing=qs))
    np.testing.assert_array_equal(np.asarray(flow.plate_pressure_drop(-q, **SLOT, smoothing=qs)),
                                  -dp)  # fmt: skip
    assert dp[0] == 0.0
    assert np.all(np.diff(dp) > 0)  # monotone through the band
    if qs is None:  # the exact law jumps to T at 0⁺
        assert dp[1] == pytest.approx(t / _numpy_cubic_phi(q[1] / q_star), rel=1e-10)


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
    # at q = 0, the band's pre-yield slope (with a smoothing scale: the exact law jumps)
    x0 = np.concatenate([[0.0], x[1:], [1e-3 * q_star]])
    assert_grad_fd(_as_vector_fn(fn), x0, zero_scale=1e-3 * q_star)


@pytest.mark.parametrize("fn", [flow.plate_pressure_drop, flow.gavin_pressure_drop])
def test_plate_finite_at_zero_flow_and_zero_yield(fn):
    k, t, q_star = slot_scales(**SLOT)
    qs = flow.DEFAULT_RELATIVE_SMOOTHING * q_star
    grad = jax.grad(fn, argnums=tuple(range(6)))
    banded = jax.grad(functools.partial(fn, smoothing=qs), argnums=tuple(range(6)))
    for q, tau in [(0.0, SLOT["yield_stress"]), (1e-4, 0.0), (0.0, 0.0), (-1e-4, 0.0)]:
        args = (q, *(SLOT[a] for a in _PLATE_ARGS[1:5]), tau)
        assert np.isfinite(float(fn(*args)))
        for gr in (grad, banded):
            g = np.array(gr(*args))
            assert np.all(np.isfinite(g)), g
            assert g[0] > 0
    # Analytic slopes: at q = 0, exact: k (the double where); with q_s: k + T c(0)/q_s
    # with c = 2 (plate) or 2.07 (Gavin); at τ_y = 0, ∂Δp/∂τ_y = c L/h sgn q with c = 3
    # (plate) or 3.07 (Gavin).
    c0, cinf = (2.0, 3.0) if fn is flow.plate_pressure_drop else (2.07, 3.07)
    assert float(grad(0.0, *(SLOT[a] for a in _PLATE_ARGS[1:]))[0]) == pytest.approx(k, rel=1e-12)
    assert float(fn(0.0, *(SLOT[a] for a in _PLATE_ARGS[1:]))) == 0.0
    g = banded(0.0, *(SLOT[a] for a in _PLATE_ARGS[1:]))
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


# ---------------------------------------------------------------------------------------
# property tests (hypothesis): random valid slots and flows

_exponent = st.floats(-1.0, 1.0, allow_nan=False)
_slot = st.builds(
    lambda a, b, c, d, e: dict(gap=5e-4 * 10**a, width=0.03 * 10**b, length=0.01 * 10**c,
                               viscosity=0.3 * 10**d, yield_stress=2e4 * 10**e),
    _exponent, _exponent, _exponent, _exponent, _exponent,
)  # fmt: skip
_plate = jax.jit(flow.plate_pressure_drop)
_coefficient = jax.jit(flow.plate_yield_coefficient)
_plate_grad = jax.jit(jax.vmap(jax.grad(flow.plate_pressure_drop, argnums=(0, 5)),
                               (0, None, None, None, None, 0)))  # fmt: skip


@settings(max_examples=60, deadline=None)
@given(_slot, st.lists(st.floats(0.05, 0.75), min_size=16, max_size=16))
def test_property_plate_is_odd_and_monotone_in_flow(slot, log_steps):
    k, t, q_star = slot_scales(**slot)
    r = 10.0 ** (-6.0 + np.cumsum(log_steps))  # P0/T from 1e-6 to 1e6, increasing
    q = np.concatenate([-r[::-1], [0.0], r]) * q_star
    dp = np.asarray(_plate(q, *slot.values()))
    assert np.all(np.isfinite(dp))
    assert np.all(np.diff(dp) > 0)  # strictly monotone, across the jump at q = 0
    np.testing.assert_allclose(dp[::-1], -dp, rtol=1e-15, atol=0)  # odd (to an ulp under jit)
    assert dp[16] == 0.0 and dp[17] > t  # Δp → T⁺ as q → 0⁺


@settings(max_examples=60, deadline=None)
@given(_slot, st.floats(-16.0, -8.0), st.floats(3.0, 6.0))
def test_property_yield_coefficient_limits(slot, log_small, log_large):
    k, t, q_star = slot_scales(**slot)
    small, large = 10.0**log_small, 10.0**log_large
    c_small = float(_coefficient(small * q_star, *slot.values()))
    c_large = float(_coefficient(large * q_star, *slot.values()))
    assert 2.0 < c_small < c_large < 3.0
    assert c_small == pytest.approx(2.0 + 2.0 * np.sqrt(2.0 * small / 3.0), rel=1e-7)  # c → 2
    assert 3.0 - c_large == pytest.approx((2.0 / (3.0 + 2.0 * large)) ** 2, rel=1e-2)  # c → 3


@settings(max_examples=40, deadline=None)
@given(_slot, st.floats(-6.0, 6.0))
def test_property_plate_gradients_are_finite_at_zero_flow_and_zero_yield(slot, log_ratio):
    k, t, q_star = slot_scales(**slot)
    q = jnp.array([0.0, 10.0**log_ratio * q_star, 0.0, -(10.0**log_ratio) * q_star])
    tau = jnp.array([slot["yield_stress"], slot["yield_stress"], 0.0, 0.0])
    args = [slot[a] for a in ("gap", "width", "length", "viscosity")]
    dq, dtau = (np.asarray(g) for g in _plate_grad(q, *args, tau))
    assert np.all(np.isfinite(dq)) and np.all(np.isfinite(dtau))
    assert np.all(dq > 0)
