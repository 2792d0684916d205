"""Compile time of the main job's loss and gradient, and what the persistent cache saves.

    python benchmarks/compile.py [--quick] [--x64] [--out DIR]

Each run is a fresh process that builds the main job's design problem
(`jaxmr.design.default_problem()`, its default road grid; `--quick`: two class C roads of
1 s, which compiles the same program for a smaller batch) and calls the jitted loss
(`jax.jit(problem.loss)`) and the optimiser's step function
(`jaxmr.design.loss_and_grad`) twice each; the compile time is the first call minus the
second (tracing, lowering and XLA compilation, or loading from the cache). Three processes:

1. JAX's persistent compilation cache off (`jax_enable_compilation_cache=False`) — full
   run only;
2. the cache on, in an empty folder (`jax_compilation_cache_dir`, every entry stored:
   `jax_persistent_cache_min_compile_time_secs=0`): cold, it fills the cache;
3. a second process on the same folder: warm.

The XLA share of each compile and the time spent loading from the cache come from JAX's
monitoring events; the rest is tracing and lowering, which a cache does not save. "build
s" is `default_problem` itself, which compiles and runs the comfort at the initial
design for the reference comfort (also cached).

A fourth process (cache off) shows where the gradient's compile goes: it lowers and
compiles `value_and_grad` of each stage of the design loss as a function of its own
input, with `jax.jit(...).lower(...)` then `.compile()` timed apart:
- the field table of the design's valve (`tabulated(...).prepare()`: the magnetic circuit
  solved at every travel × current node, with dB/di), summed;
- the whole force surface (`problem.system(u)`: those node solves plus the exact slice
  forces and their slopes at every travel × current × velocity node), summed;
- the simulation of the training roads with that surface given (its arrays the input);
- the design loss itself (all of them together).
"""

import os
import pathlib
import tempfile
import time

import _common

_CHILD = "JAXMR_COMPILE_CHILD"


def child(spec):
    import jax

    _common.enable_x64(spec["x64"])
    if spec.get("kind") == "parts":
        return parts(spec)
    if spec["cache"] is None:
        jax.config.update("jax_enable_compilation_cache", False)
    else:
        jax.config.update("jax_compilation_cache_dir", spec["cache"])
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
        jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    import jaxmr as mr

    grid = mr.RoadGrid(**_common.QUICK_GRID) if spec["quick"] else None
    t0 = time.perf_counter()
    problem = mr.design.default_problem(grid, sharded=False)
    build = time.perf_counter() - t0
    u = problem.init_params
    loss = jax.jit(problem.loss)
    out = {"build_s": build, "roads": int(problem.roads.t.shape[0]),
           "samples": int(problem.roads.t.shape[-1])}  # fmt: skip
    events = {}

    def listen(event, duration, **_):
        events[event] = events.get(event, 0.0) + duration

    def count(event, **_):
        events[event] = events.get(event, 0) + 1

    jax.monitoring.register_event_duration_secs_listener(listen)
    jax.monitoring.register_event_listener(count)
    for name, f in (("loss", lambda: loss(u)),
                    ("gradient", lambda: mr.design.loss_and_grad(problem, u))):  # fmt: skip
        times = []
        events.clear()
        for _ in range(2):
            t0 = time.perf_counter()
            jax.block_until_ready(f())
            times.append(time.perf_counter() - t0)
        out[f"{name}_first_s"], out[f"{name}_run_s"] = times
        out[f"{name}_compile_s"] = max(times[0] - times[1], 0.0)
        out[f"{name}_xla_s"] = events.get("/jax/core/compile/backend_compile_duration", 0.0)
        out[f"{name}_cache_load_s"] = events.get(
            "/jax/compilation_cache/cache_retrieval_time_sec", 0.0)
        out[f"{name}_cache"] = [events.get(f"/jax/compilation_cache/{e}", 0)
                                for e in ("compile_requests_use_cache", "cache_hits")]
    if spec["cache"] is not None:
        out["cache_files"] = sum(1 for p in pathlib.Path(spec["cache"]).rglob("*") if p.is_file())
    return out


