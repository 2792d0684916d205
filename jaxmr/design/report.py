"""The report of a design run: comparison on held-out roads, tables, figures.

`compare` evaluates the configurations a problem compares (`comparisons`; for the main job
a passive damper, a conventional constant-gap MR damper with skyhook, the initial and the
optimised NDS-MRD with skyhook) on the problem's held-out roads (random phases the
optimiser never saw). `write_report` writes the design, the history, the comparison, the
sensitivities and the figures into a folder and returns the text report.

Values are SI inside; tables and `design.json` show angles in degrees (`display`), and
say so in their units.
"""

import csv
import itertools
import json
import math
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import parallel, rig
from ..montecarlo import sample_statistics, simulate_batch
from ..simulate import failure_counts, failure_lines, result_names
from ..vehicles import modal_frequencies
from .nds import CONVENTIONAL_FREE

METRICS = (
    # key, column heading, its unit line in the table
    ("comfort_wk_rms", "Wk RMS acc.", "mean, m/s²"),
    ("vdv", "VDV", "mean m/s^1.75"),
    ("tyre_load_ratio", "tyre load/W", "mean RMS, -"),
    ("travel_rms", "travel", "mean RMS, mm"),
    ("peak_force", "damper force", "max |F|, N"),
)
"""The report's metrics: key, heading and the statistic over roads with its unit (every
metric is the mean over the roads except the peak force, the maximum over them; the tyre
load is the dynamic tyre load over the static load W)."""

TABLE_WIDTH = 100
"""The widest line `format_table` writes [characters]."""


def display(value, unit):
    """(value, unit) as a person reads it: radians as degrees, anything else unchanged."""
    if unit == "rad":
        return math.degrees(float(value)), "deg"
    return float(value), unit


def compare(problem, params, road_batch=None):
    """Metrics of every configuration of `problem.comparisons(params)` on `road_batch`
    (default: the held-out roads), sharded over all devices when `problem.sharded`.

    **Returns:** (`table`: name → metric → mean over roads (peak force: the maximum), in the
    units of `METRICS`, `"comfort_per_road"`, the Wk RMS of every road [m/s²], `"roads"`,
    `"failed"` (roads whose `RESULTS` code is not successful; the means include them),
    `"failures"` (code → count); `series`: name → the saved `SimulationResult` batch)."""
    road_batch = problem.heldout_roads if road_batch is None else road_batch
    run = eqx.filter_jit(simulate_batch)
    mesh = parallel.batch_mesh() if problem.sharded else None
    table, series = {}, {}
    for name, (system, engine) in problem.comparisons(params).items():
        out = run(road_batch, system.vehicle, system.damper, system.controller, engine,
                  save=True, mesh=mesh)  # fmt: skip
        series[name] = out
        table[name] = {
            "comfort_wk_rms": float(jnp.mean(out.weighted_rms_acceleration)),
            "vdv": float(jnp.mean(out.vdv)),
            "tyre_load_ratio": float(jnp.mean(out.tyre_load_ratio)),
            "travel_rms": 1e3 * float(jnp.mean(out.travel_rms)),
            "peak_force": float(jnp.max(jnp.abs(out.damper_force))),
            "comfort_per_road": [float(c) for c in out.weighted_rms_acceleration],
        }
        fails = failure_counts(result_names(out.result))
        table[name].update(roads=len(out.vdv), failed=sum(fails.values()), failures=fails)
    return table, series


CONFIDENCE = 0.95
"""The level of the report's confidence intervals (Student t over the held-out roads)."""


def comfort_intervals(table, reference="conventional MR + skyhook"):
    """The held-out comfort of each configuration with its `CONFIDENCE` interval, and its
    paired difference from `reference` on the same roads (common random numbers: the
    interval of the mean of the per-road differences), as JSON-ready dicts."""
    base = np.asarray(table[reference]["comfort_per_road"])
    out = {}
    for name, row in table.items():
        x = np.asarray(row["comfort_per_road"])
        own, diff = (sample_statistics(v, CONFIDENCE) for v in (x, x - base))
        out[name] = {
            "n": int(x.size), "mean": float(own["mean"]), "half_width": float(own["half_width"]),
            "difference": float(diff["mean"]), "difference_half_width": float(diff["half_width"]),
            "relative_difference": float(diff["mean"] / np.mean(base)),
        }  # fmt: skip
    return out


