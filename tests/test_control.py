"""Controllers: demand laws, the saturating Controller, gradients, validation; the seed 003
gain rule."""

from __future__ import annotations

import itertools
import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import assert_grad_matches_fd, finite_difference

import jaxmr
from jaxmr import control
from jaxmr.control import (
    AbstractDemandLaw,
    Blend,
    ClippedOptimal,
    Constant,
    Controller,
    Groundhook,
    NeuralPolicy,
    OnOffSkyhook,
    PositionProportional,
    PositionScaled,
    Skyhook,
    as_controller,
    impact_gain,
)
from jaxmr.vehicles import Measurements

LN2 = math.log(2.0)


def _m(sprung=0.0, unsprung=0.0, travel=0.0, relative=None, tyre=0.0):
    """Measurements; the relative velocity defaults to sprung − unsprung."""
    relative = sprung - unsprung if relative is None else relative
    values = (sprung, unsprung, travel, relative, tyre)
    return Measurements(*(jnp.asarray(float(v)) for v in values))


def _grid():
    """A dense grid of measurements over six decades, both signs, and exact zeros."""
    speeds = np.array([0.0, 1e-6, 1e-4, 3e-3, 0.01, 0.05, 0.3, 1.0, 5.0])
    speeds = np.concatenate([-speeds[1:], speeds])
    travels = np.array([-0.2, -0.05, -0.01, -1e-4, 0.0, 1e-4, 0.01, 0.05, 0.2])
    pts = np.array(list(itertools.product(speeds, speeds, travels, speeds[::2])))
    tyre = np.resize(0.1 * travels[::-1], len(pts))  # tyre deflections cycling ±20 mm
    return Measurements(*(jnp.asarray(pts[:, j]) for j in range(4)), jnp.asarray(tyre))


def _laws():
    sky = Skyhook(gain=15.0)
    ground = Groundhook(gain=15.0)
    return {
        "constant": Constant(current=1.2),
        "skyhook": sky,
        "skyhook_on_off": OnOffSkyhook(),
        "skyhook_base": Skyhook(gain=15.0, base_current=0.3),
        "groundhook": ground,
        "hybrid": Blend(sky, ground, weight=0.3),
        "position_skyhook": PositionScaled(sky, position_gain=2.0),
        # a negative position gain scales the demand to zero beyond 1/√5 reference travels
        "position_skyhook_negative": PositionScaled(sky, position_gain=-5.0),
        "position_1": PositionProportional(gain=20.0, order=1),
        "position_2": PositionProportional(gain=300.0, order=2),
        "clipped_optimal": ClippedOptimal(gains=jnp.array([2e4, 3e3, -1e4, -500.0])),
        "clipped_optimal_lqr_like": ClippedOptimal(gains=jnp.array([4.5e3, -2.9e3, 2.1e3, 800.0])),
        "neural": NeuralPolicy(jax.random.key(0), width=8, depth=2),
    }


def _controllers():
    """Every law under the default saturation (3 A, 0.02 A smoothing)."""
    return {name: Controller(law) for name, law in _laws().items()}


@eqx.filter_jit
def _on_grid(ctrl, meas):
    return jax.vmap(ctrl)(meas)


# ---------------------------------------------------------------------------------------
# Laws


def test_constant_is_exact():
    meas = _grid()
    out = np.asarray(_on_grid(Controller(Constant(current=1.234)), meas))
    assert np.all(out == 1.234)
    assert float(Controller(Constant(current=0.0))(_m())) == 0.0
    assert float(Controller(Constant(current=3.0))(_m(0.2, 0.1))) == 3.0
    assert float(Controller(Constant(2.0), max_current=2.0)(_m(0.2, 0.1))) == 2.0
    # the demand itself (unsaturated) keeps the shape of the measurements
    assert Constant(0.5).demand(meas).shape == meas.travel.shape


