r"""Design problems: bounded physical parameters, road batches, objective, constraints,
gradient-based optimisation with checkpoints, held-out evaluation and sensitivities.

A `DesignProblem` maps a vector of *unconstrained* numbers $u$ to physical parameters
$p = p_{lo} + (p_{hi} - p_{lo})\,\sigma(u)$ (each bounded, in SI units), builds the damper and
controller from them, simulates the vehicle over a batch of roads with the fixed-step
engine and returns

$$L(u) = \frac{J(p)}{J_0} + \mu \sum_k \max(g_k(p), 0)^2 ,$$

the expected ISO 2631-1 Wk-weighted RMS sprung acceleration $J$ (normalised by its value
$J_0$ at the initial design) plus smooth quadratic penalties of the normalised constraint
violations $g_k \le 0$ (a softplus of small width replaces the max, so $L$ is smooth).
Every piece is a plain JAX function: `problem.loss` is `jit`-, `grad`- and `vmap`-able.

`optimize` runs an optax optimiser (Adam by default) on $u$, shows a progress bar with the
loss and the worst violation, returns the history, and writes a checkpoint every few steps
from which an interrupted run resumes exactly.

`default_problem()` is the main job of `jaxmr design` (DESIGN.md §1, issue "the main
job"): a passenger quarter car with an NDS-MRD (`jaxmr.dampers.DisplacementSensitive`) and
a smoothed skyhook controller, designed over ISO 8608 roads of classes B–D at 10–30 m/s.
"""

import dataclasses
import json
import math
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax

from . import control, parallel, roads
from ._numerics import softplus
from ._validation import check_positive
from .dampers import DisplacementSensitive, PistonValve
from .engines import RK4Scan
from .simulate import simulate, stable_substeps
from .vehicles import QuarterCar


@dataclasses.dataclass(frozen=True)
class Parameter:
    """A design parameter: `name`, `unit`, bounds `low` < `high`, initial `value`."""

    name: str
    unit: str
    low: float
    high: float
    value: float

    def __post_init__(self):
        if not self.low < self.value < self.high:
            raise ValueError(
                f"parameter {self.name}: initial value {self.value:g} {self.unit} must lie "
                f"strictly inside its bounds ({self.low:g}, {self.high:g}) {self.unit}"
            )


# The NDS-MRD design parameters and how each one enters the model.
NDS_PARAMETERS = (
    Parameter("cylinder_gap", "m", 0.8e-3, 3.0e-3, 1.97e-3),
    Parameter("cone_angle", "deg", 0.0, 2.4, 1.56),
    Parameter("pole_length", "m", 4e-3, 10e-3, 6e-3),
    Parameter("piston_radius", "m", 18e-3, 26e-3, 22e-3),
    Parameter("wire_diameter", "m", 0.25e-3, 0.8e-3, 0.384e-3),
    Parameter("skyhook_gain", "A·s/m", 1.0, 60.0, 20.0),
    Parameter("max_current", "A", 0.5, 3.0, 2.5),
)


def nds_system(p, base_damper, base_controller):
    """Damper and controller of the NDS-MRD design `p` (dict of physical values).

    The core radius scales with the piston radius (the reference ratio 0.659, which keeps
    the steel's flux capacity in proportion to the pole area), the rod is fixed, the cone
    keeps its zone layout; the coil fills the window between core and pole tips."""
    ratio = base_damper.core_radius / base_damper.piston_radius
    prof = eqx.tree_at(
        lambda g: (g.cylinder_gap, g.cone_angle),
        base_damper.gap_profile,
        (p["cylinder_gap"], jnp.deg2rad(p["cone_angle"])),
    )
    damper = eqx.tree_at(
        lambda d: (d.gap_profile, d.pole_length, d.piston_radius, d.core_radius, d.wire_diameter),
        base_damper,
        (prof, p["pole_length"], p["piston_radius"], ratio * p["piston_radius"],
         p["wire_diameter"]),
    )  # fmt: skip
    ctrl = eqx.tree_at(
        lambda c: (c.law.gain, c.max_current),
        base_controller,
        (p["skyhook_gain"], p["max_current"]),
    )
    return damper, ctrl


