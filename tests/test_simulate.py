"""`simulate`: both engines against exact linear theory, each other, SciPy-free oracles."""

import math

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxmr as mr
from jaxmr.engines import Diffrax, RK4Scan
from jaxmr.simulate import stable_substeps

from .helpers import finite_difference

CAR = mr.QuarterCar(sprung_mass=300.0, unsprung_mass=40.0, spring_stiffness=20e3,
                    tyre_stiffness=200e3)  # fmt: skip
LINEAR = mr.dampers.Linear(damping=1500.0)


def accel_transfer(car, c, f):
    """Exact sprung-acceleration / road-height transfer function of the linear quarter car."""
    w = 2 * np.pi * np.asarray(f, dtype=float)
    ms, mu, ks, kt = car.sprung_mass, car.unsprung_mass, car.spring_stiffness, car.tyre_stiffness
    out = []
    for wi in np.atleast_1d(w):
        a = np.array(
            [
                [-ms * wi**2 + 1j * wi * c + ks, -(1j * wi * c + ks)],
                [-(1j * wi * c + ks), -mu * wi**2 + 1j * wi * c + ks + kt],
            ]
        )
        zs, _ = np.linalg.solve(a, np.array([0.0, kt]))
        out.append(-(wi**2) * zs)
    return np.array(out)


@eqx.filter_jit
def run(car, damper, road, controller=None, substeps=1, save=True):
    return mr.simulate(car, damper, road, controller, engine=RK4Scan(substeps), save=save)


def harmonic_amplitude(t, y, f):
    c = np.mean(y * np.cos(2 * np.pi * f * t)) * 2
    s = np.mean(y * np.sin(2 * np.pi * f * t)) * 2
    return math.hypot(c, s)


@pytest.mark.parametrize("f", [0.8, 1.3, 4.0, 11.0])
def test_sine_amplitude_ratio_matches_transfer_function(f):
    amp = 0.01
    road = mr.roads.sine(amplitude=amp, frequency=f, duration=8.0, dt=1e-3)
    out = run(CAR, LINEAR, road)
    t, a = np.asarray(out.t), np.asarray(out.sprung_acceleration)
    n_cycles = int(4.0 * f)
    keep = t >= t[-1] - n_cycles / f
    measured = harmonic_amplitude(t[keep], a[keep], f) / amp
    exact = abs(accel_transfer(CAR, 1500.0, f)[0])
    assert measured == pytest.approx(exact, rel=0.01)


def test_iso_road_rms_matches_frequency_domain_integral():
    speed, n_roads, duration, skip = 20.0, 8, 24.0, 4.0
    keys = jax.random.split(jax.random.key(1), n_roads)
    roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=speed, duration=duration, dt=2e-3,
                                                key=k))(keys)  # fmt: skip
    outs = eqx.filter_jit(jax.vmap(lambda r: mr.simulate(CAR, LINEAR, r, engine=RK4Scan(1))))(roads)
    t = np.asarray(outs.t[0])
    ms = np.mean(np.asarray(outs.sprung_acceleration)[:, t >= skip] ** 2, axis=1)
    # ∫ |H_a(f)|² G_t(f) df with the temporal PSD G_t(f) = G_d(f/V)/V over the ISO band
    n = np.geomspace(0.011, 2.83, 20000)
    g = np.asarray(mr.roads.iso8608_psd(jnp.asarray(n), "C"))
    h2 = np.abs(accel_transfer(CAR, 1500.0, n * speed)) ** 2
    exact = np.trapezoid(h2 * g, n)
    err = 4 * ms.std(ddof=1) / math.sqrt(n_roads)
    assert abs(ms.mean() - exact) < err + 0.02 * exact


def test_engines_agree_on_a_nonlinear_damper_with_control():
    nds = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01).tabulated()
    road = mr.roads.bump(height=0.05, length=2.0, speed=10.0, duration=1.5, dt=1e-3)
    sky = mr.control.Controller(mr.control.Skyhook(gain=15.0))
    n = stable_substeps(CAR, nds, road.dt, sky)
    fixed = run(CAR, nds, road, sky, substeps=4 * n)
    default = run(CAR, nds, road, sky, substeps=n)
    adaptive = eqx.filter_jit(
        lambda: mr.simulate(CAR, nds, road, sky, engine=Diffrax(
            stepsize_controller=diffrax.PIDController(rtol=1e-9, atol=1e-11, dtmax=road.dt)))
    )()  # fmt: skip
    scale = float(np.max(np.abs(np.asarray(adaptive.sprung_acceleration))))
    # At the stability step the velocity reversals (the seal friction's 1 mm/s tanh) are
    # resolved to about 2 % of the peak locally; the integrated metrics to 1e-3. At a quarter
    # of that step the whole history agrees with the adaptive reference to 1e-3 of the peak.
    np.testing.assert_allclose(fixed.sprung_acceleration, adaptive.sprung_acceleration,
                               atol=1e-3 * scale)  # fmt: skip
    np.testing.assert_allclose(default.sprung_acceleration, adaptive.sprung_acceleration,
                               atol=2e-2 * scale)  # fmt: skip
    assert adaptive.result == mr.engines.RESULTS.successful
    for ours, ref in zip(jax.tree.leaves(default.integrals), jax.tree.leaves(adaptive.integrals),
                         strict=True):  # fmt: skip
        np.testing.assert_allclose(ours, ref, rtol=1e-3)