def test_skyhook_semi_active_condition():
    sky = Controller(Skyhook(gain=5.0))
    s = sky.current_smoothing
    # ż_s v < 0, far outside the product band s² = 1e-4 m²/s²: off (the clip's floor s ln 2)
    for zs, v in [(0.2, -0.3), (-0.2, 0.3), (1.0, -0.05)]:
        off = float(sky(_m(zs, 0.0, 0.0, v)))
        assert 0.0 <= off <= s * LN2 + 1e-12
    tight = Controller(Skyhook(gain=5.0), current_smoothing=1e-7)
    assert 0.0 <= float(tight(_m(0.2, 0.0, 0.0, -0.3))) < 1e-7
    # ż_s v > 0: proportional to |ż_s| (while inside (0, I_max))
    for zs, v in [(0.2, 0.3), (-0.2, -0.3), (0.1, 0.05), (-0.4, -1.0)]:
        # smooth_abs is exact to 1 - tanh(|ż_s|/s) < 1e-8 beyond 10 switch scales
        assert float(sky(_m(zs, 0.0, 0.0, v))) == pytest.approx(5.0 * abs(zs), rel=1e-8)
    assert float(sky(_m(0.8, 0.0, 0.0, 0.3))) == pytest.approx(3.0, abs=s * LN2)  # saturated
    base = Controller(Skyhook(gain=5.0, base_current=0.5))
    assert float(base(_m(0.2, 0.0, 0.0, -0.3))) == pytest.approx(0.5, abs=1e-12)
    assert float(base(_m(0.2, 0.0, 0.0, 0.3))) == pytest.approx(1.5, abs=1e-12)


def test_skyhook_on_off():
    for smoothing, tol in [(0.02, 0.02 * LN2 + 1e-12), (1e-7, 1e-6)]:
        sky = Controller(OnOffSkyhook(on_current=2.5), max_current=2.5,
                         current_smoothing=smoothing)  # fmt: skip
        assert 0.0 <= float(sky(_m(0.2, 0.0, 0.0, -0.3))) <= tol
        assert 2.5 - tol <= float(sky(_m(0.2, 0.0, 0.0, 0.3))) <= 2.5
        assert 2.5 - tol - 1e-8 <= float(sky(_m(-0.01, 0.0, 0.0, -0.1))) <= 2.5
    # the base current adds to the on current (unsaturated demand)
    law = OnOffSkyhook(on_current=1.0, base_current=0.25)
    assert float(law.demand(_m(0.2, 0.0, 0.0, 0.3))) == pytest.approx(1.25, abs=1e-12)
    assert float(law.demand(_m(0.2, 0.0, 0.0, -0.3))) == pytest.approx(0.25, abs=1e-12)


@pytest.mark.parametrize("name", sorted(_controllers()))
def test_current_within_limits(name):
    ctrl = _controllers()[name]
    out = np.asarray(_on_grid(ctrl, _grid()))
    assert np.all(np.isfinite(out))
    # within rounding: the smooth clip's a − softplus(a − b) cancels for large |a|
    # (−1.4e-67 A for a negative demand, +8e-14 A above I_max for a 7 kA demand)
    assert out.min() >= -1e-15 * ctrl.max_current
    assert out.max() <= ctrl.max_current * (1 + 1e-12)


@pytest.mark.parametrize("max_current", [0.5, 1.0, 6.0])
def test_current_within_limits_other_max(max_current):
    ctrl = Controller(Skyhook(gain=100.0), max_current=max_current)
    out = np.asarray(_on_grid(ctrl, _grid()))
    assert out.min() >= 0.0 and out.max() <= max_current * (1 + 1e-12)
    assert out.max() == pytest.approx(max_current, rel=1e-12)


def test_current_within_limits_small_max_current():
    # The saturation needs max_current ≫ current_smoothing; below 10× it is refused.
    with pytest.raises(ValueError, match="current_smoothing"):
        Controller(Skyhook(gain=100.0), max_current=0.01)
    ctrl = Controller(Skyhook(gain=100.0), max_current=0.25)
    out = np.asarray(_on_grid(ctrl, _grid()))
    assert out.min() >= 0.0 and out.max() <= 0.25


