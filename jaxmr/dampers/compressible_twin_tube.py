r"""The seed 002 twin-tube bypass damper with fluid compressibility, the gas reservoir and
the valve's field dynamics: the chamber pressures, the valve flow and the valve's flux as
states.

The quasi-static model of seed 002 (eqs. 1–12, `TwinTubeBypass`) sets the chamber
pressures from the flows at every instant, so its force follows the velocity and the
current without lag. Seed 002 measures more: loops that are "slightly oblique"
(an effective stiffness about 100 times larger at 1.6 A than at 0 A), a force that takes
0.342 s to rise after a current step and 0.29 s to fall, and 1200 N left after the
current is switched off (residual magnetism). `CompressibleTwinTube` adds the physics the
seed ascribes them to, keeping `TwinTubeBypass` (its `valve`) for the geometry, the MR
valve law, the check-valve data, the fluid and the seal friction.

**Chambers** (travel x from mid-stroke, extension positive; the rod leaves the rebound
chamber). Volumes $V_{reb} = A_{ann}(L_{reb} - x) + V_d$ and $V_{com} = A_{pis}(L_{com} + x)$
($A_{ann} = A_{pis} - A_{rod}$, $V_d$ the dead volume between the rebound chamber and the
valve). The fluid's density is linear in pressure with the effective bulk modulus
$\beta$, which adds the inner tube's wall compliance to the fluid's,
$1/\beta = 1/\beta_f + D/(E t)$ (thin wall of bore D, thickness t, modulus E). The fluid
in chamber i, as a volume at the reference pressure $P_0$, is
$m_i = V_i(1 + (P_i - P_0)/\beta)$, and $\dot m_i$ is its net inflow, so

$$\dot P_i = \frac{\beta}{V_i}\big(Q_{in} - Q_{out} - \dot V_i\big)
- (P_i - P_0)\frac{\dot V_i}{V_i},$$

mass-conserving exactly. Flows (all in the one circulation direction of seed 002):
$Q$ rebound chamber → MR valve → reservoir, $Q_f$ reservoir → foot valve → compression
chamber, $Q_p$ compression chamber → piston valve → rebound chamber.

**Reservoir.** The outer tube holds the gas volume $V_{g0}$ at mid-stroke and rest, at
gauge pressure $P_0$ (seed 002: $P_0$ = 1 atm, gauge 0). Fluid leaving the inner tube
fills it: by conservation the gas volume is $V_g = V_{g0} + A_{rod}x + \sum_i
(P_i - P_0)V_i/\beta$ (no state needed), and the gas is polytropic,
$P_{res} + P_{atm} = (P_0 + P_{atm})(V_{g0}/V_g)^n$.

**Valves.** The MR valve (seed 002 eq. 5, `TwinTubeBypass.valve_pressure_drop_at_field`,
with its shear thinning if it has one) carries the fluid column of its passage and disks,
whose inertance $I = \rho\,[L/A_{pass} + 2\ln(r_2/r_1)/(2\pi h)]$ makes the flow a state,
$I\dot Q = P_{reb} - P_{res} - \Delta P_{MR}(Q, B)$: below the yield pressure the flow
stops (within the sign's smoothing) and the chamber holds its pressure, which is what
makes the loops oblique. The check valves are one-way ports with a laminar and an orifice
loss (`jaxmr.hydraulics.check_valve_flow`): $Q_f = Q(P_{res} - P_{com})$ through the foot
valve, $Q_p = Q(P_{com} - P_{reb})$ through the piston valve.

**Force** (gauge pressures; the atmosphere on the rod's outer end is the gauge zero):
$F = P_{reb}A_{ann} - P_{com}A_{pis} + F_{fric}(v)$. With a rigid fluid and wall, ports
of zero length and no field lag, the quasi-static pressures of seed 002 eqs. 6–9 make
every rate vanish and the force is `TwinTubeBypass`'s (the incompressible limit; a
1.6 A, 15 mm loop at 1000 β is within 0.2 % of it).

**What it gives** (`experiments/seed002_rail.py`, against seed 002): peak force 992 N at
0 A (calibrated) and 8.42 kN at 1.6 A (9 kN), 15 mm, 1 Hz; $k_{eff}$ 1.2 kN/m at 0 A
(gas spring and the chambers' lag) and 495 kN/m at 1.6 A (the chamber holding its
pressure at the reversals until the valve yields), a ratio of 400 (about 100);
$c_{eff}$ ratio 10.3 (about 9); 0 A asymmetry 1.5 % / 2.0 % at 15 / 25 mm (about 4 % /
3 %). After a 0 → 1 A step at 0.03 m/s the force reaches 90 % in 0.73 s (0.342 s): the
field's lag $L/R + G_e/\mathcal{R}_m$ = 0.14 + 0.28 s at 1 A; the chambers' compliance
alone gives 13 ms, and without eddy currents the coil's $L/R$ gives 0.339 s. The
remanence of $H_c$ = 96 A/m leaves 0.023 T and 548 N after 1 → 0 A (1200 N).

**Field.** `field` is the valve's `jaxmr.magnetics.dynamics.FieldDynamics` (coil with
its inductance from the circuit's reluctance, eddy currents, hysteresis;
`jaxmr.magnetics.rail_valve`); the command current sets its voltage and its gap flux
density sets the yield stress. With `field=None` the gap field follows the current
without lag through `valve.field_law`.

State: $[P_{reb}/P_s, P_{com}/P_s, Q/Q_s]$ (+ the field's $[\Phi/\Phi_s, z]$), at rest
$P_i = P_0$, Q = 0, and the field demagnetised or at `initial_field_state` (`with_current`
settles it at a current, so that a loop at constant current starts settled). The check
valves make the state equations stiff (their open ports tie two chambers with time
constants of microseconds): integrate with an implicit solver
(`jaxmr.engines.Diffrax(solver=diffrax.Kvaerno3(), ...)`); explicit RK4 is stable below
about 0.3 µs and within 1e-4 of the force at 0.125 µs (a quarter-car bump against
Kvaerno3 at rtol 1e-7, `tests/test_seed002.py`).

**Reference values** (`SEED002_COMPRESSIBLE`; each assumed value with its source):

- valve geometry, fluid, check valves, friction: `TwinTubeBypass`'s defaults (seed 002
  Table 1, the rest chosen there, with its feed hole $r_1$ = 8 mm calibrated to the 0 A
  force of "almost 1 kN") and a sign scale of 0.1 mm/s × $A_{rod}$ (numerical: a creep
  flow below yield). The plastic viscosity is Newtonian: a shear thinning
  (`jaxmr.fluids.SEED002_THINNING`, `TwinTubeBypass.thinning`) cannot make the 1.6 A
  force fall with speed, and the seed's own 0 A numbers (300 N at 0.03 m/s, about 1 kN
  at the 0.094 m/s peak of the 15 mm, 1 Hz loop) ask for a viscous force that grows at
  least linearly with speed (the seed 002 experiment runs the thinning as a variant);
- the field: `jaxmr.magnetics.rail_valve.rail_valve_dynamics()` (its own sources);
- fluid bulk modulus β_f = 1.43 GPa: silicone oil's 1.0 GPa (compressibility ≈ 1e-9 1/Pa
  of PDMS fluids at 25 °C, Dow Corning 200 fluid data) with the 30 vol % of iron
  (160 GPa) in series (Reuss bound);
- inner tube: bore 50 mm (Table 1), wall 5 mm of steel, E = 210 GPa (wall assumed);
- chambers 75 mm long each at mid-stroke: Table 1's 170 mm cylinder less a 20 mm piston
  (assumed), halved; dead volume 7.9 cm³: a Ø10 mm × 100 mm feed passage (assumed);
- gas 230 cm³ at mid-stroke: half of the 460 cm³ annulus between an Ø60 mm inner tube and
  the Ø84 mm bore of the Ø92 mm outer housing (Table 1), 170 mm long (assumed half full),
  at 0 Pa gauge (seed 002: $P_0$ = 1 atm), isothermal (n = 1: 0.5–1 Hz cycling in a
  metal tube);
- check-valve ports 5 mm (foot: a seat plate) and 20 mm (piston: its assumed thickness);
- stroke 114 mm (Table 1).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .. import hydraulics
from .._fields import FloatLike, check_fields, nonnegative, positive, quantity
from .._validation import check_finite, check_less, concrete, float_array
from ..magnetics.dynamics import FieldDynamics
from ..magnetics.rail_valve import rail_valve_dynamics
from .base import AbstractDamper
from .twin_tube import TwinTubeBypass

ATMOSPHERE = 101325.0
"""Standard atmosphere [Pa]."""

SEED002_VALVE = TwinTubeBypass(velocity_smoothing=1e-4)
"""The hydraulic part of the seed 002 reference damper: `TwinTubeBypass`'s defaults with a
0.1 mm/s sign scale (module docstring)."""


class CompressibleTwinTube(AbstractDamper):
    r"""Seed 002 twin-tube bypass damper with compressible chambers, the gas reservoir, the
    valve's fluid inertia and its field dynamics (module docstring).

    **Fields** (SI; defaults: the seed 002 reference values of the module docstring):
    - `valve`: `TwinTubeBypass`, the geometry, MR valve law, check valves, fluid and
      seal friction (its `driver`, `reservoir_pressure` and, with a `field`, `field_law`
      are not used).
    - `field`: `FieldDynamics` of the valve's magnetic circuit, or `None` (no lag: the gap
      field is `valve.field_law(current)`).
    - `bulk_modulus` β_f [Pa]; `tube_wall_thickness` t [m], `tube_modulus` E [Pa].
    - `rebound_length`, `compression_length` [m]: chamber lengths at mid-stroke;
      `dead_volume` V_d [m³] on the rebound side.
    - `gas_volume` V_g0 [m³] and `reservoir_pressure` P0 [Pa, gauge] at mid-stroke and
      rest; `atmospheric_pressure` [Pa]; `polytropic_index` n ≥ 1.
    - `foot_port_length`, `piston_port_length` [m]: the check valves' port lengths;
      `check_smoothing` [Pa]: the width of their smooth opening.
    - `inertance` I [kg/m⁴] of the MR valve's fluid, or `None` (from its geometry).
    - `stroke` [m]; `initial_field_state`: the field's state at rest, shape (2,), or
      `None` (demagnetised; `with_current` settles it at a current).
    - `pressure_scale` P_s [Pa], `flow_scale` Q_s [m³/s]: state scaling.
    """

    valve: TwinTubeBypass = SEED002_VALVE
    field: FieldDynamics | None = rail_valve_dynamics()
    bulk_modulus: FloatLike = positive(1.43e9, "Pa")
    tube_wall_thickness: FloatLike = positive(5e-3, "m")
    tube_modulus: FloatLike = positive(2.1e11, "Pa")
    rebound_length: FloatLike = positive(0.075, "m")
    compression_length: FloatLike = positive(0.075, "m")
    dead_volume: FloatLike = nonnegative(7.9e-6, "m³")
    gas_volume: FloatLike = positive(2.3e-4, "m³")
    reservoir_pressure: FloatLike = quantity(0.0, "Pa", low=-ATMOSPHERE, low_open=True)
    atmospheric_pressure: FloatLike = positive(ATMOSPHERE, "Pa")
    polytropic_index: FloatLike = quantity(1.0, "", low=1.0, high=1.67)
    foot_port_length: FloatLike = nonnegative(5e-3, "m")
    piston_port_length: FloatLike = nonnegative(20e-3, "m")
    check_smoothing: FloatLike = positive(100.0, "Pa")
    inertance: FloatLike | None = quantity(None, "kg/m⁴", low=0.0, low_open=True)
    stroke: FloatLike = positive(0.114, "m")
    initial_field_state: FloatLike | None = quantity(None, "")
    pressure_scale: FloatLike = positive(1e6, "Pa")
    flow_scale: FloatLike = positive(1e-4, "m³/s")

    def __check_init__(self):
        check_fields(self)  # the cross-field checks below need valid numbers
        for name in ("rebound_length", "compression_length"):
            check_less("stroke / 2", 0.5 * self.stroke, name, getattr(self, name), unit="m")

    # --- geometry and fluid ---------------------------------------------------------------

    @property
    def effective_bulk_modulus(self):
        r"""β [Pa]: $1/\beta = 1/\beta_f + D/(E t)$ (fluid and tube wall in series)."""
        wall = self.valve.piston_diameter / (self.tube_modulus * self.tube_wall_thickness)
        return 1.0 / (1.0 / self.bulk_modulus + wall)

    @property
    def valve_inertance(self):
        r"""I [kg/m⁴] of the MR valve's fluid: $\rho[L/A_{pass} + 2\ln(r_2/r_1)/(2\pi h)]$,
        or the `inertance` field when given."""
        if self.inertance is not None:
            return self.inertance
        v = self.valve
        passage = v.passage_length / (0.25 * jnp.pi * v.passage_diameter**2)
        disks = (
            2.0 * jnp.log(v.disk_outer_radius / v.disk_inner_radius) / (2.0 * jnp.pi * v.disk_gap)
        )
        return v.fluid.density * (passage + disks)

    def volumes(self, x):
        """Chamber volumes $(V_{reb}, V_{com})$ [m³] at travel `x` [m]."""
        v = self.valve
        reb = v.annulus_area * (self.rebound_length - x) + self.dead_volume
        return reb, v.piston_area * (self.compression_length + x)

    def chamber_stiffness(self):
        r"""Hydraulic stiffness of the rebound chamber at mid-stroke, $\beta A_{ann}^2/V_{reb}$
        [N/m]: the slope of the force while the MR valve holds (below yield)."""
        reb, _ = self.volumes(0.0)
        return self.effective_bulk_modulus * self.valve.annulus_area**2 / reb

    # --- state ------------------------------------------------------------------------

    def _split(self, state):
        p_reb = state[0] * self.pressure_scale
        p_com = state[1] * self.pressure_scale
        return p_reb, p_com, state[2] * self.flow_scale, state[3:]

    def pressures(self, x, state):
        """Gauge pressures $(P_{reb}, P_{com}, P_{res})$ [Pa] at travel `x` [m]."""
        p_reb, p_com, _, _ = self._split(state)
        reb, com = self.volumes(x)
        beta, p0 = self.effective_bulk_modulus, self.reservoir_pressure
        gas = (
            self.gas_volume
            + self.valve.rod_area * x
            + ((p_reb - p0) * reb + (p_com - p0) * com) / beta
        )
        absolute = (p0 + self.atmospheric_pressure) * (
            self.gas_volume / gas
        ) ** self.polytropic_index
        return p_reb, p_com, absolute - self.atmospheric_pressure

    def fluid_volumes(self, x, state):
        r"""Fluid in the rebound and compression chambers as volumes at $P_0$,
        $m_i = V_i(1 + (P_i - P_0)/\beta)$ [m³] (module docstring)."""
        p_reb, p_com, _ = self.pressures(x, state)
        reb, com = self.volumes(x)
        beta, p0 = self.effective_bulk_modulus, self.reservoir_pressure
        return reb * (1.0 + (p_reb - p0) / beta), com * (1.0 + (p_com - p0) / beta)

    def gap_flux_density(self, current, state):
        """Flux density [T] in the disk gaps for the command `current` [A]."""
        if self.field is None:
            return self.valve.gap_flux_density(current)
        return self.field.gap_flux_density(self._split(state)[3])

    def coil_current(self, current, state):
        """The coil current [A] (the command itself without a `field`)."""
        if self.field is None:
            return jnp.asarray(current)
        return self.field.coil_current(current, self._split(state)[3])

    def flows(self, x, current, state):
        """$(Q, Q_f, Q_p)$ [m³/s]: the MR valve, foot valve and piston valve flows."""
        v = self.valve
        p_reb, p_com, p_res = self.pressures(x, state)
        eta, rho, c = v.fluid.viscosity, v.fluid.density, v.discharge_coefficient
        ps = self.check_smoothing
        q_f = hydraulics.check_valve_flow(p_res - p_com, v.foot_valve_area, c, rho, eta,
                                          self.foot_port_length, smoothing=ps)  # fmt: skip
        q_p = hydraulics.check_valve_flow(p_com - p_reb, v.piston_valve_area, c, rho, eta,
                                          self.piston_port_length, smoothing=ps)  # fmt: skip
        return self._split(state)[2], q_f, q_p

    # --- AbstractDamper -------------------------------------------------------------------

    def init_state(self):
        """Pressures $P_0$, no flow, and the field at `initial_field_state` (default:
        demagnetised)."""
        p = self.reservoir_pressure / self.pressure_scale
        hydraulic = jnp.stack([p, p, jnp.zeros_like(p)])
        if self.field is None:
            return hydraulic
        field = (
            self.field.init_state()
            if self.initial_field_state is None
            else self.initial_field_state
        )
        return jnp.concatenate([hydraulic, field])

    def force(self, x, v, current, state):
        """Force [N] against the motion and d state / dt at travel `x` [m], velocity `v`
        [m/s] and command `current` [A].

        **Raises:** `ValueError` for a NaN or infinite concrete `x`, `v` or `current`."""
        for name, value, unit in (("x", x, "m"), ("v", v, "m/s"), ("current", current, "A")):
            check_finite(name, value, unit=unit)
        valve = self.valve
        p_reb, p_com, p_res = self.pressures(x, state)
        q, q_f, q_p = self.flows(x, current, state)
        reb, com = self.volumes(x)
        beta, p0 = self.effective_bulk_modulus, self.reservoir_pressure
        a_ann, a_pis = valve.annulus_area, valve.piston_area
        # mass-conserving pressure rates; dV_reb/dt = -A_ann v, dV_com/dt = A_pis v
        dp_reb = beta / reb * (q_p - q + a_ann * v) + (p_reb - p0) * a_ann * v / reb
        dp_com = beta / com * (q_f - q_p - a_pis * v) - (p_com - p0) * a_pis * v / com
        b = self.gap_flux_density(current, state)
        dq = (p_reb - p_res - valve.valve_pressure_drop_at_field(q, b)) / self.valve_inertance
        hydraulic = jnp.stack([dp_reb / self.pressure_scale, dp_com / self.pressure_scale,
                               dq / self.flow_scale])  # fmt: skip
        if self.field is None:
            dstate = hydraulic
        else:
            dstate = jnp.concatenate([hydraulic, self.field.derivative(current, state[3:])])
        force = p_reb * a_ann - p_com * a_pis + valve.friction(v)
        return force, dstate

    def prepare(self):
        """Nothing to prepare: this damper itself."""
        return self

    def check_travel(self, x):
        """`ValueError` if a concrete travel `x` [m] leaves ±`stroke`/2 (mid-stroke origin)."""
        xs, half = concrete(x), concrete(0.5 * self.stroke)
        if xs is None or half is None:
            return
        if np.any(np.abs(xs) > half * (1 + 1e-12)):
            raise ValueError(
                f"x must stay within ±stroke/2 = ±{float(np.max(half)):.6g} m of mid-stroke; "
                f"got {float(np.max(np.abs(xs))):.6g} m"
            )


SEED002_COMPRESSIBLE = CompressibleTwinTube()
"""The seed 002 reference damper (module docstring)."""


def with_current(damper: CompressibleTwinTube, current) -> CompressibleTwinTube:
    """`damper` whose field starts settled at the steady `current` [A] ≥ 0 (its
    `FieldDynamics.steady_state`; a circuit solve: build it outside a long-compiling
    trace); without a `field`, `damper` itself."""
    if damper.field is None:
        return damper
    state = damper.field.steady_state(float_array(current))
    return eqx.tree_at(lambda d: d.initial_field_state, damper, state,
                       is_leaf=lambda v: v is None)  # fmt: skip
