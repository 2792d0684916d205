r"""How a piston valve obtains its pole flux densities $B(x, i)$ and its field force.

A `jaxmr.dampers.piston.PistonValve` evaluates its pole fields through its `field` model:

- `CircuitField()`: solve the valve's nonlinear magnetic circuit at every evaluation
  (exact; one Newton solve per call).
- `TabulatedField(travel_limit, current_limit, n_travel, n_current)`: the grid settings of
  a table. `PistonValve.prepare()` solves the circuit once on that grid, from the valve's
  geometry at that moment, and returns the valve with a `FieldTable`. An unprepared
  `TabulatedField` refuses to be evaluated (`ValueError`): building a table at every
  evaluation would be slow, and a table kept from an earlier geometry would be wrong.
- `FieldTable`: the prepared table, cubic in both axes, odd in current and extrapolated
  along its last slope beyond the current limit.
- `TabulatedForce(travel_limit, current_limit, velocity_limit, n_travel, n_current,
  n_velocity)`: the grid settings of a force surface. `PistonValve.prepare()` builds a
  `ForceSurface`: the valve's exact field force $F(x, v, i)$ (the slice sum of
  `PistonValve.slice_force`, seal friction excluded) on a grid in travel × the stretched
  velocity $w = \operatorname{asinh}(v/v_s)$ × a stretched current, with its exact
  derivatives at every node.

**Fit check.** Every prepared field model also answers `fit(valve, x, current, margin)`:
the *fit ratio* of the evaluation (at most 1 inside the ranges its force was fitted or
tabulated on) and whether the magnetic circuit solve behind it converged. The ratio is the
largest pole $|B|$ over the fluid yield law's fitted range (`PolynomialYield.b_max`, times
`1 + margin`; beyond it the yield stress is held flat) and, for a table, $|i|$ over the
table's `current_limit` (beyond it the table is extrapolated). The circuit field solves at
each evaluation and reports that solve; a table reports whether every node solve of its
construction converged (`unconverged_nodes`). `PistonValve.field_check` passes it to
`jaxmr.simulate` and `jaxmr.rig.prescribed_motion`.

A vehicle simulation evaluates the damper millions of times, so the engines use a table
(the force surface is the fastest: one row gather and a few multiply-adds per
evaluation); the exact solve serves design studies and checks. Both tables are built
inside the traced computation from the valve's geometry at that moment, so gradients with
respect to every design parameter flow through their construction.
"""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp

from .._fields import AbstractModel, FloatLike, nonnegative, positive, quantity
from .._numerics import CATMULL_ROM_MONOMIALS, HERMITE_MONOMIALS, catmull_rom, tricubic_monomial

if TYPE_CHECKING:
    from .piston import PistonValve

FIELD_FIT_MARGIN = 0.05
"""Relative margin beyond the yield law's fitted field range that the fit check allows
(the law's cap at `b_max` is smooth, `jaxmr.fluids.PolynomialYield`)."""


def field_ratio(valve: PistonValve, b, margin=FIELD_FIT_MARGIN):
    """The largest |B| of the flux densities `b` [T] over the yield law's fitted range of
    `valve`'s fluid (`b_max` times `1 + margin`) [-]; 0 for a law without a fitted range
    (`SaturatingYield`)."""
    b_max = getattr(valve.fluid.yield_law, "b_max", None)
    peak = jnp.max(jnp.abs(b))
    if b_max is None:
        return jnp.zeros_like(peak)
    return peak / (b_max * (1.0 + margin))


class AbstractFieldModel(AbstractModel):
    """How a `PistonValve` evaluates its pole flux densities (module docstring)."""

    @abc.abstractmethod
    def flux_density(self, valve: PistonValve, x, current):
        """Flux density B [T] in the gap slices of both poles, shape
        `(2, valve.slices_per_pole)`, at travel `x` [m] and effective current [A]."""

    @abc.abstractmethod
    def field_force(self, valve: PistonValve, x, v, current):
        """The valve's field force [N] (no seal friction) at travel `x` [m], velocity `v`
        [m/s] and effective current `current` [A]."""

    @abc.abstractmethod
    def prepare(self, valve: PistonValve) -> AbstractFieldModel:
        """This field model ready for many evaluations of `valve`."""

    @abc.abstractmethod
    def fit(self, valve: PistonValve, x, current, margin=FIELD_FIT_MARGIN):
        """`(ratio, converged)` at travel `x` [m] and effective current `current` [A]
        (scalars): the fit ratio [-] (at most 1 inside the fitted ranges) and whether the
        circuit solve behind the field converged (module docstring)."""