def test_groundhook_mirrors_skyhook():
    """Groundhook on (ż_u, v) is skyhook on (−ż_u, v): on while ż_u v < 0."""
    meas = _grid()
    mirrored = Measurements(
        -meas.unsprung_velocity,
        meas.sprung_velocity,
        meas.travel,
        meas.relative_velocity,
        meas.tyre_deflection,
    )
    ground = _on_grid(Controller(Groundhook(gain=15.0)), meas)
    sky = _on_grid(Controller(Skyhook(gain=15.0)), mirrored)
    np.testing.assert_array_equal(ground, sky)
    g = Controller(Groundhook(gain=5.0))
    assert float(g(_m(0.0, 0.2, 0.0, -0.3))) == pytest.approx(1.0, abs=1e-12)
    assert float(g(_m(0.0, 0.2, 0.0, 0.3))) <= g.current_smoothing * LN2 + 1e-12


def test_blend_endpoints():
    sky, ground = Skyhook(gain=15.0), Groundhook(gain=5.0)
    meas = _grid()
    s, g = _on_grid(Controller(sky), meas), _on_grid(Controller(ground), meas)
    hybrid = lambda weight: _on_grid(Controller(Blend(sky, ground, weight=weight)), meas)
    np.testing.assert_array_equal(hybrid(1.0), s)
    np.testing.assert_array_equal(hybrid(0.0), g)
    # the demand blends linearly
    m = _m(0.1, -0.2, 0.0, 0.3)  # both on, demands 1.5 A and 1.0 A
    h = Controller(Blend(sky, ground, weight=0.3))
    assert float(h(m)) == pytest.approx(0.3 * 1.5 + 0.7 * 1.0, rel=1e-8)
    # blends nest: a blend of a blend is a law like any other
    nested = Blend(Blend(sky, ground, weight=0.5), Constant(0.2), weight=0.5)
    assert float(nested.demand(m)) == pytest.approx(0.5 * 1.25 + 0.5 * 0.2, rel=1e-8)


def test_position_proportional():
    lin = Controller(PositionProportional(gain=20.0, order=1))
    quad = Controller(PositionProportional(gain=1000.0, order=2))
    # exact where the current is > 15 current_smoothing from 0 and I_max
    for x in (0.02, 0.03, -0.03, 0.05):
        assert float(lin(_m(travel=x))) == pytest.approx(20.0 * abs(x), abs=1e-9)
        assert float(quad(_m(travel=x))) == pytest.approx(1000.0 * x * x, abs=1e-9)
    # the default current smoothing (0.02 A) bends the law within ~0.1 A of the limits
    assert float(lin(_m(travel=0.005))) == pytest.approx(0.1, abs=2e-4)
    assert float(lin(_m(travel=0.2))) == pytest.approx(3.0, abs=0.02 * LN2)  # saturated
    assert 0.0 <= float(lin(_m(travel=0.0))) <= lin.current_smoothing * LN2 + 1e-12


def test_position_scaled_scales_with_travel():
    sky = Skyhook(gain=5.0)
    ctrl = Controller(PositionScaled(sky, position_gain=2.0, reference_travel=0.03))
    m = _m(0.1, 0.0, 0.03, 0.2)  # sky demand 0.5 A, scale 1 + 2 (1)^2 = 3
    assert float(ctrl(m)) == pytest.approx(1.5, rel=1e-8)
    plain = Controller(PositionScaled(sky, position_gain=0.0))
    assert float(plain(m)) == float(Controller(sky)(m))
    # a negative gain lowers the demand away from the centre, down to zero (never below)
    lower = PositionScaled(sky, position_gain=-0.5, reference_travel=0.03)
    assert float(lower.demand(m)) == pytest.approx(0.25, rel=1e-8)
    far = PositionScaled(sky, position_gain=-5.0, reference_travel=0.03)
    assert float(far.demand(m)) == 0.0
    out = np.asarray(_on_grid(far.demand, _grid()))
    assert out.min() == 0.0


