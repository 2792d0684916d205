"""The cost of exact gradients: against the forward pass and against finite differences.

    python benchmarks/gradients.py [--quick] [--x64] [--out DIR]

On the main job's design problem (`jaxmr.design.default_problem`) with a small road grid
(classes B–D × 10, 20, 30 m/s, one 3 s road each; `--quick`: two class C roads of 1 s at
20 m/s), for two functions of the P unconstrained design parameters u:

- the comfort metric `problem.comfort(u)` (the mean Wk RMS sprung acceleration), and
- the design loss `jaxmr.design.problem_loss(problem, u)` (`problem.loss(u)`: normalised
  comfort plus constraint penalties),

it times the forward pass and `jax.value_and_grad` with respect to u (each under
`eqx.filter_jit` with the problem as an argument, as the optimiser's step is compiled) and
a forward-difference gradient (P + 1 forward runs of the same compiled function, step h in
u: 1e-2 in float32, 1e-4 in float64), and reports the ratios and the largest difference
between the AD and FD gradients, relative to the largest AD component (also against
central differences, 2P more runs, whose truncation error is O(h²) instead of O(h)). Each
time is the best of a few calls after a warm-up (forward and gradient calls interleaved);
compile s is the first call minus the best.

The target is measured on the main job's design loss as `jaxmr design` runs it, in a
process of its own: `default_problem()` at its full size (108 roads of 10 s; `--quick`:
the quick grid), its road batch sharded over one CPU device per core, the forward pass
(`eqx.filter_jit(problem_loss)`) against `jaxmr.design.loss_and_grad`, the optimiser's
step function. Unsharded on one device the ratio is larger, as on the grid above: the
sharding speeds the gradient up more than the forward pass (on the main job's problem,
2.7× against 1.0×, in one measurement; why was not investigated).
"""

import os
import time

import _common
import jax.numpy as jnp
import numpy as np

import jaxmr as mr


def grid(quick):
    if quick:
        return mr.RoadGrid(**_common.QUICK_GRID)
    return mr.RoadGrid(classes=("B", "C", "D"), speeds=(10.0, 20.0, 30.0), duration=3.0)


def finite_difference(f, u, h, central=False):
    """Forward differences from P + 1 calls of `f` (central: 2P calls); returns
    (gradient, wall time [s])."""
    t0 = time.perf_counter()
    f0 = None if central else float(f(u))
    rows = []
    for k in range(u.shape[0]):
        up = float(f(u.at[k].add(h)))
        rows.append((up - float(f(u.at[k].add(-h)))) / (2 * h) if central else (up - f0) / h)
    return np.asarray(rows), time.perf_counter() - t0

_CHILD = "JAXMR_GRADIENTS_CHILD"


def main_job(spec):
    """The main job's design loss, forward against `loss_and_grad` (module docstring)."""
    devices = _common.main_job_devices()
    dtype = _common.enable_x64(spec["x64"])
    import equinox as eqx
    import jax.numpy as jnp

    grid = mr.RoadGrid(**_common.QUICK_GRID) if spec["quick"] else None
    problem = mr.design.default_problem(grid)
    u = jnp.asarray(problem.init_params)
    forward = eqx.filter_jit(mr.design.problem_loss)
    times = _common.interleaved({"fwd": lambda: forward(problem, u),
                                 "grad": lambda: mr.design.loss_and_grad(problem, u)},
                                spec["repeat"])  # fmt: skip
    return {"dtype": dtype, "devices": devices, "sharded": problem.sharded,
            "roads": int(problem.roads.t.shape[0]),
            "duration": float(problem.roads.t[0, -1] - problem.roads.t[0, 0]),
            "forward_s": times["fwd"][1], "grad_s": times["grad"][1]}  # fmt: skip


