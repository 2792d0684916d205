"""The virtual rig: motions, convergence of the integration, grad/jit/vmap."""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import assert_grad_matches_fd

from jaxmr import hysteresis as hy
from jaxmr import rig
from jaxmr.dampers.linear import Linear
from jaxmr.engines import RK4Scan


def _energy(hist):
    """∫ F v dt over the whole history (trapezoid) [J]; differentiable."""
    p = hist.force * hist.v
    return jnp.sum(0.5 * (p[1:] + p[:-1]) * (hist.t[1:] - hist.t[:-1]))


# ---------------------------------------------------------------------------------------
# Motions


def test_sine_motion_grid():
    m = rig.sine_motion(0.015, 1.0, 2, 1e-3)  # seed 002
    assert isinstance(m.t, np.ndarray) and m.t.shape == (2001,)
    assert m.t[-1] == pytest.approx(2.0, abs=1e-12)
    np.testing.assert_allclose(m.x, 0.015 * np.sin(2 * np.pi * m.t), atol=1e-15)
    np.testing.assert_allclose(m.v, 0.015 * 2 * np.pi * np.cos(2 * np.pi * m.t), atol=1e-15)


def test_triangle_motion_seed000():
    amplitude, speed, dt = 0.06, 0.016, 1e-3
    m = rig.triangle_motion(amplitude, speed, 1, dt)
    tau = 0.005 * 4 * amplitude / speed
    x, v = np.asarray(m.x), np.asarray(m.v)
    assert m.t[-1] == pytest.approx(4 * amplitude / speed + tau, abs=dt)
    miss = speed * (dt / 2) ** 2 / tau  # the peaks fall between samples
    assert amplitude - miss <= np.max(x) <= amplitude
    assert -amplitude <= np.min(x) <= -amplitude + miss
    assert abs(x[0]) < 1e-15 and abs(x[-1]) < 1e-6
    assert v[0] == pytest.approx(speed)
    at_speed = np.isclose(np.abs(v), speed, rtol=1e-12)
    assert np.mean(at_speed) > 0.985  # 99 % of the cycle at exactly 0.016 m/s
    assert np.max(np.abs(np.diff(v))) <= 2 * speed * dt / tau * (1 + 1e-9)  # continuous
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    np.testing.assert_allclose(integral, x, atol=speed * dt**2 / tau)  # x, v consistent
    with pytest.raises(ValueError, match="corner_time"):
        rig.triangle_motion(amplitude, speed, 1, dt, corner_time=20.0)


def test_triangle_through_bingham():
    """At constant speed a Bingham damper gives f_c + c0 V (seed 000's test motion)."""
    m = rig.triangle_motion(0.06, 0.016, 1, 5e-3)
    model = hy.Bingham()
    hist = rig.prescribed_motion(model, m.t, m.x, 1.0, v=m.v)
    at_speed = np.isclose(np.asarray(m.v), 0.016, rtol=1e-12)
    expected = (126 + 662) * np.tanh(16.0) + 1400 * 0.016
    np.testing.assert_allclose(np.asarray(hist.force)[at_speed], expected, rtol=1e-12)
    assert hist.state.shape == (m.t.shape[0], 0)


def test_current_step_drives_spencer_filter():
    """u follows the first-order lag of the commanded ramp exactly (to RK4 accuracy)."""
    t = np.arange(0, 0.1 + 1e-12, 1e-3)
    t_step, rise, volts = 0.02, 0.01, 2.0
    cmd = rig.current_step(t, t_step, 0.0, volts, rise_time=rise)
    assert float(cmd[0]) == 0.0 and float(cmd[-1]) == volts
    assert float(cmd[25]) == pytest.approx(1.0)
    model = hy.SpencerBoucWen()
    hist = rig.prescribed_motion(model, t, 0.01 * np.ones_like(t), cmd, v=np.zeros_like(t))
    eta, a = model.eta, volts / rise
    s = np.clip(t - t_step, 0, None)
    ramp = a * (s - (1 - np.exp(-eta * s)) / eta)
    s_end = rise
    u_end = a * (s_end - (1 - np.exp(-eta * s_end)) / eta)
    after = volts - (volts - u_end) * np.exp(-eta * (s - s_end))
    expected = np.where(s <= s_end, ramp, after)
    np.testing.assert_allclose(np.asarray(hist.state[:, 2]), expected, atol=1e-9)
    sharp = rig.current_step(t, 0.0195, 1.0, 0.0)
    assert float(sharp[19]) == 1.0 and float(sharp[20]) == 0.0