def test_fixed_step_engine_is_fourth_order():
    def final_state(dt):
        road = mr.roads.sine(amplitude=0.01, frequency=2.0, duration=1.0, dt=dt)
        return np.asarray(run(CAR, LINEAR, road, save=False).final_state.vehicle)

    ref = final_state(1.25e-4)
    dts = [4e-3, 2e-3, 1e-3]
    errs = [np.linalg.norm(final_state(dt) - ref) for dt in dts]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 3.5) & (orders < 4.6)), orders


def test_wk_states_equal_post_processing_of_the_saved_signal():
    road = mr.roads.iso8608("D", speed=15.0, duration=6.0, dt=1e-3, key=jax.random.key(3))
    out = run(CAR, LINEAR, road)
    post = float(mr.metrics.weighted_rms(out.sprung_acceleration, road.dt))
    assert float(out.weighted_rms_acceleration) == pytest.approx(post, rel=2e-3)
    assert float(out.rms_acceleration) == pytest.approx(
        float(mr.metrics.rms(out.sprung_acceleration)), rel=2e-3
    )


def test_gradients_through_simulate_match_finite_differences_under_vmap():
    road_keys = jax.random.split(jax.random.key(5), 2)
    roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=1.0, dt=1e-3,
                                                key=k))(road_keys)  # fmt: skip
    base = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01)
    sky = mr.control.Controller(mr.control.Skyhook(gain=15.0))
    n = stable_substeps(CAR, base, 1e-3, sky)

    def loss(p):
        prof = eqx.tree_at(lambda g: g.cylinder_gap, base.gap_profile, p[0])
        d = eqx.tree_at(lambda m: (m.gap_profile, m.wire_diameter), base, (prof, p[1]))
        c = eqx.tree_at(lambda s: s.law.gain, sky, p[2])
        d = d.tabulated(n_travel=9, n_current=6)
        out = jax.vmap(lambda r: mr.simulate(CAR, d, r, c, engine=RK4Scan(n), save=False))(roads)
        return jnp.mean(out.weighted_rms_acceleration)

    p = jnp.array([1.97e-3, 0.384e-3, 15.0])
    g = np.asarray(jax.jit(jax.grad(loss))(p))
    fd = finite_difference(jax.jit(loss), p, rel_step=1e-6)
    np.testing.assert_allclose(g, fd, rtol=1e-4)


def test_rk4scan_layouts_agree_in_value_and_gradient():
    """`RK4Scan(flat=True)` (one scan step per sub-step), `flat=False` (a loop of sub-steps
    in each interval's scan step) and the saved-state scan do the same arithmetic: the
    same metrics and gradient under vmap, to rounding."""
    roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=0.5, dt=1e-3,
                                                key=k))(jax.random.split(jax.random.key(3), 2))
    base = mr.hysteresis.Bingham()
    sky = mr.control.Controller(mr.control.Skyhook(gain=20.0), max_current=2.0)
    n = stable_substeps(CAR, base, 1e-3, sky)
    assert n >= 2

    def loss(p, flat, save):
        d = eqx.tree_at(lambda m: m.c0_a, base, p[0])
        c = eqx.tree_at(lambda s: s.law.gain, sky, p[1])
        engine = RK4Scan(n, flat=flat)
        out = jax.vmap(lambda r: mr.simulate(CAR, d, r, c, engine=engine, save=save))(roads)
        return jnp.mean(out.weighted_rms_acceleration + out.tyre_load_ratio)

    p = jnp.array([1400.0, 20.0])
    f = eqx.filter_jit(jax.value_and_grad(loss))
    (v_flat, g_flat), (v_loop, g_loop), (v_saved, g_saved) = (
        f(p, True, False), f(p, False, False), f(p, True, True))  # fmt: skip
    assert float(v_flat) == pytest.approx(float(v_loop), rel=1e-13)
    assert float(v_flat) == pytest.approx(float(v_saved), rel=1e-13)
    assert np.all(np.abs(np.asarray(g_flat)) > 0)
    np.testing.assert_allclose(g_flat, g_loop, rtol=1e-11)
    np.testing.assert_allclose(g_flat, g_saved, rtol=1e-11)