def test_clipped_optimal_semi_active_condition():
    """i = |F_d|/k_F (saturated at I_max) where F_d v > 0, zero where F_d v < 0, with
    F_d = −K [x, ż_s, z_u − z_r, ż_u]."""
    gains = jnp.array([4.5e3, -2.9e3, 2.1e3, 800.0])
    law = ClippedOptimal(gains=gains, force_per_current=400.0)
    ctrl = Controller(law, max_current=3.0)
    meas = _grid()
    out = np.asarray(_on_grid(ctrl, meas))
    y = np.stack(
        [meas.travel, meas.sprung_velocity, meas.tyre_deflection, meas.unsprung_velocity], -1
    )
    fd = -(y @ np.asarray(gains))
    np.testing.assert_allclose(_on_grid(law.desired_force, meas), fd, rtol=1e-14, atol=1e-11)
    power = fd * np.asarray(meas.relative_velocity)
    band = law.force_smoothing * law.velocity_smoothing  # 0.1 W
    wanted = np.abs(fd) / law.force_per_current
    off = power < -25 * band
    on = (power > 25 * band) & (np.abs(fd) > 10 * law.force_smoothing)
    inside = on & (wanted > 0.5) & (wanted < ctrl.max_current - 0.5)
    saturated = on & (wanted > ctrl.max_current + 0.5)
    assert off.sum() > 1000 and inside.sum() > 100 and saturated.sum() > 1000
    assert np.all(out[off] <= 1e-15)
    np.testing.assert_allclose(out[inside], wanted[inside], rtol=1e-8)
    np.testing.assert_allclose(out[saturated], ctrl.max_current, rtol=1e-12)
    # each entry of y is read in its slot (tyre deflection third)
    for j, name in enumerate(["travel", "sprung", "tyre", "unsprung"]):
        values = {"sprung": 0.0, "unsprung": 0.0, "travel": 0.0, "tyre": 0.0}
        values[name] = 0.01
        m = _m(values["sprung"], values["unsprung"], values["travel"], 0.0, values["tyre"])
        assert float(law.desired_force(m)) == pytest.approx(-0.01 * float(gains[j]), rel=1e-14)
    # an example: x = 1 cm, ż_s = 0.2 m/s, ż_u = −0.05 m/s (v = 0.25) → F_d = 575 N, 1.4375 A
    m = _m(0.2, -0.05, 0.01, tyre=0.0)
    assert float(law.desired_force(m)) == pytest.approx(-45.0 + 580.0 + 40.0, rel=1e-14)
    assert float(ctrl(m)) == pytest.approx(575.0 / 400.0, rel=1e-10)
    assert float(ctrl(_m(-0.2, 0.05, -0.01))) == pytest.approx(575.0 / 400.0, rel=1e-10)
    assert float(ctrl(_m(0.2, -0.05, 0.01, relative=-0.25))) <= 1e-15  # F_d v < 0: off


def test_clipped_optimal_passive_gains_are_always_on():
    """K = [0, −c, 0, c] asks for the passive force F_d = c v: always dissipative, so the
    current is c|v|/k_F everywhere beyond the smoothing."""
    c, kf = 1500.0, 1000.0
    law = ClippedOptimal(gains=jnp.array([0.0, -c, 0.0, c]), force_per_current=kf)
    ctrl = Controller(law)
    for zs, zu in [(0.3, 0.1), (-0.2, 0.1), (0.05, 0.9), (-0.5, -0.8)]:
        v = zs - zu
        assert float(law.desired_force(_m(zs, zu, 0.02, tyre=0.003))) == pytest.approx(c * v)
        assert float(ctrl(_m(zs, zu, 0.02, tyre=0.003))) == pytest.approx(
            min(c * abs(v) / kf, 3.0), abs=1e-9 + (abs(c * v / kf - 3.0) < 0.5) * 0.02 * LN2
        )


def test_clipped_optimal_batched_measurements_without_vmap():
    ctrl = Controller(ClippedOptimal(gains=jnp.array([4.5e3, -2.9e3, 2.1e3, 800.0])))
    meas = _grid()
    # a scalar tyre deflection broadcasts over batched measurements
    flat = Measurements(meas.sprung_velocity, meas.unsprung_velocity, meas.travel,
                        meas.relative_velocity, jnp.asarray(0.0))  # fmt: skip
    np.testing.assert_allclose(
        eqx.filter_jit(ctrl)(flat),
        _on_grid(ctrl, eqx.tree_at(lambda m: m.tyre_deflection, meas, 0.0 * meas.travel)),
        # a current from forces of order 1e3 N that cancel: a few of their roundings,
        # ~1e-16 · 1e3 N / k_F, apart (the two forms compile to different instructions)
        rtol=1e-14,
        atol=1e-14,
    )
    # full-state feedback needs the tyre deflection
    with pytest.raises(ValueError, match="tyre_deflection"):
        ctrl(Measurements(*(jnp.asarray(0.1) for _ in range(4))))


