r"""`simulate`: a vehicle with a damper and a controller under a road, and its two engines.

One vector field serves both engines. The state is the concatenation

`[vehicle | damper | comfort filter | integrals]`

where the comfort filter is the ISO 2631-1 Wk weighting as a linear state-space
(`jaxmr.metrics`), driven by the sprung acceleration, and the integrals are quadrature
states $\int a^2, \int a_w^2, \int a_w^4, \int x^2, \int (F_t/W)^2$ dt, so a long simulation
needs no stored time series (DESIGN.md §8–9).

Engines (DESIGN.md §8 explains the choice):

- `"rk4"` — the fast fixed-step engine: classical RK4 in a `lax.scan` over the
  pre-sampled road, with `substeps` RK4 steps per road sample. Road height at the
  sub-step times is the cubic Hermite interpolant of the sampled height and velocity, so
  the input is $C^1$ and the scheme keeps its fourth order on smooth roads.
- `"diffrax"` — `diffrax.diffeqsolve` with any solver, step-size controller and adjoint
  (default Tsit5 with a PID controller, `RecursiveCheckpointAdjoint`), the accuracy
  reference and the engine for stiff and adaptive work. Never use `BacksolveAdjoint` on a
  damped suspension (DESIGN.md §8).

Both return a `SimulationResult`.
"""

import math

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp

from . import metrics as _metrics
from .vehicles import AbstractVehicle

N_INTEGRALS = 5


class SimulationResult(eqx.Module):
    """What `simulate` returns. Time series are `None` when `save=False`.

    **Fields:**
    - `t` [s]; `sprung_acceleration` [m/s²]; `suspension_travel` [m]; `tyre_force`
      (dynamic) [N]; `damper_force` [N]; `current` (command) [A]; on the road grid.
    - `final_state`: the full state at the end.
    - `integrals`: `[∫a², ∫a_w², ∫a_w⁴, ∫x², ∫(F_t/W)²]` over the run (SI·s), with $W$
      the static tyre load; for a vehicle with several corners $x^2$ and $(F_t/W)^2$ are
      averaged over the corners.
    - `duration` [s]; `static_tyre_load` [N] (per corner).
    """

    t: jnp.ndarray | None
    sprung_acceleration: jnp.ndarray | None
    suspension_travel: jnp.ndarray | None
    tyre_force: jnp.ndarray | None
    damper_force: jnp.ndarray | None
    current: jnp.ndarray | None
    final_state: jnp.ndarray
    integrals: jnp.ndarray
    duration: jnp.ndarray
    static_tyre_load: jnp.ndarray

    @property
    def rms_acceleration(self):
        """Unweighted RMS sprung acceleration [m/s²]."""
        return jnp.sqrt(self.integrals[..., 0] / self.duration)

    @property
    def weighted_rms_acceleration(self):
        """ISO 2631-1 Wk-weighted RMS sprung acceleration [m/s²]."""
        return jnp.sqrt(self.integrals[..., 1] / self.duration)

    @property
    def vdv(self):
        """Vibration dose value of the Wk-weighted acceleration [m/s^1.75]."""
        return self.integrals[..., 2] ** 0.25

    @property
    def travel_rms(self):
        """RMS suspension travel [m]."""
        return jnp.sqrt(self.integrals[..., 3] / self.duration)

    @property
    def tyre_load_ratio(self):
        """RMS dynamic tyre load over the static load [-] (over the corners too)."""
        return jnp.sqrt(self.integrals[..., 4] / self.duration)