class CircuitField(AbstractFieldModel):
    """Solve the nonlinear magnetic circuit at every evaluation (no settings)."""

    def flux_density(self, valve, x, current):
        return valve.solved_flux_density(x, current)

    def field_force(self, valve, x, v, current):
        return valve.slice_force(x, v, self.flux_density(valve, x, current))

    def prepare(self, valve):
        """Nothing to prepare: the circuit is solved at each evaluation."""
        return self

    def fit(self, valve, x, current, margin=FIELD_FIT_MARGIN):
        """The field ratio of the solved field and whether this solve converged."""
        b, converged = valve.solved_field(x, current)
        return field_ratio(valve, b, margin), converged


class FieldTable(AbstractFieldModel):
    r"""Pole flux densities $B(x, i)$ tabulated on a uniform grid, cubic in both axes.

    The grid spans travel $x \in [-x_{max}, x_{max}]$ and effective current
    $i \in [0, i_{max}]$; Catmull–Rom cubics ($C^1$) interpolate in $x$ then $i$, and
    travel outside the grid is clamped. What is tabulated is the secant $B/i$ (at
    $i = 0$ its limit $\partial B/\partial i$), which varies slowly where the fluid's
    permeability falls with the field, so $B = i \cdot (B/i)$ keeps the steep low-current
    rise exact in form. Outside the current grid the map follows the circuit's symmetry
    and saturation: it is odd in current, $B(x, -i) = -B(x, i)$ (the circuit is linear in
    the sign of $N i$), and beyond $i_{max}$ it continues along the tangent at $i_{max}$
    (the saturated slope), not along the secant. Built by `TabulatedField.prepare` (from a
    valve's geometry at that moment: edit the valve, then prepare it again).

    The current nodes are uniform in $i$, or, with a `current_scale` $i_s$, uniform in
    $\operatorname{asinh}(i/i_s)$ (the nodes of a `ForceSurface`, whose table reuses the
    surface's own node solves).

    **Fields:** `travel_limit` $x_{max}$ [m], `current_limit` $i_{max}$ [A], `values`
    [T/A] (the secant B/i) of shape `(n_travel, n_current, 2, slices_per_pole)`,
    `unconverged_nodes` [-] (how many node solves of its construction did not converge),
    `current_scale` $i_s$ [A] (`None`: uniform current nodes).
    """

    travel_limit: FloatLike = positive(unit="m")
    current_limit: FloatLike = positive(unit="A")
    values: FloatLike = quantity(unit="T/A")
    unconverged_nodes: FloatLike = nonnegative(0.0)
    current_scale: FloatLike | None = positive(None, "A")

    def _current_coordinate(self, size):
        """The current grid coordinate (0 … n_current − 1) of `size` = |i| [A]."""
        n_i = self.values.shape[1]
        if self.current_scale is None:
            return size * ((n_i - 1) / self.current_limit)
        u_max = jnp.arcsinh(self.current_limit / self.current_scale)
        return jnp.arcsinh(size / self.current_scale) * ((n_i - 1) / u_max)

    def flux_density(self, valve, x, current):
        n_x, n_i = self.values.shape[:2]
        u = (x + self.travel_limit) * ((n_x - 1) / (2.0 * self.travel_limit))
        size = jnp.abs(current)
        secants = catmull_rom(self.values, u)  # (n_current, 2, slices) at this travel
        inside = current * catmull_rom(secants, self._current_coordinate(size))
        # beyond i_max: the tangent dB/di = s + i ds/di at i_max (the end slope of the
        # secant's Catmull-Rom is the one-sided difference over the last node step)
        step = self.current_limit - _current_node(self.current_limit, n_i, self.current_scale,
                                                  n_i - 2)  # fmt: skip
        end = self.current_limit * secants[-1]
        tangent = secants[-1] + self.current_limit * (secants[-1] - secants[-2]) / step
        beyond = jnp.sign(current) * (end + tangent * (size - self.current_limit))
        return jnp.where(size > self.current_limit, beyond, inside)

    def field_force(self, valve, x, v, current):
        return valve.slice_force(x, v, self.flux_density(valve, x, current))

    def prepare(self, valve):
        """Already prepared: the table itself."""
        return self

    def fit(self, valve, x, current, margin=FIELD_FIT_MARGIN):
        """The field ratio of the tabulated field, or |i| over `current_limit` if larger
        (beyond it the map is extrapolated); converged when every node solve was."""
        ratio = jnp.maximum(field_ratio(valve, self.flux_density(valve, x, current), margin),
                            jnp.abs(current) / self.current_limit)  # fmt: skip
        return ratio, self.unconverged_nodes == 0


