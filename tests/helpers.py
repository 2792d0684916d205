"""Shared test oracles: central finite differences of a scalar function, in float64."""

from __future__ import annotations

import importlib
import os
import pathlib
import sys

import jax
import jax.numpy as jnp
import numpy as np


def finite_difference(f, x, *, rel_step=None, direction=None):
    """Central difference of scalar `f` at `x` (float64).

    With `direction` it returns the directional derivative along it; otherwise the full
    gradient, one coordinate at a time. The step is `sqrt(eps) * max(|x|, 1e-12·…)`
    per coordinate (scaled to the magnitude of `x`), so parameters in SI units of very
    different size are handled alike.
    """
    x = np.asarray(x, dtype=np.float64)
    eps = np.finfo(np.float64).eps
    rel = np.sqrt(eps) if rel_step is None else rel_step
    f64 = lambda y: float(f(jnp.asarray(y, dtype=jnp.float64)))
    if direction is not None:
        d = np.asarray(direction, dtype=np.float64)
        h = rel * max(np.linalg.norm(x), 1e-300) / max(np.linalg.norm(d), 1e-300)
        return (f64(x + h * d) - f64(x - h * d)) / (2 * h)
    grad = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        h = rel * max(abs(x[i]), 1e-300)
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        grad[i] = (f64(xp) - f64(xm)) / (2 * h)
    return grad


def assert_grad_matches_fd(f, x, *, rtol=1e-6, atol=0.0, rel_step=None):
    """Assert `jax.grad(f)(x)` equals the central finite difference of `f` at `x`."""
    x = jnp.asarray(x, dtype=jnp.float64)
    g = np.asarray(jax.grad(f)(x))
    fd = finite_difference(f, x, rel_step=rel_step)
    assert np.all(np.isfinite(g)), f"non-finite gradient {g}"
    np.testing.assert_allclose(g, fd, rtol=rtol, atol=atol)
    return g, fd


def forced_cpu_devices_env(count, *, fast_compile=False):
    """The environment of a subprocess whose JAX sees `count` forced CPU devices.

    `fast_compile` asks XLA for less optimised machine code, which halves the compile time
    of large gradients and leaves what is computed unchanged."""
    env = dict(os.environ)
    flags = f" --xla_force_host_platform_device_count={count}"
    if fast_compile:
        flags += " --xla_backend_optimization_level=0 --xla_llvm_disable_expensive_passes=true"
    env["XLA_FLAGS"] = env.get("XLA_FLAGS", "") + flags
    env["JAX_PLATFORMS"] = "cpu"
    return env


EXPERIMENTS = pathlib.Path(__file__).resolve().parents[1] / "experiments"


def experiment(name):
    """The script `experiments/<name>.py` as a module (imported once; the folder goes on
    `sys.path`, where the scripts find their shared helpers)."""
    if str(EXPERIMENTS) not in sys.path:
        sys.path.insert(0, str(EXPERIMENTS))
    return importlib.import_module(name)
