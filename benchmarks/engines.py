"""Throughput of the simulation paths against a hand-written scan, SciPy and diffrax.

    python benchmarks/engines.py [--quick] [--x64] [--out DIR]

A quarter car (`jaxmr.QuarterCar()`, its bump stops included) on ISO 8608 class C roads
at 20 m/s, sampled every 1 ms, with

- a linear damper (1500 N·s/m), and
- the NDS-MRD with its force surface
  (`DisplacementSensitive(velocity_smoothing=0.01).force_surface()`, prepared once) under
  skyhook (`Controller(Skyhook(gain=20.0))`),

each run by `jaxmr.simulate` on the fixed-step engine (`RK4Scan`, the sub-steps of
`jaxmr.stable_substeps`, in both of its layouts: `flat=True`, the default, and
`flat=False`; and, where fewer sub-steps meet its tolerance, on those of
`jaxmr.montecarlo.accurate_engine`, probed on 2 class C roads of its own of the batch's
duration, checked within 0.5 % of the hand kernel on the benchmark's roads), vmapped over
a batch of roads, against `hand_kernel`: a hand-written RK4 `lax.scan` of the SAME model
(quarter car with bump stops, the 8 states of the ISO 2631-1 Wk filter, the integral of
a_w², the road read by the cubic Hermite interpolant of its samples and velocities, as the
library does; the NDS kernel calls the library's damper `force` and controller, the rest
is written out). Both give the Wk-weighted RMS sprung acceleration; the benchmark asserts
that they agree to 1e-4 relative. Also, on one road: SciPy `solve_ivp` (RK45 and Radau,
rtol 1e-6, `max_step` the sample interval; float64 runs only) on the hand kernel's vector
field jitted for one state (Radau with its jitted Jacobian), and `diffrax.diffeqsolve`
through `simulate` (Tsit5 at the RK4 sub-step, and adaptive with a PID controller).

Batches 1, 64, 1024 and 10,000 (`--quick`: 1 and 64, roads of 1 s); the full run's roads
are 10 s long, shortened for the large batches to keep each point at about 1.3 million
trajectory-steps (1.25 s roads at batch 1024, 0.128 s at 10,000). It reports trajectory-
steps per second (road samples advanced, summed over the batch), ns per trajectory-step
and the compile time (first call minus the best call), and at batch 64 the cost of
`jax.grad` of the mean Wk RMS with respect to the damper's arrays (the prepared surface:
the construction of the surface is the gradient benchmark's) over the forward pass. Each
time is the best of up to 5 calls after a warm-up, the calls of the timings compared
interleaved (simulate and hand kernel; forward and gradient), so that a changing load
affects both alike.
"""

import time

import _common
import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import jaxmr as mr
from jaxmr._numerics import cubic_hermite, sampled_hermite

DT = 1e-3
PROBE_ROADS = 2  # realisations of the probe grid of `jaxmr.montecarlo.accurate_engine`
ACCURACY = 5e-3  # the accurate_engine row's Wk RMS against the hand kernel (issue 10: 0.5 %)
STATES = 13  # z_s, ż_s, z_u, ż_u, 8 Wk filter states, ∫a_w² dt


def paths():
    """name → (damper, controller or None, hand-written damper force(x, v, measurements))."""
    linear = mr.dampers.Linear(damping=1500.0)
    nds = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01).force_surface().prepare()
    skyhook = mr.control.Controller(mr.control.Skyhook(gain=20.0))
    empty = nds.init_state()
    return {
        "linear": (linear, None, lambda d, x, v, m: d.damping * v),
        "NDS-MRD + skyhook": (nds, skyhook, lambda d, x, v, m: d.force(x, v, skyhook(m), empty)[0]),
    }