class TabulatedField(AbstractFieldModel):
    """Grid settings of a field table (module docstring): `travel_limit` [m] and
    `current_limit` [A] bound the grid, `n_travel` and `n_current` (static ints ≥ 2) are
    its sizes. `prepare(valve)` builds the `FieldTable`."""

    travel_limit: FloatLike = positive(0.075, "m")
    current_limit: FloatLike = positive(3.0, "A")
    n_travel: int = eqx.field(static=True, default=31)
    n_current: int = eqx.field(static=True, default=16)

    def __check_init__(self):
        _check_sizes(self, ("n_travel", "n_current"))

    def flux_density(self, valve, x, current):
        raise _unprepared("TabulatedField")

    def field_force(self, valve, x, v, current):
        raise _unprepared("TabulatedField")

    def fit(self, valve, x, current, margin=FIELD_FIT_MARGIN):
        raise _unprepared("TabulatedField")

    def prepare(self, valve):
        """The `FieldTable` of `valve`: one batched circuit solve on the grid (compiled
        once per valve structure), differentiable with respect to every parameter of the
        valve."""
        return _solve_table(self, valve)


def _unprepared(kind):
    return ValueError(
        f"this PistonValve's field is a {kind} that has not been built: call "
        "valve.prepare() first (jaxmr.simulate and jaxmr.rig.prescribed_motion do), "
        "or use field=CircuitField() for the exact solve at every evaluation"
    )


def _check_sizes(model, names):
    for name in names:
        n = getattr(model, name)
        if not isinstance(n, int) or n < 2:
            raise ValueError(f"{name} must be an integer ≥ 2; got {n!r}")


def _current_node(current_limit, n_current, current_scale, k):
    """The current [A] of node `k` (0 … n_current − 1) of a grid on [0, current_limit]:
    uniform, or uniform in asinh(i/current_scale) with a scale [A]."""
    fraction = k / (n_current - 1)
    if current_scale is None:
        return current_limit * fraction
    return current_scale * jnp.sinh(jnp.arcsinh(current_limit / current_scale) * fraction)


def _nodes(travel_limit, current_limit, n_travel, n_current, valve, current_scale=None):
    """Grid nodes (travels [m], currents [A]), the exact flux densities B [T] and their
    current slopes dB/di [T/A] there, shape `(n_travel, n_current, 2, slices)`, and the
    number of node solves that did not converge (a float). The currents are uniform, or
    uniform in asinh(i/current_scale) with a scale [A]."""
    xs = jnp.linspace(-travel_limit, travel_limit, n_travel)
    cs = _current_node(current_limit, n_current, current_scale, jnp.arange(n_current))

    def solve(x, i):
        return jax.jvp(lambda c: valve.solved_field(x, c), (i,), (jnp.ones_like(i),),
                       has_aux=True)  # fmt: skip

    b, slope, converged = jax.vmap(jax.vmap(solve, (None, 0)), (0, None))(xs, cs)
    return xs, cs, b, slope, jnp.sum(~converged).astype(b.dtype)


