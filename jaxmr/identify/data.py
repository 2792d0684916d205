r"""Measured force histories for identification: reading, validating, building.

A `ForceHistory` is one test: a displacement history $x(t)$ [m] imposed at coil current
(or, for `jaxmr.hysteresis.SpencerBoucWen`, command voltage) $i(t)$, and the force $F(t)$
[N] measured against it, as from a servo-hydraulic test machine (the seeds' MTS tests) or
from the virtual rig `jaxmr.rig.prescribed_motion` (`from_history`, `synthetic`). Several histories
(tests at several currents) are fitted jointly by passing a list to `jaxmr.identify.fit`.

`read_csv` reads one history from a CSV file with a header row naming the columns
`time` [s], `displacement` [m], `force` [N], `current` [A or V] and optionally `velocity`
[m/s] (other names through `columns=`); any further columns are ignored. Every check
raises `ValueError` naming the file, the column and the row.
"""

from __future__ import annotations

import csv
import pathlib

import equinox as eqx
import numpy as np

from ..rig import prescribed_motion

MIN_ROWS = 4
"""The fewest samples a history may have."""

COLUMNS = ("time", "displacement", "force", "current")
"""The required CSV columns (the keys of `read_csv`'s `columns`)."""


class ForceHistory(eqx.Module):
    """One measured (or simulated) force history on its time grid.

    **Fields** (NumPy float64 arrays of shape `(N,)`):
    - `t` [s]: strictly increasing sample times.
    - `x` [m]: displacement; `v` [m/s]: velocity (given, or the second-order finite
      difference of `x`).
    - `current` [A, or V for `SpencerBoucWen`]: the input at each sample.
    - `force` [N]: the measured force against the motion.
    - `name`: a label (file name or given), used in reports.
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    current: np.ndarray
    force: np.ndarray
    name: str = eqx.field(static=True, default="history")

    @property
    def size(self) -> int:
        """The number of samples N."""
        return int(self.t.shape[0])


def _finite_difference(t, x):
    """Second-order finite-difference derivative of `x` on the (non-uniform) grid `t`."""
    return np.gradient(x, t, edge_order=2)


def _check(arrays, where):
    """Validate the columns of one history (shapes, NaNs, monotone time, row count)."""
    n = None
    for col, arr in arrays.items():
        if arr.ndim != 1:
            raise ValueError(f"{where}: {col} must be 1-D; got shape {arr.shape}")
        if n is None:
            n = arr.shape[0]
        elif arr.shape[0] != n:
            raise ValueError(
                f"{where}: {col} has {arr.shape[0]} samples, time has {n}; they must match"
            )
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise ValueError(
                f"{where}: {col} has {bad.size} NaN or infinite value(s), first at row "
                f"{bad[0]}; remove or interpolate them"
            )
    if n < MIN_ROWS:
        raise ValueError(f"{where}: needs at least {MIN_ROWS} samples; got {n}")
    dt = np.diff(arrays["time"])
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        k = bad[0] + 1
        raise ValueError(
            f"{where}: time must be strictly increasing; row {k} has t = "
            f"{arrays['time'][k]:.9g} s after {arrays['time'][k - 1]:.9g} s"
        )


def from_arrays(t, x, force, current, *, v=None, name="history") -> ForceHistory:
    """A `ForceHistory` from arrays: `t` [s], `x` [m], `force` [N], `current` [A or V]
    (a scalar or one value per sample), `v` [m/s] (default: the finite difference of `x`).

    **Raises:** `ValueError` for mismatched lengths, NaNs, non-increasing time or fewer
    than `MIN_ROWS` samples."""
    return _build(t, x, force, current, v, name, name)


def _build(t, x, force, current, v, name, where):
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    force = np.asarray(force, dtype=np.float64)
    current = np.asarray(current, dtype=np.float64)
    if current.ndim == 0:
        current = np.full(t.shape, float(current))
    cols = {"time": t, "displacement": x, "force": force, "current": current}
    if v is not None:
        cols["velocity"] = np.asarray(v, dtype=np.float64)
    _check(cols, where)
    vel = cols["velocity"] if v is not None else _finite_difference(t, x)
    return ForceHistory(t=t, x=x, v=vel, current=current, force=force, name=name)


def from_history(history, *, force=None, name="rig") -> ForceHistory:
    """A `ForceHistory` from a `jaxmr.rig.RigHistory` (its `t, x, v, current` and, unless
    `force` [N] is given — e.g. with added noise — its `force`)."""
    f = history.force if force is None else force
    return from_arrays(np.asarray(history.t), np.asarray(history.x), np.asarray(f),
                       np.asarray(history.current), v=np.asarray(history.v), name=name)  # fmt: skip


def synthetic(model, motion, currents, *, noise=0.0, seed=0, engine=None) -> list:
    """Force histories of `model` on the rig, one per input, with Gaussian force noise.

    **Arguments:**
    - `model`: a damper or hysteresis model; `motion`: a `jaxmr.rig.Motion`.
    - `currents`: the inputs [A, or V for `SpencerBoucWen`], one history each (named
      after them).
    - `noise`: noise standard deviation as a fraction of each history's force std [-];
      `seed`: the NumPy seed of the noise; `engine`: the rig engine (default
      `jaxmr.rig.default_engine`).
    """
    rng = np.random.default_rng(seed)
    out = []
    for i in currents:
        h = prescribed_motion(model, motion.t, motion.x, i, v=motion.v, engine=engine)
        f = np.asarray(h.force)
        noisy = f + float(noise) * np.std(f) * rng.standard_normal(f.shape)
        out.append(from_history(h, force=noisy, name=f"{float(i):g}"))
    return out


def read_csv(path, *, columns=None, name=None) -> ForceHistory:
    """Read one force history from the CSV file `path` (a header row, then numbers).

    **Arguments:**
    - `path`: the file.
    - `columns`: a dict renaming the expected columns, e.g. `{"force": "F_N"}`; keys are
      `time`, `displacement`, `force`, `current`, `velocity`. Header names are matched
      after stripping spaces, case-insensitively.
    - `name`: the history's label (default: the file name).

    **Raises:** `ValueError` (naming file, column and row) for a missing column, a value
    that is not a number, NaN or infinite values, non-increasing time, or fewer than
    `MIN_ROWS` rows.
    """
    path = pathlib.Path(path)
    names = {c: c for c in (*COLUMNS, "velocity")}
    unknown = set(columns or {}) - set(names)
    if unknown:
        raise ValueError(f"unknown column key(s) {sorted(unknown)}; valid: {sorted(names)}")
    names.update(columns or {})
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f"{path}: empty file; expected a header row {', '.join(COLUMNS)}")
    header = [h.strip().lower() for h in rows[0]]
    where = {}
    for key, col in names.items():
        if col.strip().lower() in header:
            where[key] = header.index(col.strip().lower())
    missing = [names[c] for c in COLUMNS if c not in where]
    if missing:
        raise ValueError(
            f"{path}: missing column(s) {', '.join(missing)}; the header has "
            f"{', '.join(h for h in header if h) or 'no names'}"
        )
    body = [r for r in rows[1:] if any(c.strip() for c in r)]
    data = {}
    for key, k in where.items():
        values = np.empty(len(body))
        for row, r in enumerate(body):
            try:
                values[row] = float(r[k])
            except (ValueError, IndexError):
                cell = r[k] if k < len(r) else "<missing>"
                raise ValueError(
                    f"{path}: column {names[key]}, data row {row}: {cell!r} is not a number"
                ) from None
        data[key] = values
    label = path.name if name is None else name
    return _build(data["time"], data["displacement"], data["force"], data["current"],
                  data.get("velocity"), label, str(path))


def write_csv(path, history: ForceHistory) -> None:
    """Write `history` as a CSV readable by `read_csv` (columns time, displacement,
    velocity, current, force; SI units)."""
    table = np.stack([history.t, history.x, history.v, history.current, history.force], 1)
    np.savetxt(path, table, delimiter=",", header="time,displacement,velocity,current,force",
               comments="", fmt="%.12g")  # fmt: skip


def as_list(data) -> list[ForceHistory]:
    """`data` (one `ForceHistory` or a sequence of them) as a non-empty list."""
    items = [data] if isinstance(data, ForceHistory) else list(data)
    if not items or not all(isinstance(d, ForceHistory) for d in items):
        raise ValueError("data must be a ForceHistory or a non-empty sequence of them "
                         "(jaxmr.identify.read_csv / from_arrays / from_history)")  # fmt: skip
    return items
