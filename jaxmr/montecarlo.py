r"""Monte Carlo studies: damper configurations over a grid of random ISO 8608 roads.

`study` runs every configuration (a damper and an optional controller) over a
`jaxmr.road_grid.RoadGrid` (road class × speed × realisation) in chunks of roads, each chunk
one compiled, vmapped call of the fixed-step engine that synthesises its roads and keeps
only the integrals of the response (no time series), so memory grows with the chunk, not
with the number of roads; optionally sharded over devices with `jax.shard_map` along the
batch axis (`jaxmr.parallel.batch_map`). A long study writes a checkpoint after every
chunk and resumes from it. All configurations see the same roads (common random numbers),
so differences between them are not blurred by road-to-road scatter. `simulate_batch` is
that batched simulation, shared with `jaxmr.design`. The result, its statistics and
outputs are `jaxmr.study_result.StudyResult`.
"""

import dataclasses
import functools
import math
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from . import _checkpoint, control, parallel
from ._validation import check_positive_int
from .dampers import DisplacementSensitive, Linear
from .engines import RK4Scan
from .road_grid import RoadGrid, synthesise
from .simulate import result_names, simulate, stable_substeps
from .study_result import METRICS as METRICS
from .study_result import STATISTICS as STATISTICS
from .study_result import StudyResult as StudyResult
from .study_result import sample_statistics as sample_statistics
from .vehicles import QuarterCar

PASSIVE_DAMPING = 1500.0
"""Passive reference damping [N·s/m] (ζ ≈ 0.3 on the default quarter car's body mode)."""

CHUNK_SAMPLES = 2**23
"""Road samples per compiled call of `study` by default (`default_chunk`): 838 roads of
10 s at 1 ms. In such chunks an NDS-MRD + skyhook study peaked at 1.17 GB of resident
memory for 10,000 roads and 1.19 GB for 100,000 (`benchmarks/scaling.py`)."""

STEP_TOLERANCE = 2e-3
"""Largest relative change of any metric (`METRICS`) on the probe roads (`probe_cells`)
that `accurate_engine` accepts from fewer RK4 sub-steps than `stable_substeps` asks for."""

PROBE_REALISATIONS = 2
"""Roads per probed cell (`probe_cells`)."""

ACCURATE_FROM = 1000
"""Roads per configuration from which `study` chooses its sub-steps by `accurate_engine`
by default (each probed sub-step count compiles once, a few seconds; smaller studies run
the stable count)."""


def stable_engine(vehicle, damper, dt, controller=None):
    """The fixed-step engine that keeps `vehicle` carrying `damper` (commanded by
    `controller`) stable on roads sampled every `dt` [s]: the number of RK4 sub-steps per
    road sample from `jaxmr.stable_substeps` (needs concrete parameters), in the layout of
    the faster forward pass (`RK4Scan(flat=False)`: this engine runs `jaxmr study`, the
    Monte Carlo batches and the report's held-out comparison; a gradient runs faster
    on the default `RK4Scan(substeps)`)."""
    return RK4Scan(substeps=stable_substeps(vehicle, damper, dt, controller), flat=False)


def probe_cells(grid):
    """The roads `accurate_engine` runs for a study of `grid`, as `RoadGrid.cells` arrays:
    the first `PROBE_REALISATIONS` realisations of the grid's smoothest, slowest cell and
    of its roughest, fastest one (the same roads the study runs there)."""
    keys, roughness, speeds = grid.cells()
    r, v = np.asarray(roughness), np.asarray(speeds)
    ends = [np.flatnonzero((r == pick(r)) & (v == pick(v)))[:PROBE_REALISATIONS]
            for pick in (np.min, np.max)]  # fmt: skip
    take = np.unique(np.concatenate(ends))
    return keys[take], roughness[take], speeds[take]


