"""Time and peak memory of the NDS-MRD + skyhook path versus batch and road duration.

    python benchmarks/scaling.py [--quick] [--x64] [--out DIR]

The path of `engines.py` (NDS-MRD force surface, skyhook, quarter car, `jaxmr.simulate` on
`RK4Scan` with its stable sub-steps), vmapped over ISO 8608 class C roads at 20 m/s
(1 ms samples). Every point runs in a fresh subprocess, which reports the best forward time
of the mean Wk RMS, the best time of its gradient with respect to the damper's arrays, the
compile times and its peak resident memory (VmHWM) after the forward pass and after the
gradient (the gradient's peak includes the forward's; both include compilation).

- versus batch: 1, 8, 64, 512 roads of 1 s (`--quick`: 1 and 8 roads of 0.5 s);
- versus duration: 1, 2, 5, 10 s at batch 8 (`--quick`: 0.5 and 1 s at batch 8);
- the Monte Carlo target (full run only): 10,000 roads of 10 s forward, in chunks of 1,000
  roads synthesised inside the compiled chunk (`jaxmr.montecarlo.simulate_batch`), so the
  memory does not grow with the number of roads; the wall time includes road synthesis
  and compilation. Once 240 s (twice the target) have passed, the remaining chunks are
  not run but extrapolated from the mean chunk time after the first (the table says so).
  `--quick` runs the same code on 200 roads of 1 s, no target. The road batch of each
  chunk is sharded over `jaxmr.cli.cpu_devices()` CPU devices, as `jaxmr study` and
  `jaxmr design` run it (`jaxmr.parallel`: XLA runs one device's scan on one thread).
"""

import os
import time

import _common

_CHILD = "JAXMR_SCALING_CHILD"


def child(spec):
    """One point in this process: `spec` = {"kind": "point"|"montecarlo", ...}."""
    import jax

    if spec.get("devices", 1) > 1:  # before JAX starts its CPU backend
        jax.config.update("jax_num_cpu_devices", spec["devices"])
    import engines
    import equinox as eqx
    import jax.numpy as jnp

    import jaxmr as mr

    _common.enable_x64(spec["x64"])
    car = mr.QuarterCar()
    damper, controller, _ = engines.paths()["NDS-MRD + skyhook"]
    engine = mr.engines.RK4Scan(mr.stable_substeps(car, damper, engines.DT, controller))
    base_mib = _common.peak_rss_mib()
    if spec["kind"] == "montecarlo":  # the forward layout of `jaxmr study` (stable_engine)
        engine = mr.montecarlo.stable_engine(car, damper, engines.DT, controller)
        return montecarlo(spec, car, damper, controller, engine, base_mib)
    kernel = engines.batched(engines.library_kernel(car, controller, engine))
    roads = engines.make_roads(jax.random.split(jax.random.key(0), spec["batch"]),
                               spec["duration"])  # fmt: skip
    fwd = eqx.filter_jit(lambda d, r: jnp.mean(kernel(d, r)))
    grad = eqx.filter_jit(eqx.filter_grad(lambda d, r: jnp.mean(kernel(d, r))))
    first_f, t_f = _common.timed(lambda: fwd(damper, roads), 2, budget_s=30.0)
    fwd_mib = _common.peak_rss_mib()
    first_g, t_g = _common.timed(lambda: grad(damper, roads), 2, budget_s=30.0)
    steps = spec["batch"] * (roads.t.shape[-1] - 1)
    return {"forward_s": t_f, "grad_s": t_g, "forward_compile_s": first_f - t_f,
            "grad_compile_s": first_g - t_g, "steps_per_s": steps / t_f,
            "base_mib": base_mib, "forward_peak_mib": fwd_mib,
            "grad_peak_mib": _common.peak_rss_mib(), "substeps": engine.substeps}  # fmt: skip


def montecarlo(spec, car, damper, controller, engine, base_mib):
    import engines
    import equinox as eqx
    import jax
    import numpy as np

    import jaxmr as mr

    mesh = mr.parallel.batch_mesh() if jax.device_count() > 1 else None

    @eqx.filter_jit
    def chunk(keys, d):
        roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=spec["duration"],
                                                    dt=engines.DT, key=k))(keys)  # fmt: skip
        out = mr.montecarlo.simulate_batch(roads, car, d, controller, engine, mesh=mesh)
        return out.weighted_rms_acceleration

    keys = jax.random.split(jax.random.key(0), spec["roads"])
    n_chunk = spec["chunk"]
    t0 = time.perf_counter()
    values, times = [], []
    starts = range(0, spec["roads"], n_chunk)
    for start in starts:
        t1 = time.perf_counter()
        values.append(np.asarray(chunk(keys[start:start + n_chunk], damper)))
        times.append(time.perf_counter() - t1)
        if time.perf_counter() - t0 > spec["cap_s"] and len(times) > 1:
            break
    steady = float(np.mean(times[1:])) if len(times) > 1 else times[0]
    missing = len(starts) - len(times)
    wall = time.perf_counter() - t0 + missing * steady
    return {"wall_s": wall, "first_chunk_s": times[0], "steady_chunk_s": steady,
            "without_compile_s": steady * len(starts), "chunks": len(starts),
            "extrapolated_chunks": missing,
            "mean_wk_rms": float(np.mean(np.concatenate(values))), "base_mib": base_mib,
            "peak_mib": _common.peak_rss_mib(), "substeps": engine.substeps,
            "devices": jax.device_count()}  # fmt: skip


