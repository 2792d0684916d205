r"""The main job's design problem: the NDS-MRD and its skyhook controller on a quarter car.

A passenger quarter car (`jaxmr.QuarterCar()`) with the displacement-sensitive MR damper of
seed 000 (`jaxmr.dampers.DisplacementSensitive`) commanded by a smoothed skyhook controller,
designed for the expected ISO 2631-1 Wk-weighted RMS sprung acceleration over random ISO
8608 roads (`jaxmr.road_grid.RoadGrid`, by default classes B–D at 10, 20 and 30 m/s),
subject to road holding, stroke, force-window, fluid-saturation, coil-power and coil-fill
limits (`Limits`). `default_problem()` builds it; `jaxmr design` optimises it.

**Simulation.** Each design's valve is built exactly (its circuit solved, its slices exact)
into a force surface F(x, v, i) (`PistonValve.force_surface`, differentiable through its
construction) that the scan only interpolates, and integrated with `TRAINING_SUBSTEPS`
RK4 steps per 2 ms road sample. That is beyond RK4's linear stability bound in the
valve's pre-yield band at full current (`stable_substeps` asks for 5), but the band is
narrow (|v| below the velocity smoothing): a step's overshoot leaves it, where the slope is
small, so the error stays bounded. Against 5 sub-steps the comfort moved by at most 0.04 %
at the initial design and 0.27 % near the strongest corner of the bounds (one step: 0.37 %
and 1.6 %); `tests/test_design.py` checks both within 0.5 %, and the report evaluates the
held-out comparison with the sub-steps `stable_substeps` asks for.

**Baselines.** `conventional_problem(problem)` is the same problem for the conventional
damper (the same valve in a straight bore, cone angle 0) with only its skyhook gain and
current limit free: `jaxmr design` optimises it by the same method on the same roads, so
the reported gain of the NDS-MRD is the geometry's, not the controller's. Its other five
parameters are held at their values (`NDSProblem.free`, an array), not removed: the
problem keeps the NDS-MRD problem's structure and runs on its compiled loss and gradient
(a problem of two parameters compiled its own, 15–25 s).

The seven design parameters (`nds_parameters`), SI units, angles in radians:

| name | unit | bounds | initial |
|---|---|---|---|
| `cylinder_gap` | m | 0.8–3.0 mm | 1.97 mm |
| `cone_angle` | rad | 0–2.4° | 1.56° |
| `pole_length` | m | 4–10 mm | 6 mm |
| `piston_radius` | m | 18–26 mm | 22 mm |
| `wire_diameter` | m | 0.25–0.8 mm | 0.384 mm |
| `skyhook_gain` | A·s/m | 1–60 | 20 |
| `max_current` | A | 0.5–3 | 2.5 |
"""

import dataclasses
import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import control
from .._fields import (
    AbstractModel,
    FloatLike,
    as_float_array,
    nonnegative,
    positive,
    unit_interval,
)
from .._validation import concrete
from ..dampers import Linear
from ..dampers.base import AbstractDamper
from ..engines import AbstractEngine, RK4Scan
from ..montecarlo import PASSIVE_DAMPING, nds_skyhook, stable_engine
from ..road_grid import RoadGrid
from ..roads import Road
from ..vehicles import AbstractVehicle, QuarterCar
from .problem import AbstractDesignProblem, BoundedParameters, System, with_reference_comfort


def nds_parameters():
    """The NDS-MRD design parameters: bounds and units (module docstring)."""
    return BoundedParameters.of(
        cylinder_gap=(0.8e-3, 3.0e-3, "m"),
        cone_angle=(0.0, math.radians(2.4), "rad"),
        pole_length=(4e-3, 10e-3, "m"),
        piston_radius=(18e-3, 26e-3, "m"),
        wire_diameter=(0.25e-3, 0.8e-3, "m"),
        skyhook_gain=(1.0, 60.0, "A·s/m"),
        max_current=(0.5, 3.0, "A"),
    )