def parts(spec):
    """Trace + lower and XLA compile times [s] of `value_and_grad` of each stage of the
    design loss (module docstring), the compilation cache off."""
    import equinox as eqx
    import jax
    import jax.numpy as jnp

    import jaxmr as mr

    jax.config.update("jax_enable_compilation_cache", False)
    grid = mr.RoadGrid(**_common.QUICK_GRID) if spec["quick"] else None
    problem = mr.design.default_problem(grid, sharded=False)
    u = jnp.asarray(problem.init_params)
    n_travel, n_current, _ = problem.surface_size

    def total(tree):
        return sum(jnp.sum(a) for a in jax.tree.leaves(eqx.filter(tree, eqx.is_inexact_array)))

    system = problem.system(u)
    arrays, static = eqx.partition(system.damper, eqx.is_inexact_array)

    def table(u):
        valve = problem.system(u).damper.tabulated(current_limit=problem.current_limit,
                                                   n_travel=n_travel, n_current=n_current)
        return total(valve.prepare().field)

    def simulation(arrays):
        out = mr.montecarlo.simulate_batch(problem.roads, system.vehicle,
                                           eqx.combine(arrays, static), system.controller,
                                           problem.engine)  # fmt: skip
        return jnp.mean(out.weighted_rms_acceleration)

    stages = [("field table (circuit solves at every travel × current node)", table, u),
              ("force surface (node solves + exact slice forces)",
               lambda u: total(problem.system(u).damper), u),
              ("simulation of the training roads, surface given", simulation, arrays),
              ("design loss (all stages)", problem.loss, u)]  # fmt: skip
    out = []
    for label, f, x in stages:
        t0 = time.perf_counter()
        lowered = jax.jit(jax.value_and_grad(f)).lower(x)
        t1 = time.perf_counter()
        lowered.compile()
        out.append([label, t1 - t0, time.perf_counter() - t1])
    return {"rows": out, "roads": int(problem.roads.t.shape[0])}


def main(argv=None):
    args = _common.parser(__doc__).parse_args(argv)
    dtype = "float64" if args.x64 else "float32"
    rows, targets, failures, results = [], [], [], {}
    with tempfile.TemporaryDirectory(prefix="jaxmr-xla-cache-") as cache:
        cases = [("cache off", None)] if not args.quick else []
        cases += [("cache on, cold (empty folder)", cache), ("cache on, warm (2nd process)", cache)]
        for label, folder in cases:
            spec = {"x64": args.x64, "quick": args.quick, "cache": folder}
            r = _common.run_child(__file__, _CHILD, spec)
            print(f"{label}: {r}", flush=True)
            if "error" in r:
                failures.append(f"{label}: {r['error']}")
                continue
            results[label] = r
            total = r["loss_compile_s"] + r["gradient_compile_s"]
            xla = r["loss_xla_s"] + r["gradient_xla_s"]
            load = r["loss_cache_load_s"] + r["gradient_cache_load_s"]
            rows.append([label, r["roads"], r["build_s"], r["loss_compile_s"],
                         r["gradient_compile_s"], total, xla, load, total - xla - load,
                         r["loss_run_s"], r["gradient_run_s"], r.get("cache_files"),
                         " / ".join(f"{a} of {b}" for b, a in (r["loss_cache"],
                                                                r["gradient_cache"]))])  # fmt: skip
    cold = results.get("cache off") or results.get("cache on, cold (empty folder)")
    warm = results.get("cache on, warm (2nd process)")
    notes = ["compile s = first call − second call, in a fresh process; XLA compile and "
             "cache load from JAX's monitoring events (backend_compile_duration, "
             "cache_retrieval_time_sec), the rest is tracing, lowering to MLIR and Python"]
    if cold and warm:
        c = cold["loss_compile_s"] + cold["gradient_compile_s"]
        w = warm["loss_compile_s"] + warm["gradient_compile_s"]
        notes.append(f"the warm cache cuts the loss + gradient compile from {c:.1f} s to "
                     f"{w:.1f} s ({'removes' if w < 0.2 * c else 'does not remove'} it)")
    if cold and not args.x64:
        targets.append(_common.target(
            "compile of loss and gradient ≤ 30 s (fresh process, cold cache)",
            cold["loss_compile_s"] + cold["gradient_compile_s"], 30.0, higher_is_better=False,
            unit="s"))  # fmt: skip
    table = {"title": f"compile time of the main job's loss and gradient ({dtype})",
             "columns": ["process", "roads", "build s", "loss compile s", "grad compile s",
                         "loss + grad compile s", "of which XLA compile s",
                         "cache load s", "tracing, lowering, other s", "loss run s",
                         "grad run s", "cache files",
                         "cache hits of lookups (loss / grad)"],
             "rows": rows, "notes": notes}  # fmt: skip
    tables = [table]
    r = _common.run_child(__file__, _CHILD, {"x64": args.x64, "quick": args.quick,
                                             "kind": "parts"})  # fmt: skip
    print(f"stages: {r}", flush=True)
    if "error" in r:
        failures.append(f"stages: {r['error']}")
    else:
        tables.append({"title": f"where the gradient's compile goes: value_and_grad of each "
                                f"stage ({r['roads']} roads, cache off, {dtype})",
                       "columns": ["stage", "trace + lower s", "XLA compile s"],
                       "rows": r["rows"],
                       "notes": ["each stage jitted alone as a function of its own input "
                                 "(the design vector, or the surface's arrays); one fresh "
                                 "process, stages in this order"]})  # fmt: skip
    _common.write_report(f"compile-{dtype}", args, f"Compile time ({dtype})", tables, targets,
                         dtype=dtype, failures=failures)  # fmt: skip


if __name__ == "__main__":
    if os.environ.get(_CHILD):
        _common.child_main(_CHILD, child)
    else:
        main()