def hand_rate(car, force, weighting):
    """The state derivative `rate(damper, y, z_r, v_r)` of the flat 13-state model."""
    a_w, b_w = jnp.asarray(weighting.A), jnp.asarray(weighting.B)
    c_w, d_w = jnp.asarray(weighting.C), jnp.asarray(weighting.D)
    ms, mu, k = car.sprung_mass, car.unsprung_mass, car.spring_stiffness
    kt, ct = car.tyre_stiffness, car.tyre_damping
    kb, cb, sb = car.bump_stop_stiffness, car.bump_stop_clearance, car.bump_stop_smoothing

    def rate(damper, y, zr, vr):
        zs, vs, zu, vu, w = y[0], y[1], y[2], y[3], y[4:12]
        x, v = zs - zu, vs - vu
        meas = mr.vehicles.Measurements(vs, vu, x, v, zu - zr)
        bump = kb * sb * (jnp.logaddexp((x - cb) / sb, 0.0) - jnp.logaddexp((-x - cb) / sb, 0.0))
        suspension = k * x + force(damper, x, v, meas) + bump
        tyre = kt * (zr - zu) + ct * (vr - vu)
        a = -suspension / ms
        aw = c_w @ w + d_w * a
        body = jnp.stack([vs, a, vu, (suspension + tyre) / mu])
        return jnp.concatenate([body, a_w @ w + b_w * a, (aw * aw)[None]])

    return rate


def hand_kernel(rate, substeps):
    """Wk RMS [m/s²] of one road by a hand-written RK4 `lax.scan`, `substeps` per sample."""

    def run(damper, road):
        h = road.t[1] - road.t[0]
        hs = h / substeps
        z = road.height - road.height[0]

        def interval(y, xs):
            z0, v0, z1, v1 = xs

            def at(y, s):
                zr, slope = cubic_hermite(z0, h * v0, z1, h * v1, s)
                return rate(damper, y, zr, slope / h)

            for j in range(substeps):
                k1 = at(y, j / substeps)
                k2 = at(y + 0.5 * hs * k1, (j + 0.5) / substeps)
                k3 = at(y + 0.5 * hs * k2, (j + 0.5) / substeps)
                k4 = at(y + hs * k3, (j + 1) / substeps)
                y = y + (hs / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
            return y, None

        xs = (z[:-1], road.velocity[:-1], z[1:], road.velocity[1:])
        y, _ = jax.lax.scan(interval, jnp.zeros((STATES,), z.dtype), xs)
        return jnp.sqrt(y[-1] / (road.t[-1] - road.t[0]))

    return run


def library_kernel(car, controller, engine):
    """Wk RMS [m/s²] of one road by `jaxmr.simulate`."""
    return lambda damper, road: mr.simulate(car, damper, road, controller, engine=engine,
                                            save=False).weighted_rms_acceleration  # fmt: skip


def batched(kernel):
    return eqx.filter_jit(lambda damper, roads: jax.vmap(lambda r: kernel(damper, r))(roads))


@eqx.filter_jit
def make_roads(keys, duration):
    return jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=duration, dt=DT,
                                               key=k))(keys)  # fmt: skip


def duration_for(batch, quick):
    return 1.0 if quick else min(10.0, round(1280.0 / batch, 3))


def scipy_rows(rate, damper, road, reference, substeps):
    """SciPy solve_ivp (RK45, Radau) on one road with the jitted one-state field."""
    from scipy.integrate import solve_ivp

    ts, z, vr = road.t, road.height - road.height[0], road.velocity
    field = jax.jit(lambda t, y: rate(damper, y, *sampled_hermite(ts, z, vr, t, step=DT)))
    jac = jax.jit(jax.jacfwd(lambda t, y: field(t, y), argnums=1))
    y0, t_end = np.zeros(STATES), float(ts[-1])
    t0 = time.perf_counter()
    jax.block_until_ready((field(0.0, y0), jac(0.0, y0)))
    compile_s = time.perf_counter() - t0
    rows = []
    for method in ("RK45", "Radau"):
        extra = {"jac": lambda t, y: np.asarray(jac(t, y))} if method == "Radau" else {}
        t0 = time.perf_counter()
        sol = solve_ivp(lambda t, y: np.asarray(field(t, y)), (0.0, t_end), y0, method=method,
                        rtol=1e-6, atol=1e-9, max_step=DT, **extra)  # fmt: skip
        wall = time.perf_counter() - t0
        rms = float(np.sqrt(sol.y[-1, -1] / t_end))
        n = ts.shape[0] - 1
        rows.append([f"SciPy solve_ivp {method} (rtol 1e-6), field jitted per state", 1,
                     t_end, f"{sol.nfev} f, {sol.njev} J", n / wall, 1e9 * wall / n,
                     compile_s, rms, abs(rms - reference) / reference])  # fmt: skip
    return rows