class Limits(eqx.Module):
    """Constraint limits of the default problem (each reported as a normalised violation).

    - `tyre_load_ratio`: RMS dynamic tyre load / static load, averaged over the roads,
      ≤ this [-] (road holding; the roughest roads at speed exceed 1/3 with any damper).
    - `stroke`: half stroke [m]; 3 × RMS travel (a 3σ peak), averaged over the roads, ≤ it.
    - `reference_velocity` [m/s], `max_off_force`, `min_on_force` [N]: the force window at
      the stroke centre (seed 004 designs for 826–2150 N at 0.5 m/s; here the off-state
      force must stay below `max_off_force` and the on-state force at I_max reach
      `min_on_force`).
    - `fluid_saturation` [T]: mean gap B at I_max at the stroke end ≤ it (beyond the yield
      law's fitted range the fluid gives no more force).
    - `max_power` [W]: coil power R I_max² ≤ it.
    - `max_fill`: the coil's copper fill ≤ this (the winding fits the window).
    """

    tyre_load_ratio: float = 0.45
    stroke: float = 0.06
    reference_velocity: float = 0.5
    max_off_force: float = 826.0
    min_on_force: float = 800.0
    fluid_saturation: float = 1.0
    max_power: float = 40.0
    max_fill: float = 0.6