def nds_initial_design():
    """The initial NDS-MRD design (the calibrated reference and its skyhook), physical
    values in the order of `nds_parameters`."""
    return (1.97e-3, math.radians(1.56), 6e-3, 22e-3, 0.384e-3, 20.0, 2.5)


class Limits(AbstractModel):
    """Constraint limits of the NDS-MRD problem (each reported as a normalised violation).

    - `tyre_load_ratio` [-]: RMS dynamic tyre load / static load, averaged over the roads,
      ≤ this (road holding; the roughest roads at speed exceed 1/3 with any damper).
    - `stroke` [m]: half stroke; 3 × RMS travel (a 3σ peak), averaged over the roads, ≤ it.
    - `reference_velocity` [m/s], `max_off_force`, `min_on_force` [N]: the force window at
      the stroke centre (seed 004 designs for 826–2150 N at 0.5 m/s; here the off-state
      force must stay below `max_off_force` and the on-state force at I_max reach
      `min_on_force`).
    - `fluid_saturation` [T]: mean gap B at I_max at the stroke end ≤ it (beyond the yield
      law's fitted range the fluid gives no more force).
    - `max_power` [W]: coil power R I_max² ≤ it.
    - `max_fill` [-]: the coil's copper fill ≤ this (the winding fits the window).
    """

    tyre_load_ratio: FloatLike = positive(0.45, "-")
    stroke: FloatLike = positive(0.06, "m")
    reference_velocity: FloatLike = positive(0.5, "m/s")
    max_off_force: FloatLike = positive(826.0, "N")
    min_on_force: FloatLike = positive(800.0, "N")
    fluid_saturation: FloatLike = positive(1.0, "T")
    max_power: FloatLike = positive(40.0, "W")
    max_fill: FloatLike = unit_interval(0.6, "-", open_low=True)


