"""The identification residual: a model driven through measured motions, minus the
measured forces (`jaxmr.rig.prescribed_motion` for each history)."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..rig import default_engine, prescribed_motion


def model_forces(model, histories, engines):
    """The model's force history [N] along each of `histories` (list of arrays)."""
    return [
        prescribed_motion(model, h.t, h.x, h.current, v=h.v, engine=e, throw=False).force
        for h, e in zip(histories, engines, strict=True)
    ]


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
