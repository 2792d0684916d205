r"""Monte Carlo studies: damper configurations over a grid of random ISO 8608 roads.

`study` runs every configuration (a damper and an optional controller) over the grid
road class × speed × realisation, each configuration in one vmapped call of the fixed-step
engine (`save=False`, DESIGN.md §8), optionally sharded over devices with `jax.shard_map`
along the batch axis (`jaxmr.parallel.batch_map`). All configurations see the same roads
(common random numbers), so differences between them are not blurred by road-to-road
scatter.

Per configuration and cell (class, speed) the result holds, for each metric, the mean, the
sample standard deviation $s$ (ddof 1), the 5/50/95 % percentiles and the half-width
$w = t_{(1+c)/2,\,n-1}\, s/\sqrt{n}$ of the two-sided confidence interval of the mean at
level $c$ (Student $t$, $n$ realisations). `StudyResult.realisations_needed` inverts the
normal approximation, $n = (z_{(1+c)/2}\, s / w)^2$, for a target half-width $w$.

Metrics (DESIGN.md §9): `weighted_rms_acceleration` (ISO 2631-1 Wk RMS, m/s²), `vdv`
(m/s^1.75), `travel_rms` (m) and `tyre_load_ratio` (RMS dynamic over static tyre load).
"""

import csv
import dataclasses
import json
import math
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from scipy import stats as _stats

from . import parallel
from . import roads as _roads
from ._validation import check_positive
from .design import road_batch
from .engines import RK4Scan
from .simulate import simulate, stable_substeps
from .vehicles import QuarterCar

METRICS = ("weighted_rms_acceleration", "vdv", "travel_rms", "tyre_load_ratio")
"""Metric names (the `SimulationResult` properties), in the order of the result arrays."""

STATISTICS = ("mean", "std", "p5", "p50", "p95", "half_width")
"""Per-cell statistics of each metric."""

_LABELS = {
    "weighted_rms_acceleration": ("Wk RMS", "m/s²", 1.0),
    "vdv": ("VDV", "m/s^1.75", 1.0),
    "travel_rms": ("travel RMS", "mm", 1e3),
    "tyre_load_ratio": ("tyre load ratio", "-", 1.0),
}


