"""The report of a design run: comparison on held-out roads, tables, figures.

`compare` evaluates the four configurations the main job reports — a passive damper,
a conventional (constant-gap) MR damper with skyhook, the initial NDS-MRD and the optimised
NDS-MRD, both with skyhook — on the problem's held-out roads (random phases the optimiser
never saw). `write_report` saves the design, the history, the comparison and the figures.
"""

import csv
import json
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import dampers, rig  # noqa: F401
from .engines import RK4Scan
from .simulate import simulate

PASSIVE_DAMPING = 1500.0
"""Passive reference damping [N·s/m] (ζ ≈ 0.3 on the default quarter car's body mode)."""

METRICS = (
    ("comfort_wk_rms", "Wk RMS sprung acc. [m/s²]"),
    ("vdv", "VDV [m/s^1.75]"),
    ("tyre_load_ratio", "RMS dyn. tyre load / static [-]"),
    ("travel_rms", "RMS travel [mm]"),
    ("peak_force", "peak damper force [N]"),
)


def configurations(problem, params):
    """name → (damper, controller) of the four compared configurations."""
    init_damper, init_ctrl = problem.system(problem.init_params)
    opt_damper, opt_ctrl = problem.system(params)
    conventional = dampers.MixedMode(
        velocity_smoothing=problem.base_damper.velocity_smoothing, slices_per_pole=2
    ).tabulated(n_travel=problem.table_size[0], n_current=problem.table_size[1])
    return {
        "passive": (dampers.Linear(damping=PASSIVE_DAMPING), None),
        "conventional MR + skyhook": (conventional, init_ctrl),
        "initial NDS-MRD + skyhook": (init_damper, init_ctrl),
        "optimised NDS-MRD + skyhook": (opt_damper, opt_ctrl),
    }


def compare(problem, params, road_batch=None):
    """Metrics of every configuration on `road_batch` (default: the held-out roads).

    **Returns:** (`table`: name → metric → mean over roads, `series`: name → the saved
    `SimulationResult` batch).
    """
    road_batch = problem.heldout_roads if road_batch is None else road_batch
    table, series = {}, {}
    # The MR configurations share the problem's smoothing, hence its stable sub-steps; the
    # passive damper is linear and one step per sample is stable for it.
    run = eqx.filter_jit(
        lambda d, c, n, roads: jax.vmap(
            lambda r: simulate(problem.vehicle, d, r, c, engine=RK4Scan(n))
        )(roads)
    )
    for name, (damper, ctrl) in configurations(problem, params).items():
        n = 1 if ctrl is None else problem.substeps
        out = run(damper, ctrl, n, road_batch)
        series[name] = out
        table[name] = {
            "comfort_wk_rms": float(jnp.mean(out.weighted_rms_acceleration)),
            "vdv": float(jnp.mean(out.vdv)),
            "tyre_load_ratio": float(jnp.mean(out.tyre_load_ratio)),
            "travel_rms": 1e3 * float(jnp.mean(out.travel_rms)),
            "peak_force": float(jnp.max(jnp.abs(out.damper_force))),
        }
    return table, series


def format_table(table):
    """The comparison as a fixed-width text table."""
    names = list(table)
    width = max(len(n) for n in names) + 2
    head = f"{'configuration':<{width}}" + "".join(f"{label:>34}" for _, label in METRICS)
    lines = [head, "-" * len(head)]
    for n in names:
        lines.append(f"{n:<{width}}" + "".join(f"{table[n][k]:>34.4g}" for k, _ in METRICS))
    return "\n".join(lines)


def design_summary(problem, params):
    """The design in physical units with derived quantities (JSON-ready dict)."""
    values = {k: float(v) for k, v in problem.to_physical(params).items()}
    damper, ctrl = problem.system(params)
    prof = damper.gap_profile
    units = {p.name: p.unit for p in problem.parameters}
    return {
        "parameters": {k: {"value": v, "unit": units[k]} for k, v in values.items()},
        "derived": {
            "turns": float(damper.turns),
            "coil_resistance_ohm": float(damper.coil.resistance),
            "coil_power_at_max_current_W": float(damper.coil.power(ctrl.max_current)),
            "end_gap_m": float(prof.gap(prof.stroke_half_length)),
            "core_radius_m": float(damper.core_radius),
            "piston_area_m2": float(damper.piston_area),
        },
    }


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


