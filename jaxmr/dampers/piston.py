r"""The annular MR piston valve shared by `FlowMode`, `MixedMode` and
`DisplacementSensitive`.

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
"""

import equinox as eqx
import jax
import jax.numpy as jnp

from .. import flow, hydraulics
from .._numerics import catmull_rom
from .._validation import check_less, check_nonnegative, check_positive
from ..magnetics import Coil, piston_circuit
from .base import AbstractMRDamper


class FieldMap(eqx.Module):
    r"""Pole flux densities $B(x, i)$ tabulated on a uniform grid, cubic in both axes.

    A vehicle simulation evaluates the damper millions of times; each exact evaluation
    solves the nonlinear circuit. `AbstractPistonValve.tabulated()` solves it once on a
    grid of travel $x \in [-x_{max}, x_{max}]$ and effective current $i \in [0, i_{max}]$
    (a single batched solve, differentiable with respect to every design parameter) and
    interpolates with Catmull–Rom cubics ($C^1$) in $x$ then $i$; inputs outside the grid
    are clamped. What is tabulated is the secant $B/i$ (at $i = 0$ its limit
    $\partial B/\partial i$), which varies slowly where the fluid's permeability falls with
    the field, so $B = i \cdot (B/i)$ keeps the steep low-current rise exact in form.
    Rebuild the map after changing the design (a map does not follow later
    `eqx.tree_at` edits of the geometry).

    **Fields:** `travel_limit` $x_{max}$ [m], `current_limit` $i_{max}$ [A], `values`
    [T/A] (the secant B/i) of shape `(n_x, n_i, 2, slices_per_pole)`.
    """

    travel_limit: float
    current_limit: float
    values: jnp.ndarray

    def __call__(self, x, current):
        n_x, n_i = self.values.shape[:2]
        u = (x + self.travel_limit) * ((n_x - 1) / (2.0 * self.travel_limit))
        w = current * ((n_i - 1) / self.current_limit)
        return current * catmull_rom(catmull_rom(self.values, u), w)