def accurate_engine(vehicle, damper, grid, controller=None, *, tolerance=STEP_TOLERANCE):
    r"""The fewest RK4 sub-steps per road sample whose metrics agree with the stable
    engine's on the grid's probe roads: `(engine, error)`.

    `stable_engine` counts the sub-steps from RK4's linear stability bound at the damper's
    steepest pre-yield slope. That slope holds only in a narrow band of velocity (below
    the velocity smoothing): a step beyond the bound overshoots out of the band, where the
    slope is small, so the error stays bounded instead of growing, and fewer sub-steps
    may be as accurate as the stable count. This runs the `probe_cells` of `grid` with the
    stable count and then with 1, 2, … sub-steps, and returns the first engine whose
    every metric (`METRICS`) on every probe road lies within `tolerance` (relative) of the
    stable engine's, with the same result codes and finite values; `error` is that largest
    relative difference (0 when the stable count itself is returned). Measured for the
    NDS-MRD + skyhook on classes A–D at 10 and 30 m/s (4 roads of 10 s each): at 1 ms one
    sub-step against 3 changed the metrics by at most 0.078 %, at 2 ms two against 5 by
    at most 0.15 % and one by at most 0.53 %. The probe is evidence on its roads, not a
    bound elsewhere: across those 32 roads the largest change was up to 1.3× the probe
    roads' largest, hence a tolerance of 0.2 % (`STEP_TOLERANCE`) for a comfort metric
    wanted within 0.5 %.

    **Arguments:** `vehicle`, `damper` (prepared), `grid` (a `RoadGrid`), `controller`
    (or `None`), all concrete; `tolerance` (a relative difference in (0, 1)).

    **Returns:** `(RK4Scan(substeps, flat=False), error)`.
    """
    if not 0.0 < tolerance < 1.0:
        raise ValueError(f"tolerance must lie in (0, 1); got {tolerance!r}")
    reference = stable_engine(vehicle, damper, grid.dt, controller)
    if reference.substeps == 1:
        return reference, 0.0
    cells = probe_cells(grid)

    def run(engine):
        v, c = _metrics(cells, grid.duration, grid.dt, vehicle, damper, controller, engine,
                        None)  # fmt: skip
        return np.asarray(v, dtype=np.float64), result_names(c)

    ref_values, ref_codes = run(reference)
    for n in range(1, reference.substeps):
        engine = RK4Scan(substeps=n, flat=False)
        values, codes = run(engine)
        with np.errstate(divide="ignore", invalid="ignore"):
            error = float(np.max(np.abs(values - ref_values) / np.abs(ref_values)))
        if np.all(np.isfinite(values)) and np.array_equal(codes, ref_codes) and error <= tolerance:
            return engine, error
    return reference, 0.0


def simulate_batch(road_batch, vehicle, damper, controller, engine, *, save=False, mesh=None):
    """`jaxmr.simulate` of `vehicle` with `damper` and `controller` (or `None`) on every road
    of `road_batch` (a `Road` with a leading batch axis) with `engine` (from
    `stable_engine`), vmapped and, with a `mesh` from `jaxmr.parallel.batch_mesh`, sharded
    over its devices (`jaxmr.parallel.batch_map`; the vehicle, damper and controller reach
    every shard as replicated inputs, so gradients with respect to them sum over shards).

    `save=False` keeps only the response integrals (the metrics), `True` the time series
    too. **Returns:** a `SimulationResult` with a leading batch axis. Call it under `jit`.
    """

    def one(road, vehicle, damper, controller):
        return simulate(vehicle, damper, road, controller, engine=engine, save=save)

    # prepared here, once, outside the shard_map (a table built inside it fails to trace)
    damper = damper.prepare()
    return parallel.batch_map(one, mesh)(road_batch, vehicle, damper, controller)


@eqx.filter_jit
def _metrics(cells, duration, dt, vehicle, damper, controller, engine, mesh):
    """Road cells `(keys, roughness, speeds)` (`RoadGrid.cells`) → (metrics array
    (batch, len(METRICS)), `RESULTS` codes (batch,)): the roads synthesised inside the
    compiled call, the batch sharded over `mesh` (or not, when `None`); compiled once per
    configuration structure and chunk size."""
    batch = synthesise(*cells, duration, dt)
    out = simulate_batch(batch, vehicle, damper, controller, engine, mesh=mesh)
    values = [getattr(out, m) for m in METRICS]
    stacked = jnp.stack([jnp.asarray(v, dtype=values[0].dtype) for v in values], axis=-1)
    return parallel.replicated((stacked, out.result), mesh)


