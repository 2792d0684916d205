"""Shared numerics and declarative fields: property tests against exact polynomials and
the declared ranges."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jaxmr._fields import AbstractModel, FloatLike, as_float_array, nonnegative, positive, quantity
from jaxmr._numerics import (
    CATMULL_ROM_MONOMIALS,
    HERMITE_MONOMIALS,
    catmull_rom,
    cubic_hermite,
    cubic_monomial,
    grid_location,
    sampled_hermite,
    smooth_ramp,
    tricubic_monomial,
)

finite = st.floats(-10.0, 10.0, allow_nan=False)


def _cubic(c, t):
    return c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3, c[1] + 2 * c[2] * t + 3 * c[3] * t**2


@settings(max_examples=40, deadline=None)
@given(st.lists(finite, min_size=4, max_size=4), st.floats(0.0, 1.0))
def test_cubic_hermite_reproduces_any_cubic(c, s):
    p0, m0 = _cubic(c, 0.0)
    p1, m1 = _cubic(c, 1.0)
    value, slope = cubic_hermite(p0, m0, p1, m1, s)
    exact, dexact = _cubic(c, s)
    assert float(value) == pytest.approx(exact, abs=1e-9)
    assert float(slope) == pytest.approx(dexact, abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(
    st.lists(finite, min_size=4, max_size=4),
    st.lists(st.floats(0.05, 1.0), min_size=3, max_size=8),
    st.floats(0.0, 1.0),
)
def test_sampled_hermite_is_exact_for_cubics_on_any_grid(c, steps, where):
    ts = np.concatenate([[0.0], np.cumsum(steps)])
    values, rates = _cubic(c, ts)
    time = where * ts[-1]
    value, rate = sampled_hermite(jnp.asarray(ts), jnp.asarray(values), jnp.asarray(rates), time)
    exact, dexact = _cubic(c, time)
    assert float(value) == pytest.approx(exact, abs=1e-8)
    assert float(rate) == pytest.approx(dexact, abs=1e-8)


def test_uniform_and_searched_grid_locations_agree_and_clamp():
    ts = jnp.linspace(0.0, 2.0, 11)
    for time in (-1.0, 0.0, 0.37, 1.0, 1.99, 2.0, 5.0):
        k1, s1 = grid_location(ts, time, 0.2)
        k2, s2 = grid_location(ts, time)
        assert 0 <= int(k1) <= 9 and 0.0 <= float(s1) <= 1.0
        assert float(ts[k1] + s1 * 0.2) == pytest.approx(float(ts[k2] + s2 * 0.2), abs=1e-12)
    # at a sample exactly, the time derivative is the full one (no clip tie halving)
    d = jax.grad(lambda t: sampled_hermite(ts, ts**2, 2 * ts, t, 0.2)[0])(0.4)
    assert float(d) == pytest.approx(0.8, rel=1e-12)


def test_catmull_rom_interpolates_samples_and_quadratics():
    x = jnp.arange(6.0)
    values = 3.0 * x**2 - x + 2.0
    for u in (0.0, 1.0, 4.0, 5.0):
        assert float(catmull_rom(values, u)) == pytest.approx(float(values[int(u)]))
    # central-difference slopes are exact for quadratics: interior segments are exact
    u = 2.3
    assert float(catmull_rom(values, u)) == pytest.approx(3 * u * u - u + 2.0, rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(st.lists(finite, min_size=4, max_size=4), st.floats(0.0, 1.0))
def test_monomial_forms_are_the_hermite_and_catmull_rom_segments(data, s):
    # the monomial coefficients of a segment evaluated by Horner give cubic_hermite's value
    # and slope, and catmull_rom's value between the middle two of four samples
    data = np.asarray(data)
    value, slope = cubic_monomial(jnp.asarray(data @ HERMITE_MONOMIALS), s)
    hermite = cubic_hermite(*data, s)
    assert float(value) == pytest.approx(float(hermite[0]), abs=1e-9)
    assert float(slope) == pytest.approx(float(hermite[1]), abs=1e-9)
    # samples 0 … 5, the segment between samples 2 and 3
    samples = jnp.asarray(np.concatenate([[0.5], data, [-1.5]]))
    value = cubic_monomial(jnp.asarray(data @ CATMULL_ROM_MONOMIALS), s)[0]
    assert float(value) == pytest.approx(float(catmull_rom(samples, 2.0 + s)), abs=1e-9)


def test_tricubic_monomial_value_slope_and_both_derivative_modes():
    # against the polynomial written out term by term, and its automatic derivatives
    # (the function's own JVP is a different evaluation of the same polynomial)
    c = jnp.asarray(np.random.default_rng(3).normal(size=(4, 4, 4)))
    k = jnp.arange(4.0)

    def written_out(c, sx, sw, su):
        terms = c * sx ** k[:, None, None] * sw ** k[None, :, None] * su ** k[None, None, :]
        return jnp.sum(terms), jax.grad(lambda w: jnp.sum(
            c * sx ** k[:, None, None] * w ** k[None, :, None] * su ** k[None, None, :]))(sw)

    point = (c, 0.31, 0.77, 0.58)
    for got, want in zip(tricubic_monomial(*point), written_out(*point), strict=True):
        assert float(got) == pytest.approx(float(want), rel=1e-12)
    tangents = (jnp.asarray(np.random.default_rng(4).normal(size=(4, 4, 4))), 0.3, -1.1, 0.7)
    tangents = tuple(jnp.asarray(t, float) for t in tangents)
    point = tuple(jnp.asarray(p, float) for p in point)
    for got, want in zip(jax.jvp(tricubic_monomial, point, tangents)[1],
                         jax.jvp(written_out, point, tangents)[1], strict=True):
        assert float(got) == pytest.approx(float(want), rel=1e-10)
    mixed = lambda f: lambda *a: f(*a)[0] + 0.3 * f(*a)[1]
    grads = jax.grad(mixed(tricubic_monomial), argnums=(0, 1, 2, 3))(*point)
    expected = jax.grad(mixed(written_out), argnums=(0, 1, 2, 3))(*point)
    for got, want in zip(grads, expected, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)


class _Model(AbstractModel):
    mass: FloatLike = positive(1.0, "kg")
    damping: FloatLike = nonnegative(0.0, "N·s/m")
    angle: FloatLike = quantity(0.0, "rad", low=-math.pi / 2, high=math.pi / 2)


@settings(max_examples=30, deadline=None)
@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_declared_ranges_accept_inside_and_reject_outside(value):
    if value > 0:
        assert float(_Model(mass=value).mass) == value
    else:
        with pytest.raises(ValueError, match=r"mass must lie in \(0, inf\) kg; got"):
            _Model(mass=value)
    if abs(value) <= math.pi / 2:
        _Model(angle=value)
    else:
        with pytest.raises(ValueError, match="angle must lie in"):
            _Model(angle=value)


def test_fields_are_arrays_that_grad_and_jit_trace():
    m = _Model(mass=2)
    assert isinstance(m.mass, np.ndarray) and m.mass.dtype == np.float64
    assert as_float_array(jnp.arange(3)).dtype == jnp.zeros(()).dtype
    with pytest.raises(ValueError, match="damping"):
        _Model(damping=float("nan"))

    traces = []

    @eqx.filter_jit
    def energy(model):
        traces.append(None)
        return 0.5 * model.mass * (1.0 + model.damping) ** 2

    energy(_Model(mass=2.0))
    energy(_Model(mass=3.0))  # a new value is new data, not a new program
    assert len(traces) == 1
    g = eqx.filter_grad(energy)(_Model(mass=2.0, damping=1.0))
    assert float(g.mass) == pytest.approx(2.0) and float(g.damping) == pytest.approx(4.0)
    # tracers pass through the checks (validated outside the trace instead)
    assert float(jax.jit(lambda a: _Model(mass=a).mass)(-1.0)) == -1.0


@pytest.mark.parametrize("bad", ["300", b"3", 1 + 2j, [1.0, "a"], object()])
def test_a_field_refuses_what_is_not_a_real_number(bad):
    with pytest.raises(ValueError, match=r"^mass \[kg\] must be a real number"):
        _Model(mass=bad)


def test_models_refuse_strings_in_the_users_terms():
    import jaxmr as mr

    with pytest.raises(ValueError, match="sprung_mass"):
        mr.QuarterCar(sprung_mass="300")
    with pytest.raises(ValueError, match="gain"):
        mr.control.Skyhook(gain="20")


@settings(max_examples=60, deadline=None)
@given(st.floats(-5.0, 5.0), st.floats(1e-3, 2.0))
def test_smooth_ramp_is_exact_outside_its_band_and_c1_inside(x, s):
    """max(x, 0) beyond ±s, the quadratic (x + s)²/(4s) inside; between max(x, 0) and
    max(x, 0) + s/4; its autodiff gradient is the derivative, continuous (C¹) at ±s."""
    r = float(smooth_ramp(jnp.float64(x), s))
    if abs(x) >= s:
        assert r == max(x, 0.0)
    else:
        assert r == pytest.approx((x + s) ** 2 / (4 * s), rel=1e-12)
    assert max(x, 0.0) - 1e-12 <= r <= max(x, 0.0) + s / 4 + 1e-12
    slope = float(jax.grad(smooth_ramp)(jnp.float64(x), s))
    expected = 1.0 if x >= s else 0.0 if x <= -s else (x + s) / (2 * s)
    assert slope == pytest.approx(expected, abs=1e-12)
    for edge in (-s, s):  # C¹: value and slope continuous across the band's ends
        for side in (edge * (1 - 1e-9), edge * (1 + 1e-9)):
            assert float(smooth_ramp(jnp.float64(side), s)) == pytest.approx(
                max(edge, 0.0), abs=1e-8 * s + 1e-12)
            assert float(jax.grad(smooth_ramp)(jnp.float64(side), s)) == pytest.approx(
                1.0 if edge > 0 else 0.0, abs=1e-6)