class AbstractPistonValve(AbstractMRDamper):
    """Annular MR piston valve (module docstring). Subclasses set the fields' defaults."""

    fluid: eqx.AbstractVar[object]
    steel: eqx.AbstractVar[object]
    gap_profile: eqx.AbstractVar[object]
    piston_radius: eqx.AbstractVar[float]
    rod_radius: eqx.AbstractVar[float]
    core_radius: eqx.AbstractVar[float]
    pole_length: eqx.AbstractVar[float]
    coil_length: eqx.AbstractVar[float]
    housing_thickness: eqx.AbstractVar[float]
    wire_diameter: eqx.AbstractVar[float]
    fill_factor: eqx.AbstractVar[float]
    entry_loss: eqx.AbstractVar[float]
    exit_loss: eqx.AbstractVar[float]
    velocity_smoothing: eqx.AbstractVar[float]
    driver: eqx.AbstractVar[object]
    friction: eqx.AbstractVar[object]
    shear_mode: eqx.AbstractVar[bool]
    slices_per_pole: eqx.AbstractVar[int]
    field_map: eqx.AbstractVar[object]

    def _check_geometry(self):
        check_positive("piston_radius", self.piston_radius, unit="m")
        check_nonnegative("rod_radius", self.rod_radius, unit="m")
        check_less("rod_radius", self.rod_radius, "piston_radius", self.piston_radius, unit="m")
        check_positive("core_radius", self.core_radius, unit="m")
        check_less("core_radius", self.core_radius, "piston_radius", self.piston_radius,
                   unit="m")  # fmt: skip
        check_positive("pole_length", self.pole_length, unit="m")
        check_positive("coil_length", self.coil_length, unit="m")
        check_positive("housing_thickness", self.housing_thickness, unit="m")
        check_nonnegative("entry_loss", self.entry_loss)
        check_nonnegative("exit_loss", self.exit_loss)
        check_positive("velocity_smoothing", self.velocity_smoothing, unit="m/s")
        if not isinstance(self.slices_per_pole, int) or self.slices_per_pole < 1:
            raise ValueError(f"slices_per_pole must be a positive integer; got "
                             f"{self.slices_per_pole!r}")  # fmt: skip
        self.coil  # noqa: B018 — validates that the coil fits its window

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
        at travel `x` [m] and effective current `current` [A] (from `field_map` when the
        damper is `tabulated`, else from the circuit solve)."""
        if self.field_map is not None:
            return self.field_map(x, current)
        return self.solved_flux_density(x, current)

    def solved_flux_density(self, x, current):
        """`pole_flux_density` from the nonlinear circuit solve (no table)."""
        circuit = self.circuit(x)
        sol = circuit.solve(self.turns * current, throw=False)
        u, _ = self._slice_offsets()
        out = []
        for z, idx in zip(self._pole_centres(), (2, 6), strict=True):
            h = self.gap_profile.gap(x + z + u)
            out.append(self.fluid.magnetic.flux_density(sol.mmf_drop[idx] / h))
        return jnp.stack(out)

    def tabulated(self, travel_limit=0.075, current_limit=3.0, n_travel=31, n_current=16):
        """This damper with its pole fields tabulated (`FieldMap`) for fast simulation.

        `travel_limit` [m] and `current_limit` [A] bound the grid; `n_travel`, `n_current`
        are its sizes (static)."""
        xs = jnp.linspace(-travel_limit, travel_limit, n_travel)
        cs = jnp.linspace(0.0, current_limit, n_current)[1:]

        def secants(x):
            b = jax.vmap(lambda i: self.solved_flux_density(x, i))(cs)
            zero = jnp.zeros((), dtype=cs.dtype)
            slope0 = jax.jvp(lambda i: self.solved_flux_density(x, i), (zero,), (zero + 1,))[1]
            return jnp.concatenate([slope0[None], b / cs[:, None, None]])

        table = FieldMap(travel_limit, current_limit, jax.vmap(secants)(xs))
        return eqx.tree_at(lambda d: d.field_map, self, table, is_leaf=lambda n: n is None)

    def current_dynamics(self):
        """`driver` with the coil's own resistance and inductance (at the bore centre)."""
        if self.driver is None:
            return None
        coil = self.coil
        inductance = coil.inductance(self.circuit(0.0).reluctance())
        return eqx.tree_at(
            lambda d: (d.resistance, d.inductance), self.driver, (coil.resistance, inductance)
        )

    # --- flow ---------------------------------------------------------------------------

    def _slices(self, x, current):
        """(gap, length, yield stress) of every slice along the piston, pole–coil–pole."""
        u, dl = self._slice_offsets()
        z1, z2 = self._pole_centres()
        b = self.pole_flux_density(x, current)
        tau = self.fluid.yield_stress(b)
        n_coil = max(1, self.slices_per_pole // 2)
        uc = ((jnp.arange(n_coil, dtype=float) + 0.5) / n_coil - 0.5) * self.coil_length
        z = jnp.concatenate([x + z1 + u, x + uc, x + z2 + u])
        gaps = self.gap_profile.gap(z)
        lengths = jnp.concatenate(
            [jnp.full(u.shape, dl), jnp.full(uc.shape, self.coil_length / n_coil),
             jnp.full(u.shape, dl)]
        )  # fmt: skip
        tau0 = self.fluid.yield_stress(jnp.zeros(uc.shape))
        taus = jnp.concatenate([tau[0], tau0, tau[1]])
        return gaps, lengths, taus

    def field_force(self, x, v, current):
        gaps, lengths, taus = self._slices(x, current)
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

    def yield_force(self, x, current):
        """Quasi-static force [N] as v → 0⁺ (just outside the smoothing band), no friction."""
        return self.field_force(x, 12.0 * self.velocity_smoothing, current)

    def max_force_slope(self, x, current):
        """dF/dv [N·s/m] at v = 0 (the pre-yield slope), for the explicit-step limit."""
        f = lambda v: self.field_force(x, v, current) + self.friction(v)
        return jax.grad(f)(jnp.zeros_like(jnp.asarray(x, dtype=float)))