def format_intervals(intervals, reference="conventional MR + skyhook"):
    """`comfort_intervals` as text: mean ± half-width, and the paired difference from
    `reference` with its interval, and whether the interval excludes zero."""
    n = next(iter(intervals.values()))["n"]
    pct = f"{100 * CONFIDENCE:g} %"
    lines = [f"Wk RMS [m/s²] over {n} held-out roads: mean ± {pct} CI (Student t, "
             f"{n - 1} dof); difference from {reference} on the same roads (paired)"]  # fmt: skip
    for name, r in intervals.items():
        line = f"  {name[:30]:<31}{r['mean']:8.4f} ± {r['half_width']:.4f}"
        if name != reference:
            lo = r["difference"] - r["difference_half_width"]
            hi = r["difference"] + r["difference_half_width"]
            verdict = "better" if hi < 0 else "worse" if lo > 0 else "not distinguishable"
            line += (f"   Δ {r['difference']:+.4f} ± {r['difference_half_width']:.4f} "
                     f"({100 * r['relative_difference']:+.2f} %): {verdict}")  # fmt: skip
        lines.append(line)
    return "\n".join(lines)


def format_table(table):
    """The comparison as a fixed-width text table; for `compare`'s rows, then the failed
    roads of each configuration (`jaxmr.simulate.failure_lines` where any failed)."""
    names = list(table)
    column = max(len(text) for m in METRICS for text in m[1:]) + 1
    width = min(max(len(n) for n in [*names, "configuration"]) + 2,
                TABLE_WIDTH - column * len(METRICS))  # fmt: skip
    head = f"{'configuration':<{width}}" + "".join(f"{m[1]:>{column}}" for m in METRICS)
    units = " " * width + "".join(f"{m[2]:>{column}}" for m in METRICS)
    lines = [head, units, "-" * len(head)]
    for n in names:
        cells = "".join(f"{table[n][m[0]]:>{column}.4g}" for m in METRICS)
        lines.append(f"{n[:width - 1]:<{width}}" + cells)
    if all("roads" in row for row in table.values()):
        lines.append("failed roads (runs that did not succeed; the means above include them):")
        lines += [f"  {n}: {r['failed']} of {r['roads']}" for n, r in table.items()]
        for n, r in table.items():
            lines += failure_lines(r["failures"], r["roads"], f"held-out roads of {n}")
    return "\n".join(lines)


def format_design(problem, params):
    """The initial and the design `params` side by side, with bounds (display units)."""
    pars = problem.parameters
    initial, final = (problem.to_physical(u) for u in (problem.init_params, params))
    lines = [f"{'parameter':<16}{'initial':>12}{'optimised':>12}{'low':>12}{'high':>12}  unit",
             "-" * 72]  # fmt: skip
    for k, name in enumerate(pars.names):
        row = (getattr(initial, name), getattr(final, name), pars.low[k], pars.high[k])
        shown = [display(v, pars.units[k]) for v in row]
        cells = "".join(f"{value:>12.5g}" for value, _ in shown)
        lines.append(f"{name:<16}{cells}  {shown[0][1]}")
    return "\n".join(lines)


def format_sensitivities(sensitivities):
    """The normalised sensitivities (dJ/dp)·p/J as a text table, one column per quantity."""
    keys, names = list(sensitivities), list(next(iter(sensitivities.values())))
    lines = [f"{'parameter':<16}" + "".join(f"{k:>14}" for k in keys)]
    lines += [f"{n:<16}" + "".join(f"{sensitivities[k][n]:>14.4f}" for k in keys) for n in names]
    return "\n".join(lines)


def design_summary(problem, params):
    """The design (display units; angles also in radians) with derived quantities and the
    bounds (JSON-ready dict)."""
    pars = problem.parameters
    p = problem.to_physical(params)
    entries = {}
    for k, name in enumerate(pars.names):
        unit = pars.units[k]
        value, shown = display(getattr(p, name), unit)
        entry = {"value": value, "unit": shown,
                 "bounds": [display(pars.low[k], unit)[0], display(pars.high[k], unit)[0]]}
        if shown != unit:
            entry.update(si_value=float(getattr(p, name)), si_unit=unit)
        entries[name] = entry  # fmt: skip
    return {"parameters": entries, "derived": problem.describe(p, problem.build(p))}