class _System(eqx.Module):
    """The coupled vector field (vehicle + damper + controller + filter + integrals)."""

    vehicle: AbstractVehicle
    damper: eqx.Module
    controller: eqx.Module | None
    weighting: eqx.Module
    n_vehicle: int = eqx.field(static=True)
    n_damper: int = eqx.field(static=True)
    n_filter: int = eqx.field(static=True)

    def init_state(self):
        damper = self.damper.init_state()
        return jnp.concatenate(
            [
                self.vehicle.init_state(),
                jnp.tile(damper, self.vehicle.n_corners),
                self.weighting.init_state(),
                jnp.zeros((N_INTEGRALS,)),
            ]
        )

    def split(self, y):
        a = self.n_vehicle
        b = a + self.vehicle.n_corners * self.n_damper
        c = b + self.n_filter
        return y[:a], y[a:b], y[b:c]

    def corner(self, meas, x, v, yd):
        """(current command, damper force, damper state derivative) at one corner."""
        command = 0.0 * meas.travel if self.controller is None else self.controller(meas)
        force, dyd = self.damper.force(x, v, command, yd)
        return command, force, dyd

    def evaluate_on(self, y, road, time):
        """`evaluate` at the vehicle's road input (`road_input`) at `time` [s]."""
        return self.evaluate(y, *self.vehicle.road_input(road, time))

    def evaluate(self, y, zr, vr):
        """The state derivative and the instantaneous outputs at road input (zr, vr)."""
        yv, yd, yf = self.split(y)
        meas = self.vehicle.measurements(yv, zr)
        x, v = self.vehicle.damper_motion(yv)
        n = self.vehicle.n_corners
        if n == 1:
            command, force, dyd = self.corner(meas, x, v, yd)
        else:
            command, force, dyd = jax.vmap(self.corner)(meas, x, v, yd.reshape(n, self.n_damper))
            dyd = dyd.reshape(-1)
        dyv = self.vehicle.derivative(yv, force, zr, vr)
        out = self.vehicle.outputs(yv, dyv, force, zr, vr)
        a = out.sprung_acceleration
        dyf = self.weighting.derivative(yf, a)
        aw = self.weighting.output(yf, a)
        tf = out.tyre_force
        load = tf / self.vehicle.static_tyre_load
        dint = jnp.stack([a * a, aw * aw, aw**4, jnp.mean(x * x), jnp.mean(load * load)])
        dy = jnp.concatenate([dyv, dyd, dyf, dint])
        return dy, (a, x, tf, force, command)


def _from_rest(road):
    """The road shifted to start at height 0: the vehicle starts at rest in static
    equilibrium on the road's initial height (a constant offset of the road moves only the
    equilibrium), so no spurious step transient opens the run."""
    return eqx.tree_at(lambda r: r.height, road, road.height - road.height[..., :1])


def _rk4_engine(system, road, substeps, save, remat):
    h = road.dt / substeps
    y0 = system.init_state()
    f = lambda y, time: system.evaluate_on(y, road, time)[0]

    def interval(y, k):
        t0 = road.t[k]

        def rk4(j, y):
            t = t0 + j * h
            k1 = f(y, t)
            k2 = f(y + 0.5 * h * k1, t + 0.5 * h)
            k3 = f(y + 0.5 * h * k2, t + 0.5 * h)
            k4 = f(y + h * k3, t + h)
            return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

        y_next = jax.lax.fori_loop(0, substeps, rk4, y)
        if save:
            return y_next, system.evaluate_on(y_next, road, road.t[k + 1])[1]
        return y_next, None

    if remat:
        # reverse mode keeps only the state at each road sample and recomputes the
        # sub-steps inside an interval: memory O(samples × states), not O(steps × stages ×
        # every intermediate of the damper law)
        interval = jax.checkpoint(interval)
    n = road.t.shape[0]
    y_end, outs = jax.lax.scan(interval, y0, jnp.arange(n - 1))
    if save:
        _, out0 = system.evaluate_on(y0, road, road.t[0])
        outs = jax.tree.map(lambda a0, a: jnp.concatenate([a0[None], a]), out0, outs)
    return y_end, outs


def _diffrax_engine(system, road, solver, stepsize_controller, adjoint, max_steps, dt0, save):
    field = lambda time, y, args: system.evaluate_on(y, road, time)[0]
    saveat = diffrax.SaveAt(ts=road.t) if save else diffrax.SaveAt(t1=True)
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(field),
        solver,
        t0=road.t[0],
        t1=road.t[-1],
        dt0=road.dt if dt0 is None else dt0,
        y0=system.init_state(),
        saveat=saveat,
        stepsize_controller=stepsize_controller,
        adjoint=adjoint,
        max_steps=max_steps,
    )
    y_end = sol.ys[-1]
    outs = None
    if save:
        outs = jax.vmap(lambda y, time: system.evaluate_on(y, road, time)[1])(sol.ys, road.t)
    return y_end, outs


