"""Test configuration: float64 and strict promotion for every test (STYLE.md), and XLA's
fast compilation.

The suite is bound by XLA compilation (most tests compile a gradient through a short
simulation and run it for a second), so its CPU programs are compiled with LLVM's
expensive passes off and backend optimisation level 0: the design loss's gradient
compiled 23 % faster that way (one test, 165 s against 215 s, run side by side), and a
simulation-bound test (seed 001's quick script) took the same time. What is computed is
unchanged; a user's own `XLA_FLAGS` optimisation level is left alone, and the flags reach
the tests' subprocesses through the environment."""

import os

if "xla_backend_optimization_level" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = (
        os.environ.get("XLA_FLAGS", "")
        + " --xla_backend_optimization_level=0 --xla_llvm_disable_expensive_passes=true"
    )

import jax  # noqa: E402 (after XLA_FLAGS, which JAX reads when it starts its backend)
import pytest

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_numpy_rank_promotion", "raise")
jax.config.update("jax_numpy_dtype_promotion", "strict")


@pytest.fixture(autouse=True, scope="module")
def _release_compiled_programs():
    """Drop JAX's compiled programs after each test module: a test worker runs hundreds of
    modules, and their executables would otherwise accumulate in its memory (one worker
    reached 16 GB and was killed by the kernel)."""
    yield
    jax.clear_caches()