PSD_BAND = (0.5, 30.0)
"""Frequencies [Hz] the acceleration PSD figure shows: from below the body mode (≈ 1.2 Hz)
to beyond the wheel hop (≈ 12 Hz), where the Wk-weighted comfort lives."""

PSD_RESOLUTION = 0.125
"""The finest Welch frequency resolution [Hz] the PSD asks for (8 s segments; a record
shorter than that is one segment, e.g. 1/3 Hz for a 3 s road)."""

PSD_DECADES = 4.0
"""Decades of PSD below the largest value in `PSD_BAND` that the figure's axis shows."""


def _welch(x, dt, segment=1024):
    """Averaged periodogram (Hann, 50 % overlap) of each row of `x` [unit²/Hz]."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    seg = min(segment, x.shape[-1])
    step = seg // 2
    win = np.hanning(seg)
    scale = 1.0 / (np.sum(win**2) / dt)
    starts = range(0, x.shape[-1] - seg + 1, step)
    spec = [np.abs(np.fft.rfft(win * (r[s : s + seg] - np.mean(r[s : s + seg])))) ** 2
            for r in x for s in starts]  # fmt: skip
    psd = 2.0 * scale * np.mean(spec, axis=0)
    return np.fft.rfftfreq(seg, dt), psd


def acceleration_psd(acceleration, dt, resolution=PSD_RESOLUTION):
    """Welch PSD [(m/s²)²/Hz] of sprung accelerations (rows of `acceleration`, sampled
    every `dt` [s]), averaged over the rows, with segments of `1/resolution` seconds (the
    whole record when shorter), from `PSD_BAND[0]` to `PSD_BAND[1]`.

    **Returns:** `(f, psd, df)`: frequencies [Hz], the PSD, the resolution achieved [Hz]."""
    n = np.shape(acceleration)[-1]
    seg = min(n, int(round(1.0 / (resolution * dt))))
    f, p = _welch(acceleration, dt, segment=seg)
    keep = (f >= PSD_BAND[0]) & (f <= PSD_BAND[1])
    return f[keep], p[keep], 1.0 / (seg * dt)


def plot_psd(ax, curves, modes=()):
    """Draw PSD `curves` (name → `(f, psd)`) on `ax` (log-log), with dotted lines at the
    vehicle's `modes` [Hz]; the x axis spans `PSD_BAND`, the y axis `PSD_DECADES` decades
    below the largest value drawn (the data that matter, not round-off)."""
    top = max(float(np.max(p)) for _, p in curves.values())
    for name, (f, p) in curves.items():
        ax.loglog(f, p, label=name)
    for k, f0 in enumerate(modes):
        label = ("body mode", "wheel hop")[k] if len(modes) == 2 else None
        ax.axvline(f0, color="0.5", ls=":", lw=1.0)
        if label:
            ax.text(f0, top, f" {label} {f0:.2g} Hz", fontsize=7, va="top", color="0.3")
    ax.set_xlim(*PSD_BAND)
    ax.set_ylim(top * 10.0**-PSD_DECADES, top * 2.0)


def study_error_bars(result, name, metric):
    """`(mean, lower, upper)` arrays (n_classes, n_speeds) of `metric` of configuration
    `name` in a `StudyResult`: the mean over the realisations and the ends of the
    two-sided Student t confidence interval of the mean (`result.confidence`, n − 1
    degrees of freedom), the lower end clipped at 0 (every metric is non-negative); NaN
    ends for a single realisation."""
    mean = result.stat(name, metric)
    half = result.stat(name, metric, "half_width")
    return mean, np.maximum(mean - half, 0.0), mean + half


def study_caption(result):
    """What the study figure's points and bars are, and over how many roads."""
    n = result.realisations
    if n < 2:
        return "points: one road each (no spread from a single road: no error bars)"
    dof = f"{n - 1} degree{'s' if n > 2 else ''} of freedom"
    return (f"points: mean over n = {n} roads; bars: {100 * result.confidence:g} % confidence "
            f"interval of the mean (Student t, {dof}), clipped at 0")


