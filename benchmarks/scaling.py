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
- the Monte Carlo rows: `jaxmr.study` (the library's chunked study, as `jaxmr study`
  runs it) of 10,000 and of 100,000 roads of 10 s forward (full run only; the first is the
  ≤ 120 s target), each in the library's default chunks (`jaxmr.montecarlo.default_chunk`:
  840 roads on 2 devices) synthesised inside the compiled call, so the memory does not
  grow with the number of roads: the 100,000-road row shows it. `jaxmr.study` chooses the
  RK4 sub-steps of a study of 1,000 roads or more by `jaxmr.montecarlo.accurate_engine`
  (the fewest whose metrics agree with the stable count's within 0.2 % on probe roads of
  the grid); the wall time includes that probe, road synthesis and the compiles.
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
    if spec["kind"] == "montecarlo":  # `jaxmr.study`, on its engine (stable_engine)
        return montecarlo(spec, car, damper, controller, base_mib)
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


def montecarlo(spec, car, damper, controller, base_mib):
    """`jaxmr.study` of one configuration on `spec["roads"]` class C roads at 20 m/s, in
    chunks of `spec["chunk"]` roads (`None`: the library default), timed chunk by chunk
    through its `progress` calls."""
    import engines
    import jax
    import numpy as np

    import jaxmr as mr

    grid = mr.RoadGrid(classes=("C",), speeds=(20.0,), realisations=spec["roads"],
                       duration=spec["duration"], dt=engines.DT, seed=0)  # fmt: skip
    marks = []
    t0 = time.perf_counter()
    chunk = spec["chunk"] or mr.montecarlo.default_chunk(grid, jax.device_count())
    res = mr.study({"nds": (damper, controller)}, grid, vehicle=car, chunk=chunk,
                   progress=lambda done, total, name: marks.append(time.perf_counter()))
    wall = time.perf_counter() - t0
    chunks = np.diff(marks)  # the first includes the compile
    steady = float(np.mean(chunks[1:])) if len(chunks) > 1 else float(chunks[0])
    steps = spec["roads"] * round(spec["duration"] / engines.DT)
    return {"wall_s": wall, "first_chunk_s": float(chunks[0]), "steady_chunk_s": steady,
            "without_compile_s": steady * len(chunks), "chunks": len(chunks),
            "steps_per_s": steps / (steady * len(chunks)),
            "mean_wk_rms": float(np.mean(res.samples["nds"]["weighted_rms_acceleration"])),
            "failed": int(res.failed("nds").sum()), "failures": res.failures("nds"),
            "base_mib": base_mib,
            "peak_mib": _common.peak_rss_mib(), "substeps": res.substeps["nds"],
            "step_error": res.step_errors["nds"],
            "devices": res.devices, "chunk": chunk}  # fmt: skip


def main(argv=None):
    args = _common.parser(__doc__).parse_args(argv)
    dtype = "float64" if args.x64 else "float32"
    if args.quick:
        d0, batches, b0, durations = 0.5, (1, 8), 8, (0.5, 1.0)
        runs = [{"roads": 200, "chunk": 100, "duration": 1.0}]
    else:
        d0, batches, b0, durations = 1.0, (1, 8, 64, 512), 8, (1.0, 2.0, 5.0, 10.0)
        runs = [{"roads": n, "chunk": None, "duration": 10.0} for n in (10_000, 100_000)]
    from jaxmr.cli import cpu_devices

    for run in runs:
        run["devices"] = cpu_devices()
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
    mc_rows, mc_notes = [], []
    for run in runs:
        r = _common.run_child(__file__, _CHILD, {"kind": "montecarlo", "x64": args.x64, **run})
        print(f"Monte Carlo, {run['roads']} roads: {r}", flush=True)
        if "error" in r:
            failures.append(f"Monte Carlo, {run['roads']} roads: {r['error']}")
            continue
        mc_rows.append([run["roads"], run["duration"], r["chunk"], r["devices"], r["wall_s"],
                        r["first_chunk_s"], r["steady_chunk_s"], r["without_compile_s"],
                        r["steps_per_s"], r["substeps"], r["step_error"], r["mean_wk_rms"],
                        r["failed"], r["peak_mib"]])  # fmt: skip
        if r.get("failures"):
            mc_notes.append(f"failed roads of the {run['roads']:,}, by result code: "
                            + ", ".join(f"{k} {n}" for k, n in r["failures"].items()))
        if run["roads"] == 10_000 and not args.quick and not args.x64:
            targets.append(_common.target("10,000 NDS roads of 10 s forward ≤ 120 s",
                                          r["wall_s"], 120.0, higher_is_better=False,
                                          unit="s"))  # fmt: skip
    if mc_rows:
        tables.append({"title": f"Monte Carlo: NDS-MRD + skyhook roads of {runs[0]['duration']:g}"
                                f" s, forward, jaxmr.study in chunks ({dtype})",
                       "columns": ["roads", "road s", "chunk", "devices", "wall s (all)",
                                   "first chunk s", "steady chunk s", "wall s without compile",
                                   "steps/s without compile", "sub-steps", "step error",
                                   "mean Wk RMS", "failed roads",
                                   "peak MiB"],
                       "rows": mc_rows,
                       "notes": ["each row a fresh process running jaxmr.study (class C roads "
                                 "at 20 m/s, 1 ms samples) in chunks of roads synthesised inside "
                                 "the compiled call; sub-steps: RK4 steps per 1 ms sample "
                                 "chosen by montecarlo.accurate_engine (the stable count "
                                 "is 3), step error: its largest relative change of a metric "
                                 "on the probe roads; wall time includes that probe, the "
                                 "synthesis and the compiles; peak MiB is the process's "
                                 "VmHWM", *mc_notes]})  # fmt: skip
    _common.write_report(f"scaling-{dtype}", args, f"Scaling with batch and duration ({dtype})",
                         tables, targets, dtype=dtype, failures=failures)  # fmt: skip


if __name__ == "__main__":
    if os.environ.get(_CHILD):
        _common.child_main(_CHILD, child)
    else:
        main()