def test_switching_controller_gradients_are_finite():
    road = mr.roads.sine(amplitude=0.02, frequency=1.5, duration=1.0, dt=1e-3)
    damper = mr.dampers.MixedMode(velocity_smoothing=0.01).tabulated(n_travel=9, n_current=6)

    def loss(p):
        law = mr.control.OnOffSkyhook(on_current=p[0], switch_scale=p[1])
        c = mr.control.Controller(law, max_current=p[0])
        return mr.simulate(CAR, damper, road, c, engine=RK4Scan(4), save=False).vdv

    g = jax.jit(jax.grad(loss))(jnp.array([2.0, 0.01]))
    assert np.all(np.isfinite(np.asarray(g))) and float(jnp.abs(g[0])) > 0


_SLOW = pytest.mark.slow


@pytest.mark.parametrize(
    "damper",
    [
        pytest.param(LINEAR, id="Linear"),
        pytest.param(mr.dampers.DisplacementSensitive().tabulated(), id="DisplacementSensitive"),
        pytest.param(mr.dampers.MixedMode().tabulated(), id="MixedMode", marks=_SLOW),
        pytest.param(mr.dampers.FlowMode().tabulated(), id="FlowMode", marks=_SLOW),
        pytest.param(mr.dampers.TwinTubeBypass(), id="TwinTubeBypass", marks=_SLOW),
        pytest.param(mr.dampers.BypassAbsorber(), id="BypassAbsorber", marks=_SLOW),
        pytest.param(mr.hysteresis.Bingham(), id="Bingham", marks=_SLOW),
        pytest.param(mr.hysteresis.Dahl(), id="Dahl", marks=_SLOW),
        pytest.param(mr.hysteresis.BoucWen(), id="BoucWen"),
        pytest.param(mr.hysteresis.SpencerBoucWen.spencer1997(), id="Spencer"),
        pytest.param(mr.hysteresis.ElastomerBoucWen(), id="ElastomerBoucWen", marks=_SLOW),
    ],
)
def test_default_step_is_converged_for_every_damper(damper):
    # `stable_substeps` bounds the explicit step by the damper's slopes at rest; the metrics
    # then change by less than 1 % (the smoothing budget) when it is halved.
    road = mr.roads.iso8608("D", speed=20.0, duration=1.0, dt=1e-3, key=jax.random.key(7))
    ctrl = mr.control.Controller(mr.control.Constant(current=1.0))
    n = stable_substeps(CAR, damper, road.dt, ctrl)
    coarse = run(CAR, damper, road, ctrl, substeps=n, save=False)
    fine = run(CAR, damper, road, ctrl, substeps=2 * n, save=False)
    for name in ("weighted_rms_acceleration", "travel_rms", "tyre_load_ratio"):
        assert float(getattr(coarse, name)) == pytest.approx(float(getattr(fine, name)),
                                                             rel=1e-2), name  # fmt: skip


def test_bad_arguments_raise():
    road = mr.roads.sine(amplitude=0.01, frequency=1.0, duration=0.1, dt=1e-3)
    with pytest.raises(ValueError, match="engine"):
        mr.simulate(CAR, LINEAR, road, engine="euler")
    with pytest.raises(ValueError, match="substeps"):
        mr.simulate(CAR, LINEAR, road, engine=RK4Scan(0))
    with pytest.raises(ValueError, match="sprung_mass"):
        mr.QuarterCar(sprung_mass=-1.0)
    with pytest.raises(ValueError, match="tyre_stiffness"):
        mr.QuarterCar(tyre_stiffness=0.0)


def test_a_nan_road_is_reported_not_returned_silently():
    road = mr.roads.sine(amplitude=0.01, frequency=1.0, duration=0.2, dt=1e-3)
    bad = eqx.tree_at(lambda r: r.height, road, road.height.at[50].set(jnp.nan))
    out = run(CAR, LINEAR, bad, save=False)
    assert not np.isfinite(float(out.weighted_rms_acceleration))
    assert out.result == mr.engines.RESULTS.nonfinite_state
    assert run(CAR, LINEAR, road, save=False).result == mr.engines.RESULTS.successful


