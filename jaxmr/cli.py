"""The `jaxmr` command: `jaxmr design` (the main job), `jaxmr study` (a Monte Carlo road
study of passive vs NDS-MRD + skyhook, `jaxmr.montecarlo`) and `jaxmr identify` (fit a
model to measured force histories, `jaxmr.identify`).

    jaxmr design [--steps N] [--out DIR] [--seed S] [--roads N] [--config FILE]
                 [--resume] [--quick] [--no-progress]

runs the main job: the default NDS-MRD design problem (`jaxmr.design.default_problem`: 108
roads of 10 s) optimised with Adam until the loss changes by less than `tolerance`
(relative) over 10 steps or `steps` are spent; then the conventional MR baseline
(`jaxmr.design.conventional_problem`: its skyhook gain and current limit) optimised the same
way on the same roads; then a report on at least 200 held-out roads
(`jaxmr.design.report`), with 95 % confidence intervals. It writes
into `--out` (default `results/`): `design.json` (the optimised design; lengths in m,
the cone angle in degrees, its radian value beside it), `history.csv`, `report.json` and
`report.txt` (the comparison table, the design and the sensitivities), figures (PNG) and
`checkpoint.npz`, `checkpoint_conventional.npz` (resume an interrupted run with `--resume`).
The road batch is sharded over one CPU device per core (at most 8; set
`JAXMR_CPU_DEVICES` to choose), so every core works on its share of the roads.

A `--config` TOML file may set: `steps`, `roads` (realisations per class and speed),
`heldout_roads` (at least this many held-out roads), `tolerance`, `seed`, `duration` [s],
`dt` [s], `learning_rate`, `classes` (list of "A"…"H"),
`speeds` (list, m/s), `penalty`, and a `[limits]` table with the fields of
`jaxmr.design.Limits`. An unknown key or an out-of-range value is an error (exit code 2)
that names the key; nothing is written. Command-line flags override the file. Settings
not given take the defaults of `jaxmr.road_grid.RoadGrid` (the roads),
`jaxmr.design.default_problem` (the penalty) and of this job (at most 60 steps, tolerance
1e-4, learning rate 0.1 decaying by 3 % a step).

Errors are one line on stderr: a bad setting, an `--out` that is a file or not writable
(checked before any work), or a checkpoint that is unreadable or from other settings
exit with code 2. Ctrl-C exits with code 130 after printing the command that resumes the
run from its last checkpoint. `jaxmr study` runs its roads in chunks
(`jaxmr.montecarlo.study`), writes `study_checkpoint.npz` into `--out` after every chunk
and continues from it with `--resume`, Ctrl-C likewise.

JAX's persistent compilation cache is on (default `~/.cache/jaxmr/xla`; set
`JAXMR_COMPILATION_CACHE` to another folder, or to `off`). The compiled design loss and
gradient have no host callbacks, so the cache holds them and a second run or a resume
only traces them. Without
matplotlib the figures are skipped (one line says how to install it); the tables and files
are still written.
"""

import argparse
import dataclasses
import os
import pathlib
import shlex
import sys
import tempfile
import time

from . import design, montecarlo
from .config import (
    JOB,
    QUICK,
    SCALARS,
    ConfigError,
    class_list,
    comma_list,
    load_config,
    speed_list,
)
from .road_grid import RoadGrid