class DesignProblem(eqx.Module):
    """A gradient-based design problem (module docstring).

    **Fields:** `parameters` (tuple of `Parameter`, static), `vehicle`, `base_damper`,
    `base_controller`, `roads` (a batched `jaxmr.roads.Road`), `heldout_roads`,
    `limits` (`Limits`), `substeps` (RK4 sub-steps, static), `penalty` μ (an array, so
    that changing it reuses the compiled loss), `violation_smoothing`, `reference_comfort`
    $J_0$ [m/s²] (an array), `table_size` (static), `sharded` (static: run the per-road
    simulations with the road batch sharded over all devices, `jaxmr.parallel.batch_map`;
    the loss and its gradient are then both sharded).
    """

    parameters: tuple = eqx.field(static=True)
    vehicle: QuarterCar
    base_damper: PistonValve
    base_controller: control.Controller
    roads: roads.Road
    heldout_roads: roads.Road
    limits: Limits
    substeps: int = eqx.field(static=True)
    penalty: float = 30.0
    violation_smoothing: float = 0.01
    reference_comfort: float = 1.0
    table_size: tuple = eqx.field(static=True, default=(17, 9))
    sharded: bool = eqx.field(static=True, default=False)

    # --- parameter maps ----------------------------------------------------------------

    @property
    def names(self):
        return tuple(p.name for p in self.parameters)

    @property
    def init_params(self):
        """The initial design in the unconstrained space, shape (n,)."""
        return self.to_unconstrained({p.name: p.value for p in self.parameters})

    def to_physical(self, u):
        """Unconstrained vector → dict of physical values (units of `Parameter.unit`)."""
        return {
            p.name: p.low + (p.high - p.low) * jax.nn.sigmoid(u[k])
            for k, p in enumerate(self.parameters)
        }

    def to_unconstrained(self, values):
        """Dict of physical values → unconstrained vector."""
        out = []
        for p in self.parameters:
            s = (float(values[p.name]) - p.low) / (p.high - p.low)
            if not 0.0 < s < 1.0:
                raise ValueError(
                    f"{p.name} = {float(values[p.name]):g} {p.unit} is outside its bounds "
                    f"({p.low:g}, {p.high:g}) {p.unit}"
                )
            out.append(math.log(s / (1.0 - s)))
        return jnp.asarray(out)

    def system(self, u):
        """(damper, controller) of the design `u`, the damper's field tabulated (prepared)."""
        damper, ctrl = nds_system(self.to_physical(u), self.base_damper, self.base_controller)
        n_x, n_i = self.table_size
        return damper.tabulated(current_limit=3.0, n_travel=n_x, n_current=n_i).prepare(), ctrl

    # --- evaluation -----------------------------------------------------------------------

    def evaluate(self, u, road_batch=None, system=None):
        """Per-road responses (`SimulationResult` with a batch axis, `save=False`).

        With `sharded` the road batch is split over all devices (padded when it does not
        divide among them, the padding dropped from the result); the vehicle, damper and
        controller, traced functions of `u`, reach every shard as replicated inputs."""
        road_batch = self.roads if road_batch is None else road_batch
        damper, ctrl = self.system(u) if system is None else system
        n_sub = self.substeps

        def one(road, vehicle, damper, ctrl):
            return simulate(vehicle, damper, road, ctrl, engine=RK4Scan(n_sub), save=False)

        mesh = parallel.batch_mesh() if self.sharded else None
        return parallel.batch_map(one, mesh)(road_batch, self.vehicle, damper, ctrl)

    def comfort(self, u, road_batch=None):
        """Expected Wk-weighted RMS sprung acceleration over the road batch [m/s²]."""
        return jnp.mean(self.evaluate(u, road_batch).weighted_rms_acceleration)

    def force_window(self, u, system=None):
        """(off-state, on-state) force [N] at the stroke centre and `reference_velocity`."""
        damper, ctrl = self.system(u) if system is None else system
        v = self.limits.reference_velocity
        f_off = damper.field_force(0.0, v, 0.0) + damper.friction(v)
        f_on = damper.field_force(0.0, v, ctrl.max_current) + damper.friction(v)
        return f_off, f_on

    def constraints(self, u, out=None, system=None):
        """Normalised constraint values g_k (≤ 0 is feasible), as a dict."""
        lim = self.limits
        system = self.system(u) if system is None else system
        out = self.evaluate(u, system=system) if out is None else out
        damper, ctrl = system
        f_off, f_on = self.force_window(u, system)
        coil = damper.coil
        end = self.base_damper.gap_profile.stroke_half_length - 0.5 * damper.piston_length
        b_end = jnp.mean(damper.pole_flux_density(end, ctrl.max_current))
        return {
            "tyre_load": jnp.mean(out.tyre_load_ratio) / lim.tyre_load_ratio - 1.0,
            "travel": jnp.mean(3.0 * out.travel_rms) / lim.stroke - 1.0,
            "off_force": f_off / lim.max_off_force - 1.0,
            "on_force": 1.0 - f_on / lim.min_on_force,
            "fluid_saturation": b_end / lim.fluid_saturation - 1.0,
            "coil_power": coil.power(ctrl.max_current) / lim.max_power - 1.0,
            "coil_fill": coil.fill_factor / lim.max_fill - 1.0,
        }

    def parts(self, u):
        """(comfort J [m/s²], constraints dict, loss) in one evaluation."""
        system = self.system(u)
        out = self.evaluate(u, system=system)
        j = jnp.mean(out.weighted_rms_acceleration)
        g = self.constraints(u, out, system)
        s = self.violation_smoothing
        pen = sum(softplus(v, s) ** 2 for v in g.values())
        return j, g, j / self.reference_comfort + self.penalty * pen

    def loss(self, u):
        """The scalar loss L(u) (module docstring); jit/grad/vmap-able."""
        return self.parts(u)[2]

    def sensitivities(self, u):
        r"""Normalised sensitivities $(\partial J/\partial p)\,p/J$ of the comfort and of the
        on-state force window, one entry per parameter (dicts).

        The comfort gradient is `loss_and_grad` of this problem with the penalty set to 0
        (the same compiled function as the optimiser's step), mapped from the unconstrained
        to the physical parameters ($\mathrm{d}p/\mathrm{d}u = (p_{hi} - p_{lo})\sigma(1-\sigma)$);
        the force window is differentiated through the exact circuit solve."""
        free = eqx.tree_at(lambda pb: pb.penalty, self, jnp.zeros_like(self.penalty))
        _, j, _, grad_u = loss_and_grad(free, u)
        values = self.to_physical(u)
        lows = jnp.array([p.low for p in self.parameters])
        highs = jnp.array([p.high for p in self.parameters])
        sig = jax.nn.sigmoid(u)
        dj_dp = grad_u * self.reference_comfort / ((highs - lows) * sig * (1.0 - sig))
        pvec = jnp.stack([values[n] for n in self.names])
        out = {"comfort": {n: float(dj_dp[k] * pvec[k] / j) for k, n in enumerate(self.names)}}

        def force_of(pv):
            p = dict(zip(self.names, pv, strict=True))
            damper, _ = nds_system(p, self.base_damper, self.base_controller)
            v = self.limits.reference_velocity
            return damper.field_force(0.0, v, p["max_current"]) + damper.friction(v)

        f, df = eqx.filter_jit(jax.value_and_grad(force_of))(pvec)
        out["on_force"] = {n: float(df[k] * pvec[k] / f) for k, n in enumerate(self.names)}
        return out


