"""What every benchmark shares: timing, versions, the machine, the table + JSON report.

A benchmark's JSON (`DIR/<name>.json`) holds `name`, `title`, `quick`, `dtype` (where one
applies), `machine`, `versions`, `code` (the commit measured and the time), `tables` (each
`{"title", "columns", "rows", "notes"}`, rows as lists of cells) and `targets` (each
`{"target", "value", "limit", "met", "gap"}`),
so that `run_all.py` renders every benchmark to BENCHMARKS.md the same way.
"""

import argparse
import json
import math
import os
import pathlib
import platform
import resource
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # the worktree's jaxmr, not an installed copy
    sys.path.insert(0, str(ROOT))


def parser(doc, quick_help="short roads, small batches (a smoke run)"):
    """The arguments every benchmark takes: `--quick`, `--x64`, `--out DIR`."""
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    p.add_argument("--quick", action="store_true", help=quick_help)
    p.add_argument("--x64", action="store_true", help="float64 instead of float32")
    p.add_argument("--out", default="results", help="output folder (default results/)")
    return p


def timed(f, repeat, budget_s=60.0):
    """(first call [s], best further call [s]) of `f`, blocking on its result: the first
    call includes the compile. Repeats `repeat` times, fewer (at least once) when the
    repeats would take more than `budget_s`."""
    import jax

    t0 = time.perf_counter()
    jax.block_until_ready(f())
    first = time.perf_counter() - t0
    best, spent = math.inf, 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        jax.block_until_ready(f())
        took = time.perf_counter() - t0
        best, spent = min(best, took), spent + took
        if spent + took > budget_s:
            break
    return first, best


def interleaved(functions, repeat, budget_s=60.0):
    """`timed` for several functions whose speeds are compared: after one first call each,
    the repeats alternate between them (a load that changes during the run then affects
    all alike). Returns name → (first call [s], best call [s])."""
    import jax

    first, best = {}, dict.fromkeys(functions, math.inf)
    for name, f in functions.items():
        t0 = time.perf_counter()
        jax.block_until_ready(f())
        first[name] = time.perf_counter() - t0
    spent = 0.0
    for _ in range(repeat):
        for name, f in functions.items():
            t0 = time.perf_counter()
            jax.block_until_ready(f())
            took = time.perf_counter() - t0
            best[name], spent = min(best[name], took), spent + took
        if spent > budget_s:
            break
    return {name: (first[name], best[name]) for name in functions}


def versions():
    """Versions of Python and the numerical packages (None where not installed)."""
    out = {"python": platform.python_version()}
    for name in ("jax", "jaxlib", "equinox", "diffrax", "optax", "numpy", "scipy",
                 "pymoo", "cmaes"):  # fmt: skip
        try:
            module = __import__(name)
            out[name] = getattr(module, "__version__", "?")
        except ImportError:
            out[name] = None
    return out


def code():
    """What was measured: `{"commit": short hash of the checkout's HEAD, with "+changes"
    when tracked files differ from it (None outside a git checkout), "date": UTC}`."""
    import datetime
    import subprocess

    git = lambda *a: subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True,
                                    check=True).stdout.strip()  # fmt: skip
    try:
        commit = git("rev-parse", "--short", "HEAD")
        commit += "+changes" if git("status", "--porcelain", "--untracked-files=no") else ""
    except (OSError, subprocess.CalledProcessError):
        commit = None
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return {"commit": commit, "date": date}


def machine():
    """CPU model (/proc/cpuinfo), logical cores, memory [GiB], OS, the load average."""
    model = platform.processor() or platform.machine()
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = None
    try:
        for line in pathlib.Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                memory = round(int(line.split()[1]) / 2**20, 1)
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {"cpu": model, "cores": os.cpu_count(), "memory_gib": memory,
            "system": f"{platform.system()} {platform.release()}",
            "load_average": None if load is None else [round(x, 2) for x in load]}  # fmt: skip


def peak_rss_mib():
    """This process's peak resident memory [MiB] (VmHWM, else `getrusage`)."""
    try:
        for line in pathlib.Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def enable_x64(flag):
    """Set JAX's float64 mode (call before building any array); returns the dtype name."""
    import jax

    jax.config.update("jax_enable_x64", bool(flag))
    return "float64" if flag else "float32"


