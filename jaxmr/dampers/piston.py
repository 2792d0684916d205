r"""`PistonValve`: the annular MR piston valve of `FlowMode`, `MixedMode` and
`DisplacementSensitive` (its reference designs, each a named constructor).

**Geometry.** A single-coil piston of radius $r_p$ on a rod of radius $r_r$ moves in a bore
whose radial clearance is the gap profile $h(z)$ (`jaxmr.dampers.gap_profile`). The coil
(axial window `coil_length`, radial depth $r_p - r_c$ on a core of radius $r_c$) sits
between two poles of axial length `pole_length`. The piston centre is at $z = x$.

**Magnetics.** At each position the circuit of `jaxmr.magnetics.piston_circuit` is built
with the clearance and taper the profile gives at the two pole centres
($h_k = h(x + z_k)$, $\theta_k = \arctan h'(x + z_k)$) and solved for the flux at
$N i$ (nonlinear steel and fluid, implicit differentiation). The MMF drop $U_k$ across
gap $k$ sets the local field in each slice $j$ of that pole, $B_{kj} = B_f(U_k/h_{kj})$
(the slices of a pole are in parallel, `ConicalGap`): the field rises where the gap
narrows (seed 000 §3.2–3.3).

**Flow.** The piston displaces $Q = A_p v$, $A_p = \pi(r_p^2 - r_r^2)$, through the
annulus. Along the piston the gap is cut into slices (the microelements $i$ of seed 000
§3.2) of length $\ell_j$, gap $h_j$, width $w_j = 2\pi(r_p + h_j/2)$ and yield stress
$\tau_j = \tau_y(B_j)$ (zero field over the coil window); the slices are in series, each
with the exact Bingham plate drop (`jaxmr.flow.plate_pressure_drop`), plus the entry and
exit losses of seed 000 §3.2, $(K_{entry} + K_{exit})\rho V|V|/2$ at the mean gap
velocity $V$ of the end slices:

$$F_{valve} = A_p\Big[\sum_j \Delta p_j(Q) + (K_{en} + K_{ex})\tfrac12\rho V|V|\Big].$$

In the gaps of these dampers $Re = \rho V 2h/\eta$ stays laminar (below 2000 up to several
m/s for η ≈ 0.1 Pa·s), where the Darcy factor of seed 000 equals the plate law (96/Re
with $D_h = 2h$, `jaxmr.hydraulics.darcy_friction_factor`), so the plate law serves in both the
cylindrical and conical zones. Mixed mode adds the wall drag of the sliding piston,
$\sum_j 2\pi r_p\ell_j(\tau_j\,\mathrm{sgn}\,v + \eta v/h_j)$ (Couette; seed 000 §3.1,
seed 001 eq. 2).

**Smoothing.** One velocity scale $v_s$ (`velocity_smoothing`) regularises every sign:
the valve's $Q_s = A_p v_s$ and the shear's $v_s$. Forces with $|v| \ge 12 v_s$ are the
exact law to 1e-10 (`jaxmr.flow`). The pre-yield slope is about $F_y/v_s$ [N·s/m]; the
fixed-step engine sub-steps to stay stable (`jaxmr.simulate`).

**Preparing.** `prepare()` returns the valve ready for many evaluations: a
`TabulatedField` becomes a `FieldTable` solved from the valve's current geometry
(`jaxmr.dampers.field`), a `TabulatedForce` becomes a `ForceSurface` (the exact slice
force $F_{valve}$ on a grid in travel, velocity and current, so a simulation step only
interpolates), and a `driver` receives the coil's own resistance and inductance.
`jaxmr.simulate` and `jaxmr.rig.prescribed_motion` prepare the valve once per run, inside
the traced computation. `force` on a valve that still needs preparing (a `TabulatedField`
or `TabulatedForce`, or a driver whose coil constants are not yet resolved) raises
`ValueError`; a valve with a `CircuitField` and no driver needs nothing and evaluates as
it is. A prepared valve is a snapshot of its geometry: edit the unprepared valve, then
prepare it.

**Fit check.** `field_check` (the optional method of `jaxmr.dampers.base`) reports, at the
arguments of `force`, the fit ratio of the field (the largest pole |B| over the yield
law's fitted range, or a table's current over its range; at most 1 inside) and whether the
circuit solve behind it converged (`field_fit`, `jaxmr.dampers.field`): `jaxmr.simulate`
turns it into the `RESULTS` codes `field_beyond_fit` and `circuit_not_converged`, and
`jaxmr.rig.prescribed_motion` raises on it (`field_status` is its array form).
"""