def main(argv=None):
    args = _common.parser(__doc__).parse_args(argv)
    dtype = _common.enable_x64(args.x64)
    repeat = 2 if args.quick else 3
    g = grid(args.quick)
    t0 = time.perf_counter()
    problem = mr.design.default_problem(grid=g, sharded=False)
    build_s = time.perf_counter() - t0
    u = jnp.asarray(problem.init_params)
    p = u.shape[0]
    h = 1e-4 if args.x64 else 1e-2
    functions = {"comfort metric": lambda pb, u: pb.comfort(u),
                 "design loss": mr.design.problem_loss}
    rows, targets, gradients = [], [], {}
    for name, f in functions.items():
        fwd, vg = _common.compiled(f)
        times = _common.interleaved({"fwd": lambda fwd=fwd: fwd(problem, u),
                                     "grad": lambda vg=vg: vg(problem, u)}, repeat)  # fmt: skip
        (first_f, t_f), (first_g, t_g) = times["fwd"], times["grad"]
        grad_ad = np.asarray(vg(problem, u)[1], np.float64)
        grad_fd, t_fd = finite_difference(lambda uu, fwd=fwd: fwd(problem, uu), u, h)
        grad_cd, _ = finite_difference(lambda uu, fwd=fwd: fwd(problem, uu), u, h, True)
        scale = float(np.max(np.abs(grad_ad)))
        diff = float(np.max(np.abs(grad_ad - grad_fd))) / scale
        diff_c = float(np.max(np.abs(grad_ad - grad_cd))) / scale
        rows.append([name, t_f, t_g, t_g / t_f, t_fd, t_fd / t_g, diff, diff_c, first_f - t_f,
                     first_g - t_g])  # fmt: skip
        gradients[name] = {"ad": grad_ad.tolist(), "forward_fd": grad_fd.tolist(),
                           "central_fd": grad_cd.tolist()}  # fmt: skip
    table = {"title": f"gradient cost, design problem ({g.size} roads × {g.duration:g} s, "
                      f"P = {p} parameters, {dtype})",
             "columns": ["function", "forward s", "value_and_grad s", "grad / forward",
                         f"FD ({p + 1} runs) s", "FD / AD", "max |AD − FD| / max |AD|",
                         "same, central FD",
                         "forward compile s", "grad compile s"],
             "rows": rows,
             "notes": [f"forward differences, step {h:g} in the unconstrained parameters; "
                       f"problem built in {build_s:.1f} s (reference comfort included)"],
             }  # fmt: skip
    tables, failures = [table], []
    job = _common.run_child(__file__, _CHILD, {"x64": args.x64, "quick": args.quick,
                                               "repeat": repeat})  # fmt: skip
    print(f"main job: {job}", flush=True)
    if "error" in job:
        failures.append(f"main job: {job['error']}")
    else:
        ratio = job["grad_s"] / job["forward_s"]
        tables.append({
            "title": f"the main job's design loss as jaxmr design runs it ({job['roads']} "
                     f"roads × {job['duration']:g} s, {dtype})",
            "columns": ["devices", "road batch sharded", "forward s",
                        "loss_and_grad s", "grad / forward"],
            "rows": [[job["devices"], job["sharded"], job["forward_s"], job["grad_s"], ratio]],
            "notes": ["a process of its own with one CPU device per core (module docstring); "
                      "forward: eqx.filter_jit(problem_loss), gradient: "
                      "jaxmr.design.loss_and_grad, calls interleaved"],
        })  # fmt: skip
        if not args.x64:
            targets.append(_common.target(
                "value_and_grad of the design loss ≤ 3× the loss (the main job's, as "
                "jaxmr design runs it)", ratio, 3.0, higher_is_better=False, unit="×"))
    _common.write_report(f"gradients-{dtype}", args, f"Gradient cost ({dtype})", tables,
                         targets, dtype=dtype, roads=g.size, parameters=p,
                         gradients=gradients, failures=failures)  # fmt: skip


if __name__ == "__main__":
    if os.environ.get(_CHILD):
        _common.child_main(_CHILD, main_job)
    else:
        main()
