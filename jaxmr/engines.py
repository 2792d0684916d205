r"""Integration engines: strategies that advance a state PyTree over a grid of sample times.

Every engine integrates $\dot y = f(t, y)$ (`field(t, y)`, any PyTree `y`) from the first
to the last of the sample times `ts` and returns a `Trajectory`: the final state, the state
at every sample (when asked) and a `RESULTS` code. `jaxmr.simulate` and the virtual test
rig (`jaxmr.rig`) both run on them, so the two share one integrator.

An exogenous input sampled on the same grid (a road under the wheels) is passed as
`inputs=Samples(value, rate)`: the engine interpolates it by the $C^1$ cubic Hermite
interpolant of its samples and time derivatives and calls `field(t, y, u)` with
`u = (value(t), rate(t))`. `RK4Scan` reads the two samples that bracket each interval as
the `lax.scan`'s per-interval input, time-major and contiguous, and evaluates the
interpolant at its fixed stage fractions with constant weights; indexing a batch of
long records by time inside the loop instead (a gather per stage) cost 3–4 µs per
gather for 64 roads of 8,000 samples, more than the whole vehicle.

- `RK4Scan(substeps)` — classical fourth-order Runge–Kutta with `substeps` equal steps per
  sample interval, in one `lax.scan`: the fast engine for large batches and for gradients
  (reverse mode through the scan). Without saved states the scan runs over the
  sub-steps themselves (each interval's inputs repeated `substeps` times): with a loop over
  the sub-steps nested in a scan over the intervals, the main job's loss and gradient
  (108 NDS-MRD roads of 10 s, 2 sub-steps, 2 devices) took 4.69 s and compiled in 43 s,
  against 2.99 s and 38 s flat, the same loss to the last bit (its forward pass alone:
  0.67 s nested, 0.76 s flat). Forward alone, the nested layout is the faster one at
  large batches (`benchmarks/engines.py`): `flat=False` selects it.
  With saved states it scans over the intervals, saving each one's end, its sub-steps in a
  loop. With `remat=True` each scan step is rematerialised in reverse mode
  (`jax.checkpoint`): a gradient stores one state per scan step instead of every stage
  (a batch of 64 tabulated NDS-MRD runs of 10 s needed 45 GB without it), at the cost of
  one more forward pass. Explicit RK4 is
  stable for a real eigenvalue while $|\lambda| h \le 2.78$: a smoothed MR law's
  pre-yield slope makes suspension dynamics stiff, so choose `substeps` with
  `jaxmr.simulate.stable_substeps`.
- `Diffrax(solver, stepsize_controller, adjoint, max_steps)` — `diffrax.diffeqsolve`: the
  accuracy reference and the engine for stiff (implicit solvers) and adaptive work. Its
  default is Tsit5 with a PID controller (rtol 1e-8, atol 1e-10) whose largest step is the
  sample interval, so an adaptive step never jumps over a road feature it has not sampled.
  Never give it `diffrax.BacksolveAdjoint` for a damped suspension: re-integrating damped
  dynamics backwards in time grows exponentially (gradients wrong by orders of magnitude);
  the default `RecursiveCheckpointAdjoint` is exact.

Under `vmap` prefer `RK4Scan`: a vmapped adaptive loop runs until its slowest member ends.
"""

import abc

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import PyTree

from ._numerics import cubic_hermite, sampled_hermite
from ._validation import check_positive_int


class RESULTS(eqx.Enumeration):
    """How an integration ended (`Trajectory.result`, `SimulationResult.result`). The
    engines set the first four; `jaxmr.simulate` adds the last two from the damper's
    field check (`jaxmr.dampers.base`, `field_check`)."""

    successful = ""
    nonfinite_state = (
        "The state became NaN or infinite: the explicit integration diverged. Take more "
        "sub-steps (RK4Scan(substeps=...), see jaxmr.simulate.stable_substeps) or use an "
        "implicit solver (Diffrax(solver=diffrax.Kvaerno5(), ...))."
    )
    max_steps_reached = (
        "The solver took max_steps steps before the end of the grid. Increase "
        "Diffrax(max_steps=...) or loosen the step-size controller's tolerances."
    )
    solver_failed = (
        "The diffrax solver failed (the step size collapsed or an implicit solve did not converge)."
    )
    circuit_not_converged = (
        "The magnetic circuit solve behind the damper's field did not converge (at an "
        "evaluation, or at a node of its field table): the force used its last Newton "
        "iterate. Check the valve geometry and the current."
    )
    field_beyond_fit = (
        "The damper's field left its fitted range: the pole flux density exceeds the "
        "fluid's fitted yield-law range (PolynomialYield.b_max, with a 5 % margin), where "
        "the yield stress is held flat, or the current exceeds its field table's "
        "current_limit, where the table is extrapolated. Lower the current, tabulate to a "
        "higher current_limit, or use a fluid law fitted to higher fields."
    )


