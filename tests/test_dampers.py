"""Piston-valve MR dampers (FlowMode, MixedMode, DisplacementSensitive) and gap profiles."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxmr as mr
from jaxmr.dampers import CurrentDynamics, FieldTable, PistonValve, TabulatedField
from jaxmr.dampers.gap_profile import ConeProfile, KnotProfile, UniformGap
from jaxmr.fluids import MRFluid, PolynomialYield

from .helpers import finite_difference

NDS = mr.dampers.DisplacementSensitive()
ALL = [NDS, mr.dampers.MixedMode(), mr.dampers.FlowMode()]
IDS = ["DisplacementSensitive", "MixedMode", "FlowMode"]


@eqx.filter_jit
def field_force(damper, x, v, i):
    """`damper.field_force` broadcast over arrays, compiled once per damper and shape."""
    x, v, i = jnp.broadcast_arrays(x, v, i)
    return jnp.vectorize(damper.field_force)(x, v, i)


@eqx.filter_jit
def pole_field(damper, x, i):
    """Mean gap flux density [T] over both poles, broadcast over x."""
    return jnp.vectorize(lambda xx: jnp.mean(damper.pole_flux_density(xx, i)))(x)


def loop_energy(damper, current, amplitude=0.05, frequency=1.0, n=256):
    """∮F dx = ∫ F v dt over one sine cycle x = A sin ωt (trapezoid on a periodic grid)."""
    w = 2 * math.pi * frequency
    t = jnp.arange(n, dtype=float) / (n * frequency)
    x, v = amplitude * jnp.sin(w * t), amplitude * w * jnp.cos(w * t)
    f = jax.vmap(lambda xx, vv: damper.force(xx, vv, current, damper.init_state())[0])(x, v)
    return jnp.sum(f * v) / (n * frequency)


@pytest.mark.parametrize("damper", ALL, ids=IDS)
def test_dissipative_pointwise_and_per_loop(damper):
    x = jnp.linspace(-0.06, 0.06, 7)
    v = jnp.array([-1.0, -0.1, -0.01, -1e-4, 1e-4, 0.01, 0.1, 1.0])
    f = field_force(
        damper, x[:, None, None], v[None, :, None], jnp.array([0.0, 1.0, 3.0])[None, None, :]
    )
    assert np.all(np.asarray(f) * np.asarray(v)[None, :, None] > 0)
    energy = eqx.filter_jit(jax.vmap(loop_energy, (None, 0)))(damper, jnp.array([0.0, 3.0]))
    assert np.all(np.asarray(energy) > 0)


@pytest.mark.parametrize("damper", ALL, ids=IDS)
def test_force_monotone_in_current_and_speed(damper):
    currents = jnp.linspace(0.0, 3.0, 13)
    fi = field_force(damper, jnp.array([0.0, 0.055])[:, None], 0.1, currents[None, :])
    assert np.all(np.diff(np.asarray(fi), axis=1) > 0)
    speeds = jnp.geomspace(0.03, 2.0, 15)
    fv = field_force(damper, 0.0, speeds[:, None], jnp.array([0.0, 2.0])[None, :])
    assert np.all(np.diff(np.asarray(fv), axis=0) > 0)
    # odd in v
    f_odd = field_force(damper, 0.01, jnp.array([-0.3, 0.3]), 1.0)
    np.testing.assert_allclose(f_odd[0], -f_odd[1], rtol=1e-12)


def test_nds_force_and_field_rise_towards_the_ends():
    xs = jnp.linspace(0.0, 0.06, 7)
    for i in (1.0, 3.0):
        f = np.asarray(field_force(NDS, xs, 0.05, i))
        b = np.asarray(pole_field(NDS, xs, i))
        assert np.all(np.diff(f) >= -1e-9) and f[-1] > 1.5 * f[0]
        assert np.all(np.diff(b) >= -1e-12) and b[-1] > 1.2 * b[0]
        # symmetric bore
        f_sym = field_force(NDS, jnp.array([-0.05, 0.05]), 0.05, i)
        np.testing.assert_allclose(f_sym[0], f_sym[1], rtol=1e-9)


def test_nds_reference_reproduces_calibration_targets():
    # Seed 000 §4.1 (0.016 m/s): 76 N at 0 A in the cylinder zone, 1437 N at 3 A at the end;
    # position gains +104.3 %, +94.3 %, +87.1 % at 1, 2, 3 A. The calibrated defaults give
    # (docstring of DisplacementSensitive) 75.0 N and 1471 N, 0.86 T; gains within 6 %.
    grid = np.asarray(field_force(NDS, jnp.array([0.0, 0.06])[:, None], 0.016,
                                  jnp.arange(4.0)[None, :]))  # fmt: skip
    grid = grid + float(NDS.friction(0.016))
    f = lambda x, i: grid[int(x > 0), int(i)]
    assert f(0.0, 0.0) == pytest.approx(76.0, rel=0.03)
    assert f(0.06, 3.0) == pytest.approx(1437.0, rel=0.03)
    for i, gain in ((1.0, 2.043), (2.0, 1.943), (3.0, 1.871)):
        assert f(0.06, i) / f(0.0, i) == pytest.approx(gain, rel=0.07)
    b_centre = float(pole_field(NDS, 0.0, 3.0))
    assert b_centre == pytest.approx(0.84, rel=0.05)


def test_mixed_mode_equals_nds_at_centre_and_differs_at_end():
    mm = mr.dampers.MixedMode()
    # At the centre both see the cylinder clearance; the NDS profile is flat there to 1e-9.
    x = jnp.array([0.0, 0.06])
    f_mm, f_nds = field_force(mm, x, 0.2, 2.0), field_force(NDS, x, 0.2, 2.0)
    assert float(f_mm[0]) == pytest.approx(float(f_nds[0]), rel=1e-6)
    assert float(f_nds[1]) > 1.3 * float(f_mm[1])


def test_newtonian_limit_matches_closed_form():
    # No yield stress, no minor losses, uniform gap: F = A_p ΔP0 + shear, closed form.
    newtonian = MRFluid(
        viscosity=0.1,
        density=3000.0,
        yield_law=PolynomialYield((0.0,), b_max=1.0),
        magnetic=mr.fluids.MRF_132DG.magnetic,
    )
    h = 1.2e-3
    d = eqx.tree_at(
        lambda m: (m.fluid, m.gap_profile, m.entry_loss, m.exit_loss),
        mr.dampers.MixedMode(),
        (newtonian, UniformGap(h), 0.0, 0.0),
    )
    v = 0.3
    length = d.piston_length
    width = 2 * math.pi * (d.piston_radius + h / 2)
    valve = d.piston_area * 12 * 0.1 * length * d.piston_area * v / (width * h**3)
    shear = 2 * math.pi * d.piston_radius * length * 0.1 * v / h
    assert float(d.field_force(0.0, v, 0.0)) == pytest.approx(valve + shear, rel=1e-10)


def test_gap_profiles():
    c = ConeProfile()
    z = jnp.linspace(0.05, 0.075, 8)  # well inside the cone (corner at 30 mm, width 2 mm)
    np.testing.assert_allclose(
        c.gap(z),
        c.cylinder_gap - (np.asarray(z) - c.cylinder_half_length) * math.tan(c.cone_angle),
        rtol=1e-5,
    )
    np.testing.assert_allclose(c.slope(z), -math.tan(c.cone_angle), rtol=1e-4)
    assert float(c.gap(0.0)) == pytest.approx(c.cylinder_gap, rel=1e-8)
    k = KnotProfile(knots=jnp.array([0.8e-3, 1.2e-3, 1.6e-3, 1.2e-3, 0.9e-3]))
    np.testing.assert_allclose(k.gap(k.knot_positions), k.knots, rtol=1e-6)
    # C1: the slope is continuous across a knot
    zk = float(k.knot_positions[1])
    assert float(k.slope(zk - 1e-9)) == pytest.approx(float(k.slope(zk + 1e-9)), rel=1e-5)


def test_gradient_of_loop_energy_matches_finite_differences():
    base = NDS

    def energy(p):
        h0, theta, wire = p
        prof = eqx.tree_at(lambda g: (g.cylinder_gap, g.cone_angle), base.gap_profile, (h0, theta))
        d = eqx.tree_at(lambda m: (m.gap_profile, m.wire_diameter), base, (prof, wire))
        return loop_energy(d, 2.0, amplitude=0.06, n=96)

    p = jnp.array([1.97e-3, math.radians(1.56), 0.384e-3])
    g = np.asarray(jax.jit(jax.grad(energy))(p))
    fd = finite_difference(jax.jit(energy), p, rel_step=1e-6)
    np.testing.assert_allclose(g, fd, rtol=2e-4)

    def knot_energy(knots):
        d = eqx.tree_at(lambda m: m.gap_profile, base, KnotProfile(knots=knots))
        return loop_energy(d, 1.0, amplitude=0.06, n=64)

    knots = jnp.array([0.9e-3, 1.3e-3, 1.8e-3, 1.3e-3, 1.0e-3])
    gk = np.asarray(jax.jit(jax.grad(knot_energy))(knots))
    fdk = finite_difference(jax.jit(knot_energy), knots, rel_step=1e-6)
    np.testing.assert_allclose(gk, fdk, rtol=5e-4)


def test_vmap_over_designs_and_currents():
    gaps = jnp.array([1.0e-3, 1.5e-3, 2.0e-3])
    designs = jax.vmap(lambda h: eqx.tree_at(lambda m: m.gap_profile, NDS, UniformGap(h)))(gaps)
    f = jax.jit(jax.vmap(lambda d: d.field_force(0.0, 0.2, 1.0)))(designs)
    assert np.all(np.diff(np.asarray(f)) < 0)  # wider gap, less force
    # vmapped designs agree with each design evaluated on its own
    single = field_force(eqx.tree_at(lambda m: m.gap_profile, NDS, UniformGap(1.5e-3)), 0.0,
                         0.2, 1.0)  # fmt: skip
    assert float(f[1]) == pytest.approx(float(single), rel=1e-12)


def test_driver_makes_the_damper_stateful():
    d = eqx.tree_at(lambda m: m.driver, NDS, CurrentDynamics(), is_leaf=lambda n: n is None)
    with pytest.raises(ValueError, match="prepare"):  # coil R and L not resolved yet
        d.force(0.0, 0.1, 2.0, d.init_state())
    d = d.prepare()
    s0 = d.init_state()
    assert s0.shape == (4,)
    f, ds = d.force(0.0, 0.1, 2.0, s0)
    # at rest the field is off: the force is the 0 A force, and the coil starts charging
    assert float(f) == pytest.approx(float(NDS.force(0.0, 0.1, 0.0, NDS.init_state())[0]))
    assert float(ds[0]) > 0
    dyn = d.current_dynamics()
    assert float(dyn.resistance) == pytest.approx(float(NDS.coil.resistance))
    inductance = NDS.coil.inductance(NDS.circuit(0.0).reluctance())  # at the bore centre
    assert float(dyn.inductance) == pytest.approx(float(inductance))


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: ConeProfile(cone_angle=math.radians(5.0)), "cone_angle"),
        (lambda: ConeProfile(cone_angle=-0.01), "cone_angle"),
        (lambda: KnotProfile(knots=jnp.array([1e-3, 5e-3])), "knots"),
        (lambda: KnotProfile(knots=jnp.array([0.1e-3, 1e-3])), "knots"),
        (lambda: mr.dampers.DisplacementSensitive(wire_diameter=0.02), "wire_diameter"),
        (lambda: mr.dampers.DisplacementSensitive(rod_radius=0.03), "rod_radius"),
        (lambda: mr.dampers.DisplacementSensitive(core_radius=0.025), "core_radius"),
        (lambda: mr.dampers.FlowMode(pole_length=-1e-3), "pole_length"),
        (lambda: UniformGap(0.0), "clearance"),
        (lambda: TabulatedField(n_travel=1), "n_travel"),
        (lambda: NDS.tabulated(current_limit=0.0), "current_limit"),
    ],
)
def test_bad_geometry_raises(make, name):
    with pytest.raises(ValueError, match=name):
        make()


def test_tabulated_field_matches_the_circuit_solve():
    tab = NDS.tabulated().prepare()
    xs = jnp.linspace(-0.07, 0.07, 15)
    cs = jnp.linspace(0.0, 3.0, 11) + 0.07  # off the grid points
    exact = field_force(NDS, xs[:, None], 0.3, cs[None, :])
    approx = field_force(tab, xs[:, None], 0.3, cs[None, :])
    np.testing.assert_allclose(approx, exact, rtol=0.025)
    # on the grid points the map is the solve
    on_grid = field_force(tab, 0.0, 0.3, jnp.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_allclose(on_grid, field_force(NDS, 0.0, 0.3, jnp.array([0.0, 1.0, 2.0,
                               3.0])), rtol=1e-9)  # fmt: skip


def test_reference_designs_are_piston_valves_with_overrides():
    for d in ALL:
        assert isinstance(d, PistonValve) and d.prepare() is d  # nothing to prepare
    mm = mr.dampers.MixedMode(velocity_smoothing=0.01, slices_per_pole=2)
    assert float(mm.velocity_smoothing) == 0.01 and mm.slices_per_pole == 2
    assert isinstance(mm.gap_profile, UniformGap)
    assert float(mm.gap_profile.clearance) == float(NDS.gap_profile.cylinder_gap)


def test_prepare_builds_the_table_from_the_current_geometry():
    grid = NDS.tabulated(n_travel=9, n_current=6)
    assert isinstance(grid.field, TabulatedField)
    with pytest.raises(ValueError, match="prepare"):  # an unbuilt table refuses to evaluate
        grid.field_force(0.0, 0.3, 0.6)
    # an edit after `tabulated` is followed: the table is solved when the valve is prepared
    wider = eqx.tree_at(lambda m: m.gap_profile.cylinder_gap, grid, 2.2e-3)
    tab = wider.prepare()
    assert isinstance(tab.field, FieldTable) and tab.field.values.shape == (9, 6, 2, 4)
    assert tab.prepare() is tab
    exact = eqx.tree_at(lambda m: m.gap_profile.cylinder_gap, NDS, 2.2e-3)
    # x = 0 and 0.6 A are grid points: there the table is the solve
    np.testing.assert_allclose(field_force(tab, 0.0, 0.3, 0.6), field_force(exact, 0.0, 0.3, 0.6),
                               rtol=1e-9)  # fmt: skip
    assert float(field_force(tab, 0.0, 0.3, 0.6)) < float(field_force(NDS, 0.0, 0.3, 0.6))


def test_flow_mode_reference_values():
    # Seed 004's optimum (not calibrated to its numbers, module docstring of flow_mode):
    # at the stroke centre and 0.5 m/s, with seal friction, 97 N at 0 A, 944 N at 1 A and
    # 1001 N at 2 A, against the 826–2150 N the seed designs for.
    fm = mr.dampers.FlowMode()
    f = np.asarray(field_force(fm, 0.0, 0.5, jnp.array([0.0, 1.0, 2.0]))) + float(fm.friction(0.5))
    np.testing.assert_allclose(f, [97.2, 943.6, 1000.8], rtol=1e-3)