def default_chunk(grid, devices=1):
    """The roads per compiled call of `study`: as many as hold `CHUNK_SAMPLES` road samples
    (at least one), at most the whole grid, rounded up to a multiple of `devices`."""
    samples = round(grid.duration / grid.dt) + 1
    return _multiple(min(grid.size, max(1, CHUNK_SAMPLES // samples)), devices)


def _multiple(n, devices):
    """`n` rounded up to a multiple of `devices`."""
    return devices * math.ceil(n / devices)


class StudyInterrupted(KeyboardInterrupt):  # noqa: N818 (it is a KeyboardInterrupt)
    """Ctrl-C during `study`: `roads` simulations (over all configurations) were completed
    and, when `checkpoint` is not `None`, written there (resume with `resume=True`)."""

    def __init__(self, roads, checkpoint):
        super().__init__(roads, checkpoint)
        self.roads, self.checkpoint = roads, checkpoint


def default_grid():
    """The `jaxmr study` road grid: the default `RoadGrid` classes and speeds, 8
    realisations of 10 s per cell."""
    return RoadGrid(realisations=8, duration=10.0)


def study(
    configurations,
    grid=None,
    *,
    classes=None,
    speeds=None,
    realisations=None,
    duration=None,
    dt=None,
    seed=None,
    vehicle=None,
    confidence=0.95,
    sharded=None,
    chunk=None,
    substeps=None,
    checkpoint=None,
    resume=False,
    progress=None,
):
    """Monte Carlo study of damper configurations over random ISO 8608 roads.

    **Arguments:**
    - `configurations`: dict name → `(damper, controller or None)`. Tabulate MR piston
      dampers (`.tabulated()`) first: it is several times faster.
    - `grid`: the `RoadGrid` of roads (default `default_grid()`: classes B–D × 10, 20,
      30 m/s × 8 realisations of 10 s, sampled every 2 ms, seed 0).
    - `classes` (ISO 8608 letters), `speeds` [m/s], `realisations` (random phase sets per
      cell, ≥ 1; ≥ 2 for a spread), `duration` [s], `dt` [s], `seed`: each given (not
      `None`) replaces that field of `grid`.
    - `vehicle`: default `QuarterCar()`.
    - `confidence`: level of the confidence interval of the mean, in (0, 1).
    - `sharded`: shard each chunk's road batch over all devices with `jax.shard_map`
      (padded to a multiple of the device count; the padding is dropped). `None` shards
      when there are several devices; `False` never shards.
    - `chunk`: roads per compiled call (an integer ≥ 1, rounded up to a multiple of the
      devices sharded over); default `default_chunk` (`CHUNK_SAMPLES` road samples). The
      roads of a chunk are synthesised inside its call, so memory grows with `chunk`,
      not with the grid (the last chunk is padded: one compile per configuration).
    - `substeps`: RK4 sub-steps per road sample: `"stable"` (`stable_engine`, from the
      linear stability bound), `"accurate"` (`accurate_engine`: the fewest whose metrics
      agree with the stable count's within `STEP_TOLERANCE` on the grid's probe roads) or
      an integer ≥ 1 for every configuration; `None` (default): `"accurate"` from
      `ACCURATE_FROM` roads per configuration, else `"stable"`.
    - `checkpoint`: a file path (`.npz`) written after every chunk, atomically; with
      `resume=True` and an existing checkpoint of the same configurations, vehicle and
      grid (`jaxmr._checkpoint.fingerprint`), the chunks it holds are not run again and
      the result is the uninterrupted run's; one of other settings, or an unreadable one,
      raises `CheckpointError`.
    - `progress(done, total, name)`: called before the first chunk and after each one with
      the roads simulated so far over all configurations, their total and the current
      configuration's name (e.g. to update a progress bar).

    **Returns:** a `StudyResult` (its `results` name every road's outcome; `table` counts
    the failed roads).

    **Raises:** `ValueError` naming the bad argument; `CheckpointError` (see `checkpoint`);
    `StudyInterrupted` on Ctrl-C, after the last completed chunk was written.
    """
    if not isinstance(configurations, dict) or not configurations:
        raise ValueError("configurations must be a non-empty dict name → (damper, controller)")
    for name, value in configurations.items():
        if not isinstance(value, tuple | list) or len(value) != 2:
            raise ValueError(
                f"configurations[{name!r}] must be a (damper, controller or None) pair"
            )
    grid = (default_grid() if grid is None else grid).updated(
        classes=classes, speeds=speeds, realisations=realisations, duration=duration, dt=dt,
        seed=seed,
    )  # fmt: skip
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1); got {confidence!r}")
    if sharded not in (None, True, False):
        raise ValueError(f"sharded must be None, True or False; got {sharded!r}")
    if chunk is not None:
        check_positive_int("chunk", chunk, "roads")
    if substeps is None:
        substeps = "accurate" if grid.size >= ACCURATE_FROM else "stable"
    if substeps not in ("stable", "accurate"):
        check_positive_int("substeps", substeps, 'RK4 sub-steps per road sample, or "stable" '
                           'or "accurate"')  # fmt: skip

    vehicle = QuarterCar() if vehicle is None else vehicle
    n_dev = jax.device_count()
    sharded = n_dev > 1 if sharded is None else sharded
    mesh = parallel.batch_mesh() if sharded else None
    devices = n_dev if sharded else 1
    chunk = default_chunk(grid, devices) if chunk is None else _multiple(int(chunk), devices)
    names, size = list(configurations), grid.size
    values = {name: np.full((size, len(METRICS)), np.nan) for name in names}
    codes = {name: np.full(size, "", dtype="<U32") for name in names}
    done = dict.fromkeys(names, 0)
    path = None if checkpoint is None else pathlib.Path(checkpoint)
    settings_id = None
    if path is not None:
        meta = {"grid": dataclasses.asdict(grid), "configurations": names,
                "substeps": substeps if isinstance(substeps, str) else int(substeps)}
        settings_id = _checkpoint.fingerprint((configurations, vehicle), meta)
    if path is not None and resume and path.exists():
        keys = [f"{kind}_{k}" for k in range(len(names)) for kind in ("values", "codes")]
        stored = _checkpoint.read(path, settings_id, ["done", *keys],
                                  "configurations, vehicle or road grid")  # fmt: skip
        for k, name in enumerate(names):
            done[name] = int(stored["done"][k])
            values[name], codes[name] = stored[f"values_{k}"], stored[f"codes_{k}"]

    def save():
        arrays = {f"{kind}_{k}": (values if kind == "values" else codes)[name]
                  for k, name in enumerate(names) for kind in ("values", "codes")}  # fmt: skip
        _checkpoint.write(path, settings_id, done=np.asarray([done[n] for n in names]), **arrays)

    cells = grid.cells()
    counts, errors, total = {}, {}, len(names) * size
    try:
        for name in names:
            damper, controller = configurations[name]
            damper = damper.prepare()  # once (a field table), not in every chunk's call
            choose = functools.partial(_study_engine, substeps, vehicle, damper, grid, controller)
            engine = None  # chosen after the first progress call: a probe compiles
            while done[name] < size:
                if progress is not None:
                    progress(sum(done.values()), total, name)
                if engine is None:
                    engine, errors[name] = choose()
                start = done[name]
                take = np.minimum(np.arange(start, start + chunk), size - 1)  # last padded
                part = jax.tree_util.tree_map(lambda a, take=take: a[take], cells)
                v, c = _metrics(part, grid.duration, grid.dt, vehicle, damper, controller,
                                engine, mesh)  # fmt: skip
                n = min(chunk, size - start)
                values[name][start:start + n] = np.asarray(v, dtype=np.float64)[:n]
                codes[name][start:start + n] = result_names(c)[:n]
                done[name] = start + n
                if path is not None:
                    save()
            if engine is None:  # all its roads came from the checkpoint
                engine, errors[name] = choose()
            counts[name] = engine.substeps
    except KeyboardInterrupt:
        written = path if path is not None and path.exists() else None
        raise StudyInterrupted(sum(done.values()), written) from None
    if progress is not None:
        progress(total, total, names[-1])
    samples = {name: {m: values[name][:, k].reshape(grid.shape) for k, m in enumerate(METRICS)}
               for name in names}  # fmt: skip
    return StudyResult(
        configurations=tuple(names),
        grid=grid,
        confidence=float(confidence),
        samples=samples,
        statistics={name: {m: sample_statistics(x, confidence) for m, x in s.items()}
                    for name, s in samples.items()},  # fmt: skip
        substeps=counts,
        step_errors=errors,
        devices=devices,
        results={name: codes[name].reshape(grid.shape) for name in names},
    )


def _study_engine(substeps, vehicle, damper, grid, controller):
    """The engine of one configuration of `study` and its measured step error (0 unless
    `"accurate"` chose fewer sub-steps than the stable count)."""
    if substeps == "accurate":
        return accurate_engine(vehicle, damper, grid, controller)
    if substeps == "stable":
        return stable_engine(vehicle, damper, grid.dt, controller), 0.0
    return RK4Scan(substeps=int(substeps), flat=False), 0.0


def nds_skyhook(velocity_smoothing=0.01):
    """The reference NDS-MRD (`jaxmr.dampers.DisplacementSensitive`, exact field, two
    slices per pole) with `velocity_smoothing` [m/s] and its skyhook controller (gain
    20 A·s/m, at most 2.5 A): `(damper, controller)`, the starting point of the main
    design job and the MR configuration of `default_configurations`. 0.01 m/s changes the
    comfort metric by under 1 % against the rig's 2 mm/s and allows a 2.3× larger
    explicit step."""
    damper = DisplacementSensitive(velocity_smoothing=velocity_smoothing, slices_per_pole=2)
    return damper, control.Controller(control.Skyhook(gain=20.0), max_current=2.5)


def default_configurations():
    """The `jaxmr study` pair: a passive linear damper (`PASSIVE_DAMPING`) and the NDS-MRD
    of `nds_skyhook` (tabulated) with its skyhook controller."""
    nds, skyhook = nds_skyhook()
    return {
        "passive": (Linear(damping=PASSIVE_DAMPING), None),
        "NDS-MRD + skyhook": (nds.tabulated(), skyhook),
    }