def _version():
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("jaxmr")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _parser():
    grid, study = RoadGrid(), montecarlo.default_grid()
    p = argparse.ArgumentParser(
        prog="jaxmr",
        description="jaxmr: differentiable physics for designing MR dampers.",
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser(
        "design",
        help="optimise the default NDS-MRD + skyhook design and report on held-out roads",
        description=__doc__.split("\n\n")[2],
        epilog=__doc__.split("\n\n")[3],
    )
    d.add_argument("--steps", type=int, help=f"optimiser steps (default {JOB['steps']})")
    d.add_argument("--out", default="results", help="output folder (default results/)")
    d.add_argument("--seed", type=int,
                   help=f"random seed of the training roads (default {grid.seed})")  # fmt: skip
    d.add_argument("--roads", type=int, help="realisations per road class and speed "
                   f"(default {grid.realisations})")  # fmt: skip
    d.add_argument("--config", help="TOML file of settings (below)")
    d.add_argument("--resume", action="store_true", help="continue from out/checkpoint.npz")
    d.add_argument("--quick", action="store_true",
                   help="a fast smoke run: 3 steps, short roads, 2 classes")  # fmt: skip
    d.add_argument("--no-progress", action="store_true", help="no progress bar")
    classes, speeds = ", ".join(study.classes), ", ".join(f"{v:g}" for v in study.speeds)
    s = sub.add_parser(
        "study",
        help="Monte Carlo study: passive damper vs NDS-MRD + skyhook on random ISO 8608 roads",
        description="Run a passive linear damper and the NDS-MRD with skyhook control over "
        f"ISO 8608 classes {classes} at {speeds} m/s (or --classes, --speeds), several "
        "random realisations per cell, and with --design a design written by jaxmr design; "
        "print the per-cell statistics and write study.csv, study.json, study.png.",
    )
    s.add_argument("--realisations", type=int, default=study.realisations,
                   help=f"roads per class and speed (default {study.realisations})")  # fmt: skip
    s.add_argument("--duration", type=float, default=study.duration,
                   help=f"road length [s] (default {study.duration:g})")  # fmt: skip
    s.add_argument("--seed", type=int, default=study.seed,
                   help=f"random seed of the roads (default {study.seed})")  # fmt: skip
    s.add_argument("--classes", help=f"ISO 8608 classes, comma-separated (default {classes})")
    s.add_argument("--speeds", help=f"speeds [m/s], comma-separated (default {speeds})")
    s.add_argument("--design", metavar="PATH",
                   help="also study the design in a design.json from jaxmr design")
    s.add_argument("--out", default="results", help="output folder (default results/)")
    s.add_argument("--resume", action="store_true",
                   help="continue from out/study_checkpoint.npz")  # fmt: skip
    s.add_argument("--substeps", default=None, metavar="{stable,accurate,N}",
                   help="RK4 sub-steps per road sample: stable (the linear stability "
                        "bound), accurate (the fewest within 0.2 %% of it on probe roads) "
                        "or a count (default: accurate from 1,000 roads per configuration)")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.commands = {"design": d, "study": s, "identify": _identify_parser(sub)}
    return p


def _writable_folder(path):
    """`path` as a folder that exists and can be written (created if missing), checked
    before any work; `ConfigError` (exit code 2) otherwise."""
    out = pathlib.Path(path)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out} is an existing file, not a folder; choose a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out, prefix=".jaxmr-write-test-")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ConfigError(f"--out {out} is not a writable folder ({e.strerror or e})") from None
    return out


_IDENTIFYQUICK = {"steps": 20, "polish": 5, "starts": 2}
"""`jaxmr identify --quick`: a fast smoke run."""