def test_default_velocity_from_samples():
    m = rig.sine_motion(0.002, 1.0, 1, 1e-3)
    model = hy.BoucWen()
    given = rig.prescribed_motion(model, m.t, m.x, 1.0, v=m.v, engine=RK4Scan(10))
    derived = rig.prescribed_motion(model, m.t, m.x, 1.0, engine=RK4Scan(10))
    vmax = 0.002 * 2 * np.pi
    np.testing.assert_allclose(derived.v, m.v, atol=1e-4 * vmax)
    scale = float(jnp.max(jnp.abs(given.force)))
    np.testing.assert_allclose(derived.force, given.force, atol=1e-3 * scale)


def test_linear_damper_exact():
    m = rig.sine_motion(0.025, 1.0, 1, 1e-3)
    model = Linear(damping=1500.0, stiffness=2e4)
    hist = rig.prescribed_motion(model, m.t, m.x, 0.0, v=m.v)
    np.testing.assert_allclose(hist.force, 1500.0 * m.v + 2e4 * m.x, rtol=1e-14, atol=1e-12)
    # ∮ F dx = π c ω X²
    expected = math.pi * 1500.0 * 2 * math.pi * 0.025**2
    assert float(_energy(hist)) == pytest.approx(expected, rel=1e-5)


# ---------------------------------------------------------------------------------------
# Convergence (stiff models) and the default step


def _successive_differences(model, motion, current, substeps):
    """max |F_h - F_{h/2}| over the history, relative to the force amplitude."""
    forces = [
        rig.prescribed_motion(
            model, motion.t, motion.x, current, v=motion.v, engine=RK4Scan(s)
        ).force
        for s in substeps
    ]
    scale = float(jnp.max(jnp.abs(forces[-1])))
    return np.asarray(
        [
            float(jnp.max(jnp.abs(a - b))) / scale
            for a, b in zip(forces[:-1], forces[1:], strict=True)
        ]
    )


@pytest.mark.parametrize(
    "name,model,amplitude,current,dt,substeps",
    [
        # Bouc–Wen with large A, gamma: lambda ≈ 1e4 1/s at 0.16 m/s
        ("spencer", hy.SpencerBoucWen.spencer1997(), 0.025, 2.25, 2e-3, (32, 64, 128)),
        # seed 001 mount at 0 A: rubber relaxes at (k1 + k2)/c1 ≈ 2.6e3 1/s; a smoother
        # |v| (1 mm/s) keeps the velocity reversals out of the asymptotic test
        ("mount", hy.ElastomerBoucWen(velocity_scale=1e-3), 0.002, 0.0, 4e-3, (8, 16, 32)),
    ],
)
def test_rk4_converges_with_fourth_order(name, model, amplitude, current, dt, substeps):
    """Halving the step divides the change of the force history by ≈ 2⁴."""
    motion = rig.sine_motion(amplitude, 1.0, 0.5, dt)
    diff = _successive_differences(model, motion, current, substeps)
    order = np.log2(diff[:-1] / diff[1:])
    assert np.all((order > 3.5) & (order < 4.7)), (diff, order)


def test_explicit_step_too_large_is_reported():
    """RK4 diverges on Spencer's stiff Bouc–Wen with 10 ms steps: the rig raises."""
    motion = rig.sine_motion(0.025, 1.0, 1, 1e-2)
    model = hy.SpencerBoucWen.spencer1997()
    with pytest.raises(eqx.EquinoxRuntimeError, match="not finite"):
        rig.prescribed_motion(model, motion.t, motion.x, 2.25, v=motion.v, engine=RK4Scan(1))
    hist = rig.prescribed_motion(
        model, motion.t, motion.x, 2.25, v=motion.v, engine=RK4Scan(1), throw=False
    )
    assert not np.all(np.isfinite(np.asarray(hist.force)))


@pytest.mark.parametrize("frequency", [1.0, 3.0])
def test_default_substeps_are_converged(frequency):
    """Default (h ≤ 20 µs): within 1e-6 of the force amplitude of a 4× finer solution.

    Spencer 1997 at 2.25 V on a 25 mm sine: 0.16 and 0.47 m/s peak speed.
    """
    motion = rig.sine_motion(0.025, frequency, 1, 1e-3)
    model = hy.SpencerBoucWen.spencer1997()
    assert rig.default_engine(motion.t).substeps == 50
    default = rig.prescribed_motion(model, motion.t, motion.x, 2.25, v=motion.v).force
    fine = rig.prescribed_motion(
        model, motion.t, motion.x, 2.25, v=motion.v, engine=RK4Scan(200)
    ).force
    scale = float(jnp.max(jnp.abs(fine)))
    assert float(jnp.max(jnp.abs(default - fine))) < 1e-6 * scale


# ---------------------------------------------------------------------------------------
# Transformations