def figures(problem, result, series, out_dir, sensitivities=None):
    """Write the run's figures (PNG) into `out_dir`; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = pathlib.Path(out_dir)
    paths = []

    def save(fig, name):
        p = out_dir / name
        fig.tight_layout()
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)

    h = result.history
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(h["step"], h["loss"], label="loss")
    ax[0].plot(h["step"], np.array(h["comfort"]) / problem.reference_comfort,
               label="comfort / initial")  # fmt: skip
    ax[0].set_xlabel("step")
    ax[0].legend()
    ax[1].plot(h["step"], h["worst_violation"])
    ax[1].axhline(0.0, color="k", lw=0.8)
    ax[1].set_xlabel("step")
    ax[1].set_ylabel("worst normalised violation")
    save(fig, "loss_history.png")

    init_d, init_c = problem.system(problem.init_params)
    opt_d, opt_c = problem.system(result.params)
    z = jnp.linspace(-0.075, 0.075, 301)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    for d, c, label in ((init_d, init_c, "initial"), (opt_d, opt_c, "optimised")):
        ax[0].plot(1e3 * z, 1e3 * d.gap_profile.gap(z), label=label)
        xs = jnp.linspace(-0.06, 0.06, 61)
        b = jax.vmap(lambda x, d=d, c=c: jnp.mean(d.pole_flux_density(x, c.max_current)))(xs)
        ax[1].plot(1e3 * xs, b, label=f"{label}, {float(c.max_current):.2f} A")
    ax[0].set_xlabel("bore position z [mm]")
    ax[0].set_ylabel("gap h(z) [mm]")
    ax[0].legend()
    ax[1].set_xlabel("piston travel x [mm]")
    ax[1].set_ylabel("mean gap B at I_max [T]")
    ax[1].legend()
    save(fig, "gap_profile_and_field.png")

    motion = rig.sine_motion(0.05, 1.0, 1.0, 2e-3)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    i_max = float(opt_c.max_current)
    for i in np.linspace(0.0, i_max, 4):
        hist = rig.prescribed_motion(opt_d, motion.t, motion.x, float(i), v=motion.v)
        ax.plot(1e3 * np.asarray(hist.x), np.asarray(hist.force), label=f"{i:.2f} A")
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("force [N]")
    ax.set_title("optimised NDS-MRD, 1 Hz, ±50 mm")
    ax.legend()
    save(fig, "force_displacement_loops.png")

    fig, ax = plt.subplots(figsize=(6, 4.2))
    dt = problem.heldout_roads.dt
    for name, out in series.items():
        f, p = _welch(out.sprung_acceleration, dt, segment=512)
        ax.loglog(f[1:], p[1:], label=name)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("sprung acceleration PSD [(m/s²)²/Hz]")
    ax.set_xlim(0.5, 50)
    ax.legend(fontsize=8)
    save(fig, "acceleration_psd.png")

    if sensitivities is not None:
        names = list(sensitivities["comfort"])
        fig, ax = plt.subplots(figsize=(7, 3.6))
        pos = np.arange(len(names))
        ax.bar(pos - 0.2, [sensitivities["comfort"][n] for n in names], 0.4, label="comfort")
        ax.bar(pos + 0.2, [sensitivities["on_force"][n] for n in names], 0.4,
               label="on-state force")  # fmt: skip
        ax.set_xticks(pos, names, rotation=30, ha="right")
        ax.set_ylabel("(∂J/∂p)·p/J")
        ax.axhline(0, color="k", lw=0.8)
        ax.legend()
        save(fig, "sensitivities.png")
    return paths


def write_history(history, path):
    """The optimisation history as CSV (one row per step)."""
    keys = list(history)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(history[k] for k in keys), strict=True):
            w.writerow(row)


def write_json(obj, path):
    pathlib.Path(path).write_text(json.dumps(obj, indent=2))