def _identify_parser(sub):
    from .identify.catalogue import MODELS

    i = sub.add_parser(
        "identify",
        help="fit a hysteresis model or damper to measured force–displacement data",
        description="Fit the fields of a model to force histories read from CSV files "
        "(columns time [s], displacement [m], force [N], current [A, or V for spencer], "
        "optionally velocity [m/s]); several files are fitted jointly. Writes "
        "identify.json (parameters, standard errors, correlations, errors) and "
        "identify.png (measured vs fitted loops; needs matplotlib).",
    )
    i.add_argument("data", nargs="+", help="CSV file(s), one force history each")
    i.add_argument("--model", default="spencer", choices=sorted(MODELS),
                   help="the model to fit (default spencer)")  # fmt: skip
    i.add_argument("--params", help="comma-separated fields to fit (default: per model)")
    i.add_argument("--out", default="results", help="output folder (default results/)")
    i.add_argument("--steps", type=int, default=200, help="Adam steps (default 200)")
    i.add_argument("--polish", type=int, default=30, help="L-BFGS steps (default 30)")
    i.add_argument("--starts", type=int, default=4, help="vmapped starts (default 4)")
    i.add_argument("--max-step", type=float, default=1e-4,
                   help="largest RK4 sub-step [s] (default 1e-4)")  # fmt: skip
    i.add_argument("--seed", type=int, default=0, help="seed of the random starts")
    i.add_argument("--quick", action="store_true",
                   help="a fast smoke run: 20 Adam + 5 L-BFGS steps, 2 starts")  # fmt: skip
    i.add_argument("--no-progress", action="store_true", help="no progress bar")
    return i


def run_identify(args):
    import jax
    import numpy as np

    from . import identify
    from .identify import catalogue, report
    from .rig import default_engine

    try:
        histories = [identify.read_csv(p) for p in args.data]
        model, params = catalogue.model_and_params(
            args.model, args.params.split(",") if args.params else None
        )
        identify.ParameterSpace.build(model, params)  # unknown fields, missing bounds
        out = _writable_folder(args.out)
    except (OSError, ValueError) as e:
        print(f"jaxmr: error: {e}", file=sys.stderr)
        return 2
    if args.quick:
        for key, value in _IDENTIFYQUICK.items():
            setattr(args, key, value)
    engine = max((default_engine(h.t, args.max_step) for h in histories),
                 key=lambda e: e.substeps)  # fmt: skip
    t0 = time.perf_counter()
    print(f"jaxmr identify: {args.model}, {len(params)} field(s) from {len(histories)} "
          f"histor{'y' if len(histories) == 1 else 'ies'}, {engine.substeps} RK4 sub-steps "
          "per sample", flush=True)  # fmt: skip
    result = identify.fit(model, histories, params, steps=args.steps, polish=args.polish,
                          multistart=args.starts, key=jax.random.key(args.seed),
                          engine=engine, progress=not args.no_progress)  # fmt: skip
    report.write_json(out / "identify.json", result, histories, model_name=args.model)
    se = result.uncertainty.standard_errors
    for name, value in result.params.items():
        print(f"  {name:>10} = {np.array2string(value, precision=5)} ± "
              f"{np.array2string(se[name], precision=2)}")  # fmt: skip
    print(f"  NRMSE {result.nrmse:.4g}, MSE {result.loss:.4g} N², "
          f"{result.converged}/{args.starts} starts within 1 % of the best")  # fmt: skip
    written = "identify.json"
    if report.plot_loops(out / "identify.png", result, histories, [engine] * len(histories)):
        written += ", identify.png"
    else:
        print("  matplotlib is not installed: no figure (pip install jaxmr[plot])")
    print(f"wrote {out}/{written} in {time.perf_counter() - t0:.0f} s", flush=True)
    return 0


