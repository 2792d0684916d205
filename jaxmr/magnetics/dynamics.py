r"""Field dynamics of an MR valve's magnetic circuit: the coil's inductance from the
circuit's reluctance, eddy currents in solid iron and the iron's hysteresis (remanence).

**The lumped law.** One flux $\Phi$ [Wb] links the $N$-turn coil and crosses the gaps of a
`SeriesCircuit` (`jaxmr.magnetics.circuit`), whose anhysteretic MMF drop is $F(\Phi)$.
Solid iron carries eddy currents that oppose every change of the flux; lumped, they are a
shorted winding of conductance $G_e$ [S] (next section), whose ampere-turns are
$G_e\dot\Phi$. The iron's hysteresis adds its coercive MMF $\ell_{Fe}H_c z$ (last
section). Ampère's law around the flux path and the coil's voltage equation read

$$N i = F(\Phi) + \ell_{Fe} H_c z + G_e\dot\Phi, \qquad V = R i + N\dot\Phi,$$

and eliminating the coil current $i$,

$$\Big(\frac{N^2}{R} + G_e\Big)\dot\Phi = \frac{N V}{R} - F(\Phi) - \ell_{Fe}H_c z .$$

Linearised about an operating point ($\mathcal{R}_m = \mathrm{d}F/\mathrm{d}\Phi$, the
incremental reluctance) this is a first-order lag of time constant

$$\tau = \frac{N^2/R + G_e}{\mathcal{R}_m} = \frac{L}{R} + \frac{G_e}{\mathcal{R}_m},
\qquad L = \frac{N^2}{\mathcal{R}_m}$$

(the coil's inductance from the reluctance, `Coil.inductance`, and the eddy-current time
constant). For linear materials and a voltage step $V_0$ from rest the flux is exactly
$\Phi = (N V_0/R)/\mathcal{R}_m\,(1 - e^{-t/\tau})$.

**Eddy conductance.** In a solid round core of radius $a$ and length $l$ carrying an
axial flux density $B(t)$, the azimuthal field $E_\theta = r\dot B/2$ drives
$J = \sigma E_\theta$; the eddy ampere-turns enclosed at radius r,
$\int_r^a J\,l\,\mathrm{d}r'$, weighted by the share of the flux they link,
$r^2/a^2$, give $\sigma l\dot\Phi/(8\pi)$, so $G_e = \sigma l/(8\pi)$, independent of $a$
(`solid_core_eddy_conductance`). A tube $r_i < r < r_o$ carrying the return flux links
the fraction $f(r) = (r_o^2 - r^2)/(r_o^2 - r_i^2)$ of the core flux, so
$G_e = \frac{\sigma l}{2\pi}\int_{r_i}^{r_o} f^2\,\mathrm{d}r/r$ (closed form,
`return_shell_eddy_conductance`); an end plate (yoke) of thickness t, in which the flux
turns from axial to radial, links a share falling linearly through its thickness
($\int_0^t (1 - z/t)^2\mathrm{d}z = t/3$), over the pole ($r < r_c$), the coil window
($r_c < r < r_i$) and the wall (`yoke_eddy_conductance`). The lumped law assumes a
uniform flux density over each section: the gaps set the flux, and the iron's high
permeability would otherwise crowd a fast change to the surface (skin depth
$\sqrt{2/(\omega\mu\sigma)}$), so it is the first-order (slow-change) approximation, and
it ignores the coil bobbin (taken non-conducting).

**Hysteresis.** The iron's B–H law is its anhysteretic curve (the circuit's material)
shifted by $\pm H_c$: $H = H_{an}(B) + H_c z$, with the branch variable $z \in (-1, 1)$
following the flux as a Dahl (Bouc–Wen, n = 1) element,
$\dot z = (\dot\Phi/\Phi_{sw})(1 - z\,\mathrm{sgn}\,\dot\Phi)$
(the Bouc–Wen law of `jaxmr.dampers.bouc_wen` with γ = A = 1, β = 0), $\Phi_{sw}$ the flux
change over which a branch switches. On a major loop the coercivity is $H_c$ exactly; in
a gapped circuit the remanent flux at zero current solves $F(\Phi_r) = \ell_{Fe}H_c$
(`remanent_flux`), about $\ell_{Fe}H_c$ over the gaps' reluctance.

**Drive.** `drive="voltage"`: $V = R\,i_{cmd}$ (a supply set to the voltage that gives the
commanded current in steady state). `drive="current"`: a current-regulated supply with
compliance $[V_{min}, V_{max}]$: it applies the voltage that holds $i = i_{cmd}$,
$V^* = R\,i_{cmd} + N\dot\Phi^*$ with $\dot\Phi^* = (N i_{cmd} - F - \ell_{Fe}H_cz)/G_e$,
clipped smoothly to its compliance; within it the coil current is the command and only
the eddy currents lag the flux, outside it the coil's $L/R$ acts too (the formula above
with the clipped $V$ reduces to $\dot\Phi^*$ when nothing clips).

State: $[\Phi/\Phi_s, z]$ (`flux_scale` $\Phi_s$, so the states are of order one).
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .._fields import AbstractModel, FloatLike, nonnegative, positive, quantity
from .._numerics import smooth_clip, smooth_ramp
from .._validation import check_less, check_positive
from .circuit import SeriesCircuit

DRIVES = ("voltage", "current")


def solid_core_eddy_conductance(conductivity, length):
    r"""Eddy conductance $G_e = \sigma l/(8\pi)$ [S] of a solid round core carrying an
    axial flux over `length` l [m], of `conductivity` σ [S/m] (module docstring)."""
    check_positive("conductivity", conductivity, unit="S/m")
    check_positive("length", length, unit="m")
    return conductivity * length / (8.0 * math.pi)


def _log(x):
    """ln x: NumPy for concrete numbers, so that the module constants built from these
    conductances at import do not start JAX's backend (which would freeze its CPU device
    count, `jaxmr.cli`); `jnp.log` for JAX arrays and tracers (gradients)."""
    return jnp.log(x) if isinstance(x, jax.Array) else np.log(x)


def _shell_integral(inner_radius, outer_radius):
    r"""$\int_{r_i}^{r_o} f^2\,\mathrm{d}r/r$ with $f = (r_o^2 - r^2)/(r_o^2 - r_i^2)$:
    $[r_o^4\ln(r_o/r_i) - r_o^2(r_o^2 - r_i^2) + (r_o^4 - r_i^4)/4]/(r_o^2 - r_i^2)^2$."""
    ri2, ro2 = inner_radius**2, outer_radius**2
    num = ro2 * ro2 * _log(outer_radius / inner_radius) - ro2 * (ro2 - ri2)
    return (num + 0.25 * (ro2 * ro2 - ri2 * ri2)) / (ro2 - ri2) ** 2


def return_shell_eddy_conductance(conductivity, length, inner_radius, outer_radius):
    r"""Eddy conductance [S] of a tube $r_i < r < r_o$ [m] of `length` [m] carrying the
    return flux of a core inside it: $\frac{\sigma l}{2\pi}\int_{r_i}^{r_o} f^2\,
    \mathrm{d}r/r$, $f = (r_o^2 - r^2)/(r_o^2 - r_i^2)$ (module docstring)."""
    check_positive("conductivity", conductivity, unit="S/m")
    check_positive("length", length, unit="m")
    check_positive("inner_radius", inner_radius, unit="m")
    check_less("inner_radius", inner_radius, "outer_radius", outer_radius, unit="m")
    return conductivity * length / (2.0 * math.pi) * _shell_integral(inner_radius, outer_radius)


def yoke_eddy_conductance(conductivity, thickness, core_radius, inner_radius, outer_radius):
    r"""Eddy conductance [S] of an end plate (yoke) of `thickness` t [m] in which the flux
    turns from a core of `core_radius` $r_c$ to a return wall $r_i < r < r_o$ [m]:
    $\frac{\sigma t}{6\pi}\big[\tfrac14 + \ln(r_i/r_c) + \int_{r_i}^{r_o} f^2\,
    \mathrm{d}r/r\big]$ (module docstring)."""
    check_positive("conductivity", conductivity, unit="S/m")
    check_positive("thickness", thickness, unit="m")
    check_positive("core_radius", core_radius, unit="m")
    check_less("core_radius", core_radius, "inner_radius", inner_radius, unit="m")
    check_less("inner_radius", inner_radius, "outer_radius", outer_radius, unit="m")
    window = _log(inner_radius / core_radius)
    wall = _shell_integral(inner_radius, outer_radius)
    return conductivity * thickness / (6.0 * math.pi) * (0.25 + window + wall)


class FieldDynamics(AbstractModel):
    r"""Coil, eddy currents and iron hysteresis of a valve's magnetic circuit (module
    docstring): the command current in, the gap flux density out.

    **Fields:**
    - `circuit`: the anhysteretic `SeriesCircuit` (gaps and iron, $F(\Phi)$).
    - `turns` N [-], `resistance` R [Ω] of the coil.
    - `eddy_conductance` $G_e$ [S] ≥ 0 (> 0 for the current drive).
    - `coercive_field` $H_c$ [A/m] ≥ 0 and `iron_length` $\ell_{Fe}$ [m] ≥ 0: the coercive
      MMF $\ell_{Fe}H_c$ of the iron path.
    - `switching_flux` $\Phi_{sw}$ [Wb] > 0 of the Dahl branch variable.
    - `drive` (static): `"voltage"` or `"current"`; `max_voltage`, `min_voltage` [V]: the
      current drive's compliance (a unipolar supply has `min_voltage = 0`);
      `voltage_smoothing` [V] of its smooth clip.
    - `flux_scale` $\Phi_s$ [Wb] of the state; `rate_smoothing` [1/s] of the Dahl element's
      smooth $|\dot\Phi/\Phi_{sw}|$ (at rest z relaxes at this rate: keep it small).
    - `gap_index` (static): the element whose flux density sets the fluid's yield stress
      (default: the circuit's first gap).
    """

    circuit: SeriesCircuit
    turns: FloatLike = positive(unit="")
    resistance: FloatLike = positive(unit="Ω")
    eddy_conductance: FloatLike = nonnegative(0.0, "S")
    coercive_field: FloatLike = nonnegative(0.0, "A/m")
    iron_length: FloatLike = nonnegative(0.0, "m")
    switching_flux: FloatLike = positive(1e-4, "Wb")
    max_voltage: FloatLike = quantity(30.0, "V")
    min_voltage: FloatLike = quantity(0.0, "V")
    voltage_smoothing: FloatLike = positive(0.05, "V")
    flux_scale: FloatLike = positive(1e-3, "Wb")
    rate_smoothing: FloatLike = positive(1e-4, "1/s")
    drive: str = eqx.field(static=True, default="voltage")
    gap_index: int | None = eqx.field(static=True, default=None)

    def __check_init__(self):
        if self.drive not in DRIVES:
            raise ValueError(f"drive must be one of {DRIVES}; got {self.drive!r}")
        check_less("min_voltage", self.min_voltage, "max_voltage", self.max_voltage, unit="V")
        if self.drive == "current":
            check_positive("eddy_conductance (with drive='current')", self.eddy_conductance,
                           unit="S")  # fmt: skip
        if self.gap_index is None:
            self.circuit.gap_index()  # raises if the circuit has no gap

    # --- state ------------------------------------------------------------------------

    def init_state(self):
        r"""Demagnetised and at rest: $[\Phi/\Phi_s, z] = [0, 0]$, shape (2,)."""
        return jnp.zeros((2,))

    def flux(self, state):
        r"""$\Phi$ [Wb]."""
        return state[0] * self.flux_scale

    def coercive_mmf(self, state):
        r"""$\ell_{Fe} H_c z$ [A]."""
        return self.iron_length * self.coercive_field * state[1]

    def gap_flux_density(self, state):
        """Flux density [T] in the gap element that sets the yield stress."""
        i = self.circuit.gap_index() if self.gap_index is None else self.gap_index
        return self.circuit.elements[i].flux_density(self.flux(state))

    def steady_state(self, current):
        r"""The state after `current` [A] ≥ 0 has been held long enough from a demagnetised
        start (approximately: the rising branch, $z = 1 - e^{-\Phi/\Phi_{sw}}$, with $\Phi$
        from $F(\Phi) = N i - \ell_{Fe}H_c$, i.e. z taken as 1 in the balance; an
        integration from it settles the small rest)."""
        lhc = self.iron_length * self.coercive_field
        mmf = smooth_ramp(self.turns * current - lhc, 1e-3 * (lhc + 1.0))
        phi = self.circuit.solve(mmf).flux
        return jnp.stack([phi / self.flux_scale, 1.0 - jnp.exp(-phi / self.switching_flux)])

    # --- dynamics ---------------------------------------------------------------------

    def _balance(self, voltage, state):
        r"""$N V/R - F(\Phi) - \ell_{Fe}H_c z$ [A]."""
        flux_mmf = self.circuit.mmf_drop(self.flux(state))
        return self.turns * voltage / self.resistance - flux_mmf - self.coercive_mmf(state)

    def voltage(self, command, state):
        """Coil voltage [V] the drive applies for the command `command` [A]."""
        r = self.resistance
        if self.drive == "voltage":
            return r * command
        held = self.turns * self._balance(r * command, state) / self.eddy_conductance
        return smooth_clip(r * command + held, self.min_voltage, self.max_voltage,
                           self.voltage_smoothing)  # fmt: skip

    def flux_rate(self, command, state):
        r"""$\dot\Phi = (N V/R - F - \ell_{Fe}H_cz)/(N^2/R + G_e)$ [Wb/s]."""
        n2r = self.turns**2 / self.resistance
        return self._balance(self.voltage(command, state), state) / (n2r + self.eddy_conductance)

    def coil_current(self, command, state):
        r"""Coil current $i = (V - N\dot\Phi)/R$ [A]."""
        rate = self.flux_rate(command, state)
        return (self.voltage(command, state) - self.turns * rate) / self.resistance

    def derivative(self, command, state):
        r"""d state / dt for the command current `command` [A]: $\dot\Phi/\Phi_s$ and the
        Dahl law $\dot z = w - \sqrt{w^2 + s^2}\,z$, $w = \dot\Phi/\Phi_{sw}$ (the Bouc–Wen
        law of `jaxmr.dampers.bouc_wen` with n = 1, γ = A = 1, β = 0; its smooth
        $|w| \ge |w|$ keeps $|z| < 1$)."""
        rate = self.flux_rate(command, state)
        w = rate / self.switching_flux
        dz = w - jnp.sqrt(w * w + self.rate_smoothing**2) * state[1]
        return jnp.stack([rate / self.flux_scale, dz])

    # --- small-signal quantities ------------------------------------------------------

    def static_flux(self, current):
        r"""Anhysteretic flux $\Phi$ [Wb] at a steady `current` [A]: $F(\Phi) = N i$."""
        return self.circuit.solve(self.turns * current).flux

    def remanent_flux(self):
        r"""Flux [Wb] left at zero current on the descending branch once z has reached −1:
        $F(\Phi_r) = \ell_{Fe}H_c$ (module docstring)."""
        return self.circuit.solve(self.iron_length * self.coercive_field).flux

    def incremental_reluctance(self, current):
        r"""$\mathcal{R}_m = \mathrm{d}F/\mathrm{d}\Phi$ [A/Wb] on the anhysteretic curve at
        `current` [A] (at 0 A: the circuit's small-flux reluctance)."""
        flux = self.static_flux(current)
        return jax.jvp(self.circuit.mmf_drop, (flux,), (jnp.ones_like(flux),))[1]

    def inductance(self, current):
        r"""Incremental inductance $L = N^2/\mathcal{R}_m$ [H] at `current` [A]: by the
        implicit-function theorem it equals $N^2\,\mathrm{d}\Phi/\mathrm{d}(Ni)$
        (`jaxmr.magnetics.circuit.incremental_inductance`), and at 0 A it is
        $N^2/\mathcal{R}$ with the small-flux reluctance (`Coil.inductance`)."""
        return self.turns**2 / self.incremental_reluctance(current)

    def time_constant(self, current):
        r"""Small-signal lag $\tau = L/R + G_e/\mathcal{R}_m$ [s] at `current` [A]."""
        reluctance = self.incremental_reluctance(current)
        return (self.turns**2 / self.resistance + self.eddy_conductance) / reluctance

    def step_response(self, t, current):
        r"""Closed-form flux [Wb] of the linear lag after a voltage step to $R\,i$ at
        $t = 0$ from rest: $(N i/\mathcal{R})(1 - e^{-t/\tau})$ with the small-flux
        reluctance (exact for linear materials, no hysteresis, voltage drive)."""
        reluctance = self.circuit.reluctance()
        tau = (self.turns**2 / self.resistance + self.eddy_conductance) / reluctance
        return self.turns * current / reluctance * -jnp.expm1(-jnp.asarray(t) / tau)


def secant_inductance(dynamics: FieldDynamics, current):
    r"""Secant inductance $N\Phi/i$ [H] on the anhysteretic curve at `current` [A] > 0."""
    return dynamics.turns * dynamics.static_flux(current) / current


__all__ = [
    "DRIVES",
    "FieldDynamics",
    "return_shell_eddy_conductance",
    "secant_inductance",
    "solid_core_eddy_conductance",
    "yoke_eddy_conductance",
]