def _table(travel_limit, current_limit, cs, b, slope, unconverged, current_scale=None):
    """The `FieldTable` of the node solves: secants B/i, dB/di at i = 0."""
    positive_i = cs[None, :, None, None] > 0
    secants = jnp.where(positive_i, b / jnp.where(positive_i, cs[None, :, None, None], 1.0),
                        slope)  # fmt: skip
    return FieldTable(travel_limit, current_limit, secants, unconverged, current_scale)


@eqx.filter_jit
def _solve_table(grid: TabulatedField, valve: PistonValve) -> FieldTable:
    """The secants B/i of `valve` on the grid of `grid` (`FieldTable`)."""
    _, cs, b, slope, unconverged = _nodes(grid.travel_limit, grid.current_limit,
                                          grid.n_travel, grid.n_current, valve)  # fmt: skip
    return _table(grid.travel_limit, grid.current_limit, cs, b, slope, unconverged)


class ForceSurface(AbstractFieldModel):
    r"""The valve's field force $F(x, v, i)$ [N] tabulated from the exact slices, read with
    one row gather per evaluation.

    **Grid.** Travel $x \in [-x_{max}, x_{max}]$, uniform, clamped outside. Current in the
    stretched coordinate $u = \operatorname{asinh}(|i|/i_s)$, uniform on
    $[0, \operatorname{asinh}(i_{max}/i_s)]$: the force is even in current (the yield
    stress is even in $B$, and $B$ odd in $i$), and the nodes are dense at low current,
    where the yield law's smoothed $|B|$ bends the force sharply; beyond $i_{max}$ the
    force stays at its value at $i_{max}$ (keep the grid's `current_limit` at or above the
    controller's `max_current`). Velocity in $w = \operatorname{asinh}(v/v_s)$ on
    $[-w_{max}, w_{max}]$, $w_{max} = \operatorname{asinh}(v_{max}/v_s)$, with $v_s$ the
    valve's `velocity_smoothing`: dense in the pre-yield band $|v| \lesssim v_s$ where the
    force turns, sparse at speed, where it is nearly linear plus quadratic; beyond
    $\pm v_{max}$ the force continues along its edge tangent in $v$.

    **Read.** Every node holds $F$, $\partial F/\partial w$, $\partial F/\partial u$ and
    $\partial^2 F/\partial w\,\partial u$ (per grid step; exact forward-mode derivatives of
    the construction); the interpolant is a bicubic Hermite in $(w, u)$ and a Catmull–Rom
    cubic in $x$ (`jaxmr._numerics.cubic_hermite`), a tricubic in each cell. Its 64
    monomial coefficients are computed once per surface, at construction, and stored per
    cell in one contiguous row, so the read is one row gather and a Horner evaluation in
    each axis (`jaxmr._numerics.tricubic_monomial`). Reading the $4 \times 2 \times 2
    \times 4$ node block of the cell and interpolating it at every evaluation gives the
    same interpolant, to rounding, and ran the NDS-MRD path at 0.6× the speed (the quarter
    car of `benchmarks/engines.py` with skyhook, batch 64, float32, when this layout
    replaced it). Built by `TabulatedForce.prepare`; `table` (the `FieldTable` of the same
    node solves, on the surface's travel × stretched-current grid) answers `flux_density`.

    **Fit check** (`fit`): `peak_field` holds the largest pole $|B|$ of every node,
    read bilinearly in $(x, u)$ in the cell the force read uses (exact at the nodes), so
    the check costs a 2 × 2 gather.

    **Fields:** `table` (`FieldTable`), `current_scale` $i_s$ [A], `velocity_scale` $v_s$
    [m/s], `velocity_limit` $v_{max}$ [m/s], `coefficients` [N] of shape
    `(n_travel − 1, n_current − 1, n_velocity − 1, 4, 4, 4)` (per cell, the coefficient
    of $s_x^p s_w^q s_u^r$ at `[..., p, q, r]`, $s$ the cell's local coordinates),
    `peak_field` [T] of shape `(n_travel, n_current)`,
    `unconverged_nodes` [-] (node solves of its construction that did not converge).
    """

    table: FieldTable
    current_scale: FloatLike = positive(unit="A")
    velocity_scale: FloatLike = positive(unit="m/s")
    velocity_limit: FloatLike = positive(unit="m/s")
    coefficients: FloatLike = quantity(unit="N")
    peak_field: FloatLike = nonnegative(unit="T")
    unconverged_nodes: FloatLike = nonnegative(0.0)

    def flux_density(self, valve, x, current):
        return self.table.flux_density(valve, x, current)

    def _cells(self, x, current):
        """Cell indices and fractions of the travel and current axes at `x` [m] and
        `current` [A] (both clamped to the grid)."""
        n_x, n_i = self.peak_field.shape
        x_max, i_max = self.table.travel_limit, self.table.current_limit
        ix, fx = _cell(jnp.clip((x + x_max) * ((n_x - 1) / (2.0 * x_max)), 0.0, n_x - 1.0), n_x)
        u_max = jnp.arcsinh(i_max / self.current_scale)
        u = jnp.arcsinh(jnp.minimum(jnp.abs(current), i_max) / self.current_scale)
        ii, fi = _cell(u * ((n_i - 1) / u_max), n_i)
        return ix, fx, ii, fi

    def field_force(self, valve, x, v, current):
        n_w = self.coefficients.shape[2] + 1
        ix, fx, ii, fi = self._cells(x, current)
        w_max = jnp.arcsinh(self.velocity_limit / self.velocity_scale)
        v_in = jnp.clip(v, -self.velocity_limit, self.velocity_limit)
        w = jnp.arcsinh(v_in / self.velocity_scale)
        iw, fw = _cell((w + w_max) * ((n_w - 1) / (2.0 * w_max)), n_w)
        # the cell's tricubic (coefficients indexed x power, w power, u power)
        f, df = tricubic_monomial(self.coefficients[ix, ii, iw], fx, fw, fi)
        # beyond the velocity grid: the edge tangent dF/dv = dF/dw / (v_s cosh w_max), with
        # v_s cosh w_max = sqrt(v_s² + v_max²) (a constant of the surface)
        edge = jnp.sqrt(self.velocity_scale**2 + self.velocity_limit**2)
        dfdv = df * ((n_w - 1) / (2.0 * w_max)) / edge
        return f + jnp.where(v == v_in, 0.0, dfdv * (v - v_in))

    def prepare(self, valve):
        """Already prepared: the surface itself."""
        return self

    def fit(self, valve, x, current, margin=FIELD_FIT_MARGIN):
        """The field ratio of `peak_field` (bilinear), or |i| over the current limit if
        larger (beyond it the surface holds its edge value); converged when every node
        solve of the surface and of its table was."""
        ix, fx, ii, fi = self._cells(x, current)
        p = jax.lax.dynamic_slice(self.peak_field, (ix, ii), (2, 2))
        along_i = p[:, 0] + fi * (p[:, 1] - p[:, 0])
        peak = along_i[0] + fx * (along_i[1] - along_i[0])
        ratio = jnp.maximum(field_ratio(valve, peak, margin),
                            jnp.abs(current) / self.table.current_limit)  # fmt: skip
        return ratio, (self.unconverged_nodes == 0) & (self.table.unconverged_nodes == 0)


