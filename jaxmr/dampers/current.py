r"""Current and field dynamics shared by every MR damper (seed 003 eq. 7; seed 000 §1).

Seed 003 eq. 7 writes the controllable force as
$F_\tau(s) = k_H e^{-sT_d} U(s) / ((T_e s + 1)(T_m s + 1))$: an electrical lag
$T_e = L/R$, a fluid (field-formation) lag $T_m$ (1–2 ms) and a particle-chain delay $T_d$
(2–5 ms). `CurrentDynamics` realises this chain as smooth states:

1. **Coil.** $L\,\dot i = V - R\,i$ with the driver voltage
   $V = \mathrm{clip}_{\pm V_{max}}\big(R\, i_{cmd} + G\,(i_{cmd} - i)\big)$. With the
   regulator gain $G = 0$ it is a voltage drive ($V = R i_{cmd}$, time constant $L/R$ as in
   seed 003); a large $G$ is the current-controlled driver of seed 000 §1 (Yang et al.), whose
   over-drive voltage is limited by $V_{max}$. The clip is smooth (width `voltage_smoothing`).
2. **Fluid lag.** $T_m \dot i_m = i - i_m$.
3. **Chain delay.** The pure delay $e^{-sT_d}$ is realised by two first-order lags of
   $T_d/2$ each (same mean delay $T_d$, monotone step response, no negative undershoot
   as a Padé approximant would give, which would be unphysical for an even yield law).

The output $i_{eff}$ (the last stage) is the current that sets the field in the gap.
State: `[i, i_m, d_1, d_2]`, all in A.
"""

from __future__ import annotations

import jax.numpy as jnp

from .._fields import AbstractModel, FloatLike, nonnegative, positive
from .._numerics import smooth_clip


class CurrentDynamics(AbstractModel):
    """Coil, driver, fluid lag and chain delay (module docstring).

    **Fields:**
    - `resistance`: coil resistance R [Ω].
    - `inductance`: coil inductance L [H] (`jaxmr.magnetics.Coil` gives both; a damper
      that models its coil puts the coil's values here, see its `current_dynamics`).
    - `max_voltage`: driver supply limit V_max [V].
    - `regulator_gain`: G [V/A]; 0 for a voltage drive, large for a current driver.
    - `fluid_time_constant`: T_m [s] (seed 003: 1–2 ms).
    - `chain_delay`: T_d [s] (seed 003: 2–5 ms).
    - `voltage_smoothing`: width of the smooth voltage clip [V].
    """

    resistance: FloatLike = positive(4.0, "Ω")
    inductance: FloatLike = positive(0.02, "H")
    max_voltage: FloatLike = positive(12.0, "V")
    regulator_gain: FloatLike = nonnegative(0.0, "V/A")
    fluid_time_constant: FloatLike = positive(1.5e-3, "s")
    chain_delay: FloatLike = positive(3e-3, "s")
    voltage_smoothing: FloatLike = positive(0.05, "V")

    @property
    def electrical_time_constant(self):
        """T_e = L/R [s]."""
        return self.inductance / self.resistance

    def init_state(self):
        """All stages at rest (0 A), shape (4,)."""
        return jnp.zeros((4,))

    def effective_current(self, state):
        """The current that sets the field, i_eff [A] (last stage)."""
        return state[3]

    def voltage(self, command, state):
        """Driver voltage [V] for the current command [A]."""
        i = state[0]
        v = self.resistance * command + self.regulator_gain * (command - i)
        return smooth_clip(v, -self.max_voltage, self.max_voltage, self.voltage_smoothing)

    def derivative(self, command, state):
        """d state / dt [A/s] for the current command `command` [A]."""
        i, i_m, d1, d2 = state[0], state[1], state[2], state[3]
        di = (self.voltage(command, state) - self.resistance * i) / self.inductance
        di_m = (i - i_m) / self.fluid_time_constant
        half = 0.5 * self.chain_delay
        return jnp.stack([di, di_m, (i_m - d1) / half, (d1 - d2) / half])
