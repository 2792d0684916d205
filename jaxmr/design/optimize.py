"""Gradient-based optimisation of a design problem, with checkpoints and exact resume.

`optimize` runs an optax optimiser (Adam by default, `default_optimizer`) on the
unconstrained parameters of a design problem (`jaxmr.design.AbstractDesignProblem`), shows
a progress bar with the loss and the worst constraint violation, returns the history, and
writes a checkpoint every few steps from which an interrupted run resumes to the same
result, to the last bit, as an uninterrupted one. The checkpoint records a fingerprint of
the settings (the problem's arrays and structure, the number of steps and any `settings`
given): a checkpoint of other settings, or an unreadable one, is refused with a
`CheckpointError` naming the file and the fix. A `KeyboardInterrupt` (Ctrl-C) writes the
last completed step to the checkpoint and is re-raised as `OptimizationInterrupted`.
"""

import json
import math
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax

from .. import _checkpoint


class OptimizeResult(eqx.Module):
    """`optimize`'s result: final unconstrained `params`, physical `design` (dict name →
    float, SI units: angles in radians), the per-step `history` (dict of lists: loss,
    comfort, worst violation, each constraint as `g_<name>`, evaluated at the parameters
    each step started from), `final` (the same record at the final parameters), `steps`
    taken and `converged` (the stopping rule of `optimize`'s `tolerance` was met; `False`
    when the run used all its steps or had no tolerance)."""

    params: jnp.ndarray
    design: dict = eqx.field(static=True)
    history: dict = eqx.field(static=True)
    final: dict = eqx.field(static=True)
    steps: int = eqx.field(static=True)
    converged: bool = eqx.field(static=True, default=False)


def default_optimizer(learning_rate=0.08, decay=0.97, floor=0.05):
    """Adam in the unconstrained space (where a unit step moves a parameter across about a
    quarter of its range) with the step size `learning_rate` · `decay`^k, k the step,
    never below `floor` · `learning_rate`: large steps first, then small enough for the
    loss to settle (`optimize`'s `tolerance`)."""
    schedule = lambda k: learning_rate * jnp.maximum(decay**k, floor)
    return optax.adam(schedule)


def converged(losses, tolerance, window=10):
    """Whether the last loss of `losses` differs from the one `window` steps earlier by
    less than `tolerance` relative to it (`False` before `window + 1` losses)."""
    if len(losses) <= window:
        return False
    last, before = losses[-1], losses[-1 - window]
    return abs(last - before) < tolerance * abs(last)


class OptimizationInterrupted(KeyboardInterrupt):  # noqa: N818 (it is a KeyboardInterrupt)
    """Ctrl-C during `optimize`: `step` steps were completed and, when `checkpoint` is not
    `None`, written there (resume with `resume=True`)."""

    def __init__(self, step, checkpoint):
        super().__init__(step, checkpoint)
        self.step, self.checkpoint = step, checkpoint


def fingerprint(problem, steps, settings=None):
    """A hex digest of what a run's result depends on: every array of `problem` (bytes,
    shape, dtype), its structure (static fields, without memory addresses), `steps` and
    the JSON-able `settings` (e.g. the learning rate)."""
    return _checkpoint.fingerprint(problem, {"steps": steps, "settings": settings})


def _checkpoint_write(path, step, params, opt_state, history, settings_id):
    leaves = jax.tree_util.tree_leaves(opt_state)
    arrays = {f"opt_{k}": np.asarray(x) for k, x in enumerate(leaves)}
    _checkpoint.write(path, settings_id, step=step, params=np.asarray(params),
                      history=json.dumps(history), **arrays)  # fmt: skip


def _checkpoint_read(path, opt_state, settings_id):
    leaves, treedef = jax.tree_util.tree_flatten(opt_state)
    names = ["step", "params", "history", *(f"opt_{k}" for k in range(len(leaves)))]
    data = _checkpoint.read(path, settings_id, names,
                            "problem, road grid, steps or learning rate")  # fmt: skip
    restored = [jnp.asarray(data[f"opt_{k}"]) for k in range(len(leaves))]
    history = json.loads(str(data["history"]))
    step, params = int(data["step"]), jnp.asarray(data["params"])
    return step, params, jax.tree_util.tree_unflatten(treedef, restored), history


@eqx.filter_jit
def loss_and_grad(problem, params):
    """(loss, objective, constraints, ∇loss) of `problem` at `params`, compiled once per
    problem structure (its float fields, `penalty` included, are traced). With
    `problem.sharded` the gradient is sharded like the loss: it differentiates
    `problem.parts` through the `shard_map` of `problem.evaluate`."""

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
    # A sharded loss returns its gradient, and so the new parameters, replicated over its
    # mesh; the initial parameters are one uncommitted array. Bring the new ones back to
    # that placement (as a checkpoint's are), so that every step calls the same compiled
    # loss and gradient: a new input sharding would compile them again (a minute or more).
    return jnp.asarray(np.asarray(params)), opt_state, loss, j, g