def main_job_devices():
    """Give JAX one CPU device per core, as `jaxmr design` does (`jaxmr.cli.cpu_devices`),
    so that the main job's problem shards its road batch as it does there. Call before JAX
    starts its backends (in a child process). **Returns:** the device count."""
    import jax

    from jaxmr.cli import cpu_devices

    count = cpu_devices()
    jax.config.update("jax_num_cpu_devices", count)
    return count


def target(name, value, limit, *, higher_is_better, unit=""):
    """One target of issue 10: met or not, and by how much it is missed (a factor)."""
    met = value >= limit if higher_is_better else value <= limit
    factor = (limit / value if higher_is_better else value / limit) if value else float("inf")
    gap = None if met else f"missed by {factor:.2g}× ({value:.3g} {unit} vs {limit:.3g} {unit})"
    return {"target": name, "value": value, "limit": limit, "unit": unit, "met": bool(met),
            "gap": gap}  # fmt: skip


def fmt(x):
    """A table cell as text: numbers to 3 significant digits, None as a dash."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if x != x:
            return "nan"
        if x == 0 or 1e-2 <= abs(x) < 1e5:
            return f"{x:.3g}" if abs(x) < 1000 else f"{x:.0f}"
        return f"{x:.2e}"
    return str(x)


def print_table(table):
    cells = [[fmt(c) for c in row] for row in table["rows"]]
    widths = [max([len(h)] + [len(r[k]) for r in cells]) for k, h in enumerate(table["columns"])]
    print(f"\n{table['title']}")
    print("  ".join(h.ljust(w) for h, w in zip(table["columns"], widths, strict=True)))
    print("  ".join("-" * w for w in widths))
    for r in cells:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
    for note in table.get("notes", ()):
        print(f"  note: {note}")


def write_report(name, args, title, tables, targets=(), **extra):
    """Print the tables and targets and write `args.out/<name>.json` (module docstring)."""
    for table in tables:
        print_table(table)
    for t in targets:
        print(f"target {t['target']}: {'met' if t['met'] else t['gap']}")
    report = {"name": name, "title": title, "quick": bool(getattr(args, "quick", False)),
              "machine": machine(), "versions": versions(), "code": code(),
              "tables": list(tables),
              "targets": list(targets), "argv": sys.argv[1:], **extra}  # fmt: skip
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.json"
    path.write_text(json.dumps(report, indent=2, default=float) + "\n")
    print(f"wrote {path}")
    return report


def run_child(script, variable, spec, argv=(), env=None, echo=False):
    """Run `script` in a fresh Python process with `spec` (JSON) in the environment
    variable `variable`; returns the dict it printed on a line `RESULT {...}`, or
    `{"error": [last line of its output]}`."""
    import subprocess

    env = dict(os.environ if env is None else env, **{variable: json.dumps(spec)})
    proc = subprocess.run([sys.executable, str(script), *argv], env=env, capture_output=True,
                          text=True)  # fmt: skip
    if echo:
        print(proc.stdout, end="", flush=True)
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[len("RESULT "):])
    return {"error": (proc.stderr or proc.stdout).strip().splitlines()[-1:]}


def child_main(variable, child):
    """In a process started by `run_child`: run `child(spec)` and print its result."""
    print("RESULT " + json.dumps(child(json.loads(os.environ[variable]))), flush=True)


QUICK_GRID = {"classes": ("C",), "speeds": (20.0,), "realisations": 2, "duration": 1.0}
"""The road grid (`jaxmr.RoadGrid` fields) of every `--quick` design-problem benchmark: one
grid for all, so that a quick run's shared compilation cache (`run_all.py --quick`) serves
them all."""


def compiled(f):
    """(forward, value_and_grad with respect to u) of `f(problem, u)`, each under
    `eqx.filter_jit` with the problem as an argument (as the optimiser's step compiles)."""
    import equinox as eqx
    import jax

    forward = eqx.filter_jit(f)
    value_and_grad = eqx.filter_jit(
        lambda problem, u: jax.value_and_grad(lambda v: f(problem, v))(u)
    )
    return forward, value_and_grad
