"""Sharded vs unsharded design loss and gradient on forced CPU devices.

    python benchmarks/sharding.py [--devices N] [--quick] [--x64] [--out DIR]

It runs itself again in a subprocess with
`XLA_FLAGS=--xla_force_host_platform_device_count=N` and `JAX_PLATFORMS=cpu` set before
jax is imported (the device count is fixed when the backend starts). There it builds the
main job's design problem (`jaxmr.design.default_problem`; `--quick`: classes B and D at
10 and 30 m/s, one 1 s road each) and times, in the same run, the forward loss
(`problem.loss`) and the loss with its gradient (`jaxmr.design.loss_and_grad`), each
unsharded and with the road batch sharded over the N devices (`NDSProblem.sharded`,
`jax.shard_map` through `jaxmr.parallel.batch_map`).

Each timing is the minimum of several repeats after a warm-up call (the compile time, with
the first run, is reported separately). It prints a table and writes `DIR/sharding.json`
with the versions of jax, jaxlib, equinox and diffrax, the device count, the batch size,
the times and the ratios. Forced CPU devices share the machine's cores: the speed-up is
bounded by the number of physical cores, not by N.
"""

import argparse
import dataclasses
import json
import os
import pathlib
import platform
import subprocess
import sys
import time
import timeit

_CHILD = "JAXMR_SHARDING_BENCHMARK_CHILD"


def _arguments():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--devices", type=int, default=2, help="forced CPU devices (default 2)")
    p.add_argument("--quick", action="store_true", help="4 short roads, fewer repeats")
    p.add_argument("--x64", action="store_true", help="float64 instead of float32")
    p.add_argument("--out", default="results", help="output folder (default results/)")
    args = p.parse_args()
    if args.devices < 1:
        p.error(f"--devices must be at least 1; got {args.devices}")
    return args


def _parent(args):
    env = dict(os.environ)
    flag = f"--xla_force_host_platform_device_count={args.devices}"
    env["XLA_FLAGS"] = (env.get("XLA_FLAGS", "") + " " + flag).strip()
    env["JAX_PLATFORMS"] = "cpu"
    env[_CHILD] = "1"
    return subprocess.run([sys.executable, __file__, *sys.argv[1:]], env=env).returncode


def _timed(f, repeat):
    t0 = time.perf_counter()
    f()
    first = time.perf_counter() - t0
    return first, min(timeit.repeat(f, number=1, repeat=repeat))


def _child(args):
    import jax

    jax.config.update("jax_enable_x64", args.x64)
    import diffrax
    import equinox as eqx
    import jaxlib

    from jaxmr import design

    assert jax.device_count() == args.devices, jax.devices()
    grid = design.RoadGrid()  # the main job: classes B-D x 10, 20, 30 m/s, one 3 s road each
    if args.quick:
        grid = grid.updated(classes=("B", "D"), speeds=(10.0, 30.0), duration=1.0)
    repeat = 3 if args.quick else 5
    t0 = time.perf_counter()
    unsharded = design.default_problem(grid, sharded=False)
    build_s = time.perf_counter() - t0
    sharded = dataclasses.replace(unsharded, sharded=True)
    u = unsharded.init_params
    n_roads = unsharded.roads.t.shape[0]
    samples = unsharded.roads.t.shape[-1]

    forward = eqx.filter_jit(lambda problem, u: problem.loss(u))
    cases = {
        "forward loss": lambda problem: jax.block_until_ready(forward(problem, u)),
        "loss + gradient": lambda problem: jax.block_until_ready(design.loss_and_grad(problem, u)),
    }
    rows, values = [], {}
    for case, f in cases.items():
        times = {}
        for label, problem in (("unsharded", unsharded), ("sharded", sharded)):
            first, best = _timed(lambda f=f, problem=problem: f(problem), repeat)
            times[label] = {"first_call_s": first, "best_s": best}
            out = f(problem)
            values[(case, label)] = float(out if case == "forward loss" else out[0])
        rows.append({
            "case": case,
            "unsharded_s": times["unsharded"]["best_s"],
            "sharded_s": times["sharded"]["best_s"],
            "speedup": times["unsharded"]["best_s"] / times["sharded"]["best_s"],
            "unsharded_first_call_s": times["unsharded"]["first_call_s"],
            "sharded_first_call_s": times["sharded"]["first_call_s"],
        })  # fmt: skip
    for label in ("unsharded", "sharded"):
        key = f"{label}_s"
        rows[1][f"grad_over_forward_{label}"] = rows[1][key] / rows[0][key]
    loss_difference = max(
        abs(values[(c, "sharded")] - values[(c, "unsharded")]) / abs(values[(c, "unsharded")])
        for c in cases
    )

    versions = {
        "jax": jax.__version__,
        "jaxlib": jaxlib.__version__,
        "equinox": eqx.__version__,
        "diffrax": diffrax.__version__,
    }
    per_device = -(-n_roads // args.devices)
    report = {
        "quick": args.quick,
        "dtype": "float64" if args.x64 else "float32",
        "devices": jax.device_count(),
        "platform": jax.devices()[0].platform,
        "cpu_count": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
        "batch": n_roads,
        "padded_batch": per_device * args.devices,
        "samples_per_road": samples,
        "substeps": unsharded.engine.substeps,
        "repeats": repeat,
        "problem_build_s": build_s,
        "max_relative_loss_difference": loss_difference,
        "versions": versions,
        "rows": rows,
    }
    print(f"design loss on {args.devices} forced CPU devices ({os.cpu_count()} cores), "
          f"{n_roads} roads × {samples} samples (padded to {per_device * args.devices}), "
          f"{report['dtype']}, best of {repeat}")  # fmt: skip
    head = f"{'case':<18}{'unsharded s':>13}{'sharded s':>11}{'speed-up':>10}{'1st call s':>22}"
    print(head)
    print("-" * len(head))
    for r in rows:
        first = f"{r['unsharded_first_call_s']:.1f} / {r['sharded_first_call_s']:.1f}"
        print(f"{r['case']:<18}{r['unsharded_s']:>13.4f}{r['sharded_s']:>11.4f}"
              f"{r['speedup']:>10.2f}{first:>22}")  # fmt: skip
    print(f"gradient / forward: unsharded {rows[1]['grad_over_forward_unsharded']:.2f}, "
          f"sharded {rows[1]['grad_over_forward_sharded']:.2f}; sharded vs unsharded loss "
          f"differ by {loss_difference:.1e} (relative)")  # fmt: skip
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sharding.json").write_text(json.dumps(report, indent=2))
    print(f"versions: {versions}; wrote {out / 'sharding.json'}")
    return 0


def main():
    args = _arguments()
    return _child(args) if os.environ.get(_CHILD) == "1" else _parent(args)


if __name__ == "__main__":
    sys.exit(main())