def plot_study(result, path):
    """The study figure (PNG): each metric against speed, one panel per class, one line
    per configuration with `study_error_bars`, captioned by `study_caption`."""
    from ..study_result import METRIC_LABELS, METRICS

    nc = len(result.classes)
    fig, axes = _figure(len(METRICS), nc, figsize=(3.2 * nc + 1, 9.4))
    axes = np.asarray(axes).reshape(len(METRICS), nc)
    speeds = np.asarray(result.speeds, dtype=float)
    last = len(METRICS) - 1
    for (r, m), (i, c) in itertools.product(enumerate(METRICS), enumerate(result.classes)):
        label, unit, scale = METRIC_LABELS[m]
        ax = axes[r, i]
        for name in result.configurations:
            mean, lower, upper = (scale * a[i] for a in study_error_bars(result, name, m))
            bars = np.stack([mean - lower, upper - mean]) if result.realisations > 1 else None
            ax.errorbar(speeds, mean, yerr=bars, marker="o", capsize=3, label=name)
        ax.grid(alpha=0.3)
        ax.set(title=f"ISO 8608 class {c}" if r == 0 else "",
               ylabel=f"{label} [{unit}]" if i == 0 else "",
               xlabel="speed [m/s]" if r == last else "")  # fmt: skip
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(study_caption(result), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return fig


def _figure(nrows=1, ncols=1, figsize=(6, 4.2)):
    """A Matplotlib figure with its own Agg canvas (no pyplot, no global backend) and its
    axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols)


def figures(problem, result, series, out_dir, sensitivities=None):
    """Write the run's figures (PNG) into `out_dir`; returns their paths."""
    out_dir = pathlib.Path(out_dir)
    paths = []

    def save(fig, name):
        p = out_dir / name
        fig.tight_layout()
        fig.savefig(p, dpi=110)
        paths.append(p)

    h = result.history
    fig, ax = _figure(1, 2, figsize=(10, 3.6))
    ax[0].plot(h["step"], h["loss"], label="loss")
    ax[0].plot(h["step"], np.array(h["comfort"]) / float(problem.reference_comfort),
               label="comfort / initial")  # fmt: skip
    ax[0].set_xlabel("step")
    ax[0].legend()
    ax[1].plot(h["step"], h["worst_violation"])
    ax[1].axhline(0.0, color="k", lw=0.8)
    ax[1].set_xlabel("step")
    ax[1].set_ylabel("worst normalised violation")
    save(fig, "loss_history.png")

    designs = {"initial": problem.init_params, "optimised": result.params}
    z = jnp.linspace(-0.075, 0.075, 301)
    xs = jnp.linspace(-0.06, 0.06, 61)
    fig, ax = _figure(1, 2, figsize=(10, 3.6))
    for label, u in designs.items():
        system = problem.system(u)
        damper, i_max = system.damper, system.controller.max_current
        ax[0].plot(1e3 * z, 1e3 * damper.gap_profile.gap(z), label=label)
        b = jax.vmap(lambda x, d=damper, i=i_max: jnp.mean(d.pole_flux_density(x, i)))(xs)
        ax[1].plot(1e3 * xs, b, label=f"{label}, {float(i_max):.2f} A")
    ax[0].set_xlabel("bore position z [mm]")
    ax[0].set_ylabel("gap h(z) [mm]")
    ax[0].legend()
    ax[1].set_xlabel("piston travel x [mm]")
    ax[1].set_ylabel("mean gap B at I_max [T]")
    ax[1].legend()
    save(fig, "gap_profile_and_field.png")

    motion = rig.sine_motion(0.05, 1.0, 1.0, 2e-3)
    fig, ax = _figure()
    system = problem.system(result.params)
    damper, i_max = system.damper, float(system.controller.max_current)
    for i in np.linspace(0.0, i_max, 4):
        hist = rig.prescribed_motion(damper, motion.t, motion.x, float(i), v=motion.v)
        ax.plot(1e3 * np.asarray(hist.x), np.asarray(hist.force), label=f"{i:.2f} A")
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("force [N]")
    ax.set_title("optimised design, 1 Hz, ±50 mm")
    ax.legend()
    save(fig, "force_displacement_loops.png")

    fig, ax = _figure()
    curves, df = {}, None
    for name, out in series.items():
        f, p, df = acceleration_psd(out.sprung_acceleration, problem.heldout_roads.dt)
        curves[name] = (f, p)
    modes = modal_frequencies(problem.vehicle)
    plot_psd(ax, curves, () if modes is None else modes)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("sprung acceleration PSD [(m/s²)²/Hz]")
    ax.set_title(f"held-out roads, Welch average over {problem.heldout_roads.t.shape[0]} "
                 f"roads, {df:.2g} Hz resolution", fontsize=9)  # fmt: skip
    ax.legend(fontsize=8)
    save(fig, "acceleration_psd.png")

    if sensitivities is not None:
        keys = list(sensitivities)
        names = list(sensitivities[keys[0]])
        fig, ax = _figure(figsize=(7, 3.6))
        pos = np.arange(len(names))
        width = 0.8 / len(keys)
        for k, key in enumerate(keys):
            ax.bar(pos + (k - 0.5 * (len(keys) - 1)) * width,
                   [sensitivities[key][n] for n in names], width, label=key)  # fmt: skip
        ax.set_xticks(pos, names, rotation=30, ha="right")
        ax.set_ylabel("(∂J/∂p)·p/J")
        ax.axhline(0, color="k", lw=0.8)
        ax.legend()
        save(fig, "sensitivities.png")
    return paths


MISSING_MATPLOTLIB = (
    "figures skipped: matplotlib is not installed (pip install matplotlib, or "
    "pip install 'jaxmr[plot]')"
)


def optional_figures(draw, *args):
    """`draw(*args)` (a function that writes figures with matplotlib); `None`, or the
    one-line note `MISSING_MATPLOTLIB` when matplotlib cannot be imported."""
    try:
        draw(*args)
    except ModuleNotFoundError as e:
        if (e.name or "").split(".")[0] != "matplotlib":
            raise
        return MISSING_MATPLOTLIB
    return None


def write_history(history, path):
    """The optimisation history as CSV (one row per step)."""
    keys = list(history)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(history[k] for k in keys), strict=True):
            w.writerow(row)