RK4_REAL_LIMIT = 2.78
"""Explicit RK4 is stable for a real eigenvalue λ < 0 while |λ| h ≤ 2.785."""

RK4_IMAG_LIMIT = 2.82
"""... and for an imaginary eigenvalue ±iω while ω h ≤ 2√2 ≈ 2.83."""


RK4_COMPLEX_LIMIT = 2.5
"""A conservative radius for complex eigenvalues inside RK4's stability region."""


def probe_motion(vehicle, velocity=1.0):
    """The damper motion `stable_substeps` samples: two cycles of a sine about the vehicle's
    `travel_centre`, amplitude half its `travel_scale`, peak speed `velocity` [m/s], 100
    samples per cycle (a `jaxmr.rig.Motion`)."""
    from .rig import Motion, sine_motion

    amplitude = 0.5 * float(vehicle.travel_scale)
    frequency = velocity / (2 * math.pi * amplitude)
    sine = sine_motion(amplitude, frequency, 2.0, 1.0 / (100 * frequency))
    return Motion(sine.t, float(vehicle.travel_centre) + sine.x, sine.v)


def stable_substeps(vehicle, damper, dt, controller=None, *, velocity=1.0, safety=0.7):
    r"""RK4 sub-steps per road sample that keep the fixed-step engine stable.

    The fast modes of a suspension with a smoothed MR law (DESIGN.md §8) are

    - the damper's pre-yield slope on the mass it moves, $\lambda = c_{max}/m$ with
      $c_{max} = \max|\partial F/\partial v|$ and $m$ the vehicle's `damper_mass`;
    - the vehicle's highest undamped frequency, or the damper's own stiffness
      $\sqrt{\max|\partial F/\partial x|/m}$ if higher (stiff mounts);
    - the eigenvalues of the damper's internal dynamics, $\partial\dot s/\partial s$
      (hysteresis states such as Bouc–Wen's $z$, whose rate grows with $|v|$ near
      saturation; the coil, fluid and chain lags of a driver).

    The slopes and eigenvalues are sampled along `probe_motion` (a sine over the damper's
    working travel, peak speed `velocity` [m/s]) at zero and maximum current. RK4 is
    stable for real $|\lambda| h \le 2.78$, imaginary $\omega h \le 2.82$ and
    (conservatively) any complex $|\lambda| h \le 2.5$; the sub-step is `safety` times
    the smallest limit. Needs concrete (not traced) parameters: evaluate it once, outside
    `jit`, and pass the result as `substeps`.

    **Returns:** the number of sub-steps (int ≥ 1).
    """
    from .rig import prescribed_motion

    damper = damper.prepare()
    i_max = 3.0 if controller is None else float(controller.max_current)
    motion = probe_motion(vehicle, velocity)

    def rates(current):
        hist = prescribed_motion(damper, motion.t, motion.x, current, v=motion.v)
        both = jax.jacfwd(lambda x, v, s: damper.force(x, v, current, s), argnums=(0, 1, 2))

        def at(x, v, s):
            (dfdx, dfdv, _), (_, _, dsds) = both(x, v, s)
            eig = jnp.max(jnp.abs(jnp.linalg.eigvals(dsds))) if s.shape[0] else 0.0 * x
            return jnp.abs(dfdx), jnp.abs(dfdv), eig

        return jax.vmap(at)(hist.x, hist.v, hist.state)

    mass = float(vehicle.damper_mass)
    dfdx, dfdv, eig = (max(float(jnp.max(a)), float(jnp.max(b))) for a, b in
                       zip(*(jax.jit(rates)(c) for c in (0.0, i_max)), strict=True))  # fmt: skip
    omega = max(float(vehicle.highest_frequency), math.sqrt(dfdx / mass))
    limits = [RK4_IMAG_LIMIT / omega]
    if dfdv > 0:
        limits.append(RK4_REAL_LIMIT * mass / dfdv)
    if eig > 0:
        limits.append(RK4_COMPLEX_LIMIT / eig)
    h_max = safety * min(limits)
    return max(1, math.ceil(dt / h_max - 1e-9))