def _record(step, loss, j, g):
    """The history record of one step (floats); stops on a non-finite loss."""
    loss = float(loss)
    if not math.isfinite(loss):
        raise FloatingPointError(
            f"the loss became {loss} at step {step}; lower the learning rate or tighten the "
            f"parameter bounds (last finite design kept in the checkpoint)"
        )
    worst = max(float(v) for v in g.values())
    record = {"step": step, "loss": loss, "comfort": float(j), "worst_violation": worst}
    record.update({f"g_{name}": float(v) for name, v in g.items()})
    return record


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
    settings=None,
    tolerance=None,
    window=10,
):
    """Minimise `problem.loss` with an optax optimiser from `problem.init_params`.

    **Arguments:**
    - `problem`: a `jaxmr.design.AbstractDesignProblem`.
    - `optimizer`: an `optax.GradientTransformation`; default `default_optimizer()`.
    - `steps`: the largest number of optimiser steps.
    - `tolerance`, `window`: stop once the loss changed by less than `tolerance` (relative)
      over the last `window` steps (`converged`); `None` runs all `steps`.
    - `checkpoint`: a file path (`.npz`); written every `checkpoint_every` steps and at the
      end, atomically. With `resume=True` and an existing checkpoint the run continues from
      it and reaches the same result as an uninterrupted run; a checkpoint written with
      other settings (`fingerprint`) or an unreadable one raises `CheckpointError`.
    - `progress`: show a tqdm bar with the loss and the worst violation.
    - `callback(step, params, record)`: called after each step (e.g. to stop early).
    - `settings`: JSON-able settings not visible in `problem` or `steps` that the result
      depends on (e.g. `{"learning_rate": 0.1}`), recorded in the checkpoint's fingerprint.

    **Returns:** an `OptimizeResult`.

    **Raises:** `CheckpointError` (see `checkpoint`); `OptimizationInterrupted` on Ctrl-C,
    after writing the last completed step to `checkpoint`.
    """
    optimizer = default_optimizer() if optimizer is None else optimizer
    params = problem.init_params
    opt_state = optimizer.init(params)
    history = {"step": [], "loss": [], "comfort": [], "worst_violation": []}
    start = 0
    path = None if checkpoint is None else pathlib.Path(checkpoint)
    rule = {"settings": settings, "tolerance": tolerance, "window": window}
    settings_id = None if path is None else fingerprint(problem, steps, rule)
    if path is not None and resume and path.exists():
        start, params, opt_state, history = _checkpoint_read(path, opt_state, settings_id)

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=steps, initial=start, desc="jaxmr design", unit="step")
        if start < steps:
            # the first step compiles the loss and its gradient (tens of seconds on a laptop
            # CPU), unless this process already has (`with_reference_comfort` does) or JAX's
            # persistent compilation cache holds them
            bar.set_postfix_str("compiling the loss and its gradient ...")

    done = (start, params, opt_state)  # the last completed step
    if tolerance is not None and converged(history["loss"], tolerance, window):
        steps = start  # resumed from a run that had already converged
    try:
        for k in range(start, steps):
            new_params, new_state, loss, j, g = _step(problem, optimizer, params, opt_state)
            record = _record(k + 1, loss, j, g)
            for name, v in record.items():
                history.setdefault(name, []).append(v)
            params, opt_state = new_params, new_state
            done = (k + 1, params, opt_state)
            if bar is not None:
                bar.set_postfix(loss=f"{record['loss']:.4f}", comfort=f"{record['comfort']:.4f}",
                                worst=f"{record['worst_violation']:+.3f}")  # fmt: skip
                bar.update(1)
            if path is not None and ((k + 1) % checkpoint_every == 0 or k + 1 == steps):
                _checkpoint_write(path, *done, history, settings_id)
            if callback is not None:
                callback(k + 1, params, record)
            if tolerance is not None and converged(history["loss"], tolerance, window):
                if path is not None:
                    _checkpoint_write(path, *done, history, settings_id)
                break
    except KeyboardInterrupt:
        if path is not None and done[0] > start:
            kept = {name: v[: done[0]] for name, v in history.items()}
            _checkpoint_write(path, *done, kept, settings_id)
        written = path if path is not None and path.exists() else None
        raise OptimizationInterrupted(done[0], written) from None
    finally:
        if bar is not None:
            bar.close()
    taken = done[0]
    final = _record(taken, *loss_and_grad(problem, params)[:3])
    design = {n: float(v) for n, v in problem.to_physical(params)._asdict().items()}
    stopped = tolerance is not None and converged(history["loss"], tolerance, window)
    return OptimizeResult(params=params, design=design, history=history, final=final,
                          steps=taken, converged=stopped)  # fmt: skip