def road_batch(classes, speeds, realisations, duration, dt, key):
    """ISO 8608 roads: every class × speed × realisation, one random phase set each."""
    cells = [(c, v) for c in classes for v in speeds for _ in range(realisations)]
    keys = jax.random.split(key, len(cells))
    g = jnp.asarray([roads.iso8608_roughness(c) for c, _ in cells])
    vs = jnp.asarray([float(v) for _, v in cells])
    return jax.vmap(lambda k, gd, v: roads.iso8608(gd, speed=v, duration=duration, dt=dt,
                                                   key=k))(keys, g, vs)  # fmt: skip


@eqx.filter_jit
def _comfort(problem, u):
    """`problem.comfort(u)`, compiled once per problem structure (reused by every
    `default_problem` call with the same road grid)."""
    return problem.comfort(u)


def default_problem(
    *,
    classes=("B", "C", "D"),
    speeds=(10.0, 20.0, 30.0),
    realisations=1,
    duration=3.0,
    dt=1e-3,
    seed=0,
    limits=None,
    penalty=30.0,
    velocity_smoothing=0.01,
    sharded=None,
):
    """The main job's problem: NDS-MRD + smoothed skyhook on a passenger quarter car.

    Training roads: every class in `classes` × speed in `speeds` × `realisations` random
    phase sets of `duration` s; held-out roads: the same grid with other random phases
    (key `seed + 1`). The damper starts from the calibrated reference
    (`DisplacementSensitive`) with `velocity_smoothing` [m/s] for the simulation: 0.01 m/s
    changes the comfort metric by under 1 % against the rig's 2 mm/s (0.8 % on the
    smoothest road, class B at 10 m/s; `tests/test_design.py` checks it) and allows a
    2.3× larger explicit step.

    `sharded`: shard the road batch of the loss and its gradient over all devices
    (`DesignProblem.sharded`); `None` shards when `jax.device_count() > 1`.
    """
    check_positive("duration", duration, unit="s")
    check_positive("dt", dt, unit="s")
    if realisations < 1:
        raise ValueError(f"realisations must be ≥ 1; got {realisations}")
    if sharded not in (None, True, False):
        raise ValueError(f"sharded must be None, True or False; got {sharded!r}")
    if sharded is None:
        sharded = jax.device_count() > 1
    vehicle = QuarterCar()
    base = DisplacementSensitive(velocity_smoothing=velocity_smoothing, slices_per_pole=2)
    ctrl = control.Controller(control.Skyhook(gain=20.0), max_current=2.5)
    key = jax.random.key(seed)
    train = road_batch(classes, speeds, realisations, duration, dt, key)
    held = road_batch(classes, speeds, realisations, duration, dt, jax.random.key(seed + 1))
    n = stable_substeps(vehicle, base, dt, ctrl)
    problem = DesignProblem(
        parameters=NDS_PARAMETERS,
        vehicle=vehicle,
        base_damper=base,
        base_controller=ctrl,
        roads=train,
        heldout_roads=held,
        limits=Limits() if limits is None else limits,
        substeps=n,
        penalty=jnp.asarray(penalty, dtype=float),
        reference_comfort=jnp.asarray(1.0, dtype=float),
        sharded=bool(sharded),
    )
    j0 = float(_comfort(problem, problem.init_params))
    return eqx.tree_at(lambda p: p.reference_comfort, problem, jnp.asarray(j0, dtype=float))


# --- optimisation -------------------------------------------------------------------------


class OptimizeResult(eqx.Module):
    """`optimize`'s result: final unconstrained `params`, physical `design` (dict), the
    per-step `history` (dict of lists: loss, comfort, worst violation, each constraint,
    evaluated at the parameters each step started from), `final` (the same record at the
    final parameters) and `steps` taken."""

    params: jnp.ndarray
    design: dict = eqx.field(static=True)
    history: dict = eqx.field(static=True)
    final: dict = eqx.field(static=True)
    steps: int = eqx.field(static=True)


def _checkpoint_write(path, step, params, opt_state, history):
    leaves = jax.tree_util.tree_leaves(opt_state)
    arrays = {f"opt_{k}": np.asarray(x) for k, x in enumerate(leaves)}
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, step=step, params=np.asarray(params), history=json.dumps(history), **arrays)
    tmp.replace(path)


def _checkpoint_read(path, opt_state):
    data = np.load(path, allow_pickle=False)
    leaves, treedef = jax.tree_util.tree_flatten(opt_state)
    restored = [jnp.asarray(data[f"opt_{k}"]) for k in range(len(leaves))]
    history = json.loads(str(data["history"]))
    return (int(data["step"]), jnp.asarray(data["params"]),
            jax.tree_util.tree_unflatten(treedef, restored), history)  # fmt: skip