def simulate(
    vehicle,
    damper,
    road,
    controller=None,
    *,
    engine="rk4",
    substeps=None,
    save=True,
    weighting="Wk",
    remat=True,
    solver=None,
    stepsize_controller=None,
    adjoint=None,
    max_steps=1_000_000,
    dt0=None,
):
    """Simulate `vehicle` carrying `damper` (commanded by `controller`) over `road`.

    **Arguments:**
    - `vehicle`: a `jaxmr.vehicles.AbstractVehicle` (e.g. `QuarterCar`).
    - `damper`: any model of `jaxmr.dampers` or `jaxmr.hysteresis`.
    - `road`: a `jaxmr.roads.Road` (`t`, `height`, `velocity` on a uniform grid).
    - `controller`: a `jaxmr.control` controller, or `None` for zero current.
    - `engine`: `"rk4"` (fixed step, `substeps` per road sample) or `"diffrax"`.
    - `substeps`: RK4 steps per road sample; default `stable_substeps(...)`, which needs
      concrete parameters (pass an int when the vehicle or damper is traced).
    - `save`: store time series on the road grid (`False` keeps only the integrals:
      use it for large batches, DESIGN.md §8).
    - `weighting`: frequency weighting of the comfort integrals (`"Wk"`, `"Wd"`, ...).
    - `remat`: for `"rk4"`, rematerialise each road interval in reverse mode
      (`jax.checkpoint`): a gradient then stores one state per road sample and recomputes
      the sub-steps, which bounds its memory for long roads and large batches (a batch of
      64 tabulated NDS-MRD runs of 10 s needed 45 GB without it) at the cost of one more
      forward pass. No effect on the forward pass.
    - `solver`, `stepsize_controller`, `adjoint`, `max_steps`, `dt0`: for `"diffrax"`
      (defaults: Tsit5, PID rtol 1e-8 atol 1e-10 with `dtmax` = the road step,
      `RecursiveCheckpointAdjoint`). An adaptive controller must not step over the road's
      features: on a flat stretch its error estimate is zero and, without `dtmax`, it
      would jump across a bump it never sampled.

    **Returns:** a `SimulationResult`.
    """
    damper = damper.prepare()
    if engine not in ("rk4", "diffrax"):
        raise ValueError(f"engine must be 'rk4' or 'diffrax'; got {engine!r}")
    if engine == "rk4" and substeps is None:
        substeps = stable_substeps(vehicle, damper, road.dt, controller)
    if engine == "rk4" and (not isinstance(substeps, int) or substeps < 1):
        raise ValueError(f"substeps must be a positive integer; got {substeps!r}")
    if road.t.shape[0] < 2:
        raise ValueError(f"road must have at least 2 samples; got {road.t.shape[0]}")
    filt = _metrics.weighting_filter(weighting)
    system = _System(
        vehicle,
        damper,
        controller,
        filt,
        n_vehicle=vehicle.init_state().shape[0],
        n_damper=damper.init_state().shape[0],
        n_filter=filt.init_state().shape[0],
    )
    road = _from_rest(road)
    if engine == "rk4":
        y_end, outs = _rk4_engine(system, road, substeps, save, remat)
    else:
        y_end, outs = _diffrax_engine(
            system,
            road,
            diffrax.Tsit5() if solver is None else solver,
            diffrax.PIDController(rtol=1e-8, atol=1e-10, dtmax=road.dt)
            if stepsize_controller is None
            else stepsize_controller,
            diffrax.RecursiveCheckpointAdjoint() if adjoint is None else adjoint,
            max_steps,
            dt0,
            save,
        )
    integrals = y_end[-N_INTEGRALS:]
    duration = road.t[-1] - road.t[0]
    series = (None,) * 5 if outs is None else outs
    return SimulationResult(
        t=road.t if save else None,
        sprung_acceleration=series[0],
        suspension_travel=series[1],
        tyre_force=series[2],
        damper_force=series[3],
        current=series[4],
        final_state=y_end,
        integrals=integrals,
        duration=duration,
        static_tyre_load=jnp.asarray(vehicle.static_tyre_load),
    )