def test_neural_policy_runs_and_differentiates():
    policy = Controller(NeuralPolicy(jax.random.key(1), width=8, depth=2))
    meas = _grid()
    out = np.asarray(_on_grid(policy, meas))
    assert np.all(np.isfinite(out)) and np.all((out >= 0) & (out <= 3.0 * (1 + 1e-14)))

    def loss(p, m):
        return jnp.sum(jax.vmap(p)(m) ** 2)

    for m in (meas, jax.tree.map(lambda a: a[:1] * 0.0, meas)):  # the grid; exactly at rest
        grads = eqx.filter_grad(loss)(policy, m)
        leaves = jax.tree.leaves(eqx.filter(grads, eqx.is_inexact_array))
        assert leaves and all(bool(jnp.all(jnp.isfinite(g))) for g in leaves)
        assert any(float(jnp.max(jnp.abs(g))) > 0 for g in leaves)
    # a directional derivative along the first layer's weights matches finite differences
    w0 = policy.law.mlp.layers[0].weight
    direction = jax.random.normal(jax.random.key(2), w0.shape)
    small = _m(0.1, -0.2, 0.01, 0.3)
    first = lambda p: p.law.mlp.layers[0].weight
    along = lambda t: eqx.tree_at(first, policy, w0 + t * direction)(small) ** 2
    g = jax.grad(along)(0.0)
    h = 1e-6
    fd = (float(along(h)) - float(along(-h))) / (2 * h)
    assert float(g) != 0.0 and float(g) == pytest.approx(fd, rel=1e-6)


# ---------------------------------------------------------------------------------------
# Gradients with respect to the gains, including exactly at zero velocity

_LQR_LIKE = ClippedOptimal(gains=jnp.array([4.5e3, -2.9e3, 2.1e3, 800.0]))
_GAIN_CASES = {
    "constant.current": (Constant(current=1.2), lambda c: c.law.current),
    "skyhook.gain": (Skyhook(gain=15.0), lambda c: c.law.gain),
    "skyhook.base_current": (Skyhook(gain=15.0, base_current=0.4), lambda c: c.law.base_current),
    "skyhook.switch_scale": (Skyhook(gain=15.0), lambda c: c.law.switch_scale),
    "skyhook.max_current": (Skyhook(gain=15.0), lambda c: c.max_current),
    "skyhook.current_smoothing": (Skyhook(gain=15.0), lambda c: c.current_smoothing),
    "skyhook_on_off.on_current": (OnOffSkyhook(), lambda c: c.law.on_current),
    "skyhook_on_off.max_current": (OnOffSkyhook(), lambda c: c.max_current),
    "groundhook.gain": (Groundhook(gain=15.0), lambda c: c.law.gain),
    "hybrid.weight": (
        Blend(Skyhook(gain=15.0), Groundhook(gain=25.0), weight=0.4),
        lambda c: c.law.weight,
    ),
    "hybrid.first.gain": (
        Blend(Skyhook(gain=15.0), Groundhook(gain=25.0), weight=0.4),
        lambda c: c.law.first.gain,
    ),
    "position_skyhook.position_gain": (
        PositionScaled(Skyhook(gain=15.0), position_gain=2.0),
        lambda c: c.law.position_gain,
    ),
    "position_1.gain": (PositionProportional(gain=20.0, order=1), lambda c: c.law.gain),
    "position_2.gain": (PositionProportional(gain=300.0, order=2), lambda c: c.law.gain),
    "clipped_optimal.gains": (
        ClippedOptimal(gains=jnp.array([2e4, 3e3, -1e4, -500.0])),
        lambda c: c.law.gains,
    ),
    "clipped_optimal.force_smoothing": (_LQR_LIKE, lambda c: c.law.force_smoothing),
    "clipped_optimal.velocity_smoothing": (_LQR_LIKE, lambda c: c.law.velocity_smoothing),
}