def _cell(u, n):
    """Cell index (0 … n − 2) and fraction of the grid coordinate `u` (not clamped)."""
    i = jnp.clip(jnp.floor(u).astype(jnp.int32), 0, n - 2)
    return i, u - i.astype(u.dtype)


class TabulatedForce(AbstractFieldModel):
    """Grid settings of a force surface (`ForceSurface`): `travel_limit` [m],
    `current_limit` [A] and `velocity_limit` [m/s] bound the grid, `current_scale` [A]
    stretches its current axis; `n_travel`, `n_current` and `n_velocity` (static ints ≥ 2)
    are its sizes. `prepare(valve)` builds the `ForceSurface`. The defaults keep the
    comfort metric of a quarter car with skyhook within 0.1 % of the exact slices on ISO
    8608 class C and D roads (`tests/test_force_surface.py`)."""

    travel_limit: FloatLike = positive(0.075, "m")
    current_limit: FloatLike = positive(3.0, "A")
    velocity_limit: FloatLike = positive(5.0, "m/s")
    current_scale: FloatLike = positive(0.3, "A")
    n_travel: int = eqx.field(static=True, default=31)
    n_current: int = eqx.field(static=True, default=24)
    n_velocity: int = eqx.field(static=True, default=49)

    def __check_init__(self):
        _check_sizes(self, ("n_travel", "n_current", "n_velocity"))

    def flux_density(self, valve, x, current):
        raise _unprepared("TabulatedForce")

    def field_force(self, valve, x, v, current):
        raise _unprepared("TabulatedForce")

    def fit(self, valve, x, current, margin=FIELD_FIT_MARGIN):
        raise _unprepared("TabulatedForce")

    def prepare(self, valve):
        """The `ForceSurface` of `valve`: the circuit solved at every travel × current node,
        then the exact slice force and its derivatives at every node (compiled once per
        valve structure), differentiable with respect to every parameter of the valve."""
        return _solve_surface(self, valve)