class Samples(eqx.Module):
    """An exogenous input sampled on an engine's grid `ts`: `value` and its time derivative
    `rate` [value/s], PyTrees of one structure whose arrays have the time axis first
    (shape `(N, ...)`)."""

    value: PyTree
    rate: PyTree


def _interpolated(start, end, h, s):
    """`(value, rate)` of the input between the samples `start` and `end` (`(value, rate)`
    pairs of PyTrees) at the fraction `s` of an interval of length `h` [s]."""
    pairs = jax.tree.map(lambda p0, m0, p1, m1: cubic_hermite(p0, h * m0, p1, h * m1, s),
                         start[0], start[1], end[0], end[1])  # fmt: skip
    outer = jax.tree.structure(start[0])
    value, slope = jax.tree.transpose(outer, jax.tree.structure((0, 0)), pairs)
    return value, jax.tree.map(lambda d: d / h, slope)


def _input_at(ts, inputs, time):
    """`(value, rate)` of `inputs` (`Samples`) at any `time` [s] (a gather: adaptive use)."""
    pairs = jax.tree.map(lambda p, m: sampled_hermite(ts, p, m, time), inputs.value, inputs.rate)
    outer = jax.tree.structure(inputs.value)
    return jax.tree.transpose(outer, jax.tree.structure((0, 0)), pairs)


class Trajectory(eqx.Module):
    """What an engine returns: `final` (the state at `ts[-1]`), `states` (the state at every
    sample time, stacked along a leading axis, or `None`) and `result` (`RESULTS`)."""

    final: PyTree
    states: PyTree | None
    result: RESULTS


def _all_finite(tree):
    leaves = [jnp.all(jnp.isfinite(a)) for a in jax.tree.leaves(tree)]
    return jnp.all(jnp.stack(leaves)) if leaves else jnp.array(True)


class AbstractEngine(eqx.Module):
    """An integration strategy (module docstring)."""

    @abc.abstractmethod
    def integrate(self, field, y0, ts, *, save: bool, inputs: Samples | None = None
                  ) -> Trajectory:  # fmt: skip
        """Integrate `field(t, y)` from `y0` at `ts[0]` over the increasing sample times
        `ts` [s] (shape `(N,)`, N ≥ 2); with `save` also return the state at every
        sample. With `inputs` (`Samples` on `ts`) the field is `field(t, y, u)`, `u` the
        interpolated input `(value, rate)` at `t`."""


