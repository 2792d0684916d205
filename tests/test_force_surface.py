"""The prepared valve representations of `jaxmr.dampers.field`: the field table outside its
grid, and the force surface F(x, v, i) against the exact slices, in a simulation and in its
gradient."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxmr as mr
from jaxmr.dampers import ForceSurface, TabulatedForce

from .helpers import finite_difference
from .test_dampers import field_force

NDS = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01)
CAR = mr.QuarterCar()
SKYHOOK = mr.control.Controller(mr.control.Skyhook(gain=20.0))


@eqx.filter_jit
def pole_field(damper, x, i):
    """Mean gap flux density [T] over both poles, broadcast over the current."""
    return jnp.vectorize(lambda ii: jnp.mean(damper.pole_flux_density(x, ii)))(i)


@pytest.fixture(scope="module")
def table():
    return NDS.tabulated().prepare()


@pytest.fixture(scope="module")
def surface():
    return NDS.force_surface().prepare()


def test_field_table_outside_its_current_grid(table):
    # odd in current: B(-i) = -B(i), so the force at -1 A is the force at +1 A; beyond the
    # 3 A grid the map follows the saturated tangent, not the secant
    currents = jnp.array([-2.5, -1.0, -0.3, 3.5, 4.0, 5.0])
    b_exact, b_tab = pole_field(NDS, 0.0, currents), pole_field(table, 0.0, currents)
    np.testing.assert_allclose(b_tab[:3], b_exact[:3], rtol=1e-3)
    np.testing.assert_allclose(b_tab[3:], b_exact[3:], rtol=0.02)  # 1.138 T vs 1.124 T at 5 A
    f_exact = field_force(NDS, 0.0, 0.3, currents)
    np.testing.assert_allclose(field_force(table, 0.0, 0.3, currents), f_exact, rtol=2e-3)
    np.testing.assert_allclose(field_force(table, 0.0, 0.3, -1.0),
                               field_force(table, 0.0, 0.3, 1.0), rtol=1e-12)  # fmt: skip
    # continuous at the grid edge, and the slope at 0 A is the circuit's
    edge = pole_field(table, 0.0, jnp.array([3.0 - 1e-9, 3.0 + 1e-9]))
    assert abs(float(edge[1] - edge[0])) < 1e-8
    slope = jax.grad(lambda i: jnp.mean(table.pole_flux_density(0.0, i)))(0.0)
    exact_slope = jax.grad(lambda i: jnp.mean(NDS.pole_flux_density(0.0, i)))(0.0)
    assert float(slope) == pytest.approx(float(exact_slope), rel=1e-9)


def test_force_surface_field_table_reuses_its_node_solves(surface):
    # the surface's table is built from the surface's own node solves (asinh-stretched
    # currents): exact at a node, within 1e-3 of the circuit between nodes and in both
    # regions beyond its current grid (odd in current, the saturated tangent past 3 A)
    table = surface.field.table
    assert table.current_scale is not None
    assert table.values.shape[:2] == surface.field.peak_field.shape
    u_max = np.arcsinh(3.0 / float(table.current_scale))
    node = float(table.current_scale) * np.sinh(u_max * 5 / (table.values.shape[1] - 1))
    currents = jnp.array([node, 0.013, 0.21, 0.77, 1.9, 2.8, -1.3])
    for x in (0.0, 0.0317):
        b_exact, b_surf = pole_field(NDS, x, currents), pole_field(surface, x, currents)
        np.testing.assert_allclose(b_surf[0], b_exact[0], rtol=1e-9 if x == 0.0 else 1e-3)
        np.testing.assert_allclose(b_surf, b_exact, rtol=1e-3)
    beyond = jnp.array([3.5, 4.0])
    np.testing.assert_allclose(pole_field(surface, 0.0, beyond), pole_field(NDS, 0.0, beyond),
                               rtol=0.02)  # fmt: skip
    edge = pole_field(surface, 0.0, jnp.array([3.0 - 1e-9, 3.0 + 1e-9]))
    assert abs(float(edge[1] - edge[0])) < 1e-8


def test_force_surface_is_the_solve_at_its_nodes(surface):
    assert isinstance(surface.field, ForceSurface)
    n_w = surface.field.coefficients.shape[2] + 1
    w_max = np.arcsinh(5.0 / 0.01)
    v_nodes = 0.01 * np.sinh(np.linspace(-w_max, w_max, n_w))[[10, 20, 30, 40]]
    # x = 0 is a travel node, 0 A and 3 A are current nodes
    exact = field_force(NDS, 0.0, v_nodes[:, None], jnp.array([0.0, 3.0])[None, :])
    approx = field_force(surface, 0.0, v_nodes[:, None], jnp.array([0.0, 3.0])[None, :])
    np.testing.assert_allclose(approx, exact, rtol=1e-9)


def test_force_surface_is_smooth_across_its_cells(surface):
    # the read's per-cell polynomials meet at every cell face with equal value and slope
    # (C¹; the coefficients of neighbouring cells are built independently), and at a node
    # its velocity and current slopes are the exact ones
    w_max = np.arcsinh(5.0 / 0.01)
    n_x, n_i = surface.field.peak_field.shape
    n_w = surface.field.coefficients.shape[2] + 1
    x_face = -0.075 + 0.15 * 17 / (n_x - 1)
    v_face = 0.01 * np.sinh(w_max * (2 * 29 / (n_w - 1) - 1))
    i_face = 0.3 * np.sinh(np.arcsinh(10.0) * 9 / (n_i - 1))
    point = np.array([x_face, v_face, i_face])
    force = jax.jit(lambda p: surface.field_force(p[0], p[1], p[2]))
    slope = jax.jit(jax.grad(lambda p: surface.field_force(p[0], p[1], p[2])))
    for axis in range(3):
        eps = np.zeros(3)
        eps[axis] = 1e-9 * max(abs(point[axis]), 1e-3)
        below, above = point - eps, point + eps
        np.testing.assert_allclose(force(above), force(below), rtol=1e-6)
        np.testing.assert_allclose(slope(above), slope(below), rtol=1e-5, atol=1e-6)
    # at the node, the slopes in velocity and current are the exact solve's (the node's
    # forward-mode derivatives, each in its own axis)
    exact = jax.grad(lambda p: NDS.field_force(p[0], p[1], p[2]))(jnp.asarray(point))
    np.testing.assert_allclose(slope(point)[1:], exact[1:], rtol=1e-6)


def test_force_surface_against_the_exact_slices(surface, table):
    xs = jnp.linspace(-0.045, 0.045, 7)[:, None, None]
    vs = jnp.array([-1.5, -0.4, -0.05, -0.012, -0.003, 0.001, 0.007, 0.03, 0.2, 1.0, 2.5])
    cs = jnp.array([0.0, 0.07, 0.35, 0.9, 1.6, 2.3, 2.95])[None, None, :]
    exact = np.asarray(field_force(table, xs, vs[None, :, None], cs))
    approx = np.asarray(field_force(surface, xs, vs[None, :, None], cs))
    np.testing.assert_allclose(approx, exact, rtol=0.05)
    # odd in velocity, even in current
    np.testing.assert_allclose(field_force(surface, xs, -vs[None, :, None], cs), -approx,
                               rtol=1e-9)  # fmt: skip
    np.testing.assert_allclose(field_force(surface, xs, vs[None, :, None], -cs), approx,
                               rtol=1e-12)  # fmt: skip
    # beyond the velocity grid it continues along the edge tangent (exact law ~linear there)
    far = field_force(surface, 0.0, jnp.array([6.0, -6.0]), 1.0)
    np.testing.assert_allclose(far, field_force(NDS, 0.0, jnp.array([6.0, -6.0]), 1.0),
                               rtol=0.02)  # fmt: skip
    # beyond the current grid the force saturates at the grid edge (below the exact solve,
    # whose yield law is flat beyond 1 T)
    f3, f5 = (float(field_force(surface, 0.0, 0.3, i)) for i in (3.0, 5.0))
    assert f5 == pytest.approx(f3, rel=1e-12)
    assert float(field_force(NDS, 0.0, 0.3, 3.0)) * 0.999 < f5 < float(
        field_force(NDS, 0.0, 0.3, 5.0)
    )


def test_force_surface_follows_the_geometry_and_refuses_unprepared():
    grid = NDS.force_surface(n_travel=9, n_current=6, n_velocity=17)
    assert isinstance(grid.field, TabulatedForce)
    with pytest.raises(ValueError, match="prepare"):
        grid.field_force(0.0, 0.3, 0.6)
    with pytest.raises(ValueError, match="n_velocity"):
        TabulatedForce(n_velocity=1)
    wider = eqx.tree_at(lambda m: m.gap_profile.cylinder_gap, grid, 2.2e-3).prepare()
    assert wider.field.coefficients.shape == (8, 5, 16, 4, 4, 4) and wider.prepare() is wider
    exact = eqx.tree_at(lambda m: m.gap_profile.cylinder_gap, NDS, 2.2e-3)
    v_node = 0.01 * np.sinh(np.arcsinh(500.0) * 4 / 8)  # a velocity node, x = 0, 0 A
    np.testing.assert_allclose(field_force(wider, 0.0, v_node, 0.0),
                               field_force(exact, 0.0, v_node, 0.0), rtol=1e-9)  # fmt: skip


def comfort(damper, roads, substeps=3):
    """Wk RMS [m/s²] of the quarter car with skyhook on each road."""
    engine = mr.engines.RK4Scan(substeps)
    return jax.vmap(lambda r: mr.simulate(CAR, damper, r, SKYHOOK, engine=engine, save=False)
                    .weighted_rms_acceleration)(roads)  # fmt: skip


def test_force_surface_comfort_within_half_a_percent_of_the_exact_slices():
    keys = jax.random.split(jax.random.key(3), 2)
    roads = [jax.vmap(lambda k, c=c: mr.roads.iso8608(c, speed=20.0, duration=1.5, dt=1e-3,
                                                      key=k))(keys) for c in "CD"]  # fmt: skip
    road = jax.tree.map(lambda *a: jnp.concatenate(a), *roads)
    n = mr.stable_substeps(CAR, NDS.force_surface(), 1e-3, SKYHOOK)
    assert n == mr.stable_substeps(CAR, NDS.tabulated(), 1e-3, SKYHOOK)
    run = eqx.filter_jit(comfort)
    old, new = np.asarray(run(NDS.tabulated(), road, n)), np.asarray(run(NDS.force_surface(),
                                                                           road, n))  # fmt: skip
    np.testing.assert_allclose(new, old, rtol=5e-3)


def test_force_surface_comfort_gradient_against_finite_differences():
    road = mr.roads.iso8608("C", speed=20.0, duration=0.6, dt=1e-3, key=jax.random.key(5))
    batch = jax.tree.map(lambda a: a[None], road)

    def loss(gap):
        d = eqx.tree_at(lambda m: m.gap_profile.cylinder_gap, NDS.force_surface(), gap)
        return comfort(d, batch)[0]

    gap0 = float(NDS.gap_profile.cylinder_gap)
    grad = float(jax.jit(jax.grad(loss))(gap0))
    fd = finite_difference(jax.jit(loss), gap0, rel_step=1e-5)
    assert grad == pytest.approx(fd, rel=1e-4)
    assert grad != 0.0