def main(argv=None):
    args = _common.parser(__doc__).parse_args(argv)
    dtype = "float64" if args.x64 else "float32"
    if args.quick:
        d0, batches, b0, durations = 0.5, (1, 8), 8, (0.5, 1.0)
        mc = {"roads": 200, "chunk": 100, "duration": 1.0, "cap_s": 240.0}
    else:
        d0, batches, b0, durations = 1.0, (1, 8, 64, 512), 8, (1.0, 2.0, 5.0, 10.0)
        mc = {"roads": 10_000, "chunk": 1000, "duration": 10.0, "cap_s": 240.0}
    from jaxmr.cli import cpu_devices

    mc["devices"] = cpu_devices()
    points = [(b, d0) for b in batches] + [(b0, d) for d in durations if (b0, d) not in
                                           [(b, d0) for b in batches]]  # fmt: skip
    columns = ["batch", "road s", "forward s", "steps/s", "grad s", "grad / forward",
               "forward compile s", "grad compile s", "peak MiB, forward", "peak MiB, grad",
               "MiB after setup"]  # fmt: skip
    by_batch, by_duration, failures = [], [], []
    for batch, duration in points:
        spec = {"kind": "point", "batch": batch, "duration": duration, "x64": args.x64}
        r = _common.run_child(__file__, _CHILD, spec)
        print(f"batch {batch}, {duration:g} s: {r}", flush=True)
        if "error" in r:
            failures.append(f"batch {batch}, {duration:g} s: {r['error']}")
            continue
        row = [batch, duration, r["forward_s"], r["steps_per_s"], r["grad_s"],
               r["grad_s"] / r["forward_s"], r["forward_compile_s"], r["grad_compile_s"],
               r["forward_peak_mib"], r["grad_peak_mib"], r["base_mib"]]  # fmt: skip
        (by_batch if duration == d0 else by_duration).append(row)
        if batch == b0 and duration == d0:
            by_duration.append(row)
    by_duration.sort(key=lambda row: row[1])
    tables = [
        {"title": f"NDS-MRD + skyhook versus batch ({d0:g} s roads, {dtype})",
         "columns": columns, "rows": by_batch, "notes": [
             "each point a fresh process; peak MiB is its VmHWM (compilation included)"]},
        {"title": f"NDS-MRD + skyhook versus duration (batch {b0}, {dtype})",
         "columns": columns, "rows": by_duration},
    ]  # fmt: skip
    targets = []
    r = _common.run_child(__file__, _CHILD, {"kind": "montecarlo", "x64": args.x64, **mc})
    print(f"Monte Carlo: {r}", flush=True)
    if "error" in r:
        failures.append(f"Monte Carlo: {r['error']}")
    else:
        tables.append({"title": f"Monte Carlo: {mc['roads']:,} NDS-MRD + skyhook roads of "
                                f"{mc['duration']:g} s, forward ({dtype})",
                       "columns": ["roads", "road s", "chunk", "devices", "wall s (all)",
                                   "first chunk s", "steady chunk s", "wall s without compile",
                                   "mean Wk RMS", "peak MiB"],
                       "rows": [[mc["roads"], mc["duration"], mc["chunk"], r["devices"],
                                 r["wall_s"], r["first_chunk_s"], r["steady_chunk_s"],
                                 r["without_compile_s"], r["mean_wk_rms"], r["peak_mib"]]],
                       "notes": ["roads synthesised inside each compiled chunk; wall time "
                                 "includes synthesis and the one compile"]})  # fmt: skip
        if r["extrapolated_chunks"]:
            tables[-1]["notes"].append(f"{r['extrapolated_chunks']} of {r['chunks']} chunks "
                                       "extrapolated (not run: the 240 s cap)")  # fmt: skip
        if not args.quick and not args.x64:
            targets.append(_common.target("10,000 NDS roads of 10 s forward ≤ 120 s",
                                          r["wall_s"], 120.0, higher_is_better=False,
                                          unit="s"))  # fmt: skip
    _common.write_report(f"scaling-{dtype}", args, f"Scaling with batch and duration ({dtype})",
                         tables, targets, dtype=dtype, failures=failures)  # fmt: skip


if __name__ == "__main__":
    if os.environ.get(_CHILD):
        _common.child_main(_CHILD, child)
    else:
        main()
