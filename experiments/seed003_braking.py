"""Braking runs of seed 003's impact rig, batched: simulation, per-run metrics, schedules.

Helper module of `experiments/seed003_absorber.py` (see its docstring for the cases and
the assumptions). A *case* is one mass arriving at one speed on the 20° plane, braked by
the absorber of one gap under one current law.
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from jaxmr._numerics import smooth_abs
from jaxmr.control import AbstractDemandLaw, Controller, PositionProportional
from jaxmr.dampers import BypassAbsorber
from jaxmr.engines import RK4Scan
from jaxmr.roads import Road
from jaxmr.simulate import simulate, stable_substeps
from jaxmr.vehicles import GRAVITY, ImpactRig

DT = 5e-4
MAX_CURRENT = 1.2  # A, seed 003 §5: the coils were run at 0–1.2 A
VELOCITY_SMOOTHING = 5e-3  # m/s, assumed (numerical): the Bingham sign width of the runs
SLOPE = 20.0 * np.pi / 180.0  # rad, seed 003 §6: the plane was set to 0–20°; 20° assumed
STROKE = 0.07  # m


def zero_road(duration):
    t = jnp.arange(int(round(duration / DT)) + 1, dtype=float) * DT
    return Road(t=t, height=jnp.zeros_like(t), velocity=jnp.zeros_like(t), dt=DT)


def absorber(gap):
    """The calibrated reference absorber (`BypassAbsorber` defaults) at gap `gap` [m]."""
    return BypassAbsorber(gap=gap, velocity_smoothing=VELOCITY_SMOOTHING)


def rig(mass, speed):
    return ImpactRig(moving_mass=mass, impact_velocity=speed, slope_angle=SLOPE)


class ImpactLaw(AbstractDemandLaw):
    r"""One law for every run of the table: $i = K_1|x_2| + K_2 x_2^2 + w\,i_s(x_2, \dot x_2)$.

    $K_1$ [A/m] is seed 003's linear law $i = K_p x$, $K_2$ [A/m²] its quadratic law
    $i = K_p x^2$, and $w\,i_s$ (weight $w$ 0 or 1) the schedule found here by gradient
    (beyond seed 003): $i_s = i_{max}\,\sigma(c\cdot\phi)$ with the logistic $\sigma$,
    $s = x_2/S$ the stroke fraction, $u = \dot x_2/(1\,\mathrm{m/s})$ and the features
    $\phi = (1, s, s^2, u, s u, u^2)$, `coefficients` $c$ (6,). All zero: the
    uncontrolled absorber (0 A).

    Why this form: the schedule reads only what the rig's sensors give (the rod's
    position and its rate), not the mass or energy of what hits it, so one map must serve
    every impact of 11–125 J. The logistic keeps it smooth, differentiable and inside
    $[0, i_{max}]$ without a clip (the saturation never binds, so no gradient is lost);
    the full quadratic in $(s, u)$ holds seed 003's two laws in shape (current growing
    with the stroke: $s$, $s^2$) and adds what they lack, a velocity term: a light,
    slow mass wants little current early, a heavy, fast one much, and at a given stroke
    the rod's speed tells them apart. Six numbers, each of order one."""

    linear_gain: jnp.ndarray
    quadratic_gain: jnp.ndarray
    schedule_weight: jnp.ndarray
    coefficients: jnp.ndarray

    def demand(self, m):
        x2 = m.travel
        s, u = x2 / STROKE, m.relative_velocity
        phi = jnp.stack([jnp.ones_like(s), s, s * s, u, s * u, u * u])
        sched = MAX_CURRENT * jax.nn.sigmoid(jnp.tensordot(self.coefficients, phi, 1))
        return (self.linear_gain * smooth_abs(x2, 1e-4) + self.quadratic_gain * x2 * x2
                + self.schedule_weight * sched)  # fmt: skip


# The schedule's start for the optimiser: 0.32 A at first touch rising to 0.88 A at the
# end of the stroke, whatever the speed (a smoothed K_p x law, not fitted to anything).
NEUTRAL_START = (-1.0, 2.0, 0.0, 0.0, 0.0, 0.0)

# The schedule the full mode found (`python experiments/seed003_absorber.py`: 40 Adam steps
# of 0.1 from NEUTRAL_START over the 8 range cases, 88 and 134 kg, 11–125 J; objective
# 0.4392 -> 0.3286, still falling by about 0.1 % a step at the end, so near but not at a
# minimum). `--quick` starts from it, so that CI shows this schedule on its cases; it is
# an optimiser's output, not a constant fitted to a paper number.
OPTIMISED_SCHEDULE = (-2.0559110790599266, 1.9911048700379317, 0.5023853986694269,
                      -0.39102531797284906, 0.4562023236793056, 0.28170379425618947)


