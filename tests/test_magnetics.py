"""Tests of `jaxmr.magnetics` (materials, elements, circuit, coil) against closed forms,
quadrature, finite differences and the transformations jit / vmap / grad."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
import pytest
from helpers import assert_grad_matches_fd
from scipy import integrate

from jaxmr import magnetics as mg
from jaxmr.magnetics import materials as mt
from jaxmr.magnetics.materials import MU0

STEEL = mt.STEEL_1010
FLUID = mt.MRF_132DG_BH
GEOMETRY = dict(
    core_radius=0.012,
    piston_radius=0.02,
    pole_length=0.008,
    coil_length=0.015,
    gap=0.001,
    housing_thickness=0.006,
)
TURNS = 340.0


def piston(steel=STEEL, fluid=FLUID, **overrides):
    return mg.piston_circuit(steel, fluid, **{**GEOMETRY, **overrides})


def params(current=2.0, gap=1.0e-3, core_radius=0.012, pole_length=0.008, cone_angle=0.05):
    """(current, turns, gap, core_radius, pole_length, cone_angle, steel J_s, H_k, fluid
    J_s, H_k) for `b_gap_of`."""
    return jnp.array(
        [current, TURNS, gap, core_radius, pole_length, cone_angle, 2.01, 1040.0, 0.616, 65.1e3]
    )


@jax.jit
def b_gap_of(p):
    """B in the first gap [T] as a function of `params(...)`."""
    current, turns, gap, core_radius, pole_length, cone_angle, js, hk, jf, hf = p
    circuit = piston(
        mt.FrohlichKennelly(js, hk),
        mt.FrohlichKennelly(jf, hf),
        gap=gap,
        core_radius=core_radius,
        pole_length=pole_length,
        cone_angle=cone_angle,
    )
    return mg.gap_flux_density(circuit, turns * current)


# ----------------------------------------------------------------------------- materials


def test_steel_fit_matches_published_table():
    h, b = (np.asarray(x) for x in mt.STEEL_1010_DATA)
    fit = np.asarray(STEEL.flux_density(jnp.asarray(h)))
    working = b >= 0.9
    assert np.max(np.abs(fit[working] - b[working])) < 0.1
    h_fit = np.asarray(STEEL.field_strength(jnp.asarray(b)))
    assert np.max(np.abs(h_fit[working] / h[working] - 1.0)) < 0.25
    assert 1400 < STEEL.initial_relative_permeability < 1700
    assert mt.STEEL_10 is mt.STEEL_1010


def test_fluid_fit_matches_carlson_law():
    h = jnp.linspace(10e3, 1e6, 200)
    ref = mt.carlson_flux_density(h, mt.MRF_132DG_VOLUME_FRACTION)
    assert float(jnp.max(jnp.abs(FLUID.flux_density(h) - ref))) < 0.06
    # Carlson's law itself: saturation polarisation 1.91·0.32^1.133 ≈ 0.525 T.
    j_sat = mt.carlson_flux_density(1e9, 0.32) - MU0 * 1e9
    np.testing.assert_allclose(j_sat, 0.525, atol=1e-3)


# ------------------------------------------------------------------------------ elements


def test_uniform_elements_reluctance_and_drop():
    lin = mt.LinearMaterial(1000.0)
    shell = mg.AxialShell(lin, 0.05, 0.02, 0.026)
    core = mg.AxialCylinder(lin, 0.03, 0.012)
    gap = mg.GapElement(FLUID, 1e-3, 2e-3)
    np.testing.assert_allclose(
        shell.reluctance(), 0.05 / (MU0 * 1000 * math.pi * (0.026**2 - 0.02**2))
    )
    np.testing.assert_allclose(core.reluctance(), 0.03 / (MU0 * 1000 * math.pi * 0.012**2))
    np.testing.assert_allclose(shell.mmf_drop(1e-4), shell.reluctance() * 1e-4, rtol=1e-12)
    np.testing.assert_allclose(gap.flux_density(2e-3), 1.0)
    np.testing.assert_allclose(gap.mmf_drop(2e-3), 1e-3 * FLUID.field_strength(1.0))


def test_annular_and_inclined_gaps():
    lin = mt.LinearMaterial(5.0)
    r, h, length = 0.02, 1e-3, 0.01
    ann = mg.GapElement.annular(lin, r, h, length)
    np.testing.assert_allclose(ann.area, 2 * math.pi * (r + h / 2) * length)
    exact = math.log(1 + h / r) / (2 * math.pi * MU0 * 5.0 * length)
    np.testing.assert_allclose(ann.reluctance(), exact, rtol=3e-4)
    theta = 0.3
    inc = mg.GapElement.inclined(lin, r, h, length, theta)
    np.testing.assert_allclose(inc.gap, h * math.cos(theta))
    np.testing.assert_allclose(
        inc.reluctance(),
        h * math.cos(theta) ** 2 / (MU0 * 5.0 * 2 * math.pi * (r + h / 2) * length),
    )
    np.testing.assert_allclose(
        mg.GapElement.inclined(lin, r, h, length, 0.0).reluctance(), ann.reluctance()
    )


def test_radial_disk_linear_and_nonlinear_quadrature():
    lin = mt.LinearMaterial(1200.0)
    t, r1, r2 = 0.008, 0.006, 0.02
    disk = mg.RadialDisk(lin, t, r1, r2)
    np.testing.assert_allclose(
        disk.reluctance(), math.log(r2 / r1) / (2 * math.pi * MU0 * 1200 * t)
    )
    np.testing.assert_allclose(disk.mmf_drop(3e-4), disk.reluctance() * 3e-4, rtol=1e-12)
    sat = mg.RadialDisk(STEEL, t, r1, r2)
    flux = 2.0 * 2 * math.pi * r1 * t  # 2 T at the inner radius: deep saturation there
    ref, _ = integrate.quad(
        lambda r: float(STEEL.field_strength(flux / (2 * math.pi * r * t))),
        r1,
        r2,
        epsabs=0,
        epsrel=1e-12,
    )
    np.testing.assert_allclose(sat.mmf_drop(flux), ref, rtol=1e-5)
    np.testing.assert_allclose(sat.flux_density(flux), 2.0)
    batched = sat.mmf_drop(jnp.array([0.5, 1.0]) * flux)  # explicit batch of fluxes
    assert batched.shape == (2,)


def test_conical_gap_reluctance_matches_slice_integral():
    lin = mt.LinearMaterial(5.0)
    r, hc, length, theta = 0.02, 1e-3, 0.01, 0.1
    cone = mg.ConicalGap(lin, r, hc, length, theta)
    path = lambda z: (hc + z * math.tan(theta)) * theta / math.tan(theta)
    permeance, _ = integrate.quad(
        lambda z: MU0 * 5.0 * 2 * math.pi * (r + (hc + z * math.tan(theta)) / 2) / path(z),
        -length / 2,
        length / 2,
        epsrel=1e-13,
    )
    np.testing.assert_allclose(cone.reluctance(), 1.0 / permeance, rtol=1e-10)
    h1, h2 = cone.clearances
    np.testing.assert_allclose(
        [h1, h2], [hc - 0.005 * math.tan(theta), hc + 0.005 * math.tan(theta)]
    )
    # linear fluid: the equivalent-gap MMF is exact
    np.testing.assert_allclose(cone.mmf_drop(1e-5), cone.reluctance() * 1e-5, rtol=1e-12)
    # zero angle is the annular gap, with finite gradients through the 0/0 limits
    flat = mg.ConicalGap(lin, r, hc, length, 0.0)
    np.testing.assert_allclose(
        flat.reluctance(), mg.GapElement.annular(lin, r, hc, length).reluctance(), rtol=1e-14
    )
    g = jax.grad(lambda a: mg.ConicalGap(lin, r, hc, length, a).reluctance())(0.0)
    assert np.isfinite(g) and abs(g) < 1e-6 * flat.reluctance()  # even in the angle


@pytest.mark.parametrize("h1, h2, rtol", [(0.9e-3, 1.1e-3, 1e-3), (0.5e-3, 1.5e-3, 2.5e-2)])
def test_conical_gap_nonlinear_fluid_against_exact_slices(h1, h2, rtol):
    r, length = 0.02, 0.01
    theta = math.atan((h2 - h1) / length)
    cone = mg.ConicalGap(FLUID, r, 0.5 * (h1 + h2), length, theta)
    z, w = np.polynomial.legendre.leggauss(32)
    z, w = 0.5 * length * z, 0.5 * length * w
    path = np.asarray(cone.local_path_length(jnp.asarray(z)))
    radius = r + 0.5 * np.asarray(cone.local_clearance(jnp.asarray(z)))

    def flux_of(mmf):  # exact parallel slices: same MMF across each
        return float(np.sum(w * 2 * math.pi * radius * np.asarray(FLUID.flux_density(mmf / path))))

    for mmf in (200.0, 600.0, 1200.0):
        approx = float(cone.mmf_drop(flux_of(mmf)))
        np.testing.assert_allclose(approx, mmf, rtol=rtol)
    profile = cone.local_flux_density(600.0, jnp.array([-length / 2, 0.0, length / 2]))
    assert profile[0] > profile[1] > profile[2]  # narrowest clearance carries most B


# ------------------------------------------------------------------------------- circuit


def test_linear_circuit_equals_series_reluctance_formula():
    steel, fluid = mt.LinearMaterial(1600.0), mt.LinearMaterial(5.5)
    elements = (
        mg.AxialCylinder(steel, 0.023, 0.012),
        mg.GapElement(fluid, 1e-3, 2 * math.pi * 0.0205 * 0.008),
        mg.AxialShell(steel, 0.023, 0.021, 0.027),
        mg.GapElement(fluid, 1e-3, 2 * math.pi * 0.0205 * 0.008),
    )
    circuit = mg.SeriesCircuit(list(elements))
    lengths = np.array([0.023, 1e-3, 0.023, 1e-3])
    mus = np.array([1600.0, 5.5, 1600.0, 5.5])
    areas = np.array(
        [
            math.pi * 0.012**2,
            2 * math.pi * 0.0205 * 0.008,
            math.pi * (0.027**2 - 0.021**2),
            2 * math.pi * 0.0205 * 0.008,
        ]
    )
    reluctance = np.sum(lengths / (MU0 * mus * areas))  # seed 004 eq. 26
    for mmf in (1.0, 680.0, -300.0):
        sol = circuit.solve(mmf)
        np.testing.assert_allclose(sol.flux, mmf / reluctance, rtol=1e-10)
        np.testing.assert_allclose(sol.flux_density, sol.flux / areas, rtol=1e-10)
        np.testing.assert_allclose(jnp.sum(sol.mmf_drop), mmf, rtol=1e-10)
    # every element kind, linear: the solve equals N I / Σ R_i
    full = piston(
        mt.LinearMaterial(1600.0),
        mt.LinearMaterial(5.5),
        cone_angle=(0.05, -0.02),
        gap=(1.1e-3, 0.9e-3),
    )
    np.testing.assert_allclose(full.solve(680.0).flux, 680.0 / full.reluctance(), rtol=1e-10)


def test_saturation_lowers_gap_flux_density():
    sat = piston()
    linear = piston(
        mt.LinearMaterial(STEEL.initial_relative_permeability),
        mt.LinearMaterial(FLUID.initial_relative_permeability),
    )
    mu1600 = piston(
        mt.LinearMaterial(1600.0), mt.LinearMaterial(FLUID.initial_relative_permeability)
    )
    currents = jnp.array([1e-4, 3.0])
    b_sat = jax.vmap(lambda i: mg.gap_flux_density(sat, TURNS * i))(currents)
    area = sat.elements[2].area
    b_lin = TURNS * currents / (linear.reluctance() * area)  # linear: closed form (seed 004)
    b_1600 = TURNS * currents / (mu1600.reluctance() * area)
    np.testing.assert_allclose(b_sat[0], b_lin[0], rtol=1e-3)  # same initial permeability
    assert b_sat[1] < 0.6 * b_lin[1]  # a linear law overestimates B at high current
    assert b_sat[1] < 0.6 * b_1600[1]
    assert 0.5 < b_sat[1] < 1.5


def test_gap_flux_density_rises_as_gap_narrows():
    gaps = jnp.array([2.0e-3, 1.5e-3, 1.0e-3, 0.7e-3, 0.5e-3])
    b = jax.vmap(lambda h: b_gap_of(params(gap=h)))(gaps)
    assert np.all(np.diff(np.asarray(b)) > 0)


def test_jit_vmap_over_current_and_geometry():
    circuit = piston()
    currents = jnp.array([0.0, 0.5, 1.0, 2.0, 3.0])
    f = jax.jit(jax.vmap(lambda i: circuit.solve(TURNS * i).flux_density))
    batched = f(currents)
    assert batched.shape == (5, 8)
    np.testing.assert_allclose(batched[3], circuit.solve(TURNS * 2.0).flux_density, rtol=1e-12)
    assert np.all(np.diff(np.asarray(batched[:, 2])) > 0)
    # vmap over geometry (core radius and gap together), compared one by one
    geom = jnp.stack([params(gap=0.9e-3, core_radius=0.01), params(gap=1.2e-3, pole_length=0.007)])
    vm = jax.vmap(b_gap_of)(geom)
    np.testing.assert_allclose(vm, [b_gap_of(geom[0]), b_gap_of(geom[1])], rtol=1e-12)


def test_gradients_match_finite_differences():
    # current, turns, gap, core radius, pole length, cone angle and the four B–H numbers,
    # in saturation (the linear regime is checked exactly at zero current)
    assert_grad_matches_fd(b_gap_of, params(current=3.0), rtol=2e-5)


def _b_gap_current_slope(p):
    """dB_gap/dI [T/A] at `params(...)`, by forward mode through the flux solve."""
    return jax.jvp(lambda c: b_gap_of(p.at[0].set(c)), (p[0],), (jnp.ones_like(p[0]),))[1]


def test_second_derivatives_match_finite_differences():
    # the force surface's current slope is built with jax.jvp and then differentiated with
    # respect to the design: the design gradient of dB/dI (a second derivative of the
    # solve) against central differences of the exact first derivative, in saturation;
    # jitted once, so that the 20 difference points run one compiled program
    assert_grad_matches_fd(jax.jit(_b_gap_current_slope), params(current=3.0), rtol=1e-5)


def test_differentiated_solve_has_no_host_callback():
    # a host callback in the compiled program stops JAX's persistent cache from storing it;
    # with throw=False (as the dampers call it) the twice-differentiated solve has none
    circuit = piston(cone_angle=0.05)

    def slope(i):
        b = lambda c: mg.gap_flux_density(circuit, TURNS * c, throw=False)
        return jax.jvp(b, (i,), (jnp.ones_like(i),))[1]

    lowered = jax.jit(jax.grad(slope)).lower(3.0)
    assert "callback" not in lowered.as_text()
    reference = jax.jit(jax.grad(
        lambda i: _b_gap_current_slope(params(current=i, cone_angle=0.05))))(3.0)
    np.testing.assert_allclose(lowered.compile()(3.0), reference, rtol=1e-12)


def test_model_numbers_are_array_leaves():
    # fields are arrays (jaxmr._fields): eqx.filter_grad reaches a material directly and
    # agrees with the gradient through the flat parameter vector
    def b_gap(steel):
        circuit = piston(steel, mt.FrohlichKennelly(0.616, 65.1e3), cone_angle=0.05)
        return mg.gap_flux_density(circuit, TURNS * 3.0)

    steel = mt.FrohlichKennelly(2.01, 1040.0)
    assert isinstance(steel.knee_field, np.ndarray) and steel.knee_field.dtype == np.float64
    g = eqx.filter_grad(b_gap)(steel)
    ref = jax.grad(b_gap_of)(params(current=3.0))
    np.testing.assert_allclose([g.saturation_polarization, g.knee_field], ref[6:8], rtol=1e-9)


def test_zero_current_is_finite_with_linear_gradient():
    p = params(current=0.0)
    assert float(b_gap_of(p)) == 0.0
    g = jax.grad(b_gap_of)(p)
    assert np.all(np.isfinite(g))
    circuit = piston(cone_angle=0.05)
    area = circuit.elements[2].area
    np.testing.assert_allclose(g[0], TURNS / (circuit.reluctance() * area), rtol=1e-10)
    np.testing.assert_allclose(g[1:], 0.0, atol=1e-12)
    # and the full solution at zero MMF
    sol = circuit.solve(0.0)
    assert np.all(np.asarray(sol.flux_density) == 0.0)


def test_float32_follows_input_dtype():
    # fields are float64 arrays; a float32 run casts the model's leaves (jaxmr._fields)
    circuit = jax.tree.map(lambda a: jnp.asarray(a, jnp.float32), piston())
    sol = circuit.solve(jnp.float32(2.0 * TURNS))
    assert sol.flux.dtype == sol.flux_density.dtype == jnp.float32
    ref = b_gap_of(params(cone_angle=0.0))
    np.testing.assert_allclose(sol.flux_density[2], ref, rtol=1e-4)


def test_solver_failure_is_reported():
    circuit = piston()
    sol = circuit.solve(TURNS * 3.0, max_steps=2, throw=False)
    assert sol.result != optx.RESULTS.successful
    with pytest.raises(eqx.EquinoxRuntimeError):
        eqx.filter_jit(lambda m: circuit.solve(m, max_steps=2).flux)(
            TURNS * 3.0
        ).block_until_ready()


def test_incremental_inductance():
    circuit = piston()
    coil = mg.Coil(
        inner_radius=0.012, window_length=0.015, window_depth=0.008, wire_diameter=0.5e-3
    )
    inductance = jax.jit(jax.vmap(lambda i: mg.incremental_inductance(circuit, coil.turns, i)))
    l0, l2 = inductance(jnp.array([0.0, 2.0]))
    np.testing.assert_allclose(l0, coil.inductance(circuit.reluctance()), rtol=1e-10)
    assert l2 < 0.5 * l0


# ---------------------------------------------------------------------------------- coil


def test_coil_quantities():
    coil = mg.Coil(
        inner_radius=0.012,
        window_length=0.015,
        window_depth=0.008,
        wire_diameter=0.5e-3,
        fill_factor=0.6,
    )
    a = math.pi * 0.25e-3**2
    n = 0.6 * 0.015 * 0.008 / a
    np.testing.assert_allclose(coil.turns, n)
    mlt = 2 * math.pi * (0.012 + 0.004)
    np.testing.assert_allclose(coil.mean_turn_length, mlt)
    np.testing.assert_allclose(coil.resistance, 1.72e-8 * n * mlt / a)
    hot = eqx.tree_at(lambda c: c.temperature, coil, 80.0)
    np.testing.assert_allclose(hot.resistance / coil.resistance, 1 + 3.93e-3 * 60)
    rel = 2.3e5
    np.testing.assert_allclose(coil.inductance(rel), n**2 / rel)
    np.testing.assert_allclose(coil.time_constant(rel), n**2 / rel / coil.resistance)
    np.testing.assert_allclose(coil.power(2.0), 4.0 * coil.resistance)
    np.testing.assert_allclose(coil.voltage(2.0), 2.0 * coil.resistance)
    np.testing.assert_allclose(
        coil.voltage(2.0, 100.0, rel), 2.0 * coil.resistance + 100.0 * n**2 / rel
    )
    np.testing.assert_allclose(coil.mmf(2.0), 2.0 * n)
    # from_turns round trip, and gradients reach the turn count
    c2 = mg.Coil.from_turns(
        440.0, wire_diameter=0.5e-3, inner_radius=0.012, window_length=0.015, window_depth=0.008
    )
    np.testing.assert_allclose(c2.turns, 440.0)
    dr = jax.grad(
        lambda n: (
            mg.Coil.from_turns(
                n, wire_diameter=0.5e-3, inner_radius=0.012, window_length=0.015, window_depth=0.008
            ).resistance
        )
    )(440.0)
    np.testing.assert_allclose(dr, c2.resistance / 440.0)


# ------------------------------------------------------------------------------ validation


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: mg.GapElement(FLUID, 0.0, 1e-3), "gap"),
        (lambda: mg.GapElement(FLUID, -1e-3, 1e-3), "gap"),
        (lambda: mg.GapElement.annular(FLUID, 0.01, 0.012, 0.008), "gap"),
        (lambda: mg.ConicalGap(FLUID, 0.01, 0.011, 0.008), "gap"),
        (lambda: mg.ConicalGap(FLUID, 0.02, 1e-3, 0.01, 0.3), "cone_angle"),
        (lambda: mg.AxialShell(STEEL, 0.0, 0.01, 0.02), "length"),
        (lambda: mg.AxialShell(STEEL, 0.02, 0.03, 0.02), "inner_radius"),
        (lambda: mg.AxialCylinder(STEEL, -0.01, 0.01), "length"),
        (lambda: mg.RadialDisk(STEEL, 0.0, 0.01, 0.02), "thickness"),
        (lambda: mg.SeriesCircuit(()), "elements"),
        (lambda: piston(core_radius=0.025), "core_radius"),
        (
            lambda: mg.Coil.from_turns(
                0.0, wire_diameter=5e-4, inner_radius=0.01, window_length=0.015, window_depth=0.008
            ),
            "turns",
        ),
        (
            lambda: mg.Coil.from_turns(
                2000.0,
                wire_diameter=5e-4,
                inner_radius=0.01,
                window_length=0.015,
                window_depth=0.008,
            ),
            "turns",
        ),
        (lambda: mg.Coil(0.01, 0.015, 0.0, 5e-4), "window_depth"),
        (lambda: mg.Coil(0.01, -0.015, 0.008, 5e-4), "window_length"),
        (lambda: mg.Coil(0.01, 0.015, 0.008, 5e-4, fill_factor=0.95), "fill_factor"),
        (lambda: mg.Coil(0.01, 0.015, 0.008, 5e-4, fill_factor=0.0), "fill_factor"),
        (lambda: mg.Coil(0.01, 0.015, 0.008, 0.01), "wire_diameter"),
        (lambda: mg.Coil(0.01, 0.0012, 0.0012, 1e-3, fill_factor=0.5), "less than one turn"),
    ],
)
def test_invalid_inputs_raise(build, name):
    with pytest.raises(ValueError, match=name):
        build()
