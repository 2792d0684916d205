"""Throughput of the simulation engines and the cost of a gradient.

    python benchmarks/engines.py [--quick] [--x64] [--out DIR]

(`--quick`: roads of 1 s instead of 10 s; the batch is 64 either way.)

For a quarter car on ISO 8608 class C roads (20 m/s, dt = 1 ms) it measures, in one run:

- `simulate` on the fixed-step RK4 engine (`lax.scan` over the pre-sampled road), vmapped
  over a batch of 64 roads, with a linear damper, against a hand-written RK4 `lax.scan` of
  the same linear car (`linear_kernel`);
- the NDS-MRD + skyhook path with its field tabulated (`tabulated()`: B(x, i) interpolated,
  the exact slices evaluated at every step) and with its force surface (`force_surface()`:
  F(x, v, i) interpolated, one stencil gather), and the comfort difference between the two
  on the same roads;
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


def linear_kernel(car, damping, road):
    """RMS sprung acceleration [m/s²] of the linear quarter car on `road` by a hand-written
    RK4 `lax.scan` (one step per sample, the road height linear within a sample): the
    floor the library's linear path is measured against. It integrates the unweighted
    acceleration (no Wk filter states), so it does a little less work than `simulate`."""
    ms, mu, k, kt = car.sprung_mass, car.unsprung_mass, car.spring_stiffness, car.tyre_stiffness
    h = road.t[1] - road.t[0]
    height = road.height - road.height[0]

    def rate(y, zr):
        f = k * (y[0] - y[2]) + damping * (y[1] - y[3])
        a = -f / ms
        return jnp.stack([y[1], a, y[3], (f - kt * (y[2] - zr)) / mu, a * a])

    def step(y, zr):
        z0, z1 = zr
        zm = 0.5 * (z0 + z1)
        k1 = rate(y, z0)
        k2 = rate(y + 0.5 * h * k1, zm)
        k3 = rate(y + 0.5 * h * k2, zm)
        k4 = rate(y + h * k3, z1)
        return y + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4), None

    y0 = jnp.zeros((5,), height.dtype)
    y, _ = jax.lax.scan(step, y0, (height[:-1], height[1:]))
    return jnp.sqrt(y[4] / (road.t[-1] - road.t[0]))


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short roads, small batch")
    parser.add_argument("--x64", action="store_true", help="float64 instead of float32")
    parser.add_argument("--out", default="results", help="output folder")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    jax.config.update("jax_enable_x64", args.x64)
    duration = 1.0 if args.quick else 10.0
    batch = 64
    repeat = 2 if args.quick else 3
    car = mr.QuarterCar()
    keys = jax.random.split(jax.random.key(0), batch)
    roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=duration, dt=1e-3,
                                                key=k))(keys)  # fmt: skip
    steps = batch * (roads.t.shape[-1] - 1)
    rows, comfort = [], {}
    skyhook = mr.control.Controller(mr.control.Skyhook(gain=20.0))
    nds = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01)
    cases = {
        "linear": (mr.dampers.Linear(damping=1500.0), None),
        "NDS-MRD + skyhook, field table (exact slices)": (nds.tabulated(), skyhook),
        "NDS-MRD + skyhook, force surface": (nds.force_surface(), skyhook),
    }
    for name, (damper, ctrl) in cases.items():
        n = mr.stable_substeps(car, damper, 1e-3, ctrl)
        per_road = eqx.filter_jit(lambda d, r, c=ctrl, n=n: jax.vmap(
            lambda rr: mr.simulate(car, d, rr, c, engine=mr.engines.RK4Scan(n), save=False)
            .weighted_rms_acceleration)(r))  # fmt: skip
        fwd = eqx.filter_jit(lambda d, r, f=per_road: jnp.mean(f(d, r)))

        def grad_fn(d, r, fwd=fwd):
            return eqx.filter_grad(lambda dd: fwd(dd, r))(d)

        grad = eqx.filter_jit(grad_fn)
        c_f, t_f = timed(lambda: fwd(damper, roads), repeat)
        c_g, t_g = timed(lambda: grad(damper, roads), repeat)
        comfort[name] = per_road(damper, roads)
        rows.append({"case": f"simulate, vmap B={batch}, {name}", "substeps": n,
                     "steps_per_s": steps / t_f, "ns_per_trajectory_step": 1e9 * t_f / steps,
                     "compile_s": c_f, "grad_compile_s": c_g,
                     "grad_over_forward": t_g / t_f})  # fmt: skip

    hand = eqx.filter_jit(
        lambda r: jnp.mean(jax.vmap(lambda rr: linear_kernel(car, 1500.0, rr))(r))
    )
    c_h, t_h = timed(lambda: hand(roads), repeat)
    rows.insert(1, {"case": f"hand-written RK4 lax.scan, B={batch}, linear", "substeps": 1,
                    "steps_per_s": steps / t_h, "ns_per_trajectory_step": 1e9 * t_h / steps,
                    "compile_s": c_h, "grad_compile_s": None,
                    "grad_over_forward": None})  # fmt: skip
    old, new = (jnp.asarray(comfort[k]) for k in list(cases)[1:])
    rel = (new - old) / old
    comfort_report = {"old_wk_rms": old.tolist(), "new_wk_rms": new.tolist(),
                      "max_abs_relative_difference": float(jnp.max(jnp.abs(rel))),
                      "mean_relative_difference": float(jnp.mean(rel))}  # fmt: skip

    one = jax.tree.map(lambda a: a[0], roads)
    damper = mr.dampers.Linear(damping=1500.0)
    engine = mr.engines.Diffrax(stepsize_controller=diffrax.ConstantStepSize())
    ref = eqx.filter_jit(lambda r: mr.simulate(car, damper, r, engine=engine, save=False)
                         .weighted_rms_acceleration)  # fmt: skip
    c_d, t_d = timed(lambda: ref(one), repeat)
    n_one = one.t.shape[-1] - 1
    rows.append({"case": "diffrax Tsit5 constant step, one road, linear", "substeps": 1,
                 "steps_per_s": n_one / t_d, "ns_per_trajectory_step": 1e9 * t_d / n_one,
                 "compile_s": c_d, "grad_compile_s": None, "grad_over_forward": None})  # fmt: skip

    versions = {m.__name__: m.__version__ for m in (jax, eqx, diffrax)}
    versions["jaxlib"] = jax.lib.__version__ if hasattr(jax.lib, "__version__") else "?"
    report = {"dtype": "float64" if args.x64 else "float32", "duration_s": duration,
              "batch": batch, "machine": platform.processor() or platform.machine(),
              "devices": [str(d) for d in jax.devices()], "versions": versions,
              "rows": rows, "comfort_force_surface_vs_table": comfort_report}  # fmt: skip
    print(f"{'case':<72}{'sub':>4}{'steps/s':>12}{'ns/step':>10}{'compile s':>11}"
          f"{'grad compile s':>16}{'grad/fwd':>10}")  # fmt: skip
    for r in rows:
        g = "" if r["grad_over_forward"] is None else f"{r['grad_over_forward']:.2f}"
        gc = "" if r["grad_compile_s"] is None else f"{r['grad_compile_s']:.1f}"
        print(f"{r['case']:<72}{r['substeps']:>4}{r['steps_per_s']:>12.3g}"
              f"{r['ns_per_trajectory_step']:>10.1f}{r['compile_s']:>11.1f}"
              f"{gc:>16}{g:>10}")  # fmt: skip
    print(f"comfort (Wk RMS), force surface vs field table on the same {batch} roads: "
          f"max |rel. diff| {comfort_report['max_abs_relative_difference']:.2e}, mean "
          f"{comfort_report['mean_relative_difference']:+.2e}")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "engines.json").write_text(json.dumps(report, indent=2))
    print(f"versions: {versions}; wrote {out / 'engines.json'}")


if __name__ == "__main__":
    main()