class NDSProblem(AbstractDesignProblem):
    """The NDS-MRD + skyhook design problem (module docstring; `AbstractDesignProblem`).

    **Fields:** `parameters`, `initial` (physical, `(n,)`), `vehicle`, `base_damper` (the
    reference NDS-MRD whose geometry the design edits), `base_controller` (its skyhook),
    `roads`, `heldout_roads`, `engine` (a `jaxmr.engines` engine), `limits` (`Limits`),
    `penalty` μ [-],
    `violation_smoothing` [-], `reference_comfort` J₀ [m/s²], `surface_size` (static: the
    force surface's travel × current × velocity sizes), `current_limit` [A] (static: the
    surface's upper current, at least the `max_current` bound), `sharded` (static),
    `free` (boolean, shape `(7,)`, default all `True`: the parameters the optimiser moves;
    the others stay at their `initial` value, which may lie on a bound, the loss's gradient
    with respect to them is exactly 0 and so is their comfort sensitivity; an array, so
    that a problem with other parameters held, such as `conventional_problem`'s, reuses
    the compiled loss and gradient), `reference_engine` (the engine of the report's
    held-out comparison; `None`: `engine`), `conventional_design` (shape `(2,)`: the
    skyhook gain [A·s/m] and current limit [A] of the conventional MR baseline, e.g.
    optimised by `conventional_problem`; `None`: the initial ones, which `default_problem`
    sets; an array, so that setting it keeps the problem's structure and the report's
    sensitivities reuse the compiled loss and gradient).
    """

    parameters: BoundedParameters
    initial: FloatLike = eqx.field(converter=as_float_array)
    vehicle: AbstractVehicle
    base_damper: AbstractDamper
    base_controller: control.Controller
    roads: Road
    heldout_roads: Road
    engine: AbstractEngine
    limits: Limits = eqx.field(default_factory=Limits)
    penalty: FloatLike = nonnegative(30.0, "-")
    violation_smoothing: FloatLike = positive(0.01, "-")
    reference_comfort: FloatLike = positive(1.0, "m/s²")
    surface_size: tuple = eqx.field(static=True, default=(31, 24, 49))
    current_limit: float = eqx.field(static=True, default=3.0)
    sharded: bool = eqx.field(static=True, default=False)
    free: FloatLike = eqx.field(converter=lambda m: np.asarray(m, dtype=bool),
                                default_factory=lambda: np.ones(7, dtype=bool))  # fmt: skip
    reference_engine: AbstractEngine | None = None
    conventional_design: FloatLike | None = eqx.field(converter=as_float_array, default=None)

    def __check_init__(self):
        if self.initial.shape != (len(self.parameters),):
            raise ValueError(
                f"initial must hold one value per parameter ({len(self.parameters)}); got "
                f"shape {self.initial.shape}"
            )
        if self.conventional_design is not None and self.conventional_design.shape != (2,):
            raise ValueError(
                "conventional_design must be (skyhook gain in A·s/m, current limit in A); "
                f"got shape {self.conventional_design.shape}"
            )
        every = nds_parameters().names
        if self.parameters.names != every:
            raise ValueError(
                f"parameters must be those of nds_parameters(), {every}, in that order; got "
                f"{self.parameters.names} (hold a parameter with free instead)"
            )
        if self.free.shape != (len(every),):
            raise ValueError(
                f"free must hold one flag per parameter ({len(every)}); got shape "
                f"{self.free.shape}"
            )
        lo, hi, start = (concrete(a) for a in (self.parameters.low, self.parameters.high,
                                               self.initial))  # fmt: skip
        if lo is not None and hi is not None and start is not None:
            for k, name in enumerate(every):
                if not self.free[k] and not lo[k] <= start[k] <= hi[k]:
                    unit = self.parameters.units[k]
                    raise ValueError(
                        f"held parameter {name} = {start[k]:g} {unit} is outside its bounds "
                        f"[{lo[k]:g}, {hi[k]:g}] {unit}"
                    )
            high = float(hi[every.index("max_current")])
            if self.current_limit < high:
                raise ValueError(
                    f"current_limit must be at least the max_current bound ({high:g} A); "
                    f"got {self.current_limit:g} A"
                )

    # --- parameter maps ------------------------------------------------------------------

    def physical_vector(self, u):
        """The physical parameters of the unconstrained design `u`: the bounded map of
        `BoundedParameters` for the free parameters, `initial` for the held ones (so a
        held value on its bound, such as the straight bore's cone angle 0, is exact)."""
        return jnp.where(self.free, self.parameters.physical_vector(u), self.initial)

    @property
    def init_params(self):
        """The initial design in the unconstrained space, shape (7,); a held parameter's
        entry is 0 (its interval's midpoint), never used."""
        mid = 0.5 * (self.parameters.low + self.parameters.high)
        return self.to_unconstrained(jnp.where(self.free, self.initial, mid))

    # --- the system of a design --------------------------------------------------------

    def _damper(self, p):
        """The NDS-MRD of the design `p`, its field exact. The core radius scales with the
        piston radius (the reference ratio, which keeps the steel's flux capacity in
        proportion to the pole area), the rod is fixed, the cone keeps its zone layout;
        the coil fills the window between core and pole tips."""
        base = self.base_damper
        ratio = base.core_radius / base.piston_radius
        v = lambda name: jnp.asarray(getattr(p, name))
        profile = eqx.tree_at(
            lambda g: (g.cylinder_gap, g.cone_angle),
            base.gap_profile,
            (v("cylinder_gap"), v("cone_angle")),
        )
        return eqx.tree_at(
            lambda d: (d.gap_profile, d.pole_length, d.piston_radius, d.core_radius,
                       d.wire_diameter),
            base,
            (profile, v("pole_length"), v("piston_radius"), ratio * v("piston_radius"),
             v("wire_diameter")),
        )  # fmt: skip

    def _controller(self, p):
        """The skyhook controller of the design `p`."""
        return eqx.tree_at(
            lambda c: (c.law.gain, c.max_current),
            self.base_controller,
            (jnp.asarray(p.skyhook_gain), jnp.asarray(p.max_current)),
        )  # fmt: skip

    def _surface(self, damper):
        n_travel, n_current, n_velocity = self.surface_size
        surface = damper.force_surface(current_limit=self.current_limit, n_travel=n_travel,
                                       n_current=n_current, n_velocity=n_velocity)  # fmt: skip
        return surface.prepare()

    def build(self, p):
        """The quarter car with the design's NDS-MRD (as its force surface) and skyhook."""
        return System(self.vehicle, self._surface(self._damper(p)), self._controller(p))

    def _force_window(self, damper, current):
        """(off-state, on-state at `current` [A]) force [N] at the stroke centre and
        `limits.reference_velocity`."""
        v = self.limits.reference_velocity
        f_off = damper.field_force(0.0, v, 0.0) + damper.friction(v)
        f_on = damper.field_force(0.0, v, current) + damper.friction(v)
        return f_off, f_on

    # --- objective, constraints and reported quantities ----------------------------------

    def objective(self, p, system, responses):
        """Expected Wk-weighted RMS sprung acceleration over the road batch [m/s²]."""
        return jnp.mean(responses.weighted_rms_acceleration)

    def constraints(self, p, system, responses):
        """Normalised constraints (`Limits`): tyre load, travel, off- and on-state force,
        fluid saturation at the stroke end, coil power and fill."""
        lim = self.limits
        damper = system.damper
        i_max = p.max_current
        f_off, f_on = self._force_window(damper, i_max)
        coil = damper.coil
        end = self.base_damper.gap_profile.stroke_half_length - 0.5 * damper.piston_length
        b_end = jnp.mean(damper.pole_flux_density(end, i_max))
        return {
            "tyre_load": jnp.mean(responses.tyre_load_ratio) / lim.tyre_load_ratio - 1.0,
            "travel": jnp.mean(3.0 * responses.travel_rms) / lim.stroke - 1.0,
            "off_force": f_off / lim.max_off_force - 1.0,
            "on_force": 1.0 - f_on / lim.min_on_force,
            "fluid_saturation": b_end / lim.fluid_saturation - 1.0,
            "coil_power": coil.power(i_max) / lim.max_power - 1.0,
            "coil_fill": coil.fill_factor / lim.max_fill - 1.0,
        }

    def design_quantities(self, p):
        """The on-state force [N] of the force window, through the exact circuit solve."""
        i_max = p.max_current
        return {"on_force": self._force_window(self._damper(p), i_max)[1]}

    def describe(self, p, system):
        """Turns, coil resistance and power at I_max, end gap, core radius, piston area."""
        damper = system.damper
        profile = damper.gap_profile
        return {
            "turns": float(damper.turns),
            "coil_resistance_ohm": float(damper.coil.resistance),
            "coil_power_at_max_current_W": float(
                damper.coil.power(p.max_current)),
            "end_gap_m": float(profile.gap(profile.stroke_half_length)),
            "core_radius_m": float(damper.core_radius),
            "piston_area_m2": float(damper.piston_area),
        }

    def comparisons(self, u):
        """A passive damper (`PASSIVE_DAMPING`), the conventional MR damper (the same valve
        in a straight bore: cone angle 0, the initial geometry) with skyhook at
        `conventional_design` (or the initial gain and current limit), and the initial and
        the design `u`'s NDS-MRD with skyhook, each with `reference_engine`."""
        initial, design = self.system(self.init_params), self.system(u)
        values = dict(zip(self.names, self.initial, strict=True), cone_angle=0.0)
        if self.conventional_design is not None:
            values.update(zip(CONVENTIONAL_FREE, self.conventional_design, strict=True))
        conventional = self.build(self.parameters.named(
            jnp.stack([jnp.asarray(values[n], dtype=float) for n in self.names])))
        passive = Linear(damping=PASSIVE_DAMPING)
        engine = self.engine if self.reference_engine is None else self.reference_engine
        return {
            "passive": (System(self.vehicle, passive, None),
                        stable_engine(self.vehicle, passive, self.heldout_roads.dt)),
            "conventional MR + skyhook": (conventional, engine),
            "initial NDS-MRD + skyhook": (initial, engine),
            "optimised NDS-MRD + skyhook": (design, engine),
        }  # fmt: skip