def run_study(args):
    if not 1 <= args.realisations <= 1_000_000:
        raise ConfigError(f"--realisations must be in [1, 1000000]; got {args.realisations}")
    if not 0.5 <= args.duration <= 600.0:
        raise ConfigError(f"--duration must be in [0.5, 600] s; got {args.duration:g}")
    options = {}
    if args.classes is not None:
        letters = comma_list(args.classes.upper(), "--classes", str)
        options["classes"] = class_list(letters, "--classes")
    if args.speeds is not None:
        options["speeds"] = speed_list(comma_list(args.speeds, "--speeds", float), "--speeds")
    substeps = args.substeps
    if substeps is not None and substeps not in ("stable", "accurate"):
        if not substeps.isdigit() or int(substeps) < 1:
            raise ConfigError(f"--substeps must be stable, accurate or a positive integer; "
                              f"got {substeps!r}")  # fmt: skip
        substeps = int(substeps)
    values = None if args.design is None else design.study.read_design(args.design)
    out = _writable_folder(args.out)
    t0 = time.perf_counter()
    grid = montecarlo.default_grid().updated(realisations=args.realisations,
                                             duration=args.duration, seed=args.seed,
                                             **options)  # fmt: skip
    print(f"jaxmr study: {grid.size} roads (classes {', '.join(grid.classes)} at "
          f"{', '.join(f'{v:g}' for v in grid.speeds)} m/s); tabulating the NDS-MRD"
          f"{' and the design' if values is not None else ''} ...", flush=True)  # fmt: skip
    name = f"design ({pathlib.Path(args.design).name}) + skyhook" if values is not None else ""
    configurations = design.study.study_configurations(values, name)
    result = design.study.run_study(configurations, grid, progress=not args.no_progress,
                                    checkpoint=out / "study_checkpoint.npz",
                                    resume=args.resume, substeps=substeps)  # fmt: skip
    result.to_csv(out / "study.csv")
    result.to_json(out / "study.json")
    note = design.report.optional_figures(design.report.plot_study, result, out / "study.png")
    print(result.table())
    errors = result.step_errors or {}
    print("RK4 sub-steps per road sample: " + ", ".join(
        f"{n} {k}" + (f" (probe error {100 * errors[n]:.2g} %)" if errors.get(n) else "")
        for n, k in result.substeps.items()))  # fmt: skip
    written = "study.csv, study.json" + ("" if note else ", study.png")
    print(f"\nwrote {out}/{written} in {time.perf_counter() - t0:.0f} s", flush=True)
    if note:
        print(note, flush=True)
    return 0


def _settings(args):
    cfg = load_config(args.config) if args.config else {}
    if args.quick:
        cfg = {**QUICK, **cfg}
    for key in ("steps", "seed", "roads"):
        value = getattr(args, key)
        if value is not None:
            kind, low, high = SCALARS[key]
            if not low <= value <= high:
                raise ConfigError(f"--{key} must be in [{low}, {high}]; got {value}")
            cfg[key] = value
    return {**JOB, **cfg}


def run_design(args):
    cfg = _settings(args)
    out = _writable_folder(args.out)
    t0 = time.perf_counter()
    grid = RoadGrid().updated(
        classes=cfg.get("classes"), speeds=cfg.get("speeds"), realisations=cfg.get("roads"),
        duration=cfg.get("duration"), dt=cfg.get("dt"), seed=cfg.get("seed"),
    )  # fmt: skip
    options = {"penalty": cfg["penalty"]} if "penalty" in cfg else {}
    heldout = grid.heldout(cfg["heldout_roads"])
    print("jaxmr design: building the problem (roads, reference design; this compiles the "
          "loss and its gradient) ...", flush=True)  # fmt: skip
    problem = design.default_problem(grid, heldout=heldout, **options,
                                     limits=design.Limits(**cfg.get("limits", {})))  # fmt: skip
    print(f"  {grid.size} training roads, {heldout.size} held-out roads (classes "
          f"{', '.join(heldout.classes)} at {', '.join(f'{v:g}' for v in heldout.speeds)} m/s), "
          f"{problem.engine.substeps} RK4 steps per {1e3 * grid.dt:g} ms sample in training, "
          f"{problem.reference_engine.substeps} in the held-out comparison",
          flush=True)  # fmt: skip
    if problem.sharded:
        import jax

        print(f"  road batch sharded over {jax.device_count()} devices", flush=True)

    def run(p, name, label):
        return design.optimize(
            p, design.default_optimizer(cfg["learning_rate"]), steps=cfg["steps"],
            checkpoint=out / name, resume=args.resume, progress=not args.no_progress,
            settings={"learning_rate": cfg["learning_rate"], "label": label},
            tolerance=cfg["tolerance"],
        )  # fmt: skip

    result = run(problem, "checkpoint.npz", "NDS-MRD")
    print("jaxmr design: optimising the conventional MR baseline's skyhook gain and current "
          "limit on the same roads ...", flush=True)  # fmt: skip
    baseline = run(design.conventional_problem(problem), "checkpoint_conventional.npz",
                   "conventional")  # fmt: skip
    problem = dataclasses.replace(problem, conventional_design=(
        baseline.design["skyhook_gain"], baseline.design["max_current"]))  # fmt: skip
    print("jaxmr design: evaluating on held-out roads ...", flush=True)
    print(design.report.write_report(problem, result, out, baseline=baseline))
    print(f"\nwrote {out}/ in {time.perf_counter() - t0:.0f} s", flush=True)
    return 0


