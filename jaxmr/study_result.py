r"""The result of a Monte Carlo road study (`jaxmr.montecarlo.study`): per-road samples,
per-cell statistics, failed roads, and the table, CSV and JSON outputs.

Per configuration and cell (class, speed) the result holds, for each metric, the mean, the
sample standard deviation $s$ (ddof 1), the 5/50/95 % percentiles and the half-width
$w = t_{(1+c)/2,\,n-1}\, s/\sqrt{n}$ of the two-sided confidence interval of the mean at
level $c$ (Student $t$, $n$ realisations). `StudyResult.realisations_needed` inverts the
normal approximation, $n = (z_{(1+c)/2}\, s / w)^2$, for a target half-width $w$.

Metrics: `weighted_rms_acceleration` (ISO 2631-1 Wk-weighted RMS sprung acceleration,
m/s²), `vdv` (vibration dose value, m/s^1.75), `travel_rms` (RMS suspension travel, m) and
`tyre_load_ratio` (RMS dynamic over static tyre load, -).

**Failed roads.** Every road's `jaxmr.engines.RESULTS` code is kept (`StudyResult.results`,
by name, `jaxmr.simulate.result_names`): a road whose integration diverged, or whose
damper field left its fitted range or whose circuit solve did not converge, is *failed*.
The statistics include failed roads (a diverged road's NaN makes its cell's statistics
NaN); `failed` counts them per cell, and the table and the files show the counts and say
why.
"""

import csv
import dataclasses
import json
import math
import pathlib

import numpy as np
from scipy import stats as _stats

from ._validation import check_positive
from .road_grid import RoadGrid
from .simulate import failure_counts, failure_lines, result_message

METRICS = ("weighted_rms_acceleration", "vdv", "travel_rms", "tyre_load_ratio")
"""Metric names (the `SimulationResult` properties), in the order of the result arrays."""

STATISTICS = ("mean", "std", "p5", "p50", "p95", "half_width")
"""Per-cell statistics of each metric."""

METRIC_LABELS = {
    "weighted_rms_acceleration": ("Wk RMS", "m/s²", 1.0),
    "vdv": ("VDV", "m/s^1.75", 1.0),
    "travel_rms": ("travel RMS", "mm", 1e3),
    "tyre_load_ratio": ("tyre load ratio", "-", 1.0),
}
"""Each metric's (label, display unit, factor from its SI value to that unit)."""