def diffrax_rows(car, damper, controller, road, reference, substeps, x64):
    """`simulate` on `Diffrax` engines (Tsit5 constant step, adaptive PID) on one road."""
    rtol, atol = (1e-6, 1e-9) if x64 else (1e-4, 1e-6)
    engines = {
        f"diffrax Tsit5, constant step dt/{substeps}": mr.engines.Diffrax(
            stepsize_controller=diffrax.ConstantStepSize(), dt0=DT / substeps),
        f"diffrax Tsit5, adaptive PID (rtol {rtol:g})": mr.engines.Diffrax(
            stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol, dtmax=DT)),
    }  # fmt: skip
    rows = []
    for name, engine in engines.items():
        f = eqx.filter_jit(library_kernel(car, controller, engine))
        first, best = _common.timed(lambda f=f: f(damper, road), 2)
        rms = float(f(damper, road))
        n = road.t.shape[0] - 1
        rows.append([name, 1, float(road.t[-1]), "—", n / best, 1e9 * best / n, first - best,
                     rms, abs(rms - reference) / reference])  # fmt: skip
    return rows


def main(argv=None):
    args = _common.parser(__doc__).parse_args(argv)
    dtype = _common.enable_x64(args.x64)
    batches = (1, 64) if args.quick else (1, 64, 1024, 10_000)
    repeat = 5
    car = mr.QuarterCar()
    wk = mr.weighting.weighting_filter("Wk")
    columns = ["path", "batch", "road s", "sub-steps (SciPy: evaluations)", "steps/s",
               "ns/step", "compile s", "Wk RMS m/s²", "rel. diff vs hand"]  # fmt: skip
    tables, targets, failures, at64 = [], [], [], {}
    grad_rows = []
    for name, (damper, controller, force) in paths().items():
        n = mr.stable_substeps(car, damper, DT, controller)
        rate = hand_rate(car, force, wk)
        library = batched(library_kernel(car, controller, mr.engines.RK4Scan(n)))
        nested = batched(library_kernel(car, controller, mr.engines.RK4Scan(n, flat=False)))
        hand = batched(hand_kernel(rate, n))
        accurate = "simulate, accurate_engine (RK4Scan(flat=False))"
        rows = []
        for batch in batches:
            duration = duration_for(batch, args.quick)
            roads = make_roads(jax.random.split(jax.random.key(batch), batch), duration)
            steps = batch * (roads.t.shape[-1] - 1)
            kernels = {"simulate, RK4Scan": library, "simulate, RK4Scan(flat=False)": nested,
                       "hand-written lax.scan": hand}  # fmt: skip
            # the fewest sub-steps within its tolerance on probe roads of this duration
            probe = mr.RoadGrid(classes=("C",), speeds=(20.0,), realisations=PROBE_ROADS,
                                duration=duration, dt=DT, seed=7)  # fmt: skip
            fast, step_error = mr.montecarlo.accurate_engine(car, damper, probe, controller)
            print(f"{name}, {duration:g} s roads: accurate_engine chose {fast.substeps} of "
                  f"{n} sub-steps (probe error {step_error:.2e})", flush=True)  # fmt: skip
            if fast.substeps < n:
                kernels[accurate] = batched(library_kernel(car, controller, fast))
            times = _common.interleaved({label: (lambda f=f: f(damper, roads))
                                         for label, f in kernels.items()}, repeat)  # fmt: skip
            results = {label: (np.asarray(f(damper, roads), np.float64), *times[label])
                       for label, f in kernels.items()}  # fmt: skip
            ref = results["hand-written lax.scan"][0]
            rels = {label: float(np.max(np.abs(r[0] - ref) / ref))
                    for label, r in results.items() if label.startswith("simulate")}
            rel = max(v for label, v in rels.items() if label != accurate)
            if not rel <= 1e-4:
                failures.append(f"{name}, batch {batch}: simulate vs hand kernel {rel:.2e}")
            if not rels.get(accurate, 0.0) <= ACCURACY:
                failures.append(f"{name}, batch {batch}: {accurate} vs hand kernel "
                                f"{rels[accurate]:.2e}")  # fmt: skip
            for label, (rms, first, best) in results.items():
                subs = fast.substeps if label == accurate else n
                rows.append([label, batch, duration, subs, steps / best, 1e9 * best / steps,
                             first - best, float(np.mean(rms)),
                             rels.get(label)])  # fmt: skip
                if batch == 64:
                    at64[(name, label)] = steps / best
            if batch == 64:
                grad_rows.append(gradient_row(name, library, damper, roads, 3))
                grad_rows.append(gradient_row(f"{name}, RK4Scan(flat=False)", nested, damper,
                                              roads, 3))  # fmt: skip
            if batch == 1:
                one = jax.tree.map(lambda a: a[0], roads)
                ref1 = float(ref[0])
                if args.x64:
                    short = jax.tree.map(lambda a: a[0], make_roads(
                        jax.random.split(jax.random.key(1), 1), 0.5 if args.quick else 2.0))
                    ref_short = float(hand(damper, jax.tree.map(lambda a: a[None], short))[0])
                    rows += scipy_rows(rate, damper, short, ref_short, n)
                rows += diffrax_rows(car, damper, controller, one, ref1, n, args.x64)
        print(f"{name}: simulate vs hand kernel agree to {rel:.2e} relative (last batch)")
        tables.append({"title": f"{name}, {dtype}: throughput", "columns": columns,
                       "rows": rows, "notes": [
                           "steps/s: road samples advanced per second, summed over the batch; "
                           "compile s: first call minus the best call",
                           "rel. diff: |Wk RMS − hand kernel's| / hand kernel's on the same "
                           "road(s) (SciPy: a 2 s road of its own, quick 0.5 s)"]})  # fmt: skip
    tables.append({"title": f"gradient of the mean Wk RMS, {dtype}, batch 64",
                   "columns": ["path", "forward s", "grad s", "grad / forward",
                               "grad compile s"], "rows": grad_rows, "notes": [
                       "jax.grad with respect to the damper's arrays (the prepared force "
                       "surface), reverse mode through the scan (RK4Scan remat=True)"]},
                  )  # fmt: skip
    if not args.x64:
        nds = max(v for (name, label), v in at64.items()
                  if name == "NDS-MRD + skyhook" and label != "hand-written lax.scan")
        targets.append(_common.target("NDS-MRD + skyhook ≥ 1e6 trajectory-steps/s (float32, "
                                      "batch 64; the fastest simulate path, within 0.5 % of "
                                      "the stable sub-step count)", nds, 1e6,
                                      higher_is_better=True, unit="steps/s"))  # fmt: skip
        ratio = at64[("linear", "simulate, RK4Scan")] / at64[("linear", "hand-written lax.scan")]
        targets.append(_common.target("linear path ≥ 0.8× the hand-written scan (batch 64)",
                                      ratio, 0.8, higher_is_better=True, unit="×"))  # fmt: skip
    _common.write_report(f"engines-{dtype}", args, f"Engine throughput ({dtype})", tables,
                         targets, dtype=dtype, failures=failures)  # fmt: skip
    if failures:
        raise SystemExit("simulate and the hand kernel disagree: " + "; ".join(failures))


def gradient_row(name, library, damper, roads, repeat):
    fwd = eqx.filter_jit(lambda d, r: jnp.mean(library(d, r)))
    grad = eqx.filter_jit(eqx.filter_grad(lambda d, r: jnp.mean(library(d, r))))
    times = _common.interleaved({"fwd": lambda: fwd(damper, roads),
                                 "grad": lambda: grad(damper, roads)}, repeat)  # fmt: skip
    (_, t_f), (first, t_g) = times["fwd"], times["grad"]
    return [name, t_f, t_g, t_g / t_f, first - t_g]

if __name__ == "__main__":
    main()