def controller(law):
    return Controller(law, max_current=MAX_CURRENT, current_smoothing=0.02)


def substeps_for(gap):
    """Stable RK4 sub-steps for the stiffest run of a gap (the heaviest current)."""
    ctrl = controller(PositionProportional(gain=MAX_CURRENT / STROKE))
    return stable_substeps(rig(134.0, 1.0), absorber(gap), DT, ctrl)


@functools.lru_cache(maxsize=8)
def make_runner(duration, substeps, gradient=True):
    """`run(cases, coefficients)`, one compile for every run (cached per `duration` [s],
    `substeps`, `gradient`): `cases` is a dict of arrays over runs (`mass` [kg], `speed`
    [m/s], `gap` [m], `k1` [A/m], `k2` [A/m²], `w`, `train` (1 for the runs the
    objective averages over), `delta` (runs × 6: an offset of that run's coefficients,
    for finite differences)). It returns `(objective, (losses, trajectories))` and, with
    `gradient`, `((objective, aux), d objective / d coefficients)`."""
    road = zero_road(duration)

    def one(case, coefficients):
        law = ImpactLaw(case["k1"], case["k2"], case["w"], coefficients + case["delta"])
        out = simulate(rig(case["mass"], case["speed"]), absorber(case["gap"]), road,
                       controller(law), engine=RK4Scan(substeps))  # fmt: skip
        traj = dict(
            x=out.suspension_travel,
            force=out.tyre_force,  # the foundation force: what a load cell under it reads
            current=out.current,
            final=out.final_state.vehicle,
        )
        return flatness_loss(traj["x"], traj["force"]), traj

    def run(cases, coefficients):
        losses, traj = jax.vmap(one, in_axes=(0, None))(cases, coefficients)
        train = cases["train"]
        return jnp.sum(train * losses) / jnp.maximum(jnp.sum(train), 1.0), (losses, traj)

    if gradient:
        return eqx.filter_jit(jax.value_and_grad(run, argnums=1, has_aux=True))
    return eqx.filter_jit(run)


def braking_metrics(t, x, force, final, mass, speed):
    """Per-run numbers from a saved run (NumPy, one run): stroke x₂ = S/2 − x."""
    x2 = 0.5 * STROKE - np.asarray(x)
    f = np.asarray(force)
    v2 = np.gradient(x2, t)
    moving = np.nonzero(v2 > 1e-3)[0]
    first = moving[0] if moving.size else 0
    # stop: the rod's first halt after it started moving
    after = np.nonzero(v2[first:] <= 1e-2)[0]  # below 10 mm/s: creeping, not braking
    k = first + (after[0] if after.size else len(t) - 1 - first)
    distance, time = float(x2[:k + 1].max()), float(t[k])
    window = (x2 >= 0.1 * distance) & (x2 <= 0.9 * distance) & (np.arange(len(t)) <= k)
    fw = f[window]
    mean = float(fw.mean()) if fw.size else float("nan")
    final = np.asarray(final)
    gravity = mass * GRAVITY * np.sin(SLOPE)
    supplied = 0.5 * mass * speed**2 + gravity * float(final[0])
    return dict(
        stopping_distance_mm=1e3 * distance,
        stopping_time_s=time,
        bottomed=bool(x2.max() > STROKE - 2e-4),
        peak_force_N=float(f.max()),
        mean_force_N=mean,
        flatness_cv=float(fw.std() / mean) if fw.size else float("nan"),
        force_spread=float((fw.max() - fw.min()) / mean) if fw.size else float("nan"),
        energy_absorbed_J=float(final[4] + final[5]),
        energy_supplied_J=float(supplied),
        final_speed_mps=float(final[1]),
    )


def flatness_loss(x, force):
    """Differentiable objective of one run: the force variance over the braking phase
    (rod moving, inside the stroke) relative to its mean², plus the squared shortfall of
    the stop from 95 % of the stroke (a flat force should use the stroke, seed 003 §6:
    $F_b = E_k/x_{max}$) and a bottoming penalty."""
    x2 = 0.5 * STROKE - x
    v2 = jnp.gradient(x2) / DT
    w = jax.nn.sigmoid((v2 - 0.02) / 0.005) * jax.nn.sigmoid((STROKE - 1e-3 - x2) / 2e-4)
    w = w.at[:10].set(0.0)  # the impact transient of the first 5 ms is not braking
    mean = jnp.sum(w * force) / jnp.sum(w)
    cv2 = jnp.sum(w * (force - mean) ** 2) / (jnp.sum(w) * mean**2)
    reach = jnp.max(x2) / (0.95 * STROKE)
    overrun = jax.nn.softplus((jnp.max(x2) - (STROKE - 2e-3)) / 1e-3)
    return cv2 + (reach - 1.0) ** 2 + 0.5 * overrun
