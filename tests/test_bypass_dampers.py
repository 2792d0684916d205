"""Bypass-valve MR dampers: TwinTubeBypass (seed 002) and BypassAbsorber (seed 003)."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import flow, hydraulics, metrics, rig
from jaxmr.dampers.bypass_absorber import BypassAbsorber
from jaxmr.dampers.current import CurrentDynamics
from jaxmr.dampers.twin_tube import TwinTubeBypass
from jaxmr.engines import RK4Scan
from jaxmr.fluids import SEED003_FLUID, SaturatingYield
from jaxmr.magnetics import SaturatingFieldLaw

from .helpers import finite_difference

TWIN = TwinTubeBypass()
ABSORBER = BypassAbsorber()
SEED003_AREA = 0.24e-3  # seed 003 §3, m²
# rod diameter giving the seed's rounded A_p = 0.24e-3 m² on the Ø25 mm piston
SEED003_ROD = math.sqrt(0.025**2 - 4.0 * SEED003_AREA / math.pi)


@eqx.filter_jit
def forces(damper, x, v, i):
    """`damper.force` (stateless) broadcast over arrays."""
    x, v, i = jnp.broadcast_arrays(x, v, i)
    state = damper.init_state()
    return jnp.vectorize(lambda a, b, c: damper.force(a, b, c, state)[0])(x, v, i)


@eqx.filter_jit
def sine_loops(damper, t, x, v, currents):
    """Force histories and loop energies ∮F dx of one sine motion, vmapped over currents."""

    def one(current):
        hist = rig.prescribed_motion(damper, t, x, current, v=v, engine=RK4Scan(1))
        return hist.force, metrics.loop_energy(hist.x, hist.force)

    return jax.vmap(one)(currents)


def sine(amplitude, frequency=1.0, dt=2e-3):
    m = rig.sine_motion(amplitude, frequency, 1.0, dt)
    return m.t, m.x, m.v


# ----------------------------------------------------------------------------- shared


@pytest.mark.parametrize(
    "damper, amplitude, frequency, currents",
    [
        (TWIN, 0.015, 1.0, [0.0, 0.5, 1.0, 1.75]),
        (ABSORBER, 0.02, 2.0, [0.0, 0.3, 0.6, 1.2]),
    ],
    ids=["TwinTubeBypass", "BypassAbsorber"],
)
def test_dissipative_over_a_sine_loop(damper, amplitude, frequency, currents):
    t, x, v = sine(amplitude, frequency)
    f, energy = sine_loops(damper, t, x, v, jnp.asarray(currents))
    energy = np.asarray(energy)
    assert np.all(energy > 0.0)
    assert np.all(np.diff(energy) > 0.0)  # more current, more work per cycle
    # pointwise F·v ≥ 0 (inside the stroke, no gas force)
    assert np.all(np.asarray(f) * np.asarray(v)[None, :] >= -1e-9)


@pytest.mark.parametrize("damper", [TWIN, ABSORBER], ids=["TwinTubeBypass", "BypassAbsorber"])
def test_force_monotone_in_current_and_speed(damper):
    v = jnp.linspace(-0.5, 0.5, 201)
    i = jnp.linspace(0.0, 2.0, 9)
    f = np.asarray(forces(damper, 0.0, v[None, :], i[:, None]))
    scale = np.max(np.abs(f))
    assert np.all(np.diff(f, axis=1) >= -1e-9 * scale)  # increasing in v
    # |F| grows with the current at every speed
    assert np.all(np.diff(np.abs(f), axis=0) >= -1e-9 * scale)
    assert np.all(f[:, v > 0] > 0) and np.all(f[:, v < 0] < 0)


@pytest.mark.parametrize("damper", [TWIN, ABSORBER], ids=["TwinTubeBypass", "BypassAbsorber"])
def test_jit_and_vmap_over_currents(damper):
    currents = jnp.array([0.0, 0.4, 0.8, 1.2])
    batched = jax.vmap(lambda c: damper.force(0.001, 0.05, c, damper.init_state())[0])(currents)
    one_by_one = [float(forces(damper, 0.001, 0.05, c)) for c in currents]
    eager = float(damper.force(0.001, 0.05, 0.8, damper.init_state())[0])
    np.testing.assert_allclose(np.asarray(batched), one_by_one, rtol=1e-13)
    np.testing.assert_allclose(eager, one_by_one[2], rtol=1e-13)


# ----------------------------------------------------------------- TwinTubeBypass


def test_twin_tube_valve_law_is_seed_eq5():
    """ΔP_MR against eqs. 1–5 written out by hand."""
    d = TWIN
    q, i = 7.5e-5, 1.2
    eta, rho = d.fluid.viscosity, d.fluid.density
    h, r1, r2 = d.disk_gap, d.disk_inner_radius, d.disk_outer_radius
    tau = float(d.fluid.yield_stress(d.field_law(i)))
    vis_disk = 6 * eta * q / (math.pi * h**3) * math.log(r2 / r1)  # eq. 1
    vis_pas = 128 * eta * q * d.passage_length / (math.pi * d.passage_diameter**4)  # eq. 2
    mr = 2.85 * tau / h * (r2 - r1)  # eq. 3
    vbar = q / (math.pi * d.passage_diameter**2 / 4)
    minor = d.minor_loss * rho * vbar**2 / 2  # eq. 4
    expected = 2 * mr + vis_pas + 2 * vis_disk + minor  # eq. 5
    np.testing.assert_allclose(float(d.valve_pressure_drop(q, i)), expected, rtol=1e-12)
    np.testing.assert_allclose(float(d.valve_pressure_drop(-q, i)), -expected, rtol=1e-12)


def test_twin_tube_field_law_and_seed_forces():
    d = TWIN
    np.testing.assert_allclose(float(d.gap_flux_density(1.75)), 0.8, atol=1e-4)  # FE, Fig. 4
    t, x, v = sine(0.015)
    f, _ = sine_loops(d, t, x, v, jnp.array([0.0, 1.6]))
    f = np.asarray(f)
    off, on = (f[0].max(), -f[0].min()), (f[1].max(), -f[1].min())
    # seed 002 Fig. 9: "almost 1 kN" at 0 A, 9 kN at 1.6 A (15 mm, 1 Hz)
    assert all(900.0 < p < 1050.0 for p in off), off
    assert all(8000.0 < p < 9500.0 for p in on), on
    # seed 002 Fig. 13 (0.03 m/s): ≈ 300 N at 0 A, 5440 N after the step to 1 A
    f0, f1 = np.asarray(forces(d, 0.0, 0.03, jnp.array([0.0, 1.0])))
    assert 250.0 < f0 < 450.0 and 4900.0 < f1 < 6500.0, (f0, f1)


def test_twin_tube_asymmetry_present_at_0A_and_shrinks_with_current():
    t, x, v = sine(0.015)
    currents = jnp.array([0.0, 1.0, 1.75])
    f, _ = sine_loops(TWIN, t, x, v, currents)
    eps = np.asarray(metrics.force_asymmetry(f))
    assert eps[0] > 0.005  # seed 002 Fig. 11: largest at 0 A
    assert eps[0] > eps[1] > eps[2]
    assert eps[2] < 0.5 * eps[0]
    f = np.asarray(f)
    assert -f[0].min() > f[0].max()  # compression (piston valve) is the stronger stroke


def test_twin_tube_with_gas_charge_matches_seed_asymmetry_levels():
    """Seed 002 Fig. 11: ≈ 4 % (15 mm) and ≈ 3 % (25 mm) at 0 A, ≈ 1 % with current."""
    d = eqx.tree_at(lambda m: m.reservoir_pressure, TWIN, 30e3)
    eps = {}
    for amplitude in (0.015, 0.025):
        t, x, v = sine(amplitude)
        f, energy = sine_loops(d, t, x, v, jnp.array([0.0, 1.6]))
        eps[amplitude] = np.asarray(metrics.force_asymmetry(f))
        assert np.all(np.asarray(energy) > 0)  # the gas force stores, it does not dissipate
    assert 0.03 < eps[0.015][0] < 0.05, eps
    assert 0.02 < eps[0.025][0] < 0.04, eps
    assert eps[0.025][0] < eps[0.015][0]
    assert eps[0.015][1] < 0.015 and eps[0.025][1] < 0.015, eps


def test_twin_tube_symmetric_design_of_eq11_has_no_asymmetry_and_is_eq12():
    """D = √2 d and equal check valves: F(−v) = −F(v); F = ΔP_MR A_rod + F_val (eq. 12)."""
    d = TwinTubeBypass(piston_diameter=math.sqrt(2.0) * 0.0354, foot_valve_area=1.2e-4)
    v = jnp.linspace(0.02, 0.3, 15)
    fp = np.asarray(forces(d, 0.0, v, 1.0))
    fm = np.asarray(forces(d, 0.0, -v, 1.0))
    np.testing.assert_allclose(fm, -fp, rtol=1e-12)
    q = d.rod_area * v
    valve = hydraulics.orifice_pressure_drop(d.piston_area * v, 1.2e-4, 0.7, d.fluid.density)
    eq12 = d.valve_pressure_drop(q, 1.0) * d.rod_area + valve * d.piston_area + d.friction(v)
    np.testing.assert_allclose(fp, np.asarray(eq12), rtol=1e-12)


def test_twin_tube_exact_disks_bound_the_seed_coefficient():
    """Exact radial Bingham flow has c ∈ [2, 3]; c = 2.85 lies within, so forces bracket."""
    exact = TwinTubeBypass(exact_disks=True)
    c2 = eqx.tree_at(lambda m: m.yield_coefficient, TWIN, 2.0)
    c3 = eqx.tree_at(lambda m: m.yield_coefficient, TWIN, 3.0)
    v = jnp.array([0.01, 0.1, 1.0])
    fe, f2, f3 = (np.asarray(forces(m, 0.0, v, 1.5)) for m in (exact, c2, c3))
    assert np.all(f2 <= fe) and np.all(fe <= f3)


def test_twin_tube_gradient_of_loop_energy_matches_finite_differences():
    t, x, v = sine(0.015, dt=5e-3)

    @jax.jit
    def energy(p):
        d = eqx.tree_at(
            lambda m: (m.disk_gap, m.disk_inner_radius, m.disk_outer_radius),
            TWIN,
            (p[0], p[1], p[2]),
        )
        hist = rig.prescribed_motion(d, t, x, 1.0, v=v, engine=RK4Scan(1))
        return metrics.loop_energy(hist.x, hist.force)

    p0 = jnp.array([TWIN.disk_gap, TWIN.disk_inner_radius, TWIN.disk_outer_radius])
    g = np.asarray(jax.jit(jax.grad(energy))(p0))
    fd = finite_difference(energy, p0)
    np.testing.assert_allclose(g, fd, rtol=1e-5)
    assert g[0] < 0 and g[1] < 0 and g[2] > 0  # wider gap, bigger hole: less; bigger disk: more


def test_twin_tube_driver_uses_the_coil_resistance():
    d = TwinTubeBypass(driver=CurrentDynamics(resistance=1.0, inductance=0.05))
    assert d.init_state().shape == (4,)
    assert float(d.current_dynamics().resistance) == 10.0
    assert TWIN.current_dynamics() is None and TWIN.init_state().shape == (0,)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(rod_diameter=0.05), "rod_diameter"),
        (dict(disk_gap=0.0), "disk_gap"),
        (dict(disk_gap=-1e-3), "disk_gap"),
        (dict(disk_inner_radius=0.06), "disk_inner_radius"),
        (dict(disk_inner_radius=0.0), "disk_inner_radius"),
        (dict(discharge_coefficient=1.5), "discharge_coefficient"),
        (dict(foot_valve_area=0.0), "foot_valve_area"),
        (dict(passage_diameter=-0.01), "passage_diameter"),
        (dict(velocity_smoothing=0.0), "velocity_smoothing"),
    ],
)
def test_twin_tube_bad_geometry_raises(kwargs, name):
    with pytest.raises(ValueError, match=name):
        TwinTubeBypass(**kwargs)


# ----------------------------------------------------------------- BypassAbsorber


def _seed003_absorber(gap=0.5e-3):
    """Seed 003 §3 exactly: A_p = 0.24e-3 m², τ = 50 kPa at the applied (saturating) field."""
    fluid = eqx.tree_at(lambda f: f.yield_law, SEED003_FLUID, SaturatingYield(50e3, 1e-3))
    return BypassAbsorber(fluid=fluid, rod_diameter=SEED003_ROD, gap=gap, velocity_smoothing=1e-4)


@pytest.mark.parametrize("gap, low, high", [(0.5e-3, 576.0, 864.0), (0.25e-3, 1152.0, 1728.0)])
def test_absorber_yield_force_lies_in_seed_c2_to_c3_range(gap, low, high):
    """Seed 003 §3: F_τ = c τ l_τ A_p / h from 576 N (c = 2) to 864 N (c = 3) at h = 0.5 mm."""
    d = _seed003_absorber(gap)
    np.testing.assert_allclose(float(d.piston_area), SEED003_AREA, rtol=1e-12)
    for c, target in ((2.0, low), (3.0, high)):
        f = flow.valve_yield_force(SEED003_AREA, gap, 0.012, 50e3, coefficient=c)
        np.testing.assert_allclose(float(f), target, rtol=1e-12)
    v = jnp.array([2e-3, 0.02, 0.2, 1.0, 5.0, 100.0])
    f_tau = np.asarray(jax.vmap(lambda s: d.valve_force(s, 1.0) - d.valve_force(s, 0.0))(v))
    assert np.all(np.diff(f_tau) > 0)  # c rises with the flow
    assert np.all((f_tau > low) & (f_tau < high))
    assert f_tau[0] < 1.05 * low  # low speed: c → 2
    assert f_tau[-1] > 0.97 * high  # high speed: c → 3


def test_absorber_viscous_force_is_seed_eq8():
    """0 A valve force at 1 m/s: 12 μ A_p² l v / (h³ w) = 847 N (seed 003 prints 864 N)."""
    d = _seed003_absorber()
    f = float(d.valve_force(1.0, 0.0))
    eq8 = float(flow.valve_viscous_force(1.0, SEED003_AREA, 0.5e-3, 0.094, 0.036, 0.4))
    np.testing.assert_allclose(f, eq8, rtol=1e-12)
    np.testing.assert_allclose(f, 847.0, atol=1.0)
    d25 = _seed003_absorber(0.25e-3)
    np.testing.assert_allclose(float(d25.valve_force(1.0, 0.0)), 6777.0, atol=2.0)


def test_absorber_reference_against_seed_measurements():
    d = ABSORBER
    v = jnp.array([0.02, 0.05, 0.08])
    f0 = np.asarray(forces(d, 0.0, v, 0.0))
    f1 = np.asarray(forces(d, 0.0, v, 1.0))
    # 0 A: seed 003 Fig. 13a ≈ 200 N, §5 ≈ 250 N, eq. 12 267–316 N
    assert np.all((f0 > 200.0) & (f0 < 320.0)), f0
    # 1 A, h = 0.5 mm: Fig. 13a ≈ 900 N maximum; eq. 12: 250 + 830 v + 500 √1
    assert np.all((f1 > 650.0) & (f1 < 950.0)), f1
    # eq. 12's MR term k_τ √i = 500 √i N at 0.09 m/s (the fit the field law was made to)
    i = jnp.array([0.25, 0.5, 1.0, 1.2])
    f_tau = np.asarray(forces(d, 0.0, 0.09, i) - forces(d, 0.0, 0.09, 0.0))
    np.testing.assert_allclose(f_tau, 500.0 * np.sqrt(np.asarray(i)), rtol=0.25)


def test_absorber_end_stop():
    d = ABSORBER
    half = 0.5 * d.stroke
    np.testing.assert_allclose(float(d.end_stop_force(half + 5e-4)), 1e8 * 5e-4, rtol=1e-6)
    np.testing.assert_allclose(float(d.end_stop_force(-half - 5e-4)), -1e8 * 5e-4, rtol=1e-6)
    assert abs(float(d.end_stop_force(half - 1e-4))) < 0.05
    x = jnp.linspace(-half + 5e-4, half - 5e-4, 11)
    inside = np.asarray(forces(d, x, 0.1, 1.0))
    np.testing.assert_allclose(inside, inside[5], rtol=1e-9)  # no position dependence inside
    # a loop past the stops: large force, but the stop is elastic (no extra work per cycle)
    t, xs, vs = sine(half + 5e-4, frequency=2.0, dt=1e-3)
    free = eqx.tree_at(lambda m: m.stop_stiffness, d, 0.0)
    f_stop, e_stop = sine_loops(d, t, xs, vs, jnp.array([0.5]))
    _, e_free = sine_loops(free, t, xs, vs, jnp.array([0.5]))
    assert float(jnp.max(f_stop)) > 2e4
    np.testing.assert_allclose(float(e_stop[0]), float(e_free[0]), rtol=2e-3)


def test_absorber_gradient_of_loop_energy_matches_finite_differences():
    t, x, v = sine(0.02, frequency=2.0, dt=5e-3)

    @jax.jit
    def energy(p):
        d = eqx.tree_at(
            lambda m: (m.gap, m.valve_mean_radius, m.active_length), ABSORBER, (p[0], p[1], p[2])
        )
        hist = rig.prescribed_motion(d, t, x, 0.8, v=v, engine=RK4Scan(1))
        return metrics.loop_energy(hist.x, hist.force)

    p0 = jnp.array([ABSORBER.gap, ABSORBER.valve_mean_radius, ABSORBER.active_length])
    g = np.asarray(jax.jit(jax.grad(energy))(p0))
    fd = finite_difference(energy, p0)
    np.testing.assert_allclose(g, fd, rtol=1e-5)
    assert g[0] < 0 and g[1] < 0 and g[2] > 0


def test_absorber_driver_gives_seed003_reaction_time():
    """Seed 003 Fig. 14 (0.09 m/s, current step): 3–4 ms delay, ≈ 10 ms to 90 %."""
    driver = CurrentDynamics(resistance=5.0, inductance=0.015, chain_delay=3e-3)
    d = BypassAbsorber(driver=driver)
    assert d.init_state().shape == (4,)
    dt = 2.5e-4
    t = np.arange(161, dtype=float) * dt
    x = -0.03 + 0.09 * t
    step = rig.current_step(t, 0.005, 0.0, 1.0)
    f = rig.prescribed_motion(d, t, x, step, v=jnp.full(t.shape, 0.09), engine=RK4Scan(10)).force
    delay = float(metrics.response_time(t, f, t_step=0.005, level=0.1))
    rise = float(metrics.response_time(t, f, t_step=0.005, level=0.9))
    assert 1e-3 < delay < 6e-3 and 6e-3 < rise < 16e-3, (delay, rise)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(rod_diameter=0.025), "rod_diameter"),
        (dict(gap=0.0), "gap"),
        (dict(gap=0.02), "gap"),
        (dict(active_length=0.05), "active_length"),
        (dict(gap_length=-0.036), "gap_length"),
        (dict(stroke=0.0), "stroke"),
        (dict(stop_smoothing=0.0), "stop_smoothing"),
    ],
)
def test_absorber_bad_geometry_raises(kwargs, name):
    with pytest.raises(ValueError, match=name):
        BypassAbsorber(**kwargs)


def test_field_law_is_linear_then_saturates():
    law = SaturatingFieldLaw(gain=0.5, saturation=2.0)
    np.testing.assert_allclose(float(law(0.1)), 0.05, rtol=1e-5)
    np.testing.assert_allclose(float(law(-0.1)), -0.05, rtol=1e-5)
    assert 1.99 < float(law(100.0)) <= 2.0
    with pytest.raises(ValueError, match="gain"):
        SaturatingFieldLaw(gain=0.0)


@pytest.mark.parametrize("damper", [TWIN, ABSORBER], ids=["TwinTubeBypass", "BypassAbsorber"])
def test_gradients_finite_at_rest(damper):
    """No NaN gradients at v = 0, x = 0, i = 0, w.r.t. inputs and fields."""
    f = lambda m, v, i: m.force(0.0, v, i, m.init_state())[0]
    dv, di = jax.grad(lambda v, i: f(damper, v, i), argnums=(0, 1))(0.0, 0.0)
    arrays = jax.tree.map(lambda a: jnp.asarray(a) if type(a) is float else a, damper)
    g = eqx.filter_grad(lambda m: f(m, 0.0, 0.0) + f(m, 0.02, 0.5))(arrays)
    leaves = [np.asarray(a) for a in jax.tree.leaves(eqx.filter(g, eqx.is_inexact_array))]
    assert np.isfinite(float(dv)) and float(dv) > 0 and np.isfinite(float(di))
    assert len(leaves) > 10 and all(np.all(np.isfinite(a)) for a in leaves)
