"""Throughput of the simulation engines and the cost of a gradient.

    python benchmarks/engines.py [--quick] [--x64] [--out DIR]

For a quarter car on ISO 8608 class C roads (20 m/s, dt = 1 ms) it measures, in one run:

- the fixed-step RK4 engine (`lax.scan` over the pre-sampled road), vmapped over a batch
  of roads, with a linear damper and with the tabulated NDS-MRD + skyhook;
- `diffrax.diffeqsolve` (Tsit5, constant step) on one road, the accuracy-reference engine;
- the ratio of the time of `jax.grad` of the comfort metric to the forward pass.

Each timing is the minimum of several repeats after a warm-up (compile time reported
separately). It prints a table and writes `DIR/engines.json` with the versions of jax,
jaxlib, equinox and diffrax (JAX's CPU speed varies between releases).
"""

import argparse
import json
import pathlib
import platform
import time
import timeit

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp

import jaxmr as mr


def timed(f, repeat):
    t0 = time.perf_counter()
    jax.block_until_ready(f())
    compile_s = time.perf_counter() - t0
    best = min(timeit.repeat(lambda: jax.block_until_ready(f()), number=1, repeat=repeat))
    return compile_s, best


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short roads, small batch")
    parser.add_argument("--x64", action="store_true", help="float64 instead of float32")
    parser.add_argument("--out", default="results", help="output folder")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    jax.config.update("jax_enable_x64", args.x64)
    duration = 2.0 if args.quick else 10.0
    batch = 8 if args.quick else 64
    repeat = 2 if args.quick else 3
    car = mr.QuarterCar()
    keys = jax.random.split(jax.random.key(0), batch)
    roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=duration, dt=1e-3,
                                                key=k))(keys)  # fmt: skip
    steps = batch * (roads.t.shape[-1] - 1)
    rows = []

    cases = {
        "linear": (mr.dampers.Linear(damping=1500.0), None),
        "NDS-MRD + skyhook": (
            mr.dampers.DisplacementSensitive(velocity_smoothing=0.01).tabulated(),
            mr.control.Controller(mr.control.Skyhook(gain=20.0)),
        ),
    }
    for name, (damper, ctrl) in cases.items():
        n = mr.stable_substeps(car, damper, 1e-3, ctrl)
        fwd = eqx.filter_jit(lambda d, r, c=ctrl, n=n: jnp.mean(jax.vmap(
            lambda rr: mr.simulate(car, d, rr, c, engine=mr.engines.RK4Scan(n), save=False)
            .weighted_rms_acceleration)(r)))  # fmt: skip

        def grad_fn(d, r, fwd=fwd):
            return eqx.filter_grad(lambda dd: fwd(dd, r))(d)

        grad = eqx.filter_jit(grad_fn)
        c_f, t_f = timed(lambda: fwd(damper, roads), repeat)
        c_g, t_g = timed(lambda: grad(damper, roads), repeat)
        rows.append({"case": f"rk4 scan, vmap B={batch}, {name}", "substeps": n,
                     "steps_per_s": steps / t_f, "ns_per_trajectory_step": 1e9 * t_f / steps,
                     "compile_s": c_f, "grad_over_forward": t_g / t_f})  # fmt: skip

    one = jax.tree.map(lambda a: a[0], roads)
    damper = mr.dampers.Linear(damping=1500.0)
    engine = mr.engines.Diffrax(stepsize_controller=diffrax.ConstantStepSize())
    ref = eqx.filter_jit(lambda r: mr.simulate(car, damper, r, engine=engine, save=False)
                         .weighted_rms_acceleration)  # fmt: skip
    c_d, t_d = timed(lambda: ref(one), repeat)
    n_one = one.t.shape[-1] - 1
    rows.append({"case": "diffrax Tsit5 constant step, one road, linear", "substeps": 1,
                 "steps_per_s": n_one / t_d, "ns_per_trajectory_step": 1e9 * t_d / n_one,
                 "compile_s": c_d, "grad_over_forward": None})  # fmt: skip

    versions = {m.__name__: m.__version__ for m in (jax, eqx, diffrax)}
    versions["jaxlib"] = jax.lib.__version__ if hasattr(jax.lib, "__version__") else "?"
    report = {"dtype": "float64" if args.x64 else "float32", "duration_s": duration,
              "batch": batch, "machine": platform.processor() or platform.machine(),
              "devices": [str(d) for d in jax.devices()], "versions": versions,
              "rows": rows}  # fmt: skip
    print(f"{'case':<52}{'sub':>4}{'steps/s':>12}{'ns/step':>10}{'compile s':>11}"
          f"{'grad/fwd':>10}")  # fmt: skip
    for r in rows:
        g = "" if r["grad_over_forward"] is None else f"{r['grad_over_forward']:.2f}"
        print(f"{r['case']:<52}{r['substeps']:>4}{r['steps_per_s']:>12.3g}"
              f"{r['ns_per_trajectory_step']:>10.1f}{r['compile_s']:>11.1f}{g:>10}")  # fmt: skip
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "engines.json").write_text(json.dumps(report, indent=2))
    print(f"versions: {versions}; wrote {out / 'engines.json'}")


if __name__ == "__main__":
    main()