def _finite_or_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """What `study` returns.

    **Fields:**
    - `configurations`: configuration names, in input order.
    - `grid`: the `RoadGrid` of the study; `classes`, `speeds` [m/s], `realisations`,
      `duration` [s], `dt` [s] and `seed` read it.
    - `confidence`: the level of the confidence intervals.
    - `samples`: `{configuration: {metric: array (n_classes, n_speeds, realisations)}}`,
      the per-road values (float64 NumPy, SI units).
    - `statistics`: `{configuration: {metric: {statistic: array (n_classes, n_speeds)}}}`
      with the statistics of `STATISTICS`.
    - `substeps`: `{configuration: RK4 sub-steps per road sample}`.
    - `step_errors`: `{configuration: the largest relative change of a metric on the probe
      roads against the stable sub-step count}` (`jaxmr.montecarlo.accurate_engine`; 0 when
      the stable count or a given count ran).
    - `devices`: number of devices the batch was sharded over (1 when unsharded).
    - `results`: `{configuration: str array (n_classes, n_speeds, realisations)}`, the name
      of every road's `RESULTS` code (`"successful"` or one of
      `jaxmr.simulate.FAILURES`); `None`: every road succeeded.
    """

    configurations: tuple
    grid: RoadGrid
    confidence: float
    samples: dict
    statistics: dict
    substeps: dict
    devices: int
    results: dict | None = None
    step_errors: dict | None = None

    classes = property(lambda self: self.grid.classes, doc="ISO 8608 classes of the grid.")
    speeds = property(lambda self: self.grid.speeds, doc="Speeds of the grid [m/s].")
    realisations = property(lambda self: self.grid.realisations, doc="Roads per cell.")
    duration = property(lambda self: self.grid.duration, doc="Road length [s].")
    dt = property(lambda self: self.grid.dt, doc="Road sample step [s].")
    seed = property(lambda self: self.grid.seed, doc="Key of the roads.")

    def stat(self, configuration, metric, statistic="mean"):
        """One statistic of one metric, array (n_classes, n_speeds)."""
        return self.statistics[configuration][metric][statistic]

    def failed(self, configuration):
        """Failed roads (`RESULTS` code other than successful) per cell of one configuration,
        int array (n_classes, n_speeds)."""
        if self.results is None:
            return np.zeros(self.grid.shape[:2], dtype=int)
        return np.sum(self.results[configuration] != "successful", axis=-1)

    def failures(self, configuration):
        """`{code name: number of roads}` of the failed roads of one configuration (empty
        when none failed)."""
        return {} if self.results is None else failure_counts(self.results[configuration])

    def failure_report(self):
        """For each configuration with failed roads a `FAILED` line (how many of all roads;
        the statistics include them) and one line per code with its count and message;
        the empty string when every road succeeded."""
        lines = []
        for name in self.configurations:
            lines += failure_lines(self.failures(name), self.grid.size,
                                   f"roads of {name!r}; the statistics include them")  # fmt: skip
        return "\n".join(lines)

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
                    failed = int(self.failed(name)[i, j])
                    for m in METRICS:
                        rec = {"configuration": name, "road_class": c, "speed": float(v),
                               "metric": m, "realisations": self.realisations,
                               "failed": failed}  # fmt: skip
                        for s in STATISTICS:
                            rec[s] = float(self.statistics[name][m][s][i, j])
                        out.append(rec)
        return out

    def table(self):
        """The per-cell means ± confidence half-widths and failed roads as formatted text,
        followed by `failure_report` when a road failed."""
        pct = f"{100 * self.confidence:g} %"
        head = f"{'configuration':<18}{'class':>6}{'speed':>8}"
        for m in METRICS:
            label, unit, _ = METRIC_LABELS[m]
            head += f"{label + ' [' + unit + ']':>24}"
        head += f"{'failed':>8}"
        lines = [
            f"mean ± {pct} confidence half-width over {self.realisations} realisations "
            f"of {self.duration:g} s per cell; failed: roads whose run did not succeed",
            head,
            "-" * len(head),
        ]
        for name in self.configurations:
            failed = self.failed(name)
            for i, c in enumerate(self.classes):
                for j, v in enumerate(self.speeds):
                    line = f"{name:<18}{c:>6}{v:>8.1f}"
                    for m in METRICS:
                        scale = METRIC_LABELS[m][2]
                        mean = self.stat(name, m, "mean")[i, j] * scale
                        hw = self.stat(name, m, "half_width")[i, j] * scale
                        line += f"{f'{mean:.4g} ± {hw:.2g}':>24}"
                    lines.append(line + f"{f'{failed[i, j]}/{self.realisations}':>8}")
        report = self.failure_report()
        return "\n".join(lines + ([report] if report else []))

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
            "step_errors": None if self.step_errors is None else dict(self.step_errors),
            "configurations": {
                name: {
                    **{
                        m: {
                            **{s: lists(self.statistics[name][m][s]) for s in STATISTICS},
                            "samples": [lists(a) for a in self.samples[name][m]],
                        }
                        for m in METRICS
                    },
                    "failed": self.failed(name).tolist(),
                    "failures": self.failures(name),
                    "results": None if self.results is None else self.results[name].tolist(),
                }
                for name in self.configurations
            },
            "messages": {code: result_message(code)
                         for name in self.configurations for code in self.failures(name)},
        }  # fmt: skip
        pathlib.Path(path).write_text(json.dumps(obj, indent=1))


def sample_statistics(x, confidence):
    """Statistics over the last axis of `x` (e.g. `(n_classes, n_speeds, n)`): the
    `STATISTICS` of the module docstring, the half-width from Student's t."""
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
