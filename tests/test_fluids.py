"""MR fluid laws: the seeds' polynomials, smooth saturation, monotonicity, gradients."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import fluids
from jaxmr.fluids import MRFluid, PolynomialYield, SaturatingYield, suspension_bh
from jaxmr.magnetics.materials import MU0

from .helpers import assert_grad_matches_fd

ALL = list(fluids.CATALOGUE.values())


def _raw_poly(coeffs_kpa, b):
    return 1e3 * np.polynomial.polynomial.polyval(b, coeffs_kpa)


@pytest.mark.parametrize(
    "fluid, coeffs",
    [
        (fluids.SEED002_LAB, (0.0316, 17.133, 140.69, -241.38, 111.08)),
        (fluids.MRF_132DG, (0.1442, 13.708, 158.79, -176.51, 52.962)),
    ],
)
def test_polynomial_fits_match_published_inside_range(fluid, coeffs):
    # Inside the fitted range (5 smoothing widths from each end) the law is the paper's fit.
    b = np.linspace(0.06, 0.93, 30)
    tau = np.asarray(fluid.yield_stress(jnp.asarray(b)))
    np.testing.assert_allclose(tau, _raw_poly(coeffs, b), rtol=2e-3)


def test_seed002_saturates_near_28_kpa():
    # Seed 002: "the saturated yield stress is about 28 kPa".
    tau = float(fluids.SEED002_LAB.yield_stress(2.0))
    assert 26e3 < tau < 29e3


@pytest.mark.parametrize("fluid", ALL, ids=lambda f: f.name)
def test_yield_even_monotone_flat_beyond_range(fluid):
    b = jnp.linspace(0.0, 3.0, 3001)
    tau = np.asarray(fluid.yield_stress(b))
    assert np.all(np.diff(tau) >= -1e-9 * tau.max()), "yield stress must not decrease with |B|"
    np.testing.assert_allclose(fluid.yield_stress(-b), tau, rtol=0, atol=1e-9)
    # Flat (saturated) well beyond the fitted range.
    assert abs(float(fluid.yield_stress(3.0)) - float(fluid.yield_stress(2.5))) < 1e-3 * tau.max()
    assert np.all(np.isfinite(tau))


@pytest.mark.parametrize("fluid", ALL, ids=lambda f: f.name)
def test_yield_gradient_matches_fd_and_is_finite_at_zero(fluid):
    for b0 in (0.3, 0.7, 1.2):
        assert_grad_matches_fd(fluid.yield_stress, b0, rtol=1e-6, atol=1e-2)
    g0 = jax.grad(fluid.yield_stress)(0.0)
    assert np.isfinite(g0)


def test_gradient_with_respect_to_fluid_parameters():
    b = 0.5

    def tau_of(params):
        law = SaturatingYield(saturation_stress=params[0], saturation_field=params[1])
        return law(b)

    assert_grad_matches_fd(tau_of, jnp.array([40e3, 0.6]), rtol=1e-6)


def test_jit_and_vmap():
    f = jax.jit(jax.vmap(fluids.MRF_132DG.yield_stress))
    b = jnp.linspace(0, 1.2, 7)
    np.testing.assert_allclose(f(b), fluids.MRF_132DG.yield_stress(b), rtol=1e-13)
    # vmap over fluids built from batched parameters
    laws = jax.vmap(lambda s: SaturatingYield(s, 0.5))(jnp.array([10e3, 20e3]))
    expected = np.array([10e3, 20e3]) * np.tanh(1.0)
    np.testing.assert_allclose(jax.vmap(lambda law: law(0.5))(laws), expected, rtol=1e-12)


def test_fluid_numbers_are_differentiable_array_leaves():
    fluid = fluids.MRF_132DG
    assert isinstance(fluid.viscosity, np.ndarray)
    g = eqx.filter_grad(lambda f: f.yield_stress(0.5))(fluid)
    # dτ/dc_1 = 1000 · B̃ with B̃ ≈ |B| inside the fitted range
    assert float(g.yield_law.coefficients_kpa[1]) == pytest.approx(500.0, rel=1e-3)


def test_suspension_bh_initial_permeability_and_saturation():
    bh = suspension_bh(0.32, 5.0)
    assert float(bh.initial_relative_permeability) == pytest.approx(5.0, rel=1e-12)
    # At very high field B → μ0 H + J_s with J_s = φ · 2.15 T.
    h = 1e10
    assert float(bh.flux_density(h)) - MU0 * h == pytest.approx(0.32 * 2.15, rel=1e-4)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(viscosity=0.0), "viscosity"),
        (dict(viscosity=-1.0), "viscosity"),
        (dict(density=-3.0), "density"),
    ],
)
def test_bad_fluid_parameters_raise(kwargs, name):
    base = dict(
        viscosity=0.1,
        density=3000.0,
        yield_law=SaturatingYield(30e3, 0.5),
        magnetic=suspension_bh(0.3, 5.0),
    )
    base.update(kwargs)
    with pytest.raises(ValueError, match=name):
        MRFluid(**base)


def test_bad_yield_laws_raise():
    with pytest.raises(ValueError, match="b_max"):
        PolynomialYield((0.0, 1.0), b_max=0.0)
    with pytest.raises(ValueError, match="saturation_stress"):
        SaturatingYield(-1.0, 0.5)
    with pytest.raises(ValueError, match=r"saturation_field.*\(0, inf\)"):
        SaturatingYield(1.0, 0.0)