def _finite_or_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """What `study` returns.

    **Fields:**
    - `configurations`: configuration names, in input order.
    - `classes`, `speeds` [m/s], `realisations`, `duration` [s], `dt` [s], `seed`,
      `confidence`: the grid and settings.
    - `samples`: `{configuration: {metric: array (n_classes, n_speeds, realisations)}}`,
      the per-road values (float64 NumPy).
    - `statistics`: `{configuration: {metric: {statistic: array (n_classes, n_speeds)}}}`
      with the statistics of `STATISTICS`.
    - `substeps`: `{configuration: RK4 sub-steps per road sample}`.
    - `devices`: number of devices the batch was sharded over (1 when unsharded).
    """

    configurations: tuple
    classes: tuple
    speeds: tuple
    realisations: int
    duration: float
    dt: float
    seed: int
    confidence: float
    samples: dict
    statistics: dict
    substeps: dict
    devices: int

    def stat(self, configuration, metric, statistic="mean"):
        """One statistic of one metric, array (n_classes, n_speeds)."""
        return self.statistics[configuration][metric][statistic]

    def realisations_needed(self, metric, half_width):
        r"""Realisations per cell for a confidence-interval half-width `half_width` (in the
        metric's SI unit): $n = \lceil (z\,s/w)^2 \rceil$ with $z$ the normal quantile of
        the study's `confidence` and $s$ the cell's sample standard deviation.

        **Returns:** `{configuration: int array (n_classes, n_speeds)}`, each at least 1.
        """
        if metric not in METRICS:
            raise ValueError(f"metric must be one of {', '.join(METRICS)}; got {metric!r}")
        check_positive("half_width", half_width)
        z = _stats.norm.ppf(0.5 * (1.0 + self.confidence))
        out = {}
        for name in self.configurations:
            s = self.stat(name, metric, "std")
            n = np.ceil((z * s / half_width) ** 2 * (1.0 - 1e-12))
            out[name] = np.maximum(n, 1).astype(int)
        return out

    # --- output ---------------------------------------------------------------------------

    def rows(self):
        """Flat records: one dict per configuration × class × speed × metric."""
        out = []
        for name in self.configurations:
            for i, c in enumerate(self.classes):
                for j, v in enumerate(self.speeds):
                    for m in METRICS:
                        rec = {"configuration": name, "road_class": c, "speed": float(v),
                               "metric": m, "realisations": self.realisations}  # fmt: skip
                        for s in STATISTICS:
                            rec[s] = float(self.statistics[name][m][s][i, j])
                        out.append(rec)
        return out

    def table(self):
        """The per-cell means ± confidence half-widths as formatted text."""
        pct = f"{100 * self.confidence:g} %"
        head = f"{'configuration':<18}{'class':>6}{'speed':>8}"
        for m in METRICS:
            label, unit, _ = _LABELS[m]
            head += f"{label + ' [' + unit + ']':>24}"
        lines = [
            f"mean ± {pct} confidence half-width over {self.realisations} realisations "
            f"of {self.duration:g} s per cell",
            head,
            "-" * len(head),
        ]
        for name in self.configurations:
            for i, c in enumerate(self.classes):
                for j, v in enumerate(self.speeds):
                    line = f"{name:<18}{c:>6}{v:>8.1f}"
                    for m in METRICS:
                        scale = _LABELS[m][2]
                        mean = self.stat(name, m, "mean")[i, j] * scale
                        hw = self.stat(name, m, "half_width")[i, j] * scale
                        line += f"{f'{mean:.4g} ± {hw:.2g}':>24}"
                    lines.append(line)
        return "\n".join(lines)

    def to_csv(self, path):
        """Write `rows()` as CSV (SI units)."""
        rows = self.rows()
        with pathlib.Path(path).open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)

    def to_json(self, path):
        """Write the settings, statistics and per-road samples as JSON (SI units; NaN → null)."""

        def lists(a):
            return [[_finite_or_none(x) for x in row] for row in np.asarray(a)]

        obj = {
            "classes": list(self.classes),
            "speeds": [float(v) for v in self.speeds],
            "realisations": self.realisations,
            "duration": self.duration,
            "dt": self.dt,
            "seed": self.seed,
            "confidence": self.confidence,
            "devices": self.devices,
            "substeps": dict(self.substeps),
            "configurations": {
                name: {
                    m: {
                        **{s: lists(self.statistics[name][m][s]) for s in STATISTICS},
                        "samples": [lists(a) for a in self.samples[name][m]],
                    }
                    for m in METRICS
                }
                for name in self.configurations
            },
        }
        pathlib.Path(path).write_text(json.dumps(obj, indent=1))

    def plot(self, path):
        """Figure (PNG): each metric against speed, one panel per class, one line (mean with
        confidence-interval error bars) per configuration."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        nc = len(self.classes)
        fig, axes = plt.subplots(len(METRICS), nc, figsize=(3.2 * nc + 1, 9), squeeze=False,
                                 sharex=True)  # fmt: skip
        speeds = np.asarray(self.speeds, dtype=float)
        for r, m in enumerate(METRICS):
            label, unit, scale = _LABELS[m]
            for i, c in enumerate(self.classes):
                ax = axes[r, i]
                for name in self.configurations:
                    ax.errorbar(speeds, scale * self.stat(name, m)[i],
                                yerr=scale * np.nan_to_num(self.stat(name, m, "half_width")[i]),
                                marker="o", capsize=3, label=name)  # fmt: skip
                ax.grid(alpha=0.3)
                if r == 0:
                    ax.set_title(f"ISO 8608 class {c}")
                if i == 0:
                    ax.set_ylabel(f"{label} [{unit}]")
                if r == len(METRICS) - 1:
                    ax.set_xlabel("speed [m/s]")
        axes[0, 0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def _cell_statistics(x, confidence):
    """Statistics over the last axis of `x` (n_classes, n_speeds, n)."""
    n = x.shape[-1]
    std = np.std(x, axis=-1, ddof=1) if n > 1 else np.full(x.shape[:-1], np.nan)
    t = _stats.t.ppf(0.5 * (1.0 + confidence), n - 1) if n > 1 else np.nan
    p5, p50, p95 = np.percentile(x, [5.0, 50.0, 95.0], axis=-1)
    return {
        "mean": np.mean(x, axis=-1),
        "std": std,
        "p5": p5,
        "p50": p50,
        "p95": p95,
        "half_width": t * std / math.sqrt(n),
    }


@eqx.filter_jit
def _metrics(batch, vehicle, damper, controller, substeps, mesh):
    """Batched `Road` → metrics array (batch, len(METRICS)), sharded over `mesh` (or not,
    when `None`) by `parallel.batch_map`; compiled once per configuration structure."""

    def one(road, vehicle, damper, controller):
        out = simulate(vehicle, damper, road, controller, engine=RK4Scan(substeps), save=False)
        dtype = out.duration.dtype
        return jnp.stack([jnp.asarray(getattr(out, m), dtype=dtype) for m in METRICS])

    values = parallel.batch_map(one, mesh)(batch, vehicle, damper, controller)
    return parallel.replicated(values, mesh)


def study(
    configurations,
    *,
    classes=("B", "C", "D"),
    speeds=(10.0, 20.0, 30.0),
    realisations=8,
    duration=10.0,
    dt=1e-3,
    seed=0,
    vehicle=None,
    confidence=0.95,
    sharded=None,
):
    """Monte Carlo study of damper configurations over random ISO 8608 roads.

    **Arguments:**
    - `configurations`: dict name → `(damper, controller or None)`. Tabulate MR piston
      dampers (`.tabulated()`) first: it is several times faster.
    - `classes`: ISO 8608 class letters; `speeds`: vehicle speeds [m/s].
    - `realisations`: random phase sets per cell (class, speed), ≥ 1 (≥ 2 for a spread).
    - `duration` [s], `dt` [s]: road length and sample step; `seed`: the roads' key.
    - `vehicle`: default `QuarterCar()`.
    - `confidence`: level of the confidence interval of the mean, in (0, 1).
    - `sharded`: shard the road batch over all devices with `jax.shard_map`. `None`
      shards when there are several devices and the batch divides evenly among them;
      `True` always shards, padding the batch to a multiple of the device count (the
      padding is dropped); `False` never shards.

    **Returns:** a `StudyResult`.

    **Raises:** `ValueError` naming the bad argument.
    """
    if not isinstance(configurations, dict) or not configurations:
        raise ValueError("configurations must be a non-empty dict name → (damper, controller)")
    for name, value in configurations.items():
        if not isinstance(value, tuple | list) or len(value) != 2:
            raise ValueError(
                f"configurations[{name!r}] must be a (damper, controller or None) pair"
            )
    classes = tuple(classes)
    if not classes:
        raise ValueError("classes must name at least one ISO 8608 class")
    for c in classes:
        if not isinstance(c, str) or c.strip().upper() not in _roads.ISO8608_CLASSES:
            raise ValueError(f"classes must be ISO 8608 class letters 'A'…'H'; got {c!r}")
    classes = tuple(c.strip().upper() for c in classes)
    speeds = tuple(float(v) for v in speeds)
    if not speeds or any(not (v > 0 and math.isfinite(v)) for v in speeds):
        raise ValueError(f"speeds must be a non-empty list of positive speeds (m/s); got {speeds}")
    if (
        isinstance(realisations, bool)
        or not isinstance(realisations, int | np.integer)
        or (realisations < 1)
    ):
        raise ValueError(f"realisations must be a positive integer; got {realisations!r}")
    realisations = int(realisations)
    check_positive("duration", duration, unit="s")
    check_positive("dt", dt, unit="s")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1); got {confidence!r}")
    if sharded not in (None, True, False):
        raise ValueError(f"sharded must be None, True or False; got {sharded!r}")

    vehicle = QuarterCar() if vehicle is None else vehicle
    batch = road_batch(classes, speeds, realisations, duration, dt, jax.random.key(seed))
    n_batch = len(classes) * len(speeds) * realisations
    n_dev = jax.device_count()
    if sharded is None:
        sharded = n_dev > 1 and n_batch % n_dev == 0
    mesh = parallel.batch_mesh() if sharded else None

    shape = (len(classes), len(speeds), realisations)
    samples, statistics, substeps = {}, {}, {}
    for name, (damper, controller) in configurations.items():
        n_sub = stable_substeps(vehicle, damper, dt, controller)
        values = _metrics(batch, vehicle, damper, controller, n_sub, mesh)
        values = np.asarray(values, dtype=np.float64)
        samples[name] = {m: values[:, k].reshape(shape) for k, m in enumerate(METRICS)}
        statistics[name] = {m: _cell_statistics(samples[name][m], confidence) for m in METRICS}
        substeps[name] = n_sub
    return StudyResult(
        configurations=tuple(configurations),
        classes=classes,
        speeds=speeds,
        realisations=realisations,
        duration=float(duration),
        dt=float(dt),
        seed=int(seed),
        confidence=float(confidence),
        samples=samples,
        statistics=statistics,
        substeps=substeps,
        devices=n_dev if sharded else 1,
    )


def default_configurations():
    """The `jaxmr study` pair: a passive linear damper (1500 N·s/m) and the NDS-MRD
    (tabulated, 0.01 m/s velocity smoothing as in `jaxmr.design`) with skyhook control."""
    from . import control
    from .dampers import DisplacementSensitive, Linear

    nds = DisplacementSensitive(velocity_smoothing=0.01, slices_per_pole=2).tabulated()
    return {
        "passive": (Linear(damping=1500.0), None),
        "NDS-MRD + skyhook": (nds, control.Controller(control.Skyhook(gain=20.0), max_current=2.5)),
    }
