r"""How a piston valve obtains the flux density in its pole gaps, $B(x, i)$.

A `jaxmr.dampers.piston.PistonValve` evaluates its pole fields through its `field` model:

- `CircuitField()`: solve the valve's nonlinear magnetic circuit at every evaluation
  (exact; one Newton solve per call).
- `TabulatedField(travel_limit, current_limit, n_travel, n_current)`: the grid settings of
  a table. `PistonValve.prepare()` solves the circuit once on that grid, from the valve's
  geometry at that moment, and returns the valve with a `FieldTable`. An unprepared
  `TabulatedField` refuses to be evaluated (`ValueError`): building a table at every
  evaluation would be slow, and a table kept from an earlier geometry would be wrong.
- `FieldTable`: the prepared table, cubic in both axes.

A vehicle simulation evaluates the damper millions of times, so the engines use the table;
the exact solve serves design studies and checks.
"""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp

from .._fields import AbstractModel, FloatLike, positive, quantity
from .._numerics import catmull_rom

if TYPE_CHECKING:
    from .piston import PistonValve


class AbstractFieldModel(AbstractModel):
    """How a `PistonValve` evaluates its pole flux densities (module docstring)."""

    @abc.abstractmethod
    def flux_density(self, valve: PistonValve, x, current):
        """Flux density B [T] in the gap slices of both poles, shape
        `(2, valve.slices_per_pole)`, at travel `x` [m] and effective current [A]."""

    @abc.abstractmethod
    def prepare(self, valve: PistonValve) -> AbstractFieldModel:
        """This field model ready for many evaluations of `valve`."""


class CircuitField(AbstractFieldModel):
    """Solve the nonlinear magnetic circuit at every evaluation (no settings)."""

    def flux_density(self, valve, x, current):
        return valve.solved_flux_density(x, current)

    def prepare(self, valve):
        """Nothing to prepare: the circuit is solved at each evaluation."""
        return self


class FieldTable(AbstractFieldModel):
    r"""Pole flux densities $B(x, i)$ tabulated on a uniform grid, cubic in both axes.

    The grid spans travel $x \in [-x_{max}, x_{max}]$ and effective current
    $i \in [0, i_{max}]$; Catmull–Rom cubics ($C^1$) interpolate in $x$ then $i$, and
    inputs outside the grid are clamped. What is tabulated is the secant $B/i$ (at
    $i = 0$ its limit $\partial B/\partial i$), which varies slowly where the fluid's
    permeability falls with the field, so $B = i \cdot (B/i)$ keeps the steep low-current
    rise exact in form. Built by `TabulatedField.prepare` (from a valve's geometry at
    that moment: edit the valve, then prepare it again).

    **Fields:** `travel_limit` $x_{max}$ [m], `current_limit` $i_{max}$ [A], `values`
    [T/A] (the secant B/i) of shape `(n_travel, n_current, 2, slices_per_pole)`.
    """

    travel_limit: FloatLike = positive(unit="m")
    current_limit: FloatLike = positive(unit="A")
    values: FloatLike = quantity(unit="T/A")

    def flux_density(self, valve, x, current):
        n_x, n_i = self.values.shape[:2]
        u = (x + self.travel_limit) * ((n_x - 1) / (2.0 * self.travel_limit))
        w = current * ((n_i - 1) / self.current_limit)
        return current * catmull_rom(catmull_rom(self.values, u), w)

    def prepare(self, valve):
        """Already prepared: the table itself."""
        return self


class TabulatedField(AbstractFieldModel):
    """Grid settings of a field table (module docstring): `travel_limit` [m] and
    `current_limit` [A] bound the grid, `n_travel` and `n_current` (static ints ≥ 2) are
    its sizes. `prepare(valve)` builds the `FieldTable`."""

    travel_limit: FloatLike = positive(0.075, "m")
    current_limit: FloatLike = positive(3.0, "A")
    n_travel: int = eqx.field(static=True, default=31)
    n_current: int = eqx.field(static=True, default=16)

    def __check_init__(self):
        for name in ("n_travel", "n_current"):
            n = getattr(self, name)
            if not isinstance(n, int) or n < 2:
                raise ValueError(f"{name} must be an integer ≥ 2; got {n!r}")

    def flux_density(self, valve, x, current):
        raise ValueError(
            "this PistonValve's field is a TabulatedField that has not been built: call "
            "valve.prepare() first (jaxmr.simulate and jaxmr.rig.prescribed_motion do), "
            "or use field=CircuitField() for the exact solve at every evaluation"
        )

    def prepare(self, valve):
        """The `FieldTable` of `valve`: one batched circuit solve on the grid (compiled
        once per valve structure), differentiable with respect to every parameter of the
        valve."""
        return _solve_table(self, valve)


@eqx.filter_jit
def _solve_table(grid: TabulatedField, valve: PistonValve) -> FieldTable:
    """The secants B/i of `valve` on the grid of `grid` (`FieldTable`)."""
    xs = jnp.linspace(-grid.travel_limit, grid.travel_limit, grid.n_travel)
    cs = jnp.linspace(0.0, grid.current_limit, grid.n_current)[1:]

    def secants(x):
        b = jax.vmap(lambda i: valve.solved_flux_density(x, i))(cs)
        zero = jnp.zeros((), dtype=cs.dtype)
        slope0 = jax.jvp(lambda i: valve.solved_flux_density(x, i), (zero,), (zero + 1,))[1]
        return jnp.concatenate([slope0[None], b / cs[:, None, None]])

    return FieldTable(grid.travel_limit, grid.current_limit, jax.vmap(secants)(xs))