DEFAULT_OPTIMIZER = optax.adam(0.08)
"""Adam, learning rate 0.08 in the unconstrained space (one object, so that repeated
`optimize` calls on the same problem reuse the compiled step)."""


@eqx.filter_jit
def loss_and_grad(problem, params):
    """(loss, comfort, constraints, ∇loss) of `problem` at `params`, compiled once per
    problem structure (its float fields, `penalty` included, are traced). With
    `problem.sharded` the gradient is sharded like the loss: it differentiates `parts`
    through the `shard_map` of `evaluate`."""

    def f(u):
        j, g, loss = problem.parts(u)
        return loss, (j, g)

    (loss, (j, g)), grad = jax.value_and_grad(f, has_aux=True)(params)
    return loss, j, g, grad


def _step(problem, optimizer, params, opt_state):
    """One optimiser step: the compiled loss and gradient, then the optax update."""
    loss, j, g, grad = loss_and_grad(problem, params)
    # optax mixes its integer step count with floats; allow that under strict promotion.
    with jax.numpy_dtype_promotion("standard"):
        updates, opt_state = optimizer.update(grad, opt_state, params)
        params = optax.apply_updates(params, updates)
    return params, opt_state, loss, j, g


def optimize(
    problem,
    optimizer=None,
    steps=60,
    *,
    checkpoint=None,
    checkpoint_every=5,
    resume=False,
    progress=True,
    callback=None,
):
    """Minimise `problem.loss` with an optax optimiser from `problem.init_params`.

    **Arguments:**
    - `optimizer`: an `optax.GradientTransformation`; default Adam, learning rate 0.08 in
      the unconstrained space (where a unit step moves a parameter across about a quarter
      of its range).
    - `steps`: total number of optimiser steps.
    - `checkpoint`: a file path (`.npz`); written every `checkpoint_every` steps and at the
      end, atomically. With `resume=True` and an existing checkpoint the run continues from
      it and reaches the same result as an uninterrupted run.
    - `progress`: show a tqdm bar with the loss and the worst violation.
    - `callback(step, params, record)`: called after each step (e.g. to stop early).

    **Returns:** an `OptimizeResult`.
    """
    optimizer = DEFAULT_OPTIMIZER if optimizer is None else optimizer
    params = problem.init_params
    opt_state = optimizer.init(params)
    history = {"step": [], "loss": [], "comfort": [], "worst_violation": []}
    start = 0
    path = None if checkpoint is None else pathlib.Path(checkpoint)
    if path is not None and resume and path.exists():
        start, params, opt_state, history = _checkpoint_read(path, opt_state)

    step = lambda params, opt_state: _step(problem, optimizer, params, opt_state)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=steps, initial=start, desc="jaxmr design", unit="step")

    def record_of(k, loss, j, g):
        loss = float(loss)
        if not math.isfinite(loss):
            raise FloatingPointError(
                f"the loss became {loss} at step {k}; lower the learning rate or tighten the "
                f"parameter bounds (last finite design kept in the checkpoint)"
            )
        worst = max(float(v) for v in g.values())
        record = {"step": k, "loss": loss, "comfort": float(j), "worst_violation": worst}
        record.update({f"g_{name}": float(v) for name, v in g.items()})
        return record

    for k in range(start, steps):
        new_params, new_state, loss, j, g = step(params, opt_state)
        record = record_of(k + 1, loss, j, g)
        params, opt_state = new_params, new_state
        loss, worst = record["loss"], record["worst_violation"]
        for name, v in record.items():
            history.setdefault(name, []).append(v)
        if bar is not None:
            bar.set_postfix(loss=f"{loss:.4f}", comfort=f"{record['comfort']:.4f}",
                            worst=f"{worst:+.3f}")  # fmt: skip
            bar.update(1)
        if path is not None and ((k + 1) % checkpoint_every == 0 or k + 1 == steps):
            _checkpoint_write(path, k + 1, params, opt_state, history)
        if callback is not None:
            callback(k + 1, params, record)
    if bar is not None:
        bar.close()
    final = record_of(steps, *step(params, opt_state)[2:])  # the compiled step, update unused
    design = {n: float(v) for n, v in problem.to_physical(params).items()}
    return OptimizeResult(params=params, design=design, history=history, final=final,
                          steps=steps)  # fmt: skip
