"""The identification residual: a model driven through measured motions, minus the
measured forces (`jaxmr.rig.prescribed_motion` for each history)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..rig import default_engine, prescribed_motion


def model_forces(model, histories, engines):
    """The model's force history [N] along each of `histories` (list of arrays).

    Histories on grids of one length driven by one engine are run as one `vmap`ped rig
    run: one scan in the compiled program instead of one per history (the L-BFGS step of
    seed 001's joint fit of five loops compiled in 15 s instead of 39.5 s). The forces
    come back in the order of `histories`."""
    groups = {}
    for k, (h, e) in enumerate(zip(histories, engines, strict=True)):
        groups.setdefault((h.t.shape, _engine_key(e)), []).append(k)
    forces = [None] * len(histories)
    for members in groups.values():
        engine = engines[members[0]]
        run = lambda t, x, v, i, e=engine: prescribed_motion(
            model, t, x, i, v=v, engine=e, throw=False).force  # fmt: skip
        if len(members) == 1:
            h = histories[members[0]]
            forces[members[0]] = run(h.t, h.x, h.v, h.current)
            continue
        stacked = [jnp.stack([getattr(histories[k], name) for k in members])
                   for name in ("t", "x", "v", "current")]  # fmt: skip
        batch = jax.vmap(run)(*stacked)
        for j, k in enumerate(members):
            forces[k] = batch[j]
    return forces


def _engine_key(engine):
    """A key under which equal engines group (an engine that cannot be hashed groups with
    itself only)."""
    try:
        hash(engine)
    except TypeError:
        return id(engine)
    return engine


def residuals(model, histories, engines):
    """Model minus measured force [N] over all samples of all histories, `(N,)`."""
    forces = model_forces(model, histories, engines)
    return jnp.concatenate([f - h.force for f, h in zip(forces, histories, strict=True)])


def engines_for(histories, engine=None):
    """`engine` for every history, or each history's `jaxmr.rig.default_engine`."""
    return [default_engine(h.t) if engine is None else engine for h in histories]


def force_variance(histories) -> float:
    """The variance [N²] of all measured force samples (the NRMSE's normaliser)."""
    return float(np.var(np.concatenate([h.force for h in histories])))