from __future__ import annotations

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from .. import flow, hydraulics
from .._fields import FloatLike, check_fields, nonnegative, positive, quantity
from .._validation import check_less, check_positive_int, concrete
from ..fluids import MRFluid
from ..magnetics import MAX_FILL_FACTOR, Coil, piston_circuit
from ..magnetics.materials import FrohlichKennelly
from .base import AbstractMRDamper
from .current import CurrentDynamics
from .field import (
    FIELD_FIT_MARGIN,
    AbstractFieldModel,
    CircuitField,
    TabulatedField,
    TabulatedForce,
)
from .friction import SealFriction
from .gap_profile import AbstractGapProfile


class PistonValve(AbstractMRDamper):
    """Annular MR piston valve (module docstring).

    **Fields** (SI):
    - `fluid`: the MR fluid (`jaxmr.fluids.MRFluid`); `steel`: the piston and housing
      steel's B–H law.
    - `gap_profile`: the clearance h(z) [m] along the bore (`jaxmr.dampers.gap_profile`).
    - `piston_radius` r_p, `rod_radius` r_r (< r_p), `core_radius` r_c (< r_p),
      `pole_length`, `coil_length` (the axial coil window), `housing_thickness` [m].
    - `wire_diameter` [m], `fill_factor` [-]: the coil wound in the window (it must fit).
    - `entry_loss`, `exit_loss` [-]: minor-loss coefficients (seed 000 §3.2).
    - `velocity_smoothing` v_s [m/s].
    - `field`: how the pole fields are evaluated, `CircuitField()` (default),
      `TabulatedField(...)` (see `tabulated`; a prepared valve holds a `FieldTable`),
      `TabulatedForce(...)` (see `force_surface`; prepared into a `ForceSurface`, the
      field force itself tabulated) or `RemanentField(coercivity)` (the exact solve with
      remanent steel, `jaxmr.dampers.remanent_field`).
    - `driver`: `CurrentDynamics` between command and field, or `None` for a current input
      applied directly. Its `resistance` and `inductance` are replaced by the coil's own
      (the inductance of the circuit at the bore centre) when the valve is prepared.
    - `friction`: `SealFriction`.
    - `shear_mode` (static): add the wall drag of the sliding piston (mixed mode).
    - `slices_per_pole` (static int ≥ 1): slices of each pole gap along the piston.
    - `prepared` (static): set by `prepare()`: the driver carries the coil's constants.
    """

    fluid: MRFluid
    steel: FrohlichKennelly
    gap_profile: AbstractGapProfile
    piston_radius: FloatLike = positive(unit="m")
    rod_radius: FloatLike = nonnegative(unit="m")
    core_radius: FloatLike = positive(unit="m")
    pole_length: FloatLike = positive(unit="m")
    coil_length: FloatLike = positive(unit="m")
    housing_thickness: FloatLike = positive(unit="m")
    wire_diameter: FloatLike = positive(unit="m")
    fill_factor: FloatLike = quantity(0.6, "", low=0.0, high=MAX_FILL_FACTOR, low_open=True)
    entry_loss: FloatLike = nonnegative(0.5)
    exit_loss: FloatLike = nonnegative(1.0)
    velocity_smoothing: FloatLike = positive(2e-3, "m/s")
    field: AbstractFieldModel = CircuitField()
    driver: CurrentDynamics | None = None
    friction: SealFriction = SealFriction()
    shear_mode: bool = eqx.field(static=True, default=True)
    slices_per_pole: int = eqx.field(static=True, default=4)
    prepared: bool = eqx.field(static=True, default=False)

    def __check_init__(self):
        check_fields(self)  # the cross-field checks below need valid numbers
        check_less("rod_radius", self.rod_radius, "piston_radius", self.piston_radius, unit="m")
        check_less("core_radius", self.core_radius, "piston_radius", self.piston_radius,
                   unit="m")  # fmt: skip
        check_positive_int("slices_per_pole", self.slices_per_pole)
        self.coil  # noqa: B018 — validates that the coil fits its window

    # --- preparation ----------------------------------------------------------------------

    def prepare(self) -> PistonValve:
        """This valve ready for many evaluations (module docstring): its field table built
        and its driver given the coil's resistance and inductance, both from the geometry
        the valve has now. Preparing a prepared valve keeps its table."""
        field = self.field.prepare(self)
        if self.driver is None and field is self.field:
            return self
        driver = None if self.driver is None else self._coil_driver()
        return dataclasses.replace(self, field=field, driver=driver, prepared=True)

    def tabulated(self, travel_limit=0.075, current_limit=3.0, n_travel=31, n_current=16):
        """This valve with `field=TabulatedField(...)` (unprepared: `prepare()` builds the
        table). `travel_limit` [m] and `current_limit` [A] bound the grid; `n_travel`,
        `n_current` are its sizes (static ints ≥ 2)."""
        grid = TabulatedField(travel_limit, current_limit, n_travel, n_current)
        return dataclasses.replace(self, field=grid)

    def force_surface(self, travel_limit=0.075, current_limit=3.0, velocity_limit=5.0,
                      current_scale=0.3, n_travel=31, n_current=24, n_velocity=49):  # fmt: skip
        """This valve with `field=TabulatedForce(...)` (unprepared: `prepare()` builds the
        `ForceSurface`, the valve's field force on a grid in travel × asinh(v/v_s) ×
        asinh(i/current_scale)). `travel_limit` [m], `current_limit` [A] and
        `velocity_limit` [m/s] bound the grid, `current_scale` [A] stretches its current
        axis; `n_travel`, `n_current`, `n_velocity` are its sizes (static ints ≥ 2). Keep
        `current_limit` at or above the controller's `max_current`: beyond it the surface
        holds its edge value."""
        grid = TabulatedForce(travel_limit, current_limit, velocity_limit, current_scale,
                              n_travel, n_current, n_velocity)  # fmt: skip
        return dataclasses.replace(self, field=grid)

    def _coil_driver(self):
        coil = self.coil
        inductance = coil.inductance(self.circuit(0.0).reluctance())
        return eqx.tree_at(
            lambda d: (d.resistance, d.inductance), self.driver, (coil.resistance, inductance)
        )

    def current_dynamics(self):
        """`driver` with the coil's own resistance and inductance (prepared valve), or
        `None` without a driver."""
        if self.driver is None:
            return None
        if not self.prepared:
            raise ValueError(
                "this PistonValve has a driver whose coil resistance and inductance are not "
                "resolved yet: call valve.prepare() first (jaxmr.simulate and "
                "jaxmr.rig.prescribed_motion do)"
            )
        return self.driver

    # --- derived geometry -------------------------------------------------------------

    @property
    def piston_area(self):
        """Effective area A_p = π(r_p² − r_r²) [m²]."""
        return jnp.pi * (self.piston_radius**2 - self.rod_radius**2)

    @property
    def piston_length(self):
        """Axial length of the piston, 2 L_p + L_coil [m]."""
        return 2.0 * self.pole_length + self.coil_length

    @property
    def coil(self):
        """The coil wound in the window between the poles (`jaxmr.magnetics.Coil`)."""
        return Coil(
            inner_radius=self.core_radius,
            window_length=self.coil_length,
            window_depth=self.piston_radius - self.core_radius,
            wire_diameter=self.wire_diameter,
            fill_factor=self.fill_factor,
        )

    @property
    def turns(self):
        """Coil turns N [-] (continuous)."""
        return self.coil.turns

    def _pole_centres(self):
        offset = 0.5 * (self.coil_length + self.pole_length)
        return -offset, offset

    def _slice_offsets(self):
        """Offsets [m] of the slice centres within a pole, and the slice length."""
        n = self.slices_per_pole
        u = (jnp.arange(n, dtype=float) + 0.5) / n - 0.5
        return u * self.pole_length, self.pole_length / n

    # --- magnetics ----------------------------------------------------------------------

    def circuit(self, x):
        """The magnetic circuit with the piston centre at bore position `x` [m]."""
        z1, z2 = self._pole_centres()
        prof = self.gap_profile
        h1, h2 = prof.gap(x + z1), prof.gap(x + z2)
        t1, t2 = jnp.arctan(prof.slope(x + z1)), jnp.arctan(prof.slope(x + z2))
        return piston_circuit(
            self.steel,
            self.fluid.magnetic,
            core_radius=self.core_radius,
            piston_radius=self.piston_radius,
            pole_length=self.pole_length,
            coil_length=self.coil_length,
            gap=(h1, h2),
            housing_thickness=self.housing_thickness,
            cone_angle=(t1, t2),
        )

    def pole_flux_density(self, x, current):
        """Flux density B [T] in the gap slices of both poles, shape (2, slices_per_pole),
        at travel `x` [m] and effective current `current` [A], from the `field` model."""
        return self.field.flux_density(self, x, current)

    def solved_flux_density(self, x, current, extra_mmf=0.0):
        """`pole_flux_density` from the nonlinear circuit solve (whatever the `field`);
        `extra_mmf` [A] is added to the coil's N·i (the remanent steel's MMF,
        `jaxmr.magnetics.remanent_mmf`, for `RemanentField`)."""
        return self.solved_field(x, current, extra_mmf)[0]

    def solved_field(self, x, current, extra_mmf=0.0):
        """`(B, converged)`: `solved_flux_density` and whether its circuit solve met its
        tolerance (the flux densities are those of its last Newton iterate regardless)."""
        circuit = self.circuit(x)
        sol = circuit.solve(self.turns * current + extra_mmf, throw=False)
        u, _ = self._slice_offsets()
        out = []
        for z, idx in zip(self._pole_centres(), (2, 6), strict=True):
            h = self.gap_profile.gap(x + z + u)
            out.append(self.fluid.magnetic.flux_density(sol.mmf_drop[idx] / h))
        return jnp.stack(out), sol.result == optx.RESULTS.successful

    def field_fit(self, x, current, *, margin=FIELD_FIT_MARGIN):
        """`(ratio, converged)` of the `field` model at travel `x` [m] and effective current
        `current` [A] (scalars; `jaxmr.dampers.field`, "Fit check"): the fit ratio [-],
        at most 1 while the largest pole |B| is within the fluid's yield-law fitted range
        (`PolynomialYield.b_max` times `1 + margin`; beyond it the yield stress is held
        flat) and, for a table, the current within its `current_limit`; and whether the
        circuit solve behind the field converged (a table's: all its node solves)."""
        return self.field.fit(self, x, current, margin)

    def field_check(self, x, current, state):
        """`field_fit` at travel `x` [m] and the effective current that
        `force(x, v, current, state)` uses (the command [A], or its driver's output):
        this valve's report to `jaxmr.simulate` and `jaxmr.rig.prescribed_motion`
        (`jaxmr.dampers.base`)."""
        dynamics = self.current_dynamics()
        effective = current if dynamics is None else dynamics.effective_current(state)
        return self.field_fit(x, effective)

    def field_status(self, x, current, *, margin=FIELD_FIT_MARGIN):
        """Whether the field at travel `x` [m] and effective current `current` [A] can be
        trusted: `(converged, within_fit)`, two booleans (arrays of the broadcast shape of
        `x` and `current`) from `field_fit`. `converged`: the nonlinear circuit solve met
        its tolerance (the force uses its last iterate regardless). `within_fit`: the fit
        ratio is at most 1. Works under `jit`/`vmap`."""

        def one(x, current):
            ratio, converged = self.field_fit(x, current, margin=margin)
            return converged, ratio <= 1.0

        x, current = jnp.broadcast_arrays(jnp.asarray(x, float), jnp.asarray(current, float))
        flat = jax.vmap(one)(x.ravel(), current.ravel())
        return tuple(f.reshape(x.shape) for f in flat)

    # --- flow ---------------------------------------------------------------------------

    def _slices(self, x, b):
        """(gap, length, yield stress) of every slice along the piston, pole–coil–pole, at
        travel `x` [m] with pole flux densities `b` [T] (shape `(2, slices_per_pole)`)."""
        u, dl = self._slice_offsets()
        tau = self.fluid.yield_stress(b)
        n_coil = max(1, self.slices_per_pole // 2)
        z = x + self._piston_offsets()
        gaps = self.gap_profile.gap(z)
        lengths = jnp.concatenate(
            [jnp.full(u.shape, dl), jnp.full((n_coil,), self.coil_length / n_coil),
             jnp.full(u.shape, dl)]
        )  # fmt: skip
        tau0 = self.fluid.yield_stress(jnp.zeros((n_coil,)))
        taus = jnp.concatenate([tau[0], tau0, tau[1]])
        return gaps, lengths, taus

    def field_force(self, x, v, current):
        """Valve force (plus the wall drag in shear mode) [N] against the motion at travel
        `x` [m], velocity `v` [m/s] and effective current `current` [A]; no seal friction.
        The `field` model evaluates it: the exact slices (`slice_force`) with its flux
        densities, or a prepared `ForceSurface` read with one row gather.

        **Raises:** `ValueError` for a concrete travel beyond the stroke (`check_travel`)."""
        self.check_travel(x)
        return self.field.field_force(self, x, v, current)

    def _piston_offsets(self):
        """Bore positions of the slice centres relative to the piston centre [m]."""
        u, _ = self._slice_offsets()
        z1, z2 = self._pole_centres()
        n_coil = max(1, self.slices_per_pole // 2)
        uc = ((jnp.arange(n_coil, dtype=float) + 0.5) / n_coil - 0.5) * self.coil_length
        return jnp.concatenate([z1 + u, uc, z2 + u])

    def check_travel(self, x):
        """Refuse a concrete travel `x` [m] beyond the stroke, where the gap profile closes
        (clearance ≤ 0) under the piston: `ValueError` naming the travel and the range of
        travel around the centre in which every slice has a clearance. A traced travel or
        a traced valve (built or batched inside `jit`/`vmap`) passes unchecked."""
        xc, offsets = concrete(x), concrete(self._piston_offsets())
        if xc is None or offsets is None:  # a traced travel or a traced (vmapped) design
            return
        gaps = concrete(self.gap_profile.gap(jnp.asarray(xc[..., None] + offsets)))
        if gaps is None or np.all(gaps > 0.0):
            return
        flat = gaps.reshape(-1, offsets.size).min(axis=-1)
        worst = int(np.argmin(flat))
        xw = float(xc.ravel()[worst])
        reach = np.linspace(0.0, xw, 4001)
        closed = np.flatnonzero(
            concrete(self.gap_profile.gap(jnp.asarray(reach[:, None] + offsets))).min(-1) <= 0
        )
        limit = abs(reach[max(closed[0] - 1, 0)])
        raise ValueError(
            f"travel x = {xw:g} m is beyond the stroke of this valve: the gap profile closes "
            f"under the piston there (clearance {flat[worst]:.3g} m); the travel must lie "
            f"within {limit:.4g} m of the bore centre on that side"
        )

    def slice_force(self, x, v, b):
        """`field_force` [N] from the exact slices (module docstring) at travel `x` [m] and
        velocity `v` [m/s], given the pole flux densities `b` [T] (shape
        `(2, slices_per_pole)`, as `pole_flux_density` returns)."""
        gaps, lengths, taus = self._slices(x, b)
        eta, rho = self.fluid.viscosity, self.fluid.density
        area = self.piston_area
        q = area * v
        widths = 2.0 * jnp.pi * (self.piston_radius + 0.5 * gaps)
        qs = area * self.velocity_smoothing
        dp = jnp.sum(flow.plate_pressure_drop(q, gaps, widths, lengths, eta, taus, smoothing=qs))
        end_gap = 0.5 * (gaps[0] + gaps[-1])
        speed = q / (2.0 * jnp.pi * (self.piston_radius + 0.5 * end_gap) * end_gap)
        dp = dp + hydraulics.minor_loss_pressure_drop(speed, self.entry_loss + self.exit_loss, rho)
        force = area * dp
        if self.shear_mode:
            wall = 2.0 * jnp.pi * self.piston_radius * lengths
            force = force + jnp.sum(
                flow.couette_shear_force(
                    v, gaps, wall, eta, taus, smoothing=self.velocity_smoothing
                )
            )
        return force