class RK4Scan(AbstractEngine):
    """Fixed-step classical RK4, `substeps` steps per sample interval (module docstring).

    **Fields:** `substeps` (static int ≥ 1), `remat` (static bool: rematerialise each scan
    step in reverse mode; no effect on the forward pass), `flat` (static bool: without saved
    states, one scan step per sub-step (`True`, the faster gradient) or per sample
    interval with its sub-steps in a loop (`False`, the faster forward pass of large
    batches; `jaxmr.montecarlo.stable_engine`); module docstring)."""

    substeps: int = eqx.field(static=True, default=1)
    remat: bool = eqx.field(static=True, default=True)
    flat: bool = eqx.field(static=True, default=True)

    def __check_init__(self):
        check_positive_int("substeps", self.substeps)

    def integrate(self, field, y0, ts, *, save, inputs=None):
        n = self.substeps
        axpy = lambda a, x, y: jax.tree.map(lambda xi, yi: yi + a * xi, x, y)

        def step(y, t0, t1, start, end, j):
            """Sub-step `j` (0 … n − 1) of the interval [t0, t1] from `y`."""
            h = (t1 - t0) / n
            if inputs is None:
                at = lambda t, y, s: field(t, y)
            else:
                at = lambda t, y, s: field(t, y, _interpolated(start, end, t1 - t0, s))
            t = t0 + j * h
            k1 = at(t, y, j / n)
            k2 = at(t + 0.5 * h, axpy(0.5 * h, k1, y), (j + 0.5) / n)
            k3 = at(t + 0.5 * h, axpy(0.5 * h, k2, y), (j + 0.5) / n)
            k4 = at(t + h, axpy(h, k3, y), (j + 1) / n)
            slope = jax.tree.map(lambda a, b, c, d: a + 2 * b + 2 * c + d, k1, k2, k3, k4)
            return axpy(h / 6, slope, y)

        pairs = None if inputs is None else (inputs.value, inputs.rate)
        xs = (ts[:-1], ts[1:], jax.tree.map(lambda a: a[:-1], pairs),
              jax.tree.map(lambda a: a[1:], pairs))  # fmt: skip
        if save or not self.flat:
            # one scan step per sample interval (its sub-steps in a loop), saving its end
            def body(y, xs):
                y = jax.lax.fori_loop(0, n, lambda j, y: step(y, *xs, j), y)
                return y, (y if save else None)
        else:
            # one scan step per sub-step: the intervals' inputs repeated n times, the
            # sub-step index beside them (a loop nested in the scan made the main job's
            # gradient 1.6× slower and its compile longer; module docstring)
            xs = (*jax.tree.map(lambda a: jnp.repeat(a, n, axis=0), xs),
                  jnp.tile(jnp.arange(n, dtype=ts.dtype), ts.shape[0] - 1))  # fmt: skip

            def body(y, xs):
                return step(y, *xs), None

        if self.remat:
            body = jax.checkpoint(body)
        y_end, later = jax.lax.scan(body, y0, xs)
        states = None
        if save:
            states = jax.tree.map(lambda a0, a: jnp.concatenate([a0[None], a]), y0, later)
        result = RESULTS.where(_all_finite(y_end), RESULTS.successful, RESULTS.nonfinite_state)
        return Trajectory(y_end, states, result)


class Diffrax(AbstractEngine):
    """`diffrax.diffeqsolve` (module docstring).

    **Fields:** `solver` (default `diffrax.Tsit5()`), `stepsize_controller` (`None`: a
    `diffrax.PIDController(rtol=1e-8, atol=1e-10, dtmax=...)` whose `dtmax` is the largest
    sample interval), `adjoint` (default `diffrax.RecursiveCheckpointAdjoint()`),
    `max_steps` (static int), `dt0` [s] (initial step; `None`: the first sample interval).
    """

    solver: diffrax.AbstractSolver = diffrax.Tsit5()
    stepsize_controller: diffrax.AbstractStepSizeController | None = None
    adjoint: diffrax.AbstractAdjoint = diffrax.RecursiveCheckpointAdjoint()
    max_steps: int = eqx.field(static=True, default=1_000_000)
    dt0: float | None = None

    def __check_init__(self):
        if isinstance(self.adjoint, diffrax.BacksolveAdjoint):
            raise ValueError(
                "adjoint=BacksolveAdjoint re-integrates the damped dynamics backwards in "
                "time, where they grow exponentially: its gradients are wrong. Use "
                "diffrax.RecursiveCheckpointAdjoint (the default)."
            )

    def integrate(self, field, y0, ts, *, save, inputs=None):
        if inputs is not None:
            sampled = field
            field = lambda t, y: sampled(t, y, _input_at(ts, inputs, t))
        intervals = ts[1:] - ts[:-1]
        controller = self.stepsize_controller
        if controller is None:
            controller = diffrax.PIDController(rtol=1e-8, atol=1e-10, dtmax=jnp.max(intervals))
        sol = diffrax.diffeqsolve(
            diffrax.ODETerm(lambda t, y, args: field(t, y)),
            self.solver,
            t0=ts[0],
            t1=ts[-1],
            dt0=intervals[0] if self.dt0 is None else self.dt0,
            y0=y0,
            saveat=diffrax.SaveAt(ts=ts) if save else diffrax.SaveAt(t1=True),
            stepsize_controller=controller,
            adjoint=self.adjoint,
            max_steps=self.max_steps,
            throw=False,
        )
        final = jax.tree.map(lambda a: a[-1], sol.ys)
        result = RESULTS.where(
            sol.result == diffrax.RESULTS.successful,
            RESULTS.successful,
            RESULTS.where(
                sol.result == diffrax.RESULTS.max_steps_reached,
                RESULTS.max_steps_reached,
                RESULTS.solver_failed,
            ),
        )
        result = RESULTS.where(
            (result == RESULTS.successful) & ~_all_finite(final), RESULTS.nonfinite_state, result
        )
        return Trajectory(final, sol.ys if save else None, result)