def _resume_command(argv):
    """The command line that resumes `jaxmr design` or `jaxmr study` run with `argv`."""
    args = list(argv)
    if "--resume" not in args:
        args.append("--resume")
    return shlex.join(["jaxmr", *args])


def _enable_compilation_cache():
    """Turn on JAX's persistent compilation cache for command-line runs (module docstring);
    a folder that cannot be created leaves it off, with one line saying so."""
    setting = os.environ.get("JAXMR_COMPILATION_CACHE", "")
    if setting.lower() == "off":
        return None
    path = pathlib.Path(setting or pathlib.Path.home() / ".cache" / "jaxmr" / "xla")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        print(f"jaxmr: compilation cache off ({path}: {e.strerror or e})", file=sys.stderr)
        return None
    import jax

    jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    return path


def cpu_devices():
    """The CPU device count of `jaxmr design` and `jaxmr study`: one per core, at most 8, or
    `JAXMR_CPU_DEVICES`."""
    setting = os.environ.get("JAXMR_CPU_DEVICES", "")
    try:
        return int(setting) if setting else min(8, os.cpu_count() or 1)
    except ValueError:
        raise ConfigError(
            f"JAXMR_CPU_DEVICES must be a positive integer; got {setting!r}"
        ) from None


def _use_every_core():
    """One JAX CPU device per core (at most 8, or `JAXMR_CPU_DEVICES`), so that a sharded
    road batch keeps every core busy: XLA runs a single device's scan on one thread. Set
    before JAX starts its backends; a user's own `XLA_FLAGS` device count is left alone."""
    if "xla_force_host_platform_device_count" in os.environ.get("XLA_FLAGS", ""):
        return
    count = cpu_devices()
    import jax

    try:
        jax.config.update("jax_num_cpu_devices", max(1, count))
    except RuntimeError:  # JAX already started (main() called inside a running program)
        pass


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # the command's own usage, not the top-level one (exits 2)
        parser.commands[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    _enable_compilation_cache()
    try:
        if args.command in ("design", "study"):
            _use_every_core()
        if args.command == "design":
            return run_design(args)
        if args.command == "study":
            return run_study(args)
        if args.command == "identify":
            return run_identify(args)
    except (ConfigError, design.CheckpointError, design.study.DesignFileError) as e:
        print(f"jaxmr: error: {e}", file=sys.stderr)
        return 2
    except (design.OptimizationInterrupted, montecarlo.StudyInterrupted) as e:
        done = (f"{e.step} steps" if isinstance(e, design.OptimizationInterrupted)
                else f"{e.roads} road simulations")  # fmt: skip
        if e.checkpoint is None:
            print(f"jaxmr: interrupted after {done}, before the first checkpoint; "
                  f"nothing to resume", file=sys.stderr)  # fmt: skip
        else:
            print(f"jaxmr: interrupted after {done} (checkpoint {e.checkpoint}); "
                  f"resume with: {_resume_command(argv)}", file=sys.stderr)  # fmt: skip
        return 130
    except KeyboardInterrupt:
        print(f"jaxmr: interrupted; {args.command} stopped", file=sys.stderr)
        return 130
    return 1


if __name__ == "__main__":
    sys.exit(main())