def test_default_engine_works_on_roads_built_inside_jit():
    # the natural batched call: concrete car, damper and controller, roads drawn inside jit
    nds = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01).tabulated(
        n_travel=9, n_current=6
    )
    sky = mr.control.Skyhook(gain=15.0)

    def comfort(key):
        road = mr.roads.iso8608("C", speed=20.0, duration=0.3, dt=1e-3, key=key)
        return mr.simulate(CAR, nds, road, sky, save=False).weighted_rms_acceleration

    keys = jax.random.split(jax.random.key(1), 2)
    batched = jax.jit(jax.vmap(comfort))(keys)
    n = stable_substeps(CAR, nds, 1e-3, sky)
    for k, value in zip(keys, batched, strict=True):
        road = mr.roads.iso8608("C", speed=20.0, duration=0.3, dt=1e-3, key=k)
        one = mr.simulate(CAR, nds, road, sky, engine=RK4Scan(n), save=False)
        assert float(value) == pytest.approx(float(one.weighted_rms_acceleration), rel=1e-10)
    # a traced damper cannot be probed: the error says what to pass
    with pytest.raises(ValueError, match="engine=jaxmr.engines.RK4Scan"):
        jax.jit(lambda c: comfort_of(mr.dampers.Linear(damping=c)))(1500.0)


def comfort_of(damper):
    road = mr.roads.sine(amplitude=0.01, frequency=1.0, duration=0.1, dt=1e-3)
    return mr.simulate(CAR, damper, road).weighted_rms_acceleration


@pytest.mark.parametrize("engine", [RK4Scan(substeps=1), RK4Scan(substeps=3), Diffrax()])
def test_sampled_input_is_the_hermite_interpolant_integrated_exactly(engine):
    """An engine's sampled input between samples is the cubic Hermite interpolant of its
    values and rates, so a cubic input is reproduced exactly; integrating y' = (u, u')
    (RK4's Simpson weights are exact for cubics) gives u(t) − u(0) and u'(t) − u'(0) at
    every sample on a non-uniform grid, for a PyTree input."""
    ts = jnp.array([0.0, 0.1, 0.25, 0.3, 0.55, 0.6])
    c = (0.3, -1.2, 2.0, 4.0)
    u = lambda t: c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3
    du = lambda t: c[1] + 2 * c[2] * t + 3 * c[3] * t**2
    d2u = lambda t: 2 * c[2] + 6 * c[3] * t
    inputs = mr.engines.Samples({"a": u(ts), "b": 2 * du(ts)}, {"a": du(ts), "b": 2 * d2u(ts)})
    field = lambda t, y, w: jnp.stack([w[1]["a"], w[0]["b"]])
    traj = engine.integrate(field, jnp.zeros(2), ts, save=True, inputs=inputs)
    expected = jnp.stack([u(ts) - u(ts[0]), 2 * (u(ts) - u(ts[0]))], axis=-1)
    np.testing.assert_allclose(traj.states, expected, atol=1e-11)
    assert traj.result == mr.engines.RESULTS.successful


def test_throw_raises_the_result_message_and_refuses_coarse_roads():
    road = mr.roads.sine(amplitude=0.01, frequency=1.0, duration=0.2, dt=1e-3)
    bad = eqx.tree_at(lambda r: r.height, road, road.height.at[50].set(jnp.nan))
    engine = RK4Scan(substeps=1)
    sim = eqx.filter_jit(lambda r: mr.simulate(CAR, LINEAR, r, engine=engine, save=False,
                                               throw=True).weighted_rms_acceleration)  # fmt: skip
    assert math.isfinite(float(sim(road)))
    with pytest.raises(Exception, match="NaN or infinite"):
        float(sim(bad))
    coarse = mr.roads.sine(amplitude=0.01, frequency=1.0, duration=2.0, dt=0.05)
    with pytest.raises(ValueError, match="road dt must lie in"):
        mr.simulate(CAR, LINEAR, coarse, engine=engine)


def test_default_step_resolves_the_comfort_filter_poles():
    """Wk's 100 Hz band limit (a pole at 628 rad/s) needs an RK4 step below 2.5/628 s: at
    5 ms samples a linear car alone would take one step and diverge in the filter."""
    road = mr.roads.iso8608("C", speed=20.0, duration=2.0, dt=5e-3, key=jax.random.key(0))
    n = stable_substeps(CAR, LINEAR, 5e-3)
    assert n >= math.ceil(5e-3 / (0.7 * 2.5 / 628.3))
    out = mr.simulate(CAR, LINEAR, road, save=False)
    assert out.result == mr.engines.RESULTS.successful
    fine = mr.simulate(CAR, LINEAR, road, engine=RK4Scan(substeps=4 * n), save=False)
    assert float(out.weighted_rms_acceleration) == pytest.approx(
        float(fine.weighted_rms_acceleration), rel=1e-4)