def default_problem(grid=None, *, heldout=None, limits=None, penalty=30.0,
                    velocity_smoothing=0.01, sharded=None):  # fmt: skip
    """The main job's problem: NDS-MRD + smoothed skyhook on a passenger quarter car.

    **Arguments:**
    - `grid`: the training `RoadGrid` (default `RoadGrid()`: classes B–D × 10, 20, 30 m/s,
      12 roads of 10 s per cell, 2 ms samples, seed 0).
    - `heldout`: the held-out `RoadGrid` (default `grid.heldout()`: at least 200 roads,
      other random phases, one rougher class and speeds between the trained ones).
    - `limits`: the `Limits` (default `Limits()`); `penalty` μ [-].
    - `velocity_smoothing` [m/s] of the damper in the simulation (`montecarlo.nds_skyhook`).
    - `sharded`: shard the road batch of the loss and its gradient over all devices; `None`
      shards when `jax.device_count() > 1`.

    **Returns:** an `NDSProblem` whose `reference_comfort` is the initial design's comfort.
    """
    grid = RoadGrid() if grid is None else grid
    heldout = grid.heldout() if heldout is None else heldout
    if sharded not in (None, True, False):
        raise ValueError(f"sharded must be None, True or False; got {sharded!r}")
    if sharded is None:
        sharded = jax.device_count() > 1
    vehicle = QuarterCar()
    damper, controller = nds_skyhook(velocity_smoothing)
    problem = NDSProblem(
        parameters=nds_parameters(),
        initial=nds_initial_design(),
        vehicle=vehicle,
        base_damper=damper,
        base_controller=controller,
        roads=grid.roads(),
        heldout_roads=heldout.roads(),
        limits=Limits() if limits is None else limits,
        engine=RK4Scan(TRAINING_SUBSTEPS),
        penalty=penalty,
        sharded=bool(sharded),
    )
    surface = problem.build(problem.to_physical(problem.init_params)).damper
    reference = stable_engine(vehicle, surface, heldout.dt, controller)
    conventional = [float(problem.initial[problem.names.index(n)]) for n in CONVENTIONAL_FREE]
    problem = dataclasses.replace(problem, reference_engine=reference,
                                  conventional_design=conventional)  # fmt: skip
    return with_reference_comfort(problem)


TRAINING_SUBSTEPS = 2
"""RK4 steps per road sample of the main job's training engine (module docstring)."""

CONVENTIONAL_FREE = ("skyhook_gain", "max_current")
"""The parameters of the conventional MR baseline that `conventional_problem` optimises."""


def conventional_problem(problem):
    """The conventional MR damper of `problem` (an `NDSProblem`) as a design problem: the
    same valve in a straight bore (cone angle 0) with the initial geometry, the same
    vehicle, roads, limits, penalty and reference comfort, and only its skyhook gain and
    current limit free (`CONVENTIONAL_FREE`, within the same bounds, from their initial
    values). The other parameters are held (`NDSProblem.free`), so the problem has the
    NDS-MRD problem's structure and runs on its compiled loss and gradient."""
    names = problem.names
    held_straight = np.array([n == "cone_angle" for n in names])
    free = np.array([n in CONVENTIONAL_FREE for n in names])
    initial = jnp.where(held_straight, 0.0, problem.initial)
    return dataclasses.replace(problem, initial=initial, free=free)