def _spencer_from(p):  # beta < gamma so that perturbing gamma keeps gamma >= beta
    return hy.SpencerBoucWen(
        alpha_a=p[0],
        alpha_b=p[1],
        c0_a=p[2],
        c1_a=p[3],
        k0=p[4],
        gamma=p[5],
        A=p[6],
        eta=p[7],
        beta=3e6,
    )


@pytest.mark.parametrize(
    "name,build,p0,amplitude,current",
    [
        (
            "bouc_wen",
            lambda p: hy.BoucWen(
                alpha_a=p[0], alpha_b=p[1], c0_a=p[2], gamma=p[3], beta=p[4], A=p[5], n=p[6]
            ),
            [1.26e5, 6.62e5, 1400.0, 5e5, 3e5, 1.0, 2.0],
            0.015,
            1.0,
        ),
        (
            "spencer",
            _spencer_from,
            [14000.0, 69500.0, 2100.0, 28300.0, 4690.0, 3.63e6, 301.0, 190.0],
            0.015,
            1.0,
        ),
    ],
)
def test_grad_of_loop_energy_matches_finite_differences(name, build, p0, amplitude, current):
    """jax.grad of ∫F v dt (one 1 Hz cycle from rest) w.r.t. parameters vs central FD."""
    motion = rig.sine_motion(amplitude, 1.0, 1, 4e-3)

    def energy_of(model):
        return _energy(
            rig.prescribed_motion(
                model, motion.t, motion.x, current, v=motion.v, engine=RK4Scan(80)
            )
        )

    g, _ = assert_grad_matches_fd(lambda p: energy_of(build(p)), jnp.asarray(p0), rtol=2e-5)
    assert np.all(g != 0)
    if name == "bouc_wen":  # the same gradient, taken directly w.r.t. the module's fields
        grads = eqx.filter_grad(energy_of)(build(jnp.asarray(p0)))
        assert isinstance(grads, hy.BoucWen)
        assert float(grads.alpha_b) == pytest.approx(float(g[1]), rel=1e-10)


def test_vmap_over_amplitudes_and_voltages_matches_loop():
    motion = rig.sine_motion(1.0, 1.0, 1, 2e-3)
    model = hy.SpencerBoucWen.spencer1997()
    amps = jnp.asarray([0.002, 0.015, 0.025])  # seeds 001, 002
    volts = jnp.asarray([0.0, 1.0, 2.25])

    def run(a, u):
        return rig.prescribed_motion(
            model, motion.t, a * motion.x, u, v=a * motion.v, engine=RK4Scan(20)
        ).force

    batched = jax.jit(jax.vmap(run))(amps, volts)
    for k in range(3):
        np.testing.assert_allclose(batched[k], run(amps[k], volts[k]), rtol=1e-12, atol=1e-9)


def test_jit_and_traced_grid():
    motion = rig.sine_motion(0.015, 1.0, 1, 2e-3)
    model = hy.Dahl()

    @jax.jit
    def peak(a):  # grid closed over: concrete, default substeps work inside jit
        return jnp.max(
            rig.prescribed_motion(model, motion.t, a * motion.x, 1.0, v=a * motion.v).force
        )

    eager = jnp.max(rig.prescribed_motion(model, motion.t, motion.x, 1.0, v=motion.v).force)
    assert float(peak(1.0)) == pytest.approx(float(eager), rel=1e-12)

    @jax.jit
    def traced(t, x, v):
        return rig.prescribed_motion(model, t, x, 1.0, v=v).force

    with pytest.raises(ValueError, match="engine"):
        traced(motion.t, motion.x, motion.v)
    forced = jax.jit(
        lambda t, x, v: rig.prescribed_motion(model, t, x, 1.0, v=v, engine=RK4Scan(100)).force
    )
    np.testing.assert_allclose(
        forced(motion.t, motion.x, motion.v),
        rig.prescribed_motion(model, motion.t, motion.x, 1.0, v=motion.v).force,
        rtol=1e-12,
        atol=1e-9,
    )


def test_input_validation():
    m = rig.sine_motion(0.01, 1.0, 1, 1e-2)
    model = hy.BoucWen()
    with pytest.raises(ValueError, match="x must have"):
        rig.prescribed_motion(model, m.t, m.x[:-1], 0.0)
    with pytest.raises(ValueError, match="current"):
        rig.prescribed_motion(model, m.t, m.x, jnp.zeros(3))
    with pytest.raises(ValueError, match="at least 2"):
        rig.prescribed_motion(model, m.t[:1], m.x[:1], 0.0, engine=RK4Scan(1))
    with pytest.raises(ValueError, match="dt"):
        rig.sine_motion(0.01, 1.0, 1, 0.0)