_POINTS = [
    _m(0.0, 0.0, 0.0, 0.0),  # exactly at rest
    _m(0.0, 0.0, 0.02, 0.0, 0.002),  # zero velocity, deflected
    _m(0.005, -0.003, 0.01, 0.008),  # inside the switching band
    _m(0.1, -0.05, 0.02, 0.15, -0.003),  # on
    _m(0.1, 0.3, -0.03, -0.2, 0.004),  # off for skyhook, on for groundhook
    _m(1e-3, 1e-3, 0.0, 1e-5, 1e-5),  # clipped optimal: F_d v inside its power band
]


@pytest.mark.parametrize("case", sorted(_GAIN_CASES))
def test_gain_gradients_match_fd(case):
    law, where = _GAIN_CASES[case]
    ctrl = Controller(law)
    theta0 = jnp.asarray(where(ctrl), dtype=float)
    for meas in _POINTS:
        f = jax.jit(lambda th, m=meas: eqx.tree_at(where, ctrl, th)(m))
        grad = jax.grad(f)(theta0)
        assert bool(jnp.all(jnp.isfinite(grad))), (case, meas, grad)
        fd = finite_difference(f, theta0, rel_step=1e-5)
        np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-9 * (1 + abs(float(f(theta0)))))


@pytest.mark.parametrize("name", sorted(_controllers()))
def test_measurement_gradients_finite_at_rest(name):
    ctrl = _controllers()[name]

    def f(y):
        return ctrl(Measurements(y[0], y[1], y[2], y[3], y[4]))

    for y in (
        jnp.zeros(5),
        jnp.array([0.0, 0.0, 0.02, 0.0, 0.001]),
        jnp.array([1e-9, -1e-9, 0.0, 2e-9, 1e-9]),
    ):
        g = jax.grad(f)(y)
        assert bool(jnp.all(jnp.isfinite(g))), (name, y, g)


