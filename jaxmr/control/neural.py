"""A neural-network demand law (`NeuralPolicy`): a small MLP from measurements to current."""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from .._fields import FloatLike, positive
from ..vehicles import Measurements
from .laws import AbstractDemandLaw

__all__ = ["NeuralPolicy"]


class NeuralPolicy(AbstractDemandLaw):
    r"""A small MLP (equinox) from four measurements to a current demand [A].

    The inputs $[\dot z_s, \dot z_u, x, v]$ [m/s, m/s, m, m/s] (sprung and unsprung
    velocity, travel, relative velocity) are divided by `input_scale` before the network;
    its output passes through a softplus, so the demand is ≥ 0 (saturate it with
    `jaxmr.control.Controller`).

    **Arguments:**
    - `key`: a `jax.random` key for the initial weights.
    - `width`, `depth`: the hidden width and number of hidden layers (tanh activations).
    - `input_scale`: the typical size of each input [m/s, m/s, m, m/s], > 0.

    **Fields:** `mlp` (`eqx.nn.MLP`, 4 inputs, scalar output), `input_scale`.
    """

    mlp: eqx.nn.MLP
    input_scale: FloatLike = positive(unit="m/s, m/s, m, m/s")

    def __init__(self, key, width=16, depth=2, input_scale=(0.3, 1.0, 0.03, 0.3)):
        self.mlp = eqx.nn.MLP(4, "scalar", width, depth, activation=jnp.tanh, key=key)
        self.input_scale = input_scale

    def __check_init__(self):
        if self.input_scale.shape != (4,):
            raise ValueError(f"input_scale must have shape (4,); got {self.input_scale.shape}")

    def demand(self, m: Measurements):
        u = jnp.stack([m.sprung_velocity, m.unsprung_velocity, m.travel, m.relative_velocity])
        return jax.nn.softplus(self.mlp(u / self.input_scale))