@eqx.filter_jit
def _solve_surface(grid: TabulatedForce, valve: PistonValve) -> ForceSurface:
    """The force surface of `valve` on the grid of `grid` (`ForceSurface`)."""
    x_max, i_max, i_s = grid.travel_limit, grid.current_limit, grid.current_scale
    xs, cs, b, slope, unconverged = _nodes(x_max, i_max, grid.n_travel, grid.n_current,
                                           valve, i_s)  # fmt: skip
    peak = jnp.max(jnp.abs(b), axis=(-2, -1))
    scale = valve.velocity_smoothing
    w_max = jnp.arcsinh(grid.velocity_limit / scale)
    ws = jnp.linspace(-w_max, w_max, grid.n_velocity)
    h_w = ws[1] - ws[0]
    h_u = jnp.arcsinh(i_max / i_s) / (grid.n_current - 1)
    di_du = (i_s * jnp.cosh(jnp.arcsinh(cs / i_s)) * h_u)[None, :, None, None]
    table = _table(x_max, i_max, cs, b, slope, unconverged, i_s)
    slope = slope * di_du  # dB per grid step in u

    def node(x, b, db, w):
        def force_and_w_slope(bb):
            force = lambda ww: valve.slice_force(x, scale * jnp.sinh(ww), bb)
            return jax.jvp(force, (w,), (jnp.ones_like(w),))

        (f, f_w), (f_i, f_wi) = jax.jvp(force_and_w_slope, (b,), (db,))
        return jnp.stack([f, f_w * h_w, f_i, f_wi * h_w])

    at_w = jax.vmap(node, (None, None, None, 0))
    at_i = jax.vmap(at_w, (None, 0, 0, None))
    values = jax.vmap(at_i, (0, 0, 0, None))(xs, b, slope, ws)
    values = jnp.concatenate([2 * values[:1] - values[1:2], values,
                              2 * values[-1:] - values[-2:-1]])  # fmt: skip
    return ForceSurface(table, i_s, scale, grid.velocity_limit, _cell_coefficients(values),
                        peak, unconverged)  # fmt: skip


def _cell_coefficients(values):
    """The tricubic read's monomial coefficients in every cell (`ForceSurface`, "Read") from
    the node values `(n_x + 2, n_i, n_w, 4)`: (F, F_w, F_u, F_wu) per node, the travel axis
    padded by one linearly extrapolated row at each end."""
    n_x, n_i, n_w = values.shape[0] - 2, values.shape[1], values.shape[2]
    v = jnp.stack([values[a:a + n_x - 1] for a in range(4)], axis=3)  # 4 travel rows
    v = jnp.stack([v[:, b:b + n_i - 1] for b in range(2)], axis=4)  # 2 current nodes
    v = jnp.stack([v[:, :, c:c + n_w - 1] for c in range(2)], axis=5)  # 2 velocity nodes
    v = v.reshape(v.shape[:-1] + (2, 2))  # the node's 4 values as (u order, w order)
    rows = jnp.asarray(CATMULL_ROM_MONOMIALS, values.dtype)  # (travel row, power)
    nodes = jnp.asarray(HERMITE_MONOMIALS, values.dtype).reshape(2, 2, 4)  # (node, order, power)
    return jnp.einsum("...abcij,ap,cjq,bir->...pqr", v, rows, nodes, nodes)