# ---------------------------------------------------------------------------------------
# Validation


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: Constant(current=-0.1), "current"),
        (lambda: Controller(Constant(), max_current=0.0), "max_current"),
        (lambda: Controller(Constant(current=3.5)), "current"),
        (lambda: Controller(Constant(current=1.0), max_current=0.5), "current"),
        (lambda: Skyhook(gain=-1.0), "gain"),
        (lambda: Controller(Skyhook(), max_current=-3.0), "max_current"),
        (lambda: Skyhook(switch_scale=0.0), "switch_scale"),
        (lambda: Controller(Skyhook(), current_smoothing=0.0), "current_smoothing"),
        (lambda: Controller(Skyhook(), current_smoothing=0.5), "current_smoothing"),
        (lambda: Skyhook(base_current=-1.0), "base_current"),
        (lambda: Skyhook(gain=float("nan")), "gain"),
        (lambda: OnOffSkyhook(on_current=-1.0), "on_current"),
        (lambda: OnOffSkyhook(switch_scale=0.0), "switch_scale"),
        (lambda: Groundhook(gain=-1.0), "gain"),
        (lambda: Groundhook(switch_scale=-0.01), "switch_scale"),
        (lambda: Controller(Groundhook(), max_current=float("inf")), "max_current"),
        (lambda: Blend(Skyhook(), Groundhook(), weight=1.5), "weight"),
        (lambda: PositionScaled(Skyhook(), reference_travel=0.0), "reference_travel"),
        (lambda: PositionScaled(Skyhook(), position_gain=float("inf")), "position_gain"),
        (lambda: PositionProportional(gain=-2.0), "gain"),
        (lambda: PositionProportional(order=3), "order"),
        (lambda: PositionProportional(position_smoothing=0.0), "position_smoothing"),
        (lambda: ClippedOptimal(gains=jnp.zeros(4), force_per_current=0.0), "force_per_current"),
        (lambda: ClippedOptimal(gains=jnp.zeros(4), force_smoothing=0.0), "force_smoothing"),
        (lambda: ClippedOptimal(gains=jnp.zeros(4), force_smoothing=-1.0), "force_smoothing"),
        (lambda: ClippedOptimal(gains=jnp.zeros(4), velocity_smoothing=0.0), "velocity_smoothing"),
        (
            lambda: ClippedOptimal(gains=jnp.zeros(4), velocity_smoothing=float("nan")),
            "velocity_smoothing",
        ),
        (lambda: ClippedOptimal(gains=jnp.zeros(3)), "gains"),
        (lambda: ClippedOptimal(gains=jnp.array([0.0, float("inf"), 0.0, 0.0])), "gains"),
        (lambda: Controller(NeuralPolicy(jax.random.key(0)), max_current=-1.0), "max_current"),
        (lambda: NeuralPolicy(jax.random.key(0), input_scale=(1.0, 1.0, 0.0, 1.0)), "input_scale"),
        (lambda: NeuralPolicy(jax.random.key(0), input_scale=(1.0, 1.0, 1.0)), "input_scale"),
    ],
)
def test_bad_parameters_raise(build, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        build()


# ---------------------------------------------------------------------------------------
# Composition: one saturating Controller around a law


def test_as_controller():
    law = Skyhook(gain=12.0)
    assert as_controller(None) is None
    wrapped = as_controller(law)
    assert isinstance(wrapped, Controller) and wrapped.law is law
    assert float(wrapped.max_current) == 3.0 and float(wrapped.current_smoothing) == 0.02
    ctrl = Controller(law, max_current=2.0)
    assert as_controller(ctrl) is ctrl
    for bad in (3.0, "skyhook", law.demand):
        with pytest.raises(TypeError, match=type(bad).__name__):
            as_controller(bad)
    # a controller is not a law: no controller holds another one
    for build in (lambda: Blend(ctrl, law), lambda: Blend(law, ctrl),
                  lambda: PositionScaled(ctrl), lambda: Controller(ctrl)):  # fmt: skip
        with pytest.raises(TypeError, match="Controller"):
            build()


def test_laws_are_unsaturated_and_nonnegative():
    """Every law's demand is ≥ 0 (up to rounding) and is not limited to I_max: the
    Controller alone saturates."""
    meas = _grid()
    for name, law in _laws().items():
        assert isinstance(law, AbstractDemandLaw)
        demand = np.asarray(_on_grid(law.demand, meas))
        assert np.all(np.isfinite(demand)) and demand.min() >= -1e-12, name
    big = np.asarray(_on_grid(Skyhook(gain=100.0).demand, meas))
    assert big.max() > 100.0  # 100 A·s/m at 5 m/s
    assert float(jnp.max(_on_grid(Controller(Skyhook(gain=100.0)), meas))) <= 3.0


def test_gain_changes_with_tree_at():
    ctrl = Controller(Skyhook(gain=10.0), max_current=2.5)
    m = _m(0.1, 0.0, 0.0, 0.2)
    f = jax.jit(lambda g: eqx.tree_at(lambda c: c.law.gain, ctrl, g)(m))
    assert float(f(jnp.asarray(10.0))) == pytest.approx(1.0, rel=1e-8)
    assert float(f(jnp.asarray(15.0))) == pytest.approx(1.5, rel=1e-8)
    assert float(jax.grad(f)(jnp.asarray(10.0))) == pytest.approx(0.1, rel=1e-6)


def test_simulate_wraps_a_bare_law():
    car = jaxmr.QuarterCar()
    damper = jaxmr.hysteresis.Bingham()
    road = jaxmr.roads.sine(amplitude=0.02, frequency=1.5, duration=0.3, dt=1e-3)
    bare = jaxmr.simulate(car, damper, road, Skyhook(gain=20.0), save=False)
    wrapped = jaxmr.simulate(car, damper, road, Controller(Skyhook(gain=20.0)), save=False)
    assert float(bare.weighted_rms_acceleration) == float(wrapped.weighted_rms_acceleration)
    with pytest.raises(TypeError, match="float"):
        jaxmr.simulate(car, damper, road, 20.0, save=False)


# ---------------------------------------------------------------------------------------
# impact_gain (seed 003 eq. 14)


def _eq14(ek, vp, xmax, ffs, kf, kmu, ktau):
    """Seed 003 eq. 14 as printed."""
    return (ek - (ffs + kf * vp + kmu * vp) * xmax) ** 2 / (ktau**2 * xmax**3)


def test_impact_gain_is_eq14():
    rng = np.random.default_rng(0)
    for _ in range(20):
        ek, vp = rng.uniform(40, 150), rng.uniform(0.1, 0.6)
        xmax, ffs = rng.uniform(0.03, 0.1), rng.uniform(0, 400)
        kf, kmu, ktau = rng.uniform(0, 100), rng.uniform(0, 8000), rng.uniform(200, 1500)
        if ek <= (ffs + (kf + kmu) * vp) * xmax:
            continue
        got = impact_gain(
            ek,
            vp,
            stroke=xmax,
            static_friction=ffs,
            friction_coefficient=kf,
            viscous_coefficient=kmu,
            mr_coefficient=ktau,
        )
        assert float(got) == pytest.approx(_eq14(ek, vp, xmax, ffs, kf, kmu, ktau), rel=1e-13)
        # eq. 13: at x = x_max the braking force times the stroke is E_k
        force = ffs + (kf + kmu) * vp + ktau * math.sqrt(float(got) * xmax)
        assert force * xmax == pytest.approx(ek, rel=1e-12)


def test_impact_gain_seed_case_and_variants():
    # seed 003 Fig. 17: gap 0.5 mm, E_k ≈ 45 J, v_s = 0.35 m/s → K_p = 4 A/m was used
    kp = float(impact_gain(45.0, 0.35 / 2))
    assert kp == pytest.approx(3.503, abs=1e-3)
    assert 2.0 <= kp <= 15.0  # the seed's range of gains
    # gap 0.25 mm parameters
    kp_small = impact_gain(
        90.0, 0.1, static_friction=400.0, viscous_coefficient=7500.0, mr_coefficient=1000.0
    )
    assert float(kp_small) == pytest.approx(_eq14(90.0, 0.1, 0.07, 400, 0, 7500, 1000), rel=1e-13)
    # friction alone stops the mass: no MR force needed (eq. 14 as printed gives 9.6 A/m)
    assert float(impact_gain(5.0, 0.175)) == 0.0
    # quadratic law: F_τ = k_τ √K_p x reaches the same end force
    kp2 = float(impact_gain(45.0, 0.175, order=2))
    assert kp2 * 0.07**2 == pytest.approx(kp * 0.07, rel=1e-13)
    # "work": the integral of the growing MR force over the stroke is the excess energy
    excess = 45.0 - (250.0 + 830.0 * 0.175) * 0.07
    for order in (1, 2):
        g = float(impact_gain(45.0, 0.175, order=order, criterion="work"))
        work = 500.0 * math.sqrt(g) * 0.07 ** (order / 2 + 1) / (order / 2 + 1)
        assert work == pytest.approx(excess, rel=1e-12)
    assert control.impact_gain is impact_gain


def test_impact_gain_gradient_and_errors():
    f = lambda ek: impact_gain(ek, 0.175)
    assert_grad_matches_fd(f, 45.0, rtol=1e-7)
    assert_grad_matches_fd(lambda v: impact_gain(45.0, v, order=2), 0.2, rtol=1e-7)
    assert float(jax.grad(f)(5.0)) == 0.0  # below the friction work: flat, no NaN
    for kwargs, name in [
        ({"kinetic_energy": -1.0}, "kinetic_energy"),
        ({"mean_velocity": -0.1}, "mean_velocity"),
        ({"stroke": 0.0}, "stroke"),
        ({"static_friction": -1.0}, "static_friction"),
        ({"viscous_coefficient": -1.0}, "viscous_coefficient"),
        ({"friction_coefficient": -1.0}, "friction_coefficient"),
        ({"mr_coefficient": 0.0}, "mr_coefficient"),
        ({"order": 3}, "order"),
        ({"criterion": "energy"}, "criterion"),
    ]:
        args = {"kinetic_energy": 45.0, "mean_velocity": 0.175, **kwargs}
        with pytest.raises(ValueError, match=rf"^{name} must"):
            impact_gain(**args)
