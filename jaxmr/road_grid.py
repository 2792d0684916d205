"""The grid of random ISO 8608 roads that a design is trained on and a study runs over.

A `RoadGrid` names every road class × speed × realisation once; `RoadGrid.roads(key)` builds
the batched `jaxmr.roads.Road` of it (one random phase set per road, all roads of the same
length and sample step, so the batch has one leading axis). The defaults are the main design
job's training grid: ISO 8608 classes B, C and D at 10, 20 and 30 m/s, 12 roads of 10 s per
cell (108 roads) sampled every 2 ms. `RoadGrid.heldout()` is the grid a design is judged
on: other random phases, a rougher class and speeds between the trained ones.

2 ms samples resolve what the comfort metric weighs: the Nyquist frequency, 250 Hz, is
above the Wk weighting's 100 Hz band limit and above the highest road frequency of ISO 8608
(2.83 cycles/m) up to 88 m/s; against 1 ms samples of the same roads the NDS-MRD + skyhook
comfort moved by at most 0.19 % (12 roads, classes B–D, 10 and 30 m/s). `jaxmr design`,
`jaxmr.design.default_problem`, `jaxmr study` and `jaxmr.study` all start from it.
"""

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

from . import roads as _roads
from ._validation import check_positive, check_positive_int


@dataclasses.dataclass(frozen=True)
class RoadGrid:
    """Every ISO 8608 class × speed × realisation, each road one random phase set.

    **Fields** (configuration: they set the batch shape and the number of samples, so they
    are plain Python values, not traced):
    - `classes`: ISO 8608 class letters 'A'…'H' (case and surrounding spaces ignored).
    - `speeds`: vehicle speeds [m/s], each finite and > 0.
    - `realisations`: random phase sets per cell (class, speed), an integer ≥ 1.
    - `duration` [s], `dt` [s]: road length and sample step.
    - `seed`: integer; `roads()` draws its phases from `jax.random.key(seed)`.

    **Raises:** `ValueError` naming the bad field.
    """

    classes: tuple = ("B", "C", "D")
    speeds: tuple = (10.0, 20.0, 30.0)
    realisations: int = 12
    duration: float = 10.0
    dt: float = 2e-3
    seed: int = 0

    def __post_init__(self):
        classes = tuple(self.classes)
        if not classes:
            raise ValueError("classes must name at least one ISO 8608 class")
        for c in classes:
            if not isinstance(c, str) or c.strip().upper() not in _roads.ISO8608_CLASSES:
                raise ValueError(f"classes must be ISO 8608 class letters 'A'…'H'; got {c!r}")
        speeds = tuple(float(v) for v in self.speeds)
        if not speeds or any(not (v > 0 and math.isfinite(v)) for v in speeds):
            raise ValueError(
                f"speeds must be a non-empty list of positive speeds (m/s); got {speeds}"
            )
        check_positive_int("realisations", self.realisations)
        check_positive("duration", self.duration, unit="s")
        check_positive("dt", self.dt, unit="s")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise ValueError(f"seed must be an integer; got {self.seed!r}")
        for name, value in (
            ("classes", tuple(c.strip().upper() for c in classes)),
            ("speeds", speeds),
            ("realisations", int(self.realisations)),
            ("duration", float(self.duration)),
            ("dt", float(self.dt)),
            ("seed", int(self.seed)),
        ):
            object.__setattr__(self, name, value)

    @property
    def shape(self):
        """(number of classes, number of speeds, realisations)."""
        return (len(self.classes), len(self.speeds), self.realisations)

    @property
    def size(self):
        """Number of roads in the grid."""
        return math.prod(self.shape)

    def updated(self, **options):
        """This grid with every field given in `options` that is not `None` replaced."""
        return dataclasses.replace(self, **{k: v for k, v in options.items() if v is not None})

    def heldout(self, minimum=200):
        """The grid a design trained on this one is judged on: the next rougher ISO 8608
        class added (none beyond 'H'), the speeds midway between the trained ones added,
        random phases from `seed + 1`, and enough realisations per cell for at least
        `minimum` roads (same duration and step)."""
        letters = "".join(_roads.ISO8608_CLASSES)
        classes = list(self.classes)
        roughest = max(letters.index(c) for c in classes)
        if roughest + 1 < len(letters):
            classes.append(letters[roughest + 1])
        trained = sorted(self.speeds)
        middle = {0.5 * (a + b) for a, b in zip(trained, trained[1:], strict=False)}
        speeds = sorted(set(trained) | middle)
        cells = len(classes) * len(speeds)
        return dataclasses.replace(self, classes=tuple(classes), speeds=tuple(speeds),
                                   realisations=max(1, math.ceil(minimum / cells)),
                                   seed=self.seed + 1)  # fmt: skip

    def cells(self, key=None):
        """Each road's random key, ISO 8608 roughness [m³] and speed [m/s], as three arrays
        of length `size` in the order of `roads` (the keys split from `key`, default
        `jax.random.key(seed)`): a slice of them is a slice of the grid's roads
        (`synthesise`), so a long study builds its roads a chunk at a time."""
        key = jax.random.key(self.seed) if key is None else key
        n = self.realisations
        cells = [(c, v) for c in self.classes for v in self.speeds for _ in range(n)]
        keys = jax.random.split(key, len(cells))
        roughness = jnp.asarray([_roads.iso8608_roughness(c) for c, _ in cells])
        return keys, roughness, jnp.asarray([v for _, v in cells])

    def roads(self, key=None):
        """The batched `Road` of the grid (leading axis of `size`, class-major, then speed,
        then realisation), one random phase set each, drawn from `key` (default
        `jax.random.key(seed)`)."""
        return synthesise(*self.cells(key), self.duration, self.dt)


def synthesise(keys, roughness, speeds, duration, dt):
    """The batched `Road` of the roads `(keys, roughness, speeds)` (from `RoadGrid.cells`,
    or a slice of them), each `duration` [s] long, sampled every `dt` [s]; traceable in
    the three arrays (`duration` and `dt` set the shape)."""

    def one(k, g, v):
        return _roads.iso8608(g, speed=v, duration=duration, dt=dt, key=k)

    return jax.vmap(one)(keys, roughness, speeds)
