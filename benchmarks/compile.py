"""Compile time of the main job's loss and gradient, and what the persistent cache saves.

    python benchmarks/compile.py [--quick] [--x64] [--out DIR]

Each run is a fresh process that builds the main job's design problem as `jaxmr design`
does (`jaxmr.design.default_problem()`, its default road grid, one CPU device per core
with the road batch sharded over them; `--quick`: two class C roads of 1 s, which
compiles the same program for a smaller batch). The problem's reference comfort is the
first call of `jaxmr.design.loss_and_grad`, the optimiser's step function, so that call
compiles the one program `jaxmr design` runs before its first step; its compile is the
tracing, lowering and XLA compilation (or persistent-cache load) that JAX's monitoring
events report for it. "first step s" is the build plus the next `loss_and_grad` call:
what a user waits for before the optimiser's first step. The forward loss alone
(`jax.jit(problem.loss)`, which `jaxmr design` does not compile) is timed after, first
call minus second. Three processes:

1. JAX's persistent compilation cache off (`jax_enable_compilation_cache=False`) — full
   run only;
2. the cache on, in an empty folder (`jax_compilation_cache_dir`, every entry stored:
   `jax_persistent_cache_min_compile_time_secs=0`): cold, it fills the cache;
3. a second process on the same folder: warm.

A fourth process (cache off, the road batch unsharded) shows where the gradient's compile
goes: it lowers and compiles `value_and_grad` of each stage of the design loss as a
function of its own input, with `jax.jit(...).lower(...)` then `.compile()` timed apart:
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

    devices = _common.main_job_devices()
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

    durations, counts = {}, {}

    def listen(event, duration, fun_name=None, **_):
        key = (event.rsplit("/", 1)[-1], (fun_name or "").removeprefix("jit(").rstrip(")"))
        durations[key] = durations.get(key, 0.0) + duration

    def count(event, **_):
        counts[event] = counts.get(event, 0) + 1

    jax.monitoring.register_event_duration_secs_listener(listen)
    jax.monitoring.register_event_listener(count)

    def compile_of(name):
        """(trace, lower, XLA compile or cache load) [s] of the jitted function `name`."""
        return [durations.pop((e, name), 0.0) for e in _COMPILE_EVENTS]

    grid = mr.RoadGrid(**_common.QUICK_GRID) if spec["quick"] else None
    t0 = time.perf_counter()
    problem = mr.design.default_problem(grid)
    build = time.perf_counter() - t0
    u = problem.init_params
    times = []
    for _ in range(2):
        t0 = time.perf_counter()
        jax.block_until_ready(mr.design.loss_and_grad(problem, u))
        times.append(time.perf_counter() - t0)
    gradient = compile_of("loss_and_grad")
    other = sum(v for (e, _), v in durations.items() if e == _COMPILE_EVENTS[-1])
    cache = [counts.get(f"/jax/compilation_cache/{e}", 0)
             for e in ("compile_requests_use_cache", "cache_hits")]  # fmt: skip
    loss = jax.jit(problem.loss)
    forward = []
    for _ in range(2):
        t0 = time.perf_counter()
        jax.block_until_ready(loss(u))
        forward.append(time.perf_counter() - t0)
    out = {"devices": devices, "sharded": problem.sharded,
           "roads": int(problem.roads.t.shape[0]), "build_s": build,
           "first_step_s": build + times[0], "gradient_run_s": times[1],
           "gradient_trace_s": gradient[0], "gradient_lower_s": gradient[1],
           "gradient_xla_s": gradient[2], "gradient_compile_s": sum(gradient),
           "other_xla_s": other, "cache": cache,
           "loss_compile_s": max(forward[0] - forward[1], 0.0)}  # fmt: skip
    if spec["cache"] is not None:
        out["cache_files"] = sum(1 for p in pathlib.Path(spec["cache"]).rglob("*") if p.is_file())
    return out


_COMPILE_EVENTS = ("jaxpr_trace_duration", "jaxpr_to_mlir_module_duration",
                   "backend_compile_duration")  # fmt: skip
"""JAX's monitoring events of one function's compile: tracing, lowering, XLA (which
includes a persistent-cache lookup and load)."""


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
            rows.append([label, r["devices"], r["roads"], r["build_s"], r["first_step_s"],
                         r["gradient_compile_s"], r["gradient_trace_s"],
                         r["gradient_lower_s"], r["gradient_xla_s"], r["other_xla_s"],
                         r["gradient_run_s"], r["loss_compile_s"], r.get("cache_files"),
                         "{1} of {0}".format(*r["cache"])])  # fmt: skip
    cold = results.get("cache off") or results.get("cache on, cold (empty folder)")
    warm = results.get("cache on, warm (2nd process)")
    notes = ["one fresh process each, as jaxmr design runs the problem: one CPU device per "
             "core, the road batch sharded over them",
             "build s: default_problem(), whose reference comfort is the first call of "
             "loss_and_grad (so its compile is inside build); first step s: build plus the "
             "next loss_and_grad call, the wait before the optimiser's first step",
             "loss_and_grad compile: its tracing, lowering and XLA compile (or persistent-"
             "cache load) from JAX's monitoring events; other XLA: every other function's "
             "XLA compile during build (the initial force surface, the road synthesis, the "
             "held-out engine's probe)",
             "forward loss alone: jax.jit(problem.loss), first call − second; jaxmr design "
             "does not compile it"]  # fmt: skip
    if cold and warm:
        c, w = cold["gradient_compile_s"], warm["gradient_compile_s"]
        notes.append(f"the warm cache cuts the loss and gradient's compile from {c:.1f} s to "
                     f"{w:.1f} s ({'removes' if w < 0.2 * c else 'does not remove'} it)")
    if cold and not args.x64:
        targets.append(_common.target(
            "compile of loss and gradient ≤ 30 s (the main job's loss_and_grad, fresh "
            "process, cold cache)", cold["gradient_compile_s"], 30.0,
            higher_is_better=False, unit="s"))  # fmt: skip
    table = {"title": f"compile time of the main job's loss and gradient ({dtype})",
             "columns": ["process", "devices", "roads", "build s", "first step s",
                         "loss_and_grad compile s", "of which tracing s", "lowering s",
                         "XLA compile or cache load s", "other XLA compile s",
                         "loss_and_grad run s", "forward loss alone: compile s",
                         "cache files", "cache hits of lookups"],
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