def write_json(obj, path):
    """`obj` as indented JSON."""
    pathlib.Path(path).write_text(json.dumps(obj, indent=2))


def format_runs(result, baseline=None):
    """How each optimisation ended: converged or not (and after how many steps), and
    whether its final design violates a constraint (worst normalised violation > 0)."""
    lines = []
    for label, run in (("NDS-MRD", result), ("conventional MR baseline", baseline)):
        if run is None:
            continue
        ending = (f"converged after {run.steps} steps" if run.converged else
                  f"NOT converged: stopped at the step limit ({run.steps} steps)")  # fmt: skip
        worst = run.final["worst_violation"]
        state = ("all constraints met" if worst <= 0 else
                 f"VIOLATES a constraint (worst normalised violation {worst:+.3g})")  # fmt: skip
        lines.append(f"{label}: {ending}; {state}")
        if label != "NDS-MRD":
            shown = ", ".join(f"{k} = {run.design[k]:.4g}" for k in CONVENTIONAL_FREE)
            lines.append(f"  baseline design: {shown} (SI units)")
    return "\n".join(lines)


def write_report(problem, result, out_dir, baseline=None):
    """Evaluate the optimised design `result` (an `OptimizeResult`) of `problem` on the
    held-out roads and write into `out_dir`: `design.json` (the design, derived
    quantities, the final loss and violations), `history.csv`, `report.txt`,
    `report.json` (held-out comparison, sensitivities, violations) and the figures
    (skipped without matplotlib).

    `baseline`: the `OptimizeResult` of the conventional MR baseline, reported beside.

    **Returns:** the text of `report.txt`, followed by the line `MISSING_MATPLOTLIB` when
    the figures were skipped.
    """
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    table, series = compare(problem, result.params)
    intervals = comfort_intervals(table)
    sens = problem.sensitivities(result.params)
    summary = design_summary(problem, result.params)
    fin = result.final
    violations = {k[2:]: v for k, v in fin.items() if k.startswith("g_")}
    summary["final"] = {"loss": fin["loss"], "comfort_train": fin["comfort"],
                        "violations": violations}  # fmt: skip
    write_json(summary, out / "design.json")
    write_history(result.history, out / "history.csv")
    text = "\n\n".join([
        "optimisation:\n" + format_runs(result, baseline),
        "held-out roads (other random phases):\n" + format_table(table),
        format_intervals(intervals),
        "design (angles in degrees):\n" + format_design(problem, result.params),
        "normalised sensitivities (dJ/dp)·p/J at the optimum:\n" + format_sensitivities(sens),
    ])  # fmt: skip
    (out / "report.txt").write_text(text + "\n")
    write_json({"heldout": table, "intervals": intervals, "sensitivities": sens,
                "violations": violations}, out / "report.json")  # fmt: skip
    note = optional_figures(figures, problem, result, series, out, sens)
    return text if note is None else f"{text}\n\n{note}"
