r"""Systems other than the quarter car that carry a damper.

- `EngineMount3DOF`: a quarter engine on an MR mount on the body of a quarter vehicle
  (seed 001 §5, eqs. 39–43, Table 4), excited by the engine force $F_0\sin\omega t$ and,
  optionally, the road.
- `ImpactRig`: a moving mass hitting the piston rod of an industrial impact absorber
  (seed 003 §4, eqs. 10–11), the stopping process of seed 003.

Both implement `jaxmr.vehicles.AbstractVehicle`, so `jaxmr.simulate.simulate` runs them with
any damper and controller. Read each class for what "sprung", "travel" and "tyre force"
mean in it.
"""

import math

import equinox as eqx
import jax.numpy as jnp
import jax.scipy.special as jss

from ._numerics import smooth_step, softplus
from ._validation import check_nonnegative, check_positive, check_range
from .vehicles import GRAVITY, AbstractVehicle, Measurements, Responses

_ACCELERATION_OUTPUTS = ("body", "engine")


class EngineMount3DOF(AbstractVehicle):
    r"""Quarter engine on an MR mount on a quarter vehicle (seed 001 §5, eqs. 39–43).

    Three masses in series: the engine $m_e$ (displacement $x_e$) on the mount (the
    damper) on the body $m_b$ ($x_b$, the seed's "spring-loaded" mass) on the suspension
    $k_b, c_b$ on the unsprung mass $m_t$ ($x_t$) on the tyre $k_t$ (and optional $c_t$) on
    the road $x_r$:

    $$m_e \ddot x_e = F_e(t) - F,\qquad
      m_b \ddot x_b = F - k_b (x_b - x_t) - c_b (\dot x_b - \dot x_t),$$
    $$m_t \ddot x_t = k_b (x_b - x_t) + c_b (\dot x_b - \dot x_t)
      - k_t (x_t - x_r) - c_t (\dot x_t - \dot x_r).$$

    The mount is the damper: its travel is $x = x_e - x_b$ (extension positive, the engine
    end above, DESIGN.md §3) and its force $F(x, \dot x, i, \cdot)$ acts against that
    motion, $-F$ on the engine and $+F$ on the body. With `jaxmr.hysteresis.ElastomerBoucWen`
    (seed 001 eqs. 16–23) this is the seed's model: its eqs. 39 and 40 write the mount
    force as $k_1(x_1 - x_2) + c_2(\dot x_1 - \dot x_b) + \alpha z$ on the engine and as
    $k_2(x_2 - x_b) + c_1(\dot x_2 - \dot x_b) + c_2(\dot x_1 - \dot x_b) + \alpha z$ on the
    body, the same force by eq. 42; eqs. 42–43 (the rubber's internal displacement and the
    Bouc–Wen variable) are that damper's internal state. Displacements are measured from
    static equilibrium, so gravity and the static preloads cancel.

    **Engine force.** $F_e = F_0 \sin(\omega t + \varphi)$, $\omega = 2\pi f$. The vehicle
    interface has no time argument, so the harmonic force comes from two internal states,
    a harmonic oscillator $\dot q_s = \omega q_c$, $\dot q_c = -\omega q_s$ started at
    $(\sin\varphi, \cos\varphi)$, and $F_e = F_0\, q_s / \sqrt{q_s^2 + q_c^2}$. The
    normalisation removes the amplitude drift of a fixed-step integrator (RK4 shrinks an
    undamped oscillation by $(\omega h)^6/144$ per step, 0.4 % over 5 s at 35 Hz and
    1 ms); the phase error left is a relative frequency error of $(\omega h)^4/120$
    ($2\cdot10^{-5}$ at 35 Hz, 1 ms). Unlike a phase state $\theta = \omega t$, the states
    stay bounded, so float32 runs keep their accuracy. The road channel stays free for
    the road (seed 001 §5.2.2 combines both); pass a zero road for the engine alone.

    **Controllers.** `measurements` reports the engine as the "sprung" end and the body as
    the "unsprung" end of the damper: `sprung_velocity` $= \dot x_e$,
    `unsprung_velocity` $= \dot x_b$, `travel` $= x$, `relative_velocity` $= \dot x$. So
    `jaxmr.control.Skyhook` is skyhook on the engine (on while $\dot x_e \dot x > 0$), and
    seed 001 §5.1's law for the body, $I = I_{max}$ while $\dot x_b(\dot x_e - \dot x_b)
    \le 0$ and 0 otherwise (a sky damper on the body, reachable when $F = -c\,\dot x_b$
    resists the mount motion), is `jaxmr.control.Groundhook` (on/off in the limit of a
    large gain, which saturates at $I_{max}$).

    **Outputs.** `sprung_acceleration` is the body acceleration $\ddot x_b$ (the isolated
    mass, what the comfort integrals of `simulate` weight), or the engine acceleration
    $\ddot x_e$ with `acceleration_output="engine"`; the isolation rate of seed 001
    eq. 44, $20\log_{10}(a_e/a_b)$, is `jaxmr.metrics.isolation_rate` of the two runs.
    `suspension_travel` is the mount travel $x$ (what `simulate` stores), `tyre_force` the
    dynamic tyre force $k_t(x_r - x_t) + c_t(\dot x_r - \dot x_t)$ (positive in
    compression).

    **Fields** (defaults: seed 001 Table 4 as printed, a heavy vehicle):
    - `engine_mass` $m_e$ = 300 kg, `body_mass` $m_b$ = 6615 kg, `unsprung_mass`
      $m_t$ = 500 kg;
    - `suspension_stiffness` $k_b$ = 4.95 MN/m, `suspension_damping` $c_b$ = 30 kN·s/m,
      `tyre_stiffness` $k_t$ = 1.143 MN/m, `tyre_damping` $c_t$ = 0 N·s/m;
    - `force_amplitude` $F_0$ = 1000 N (seed 001 gives no value: the order of the
      second-order free force of a four-cylinder engine), `engine_frequency` $f$ = 35 Hz
      (seed 001 Fig. 18; Table 5 covers 15–75 Hz), `engine_phase` $\varphi$ = 0 rad;
    - `acceleration_output` (static): `"body"` or `"engine"`.

    State: `[x_e, ẋ_e, x_b, ẋ_b, x_t, ẋ_t, q_s, q_c]` [m, m/s, …, -, -].
    """

    engine_mass: float = 300.0
    body_mass: float = 6615.0
    unsprung_mass: float = 500.0
    suspension_stiffness: float = 4.95e6
    suspension_damping: float = 3.0e4
    tyre_stiffness: float = 1.143e6
    tyre_damping: float = 0.0
    force_amplitude: float = 1000.0
    engine_frequency: float = 35.0
    engine_phase: float = 0.0
    acceleration_output: str = eqx.field(static=True, default="body")

    def __check_init__(self):
        check_positive("engine_mass", self.engine_mass, unit="kg")
        check_positive("body_mass", self.body_mass, unit="kg")
        check_positive("unsprung_mass", self.unsprung_mass, unit="kg")
        check_positive("suspension_stiffness", self.suspension_stiffness, unit="N/m")
        check_nonnegative("suspension_damping", self.suspension_damping, unit="N·s/m")
        check_positive("tyre_stiffness", self.tyre_stiffness, unit="N/m")
        check_nonnegative("tyre_damping", self.tyre_damping, unit="N·s/m")
        check_nonnegative("force_amplitude", self.force_amplitude, unit="N")
        check_nonnegative("engine_frequency", self.engine_frequency, unit="Hz")
        check_range("engine_phase", self.engine_phase, unit="rad")
        if self.acceleration_output not in _ACCELERATION_OUTPUTS:
            raise ValueError(
                f"acceleration_output must be one of {_ACCELERATION_OUTPUTS}; "
                f"got {self.acceleration_output!r}"
            )

    @property
    def static_tyre_load(self):
        return (self.engine_mass + self.body_mass + self.unsprung_mass) * GRAVITY

    @property
    def damper_mass(self):
        # the mount moves the engine relative to the body: their reduced mass
        return self.engine_mass * self.body_mass / (self.engine_mass + self.body_mass)

    @property
    def highest_frequency(self):
        # Gershgorin bounds of M⁻¹K and M⁻¹C of the suspension and tyre (the mount is the
        # damper's), added so that the bound also covers the damped modes; and ω.
        kb, kt = self.suspension_stiffness, self.tyre_stiffness
        cb, ct = self.suspension_damping, self.tyre_damping
        mb, mt = self.body_mass, self.unsprung_mass
        k_rate = jnp.maximum(2 * kb / mb, (2 * kb + kt) / mt)
        c_rate = jnp.maximum(2 * cb / mb, (2 * cb + ct) / mt)
        return jnp.maximum(jnp.sqrt(k_rate) + c_rate, self.angular_frequency)

    @property
    def travel_scale(self):
        # seed 001 §2: the mount is designed for a 10 mm stroke (±5 mm)
        return 5e-3

    @property
    def angular_frequency(self):
        """Engine excitation $\\omega = 2\\pi f$ [rad/s]."""
        return 2 * math.pi * self.engine_frequency

    def init_state(self):
        phase = jnp.asarray(self.engine_phase, dtype=jnp.result_type(float, self.engine_phase))
        zero = jnp.zeros_like(phase)
        return jnp.stack([zero, zero, zero, zero, zero, zero, jnp.sin(phase), jnp.cos(phase)])

    def damper_motion(self, state):
        return state[0] - state[2], state[1] - state[3]

    def engine_force(self, state):
        """Engine force $F_0 \\sin(\\omega t + \\varphi)$ [N] from the oscillator states."""
        qs, qc = state[6], state[7]
        return self.force_amplitude * qs / jnp.sqrt(qs * qs + qc * qc)

    def _tyre_force(self, state, road_height, road_velocity):
        return self.tyre_stiffness * (road_height - state[4]) + self.tyre_damping * (
            road_velocity - state[5]
        )

    def derivative(self, state, damper_force, road_height, road_velocity):
        suspension = self.suspension_stiffness * (state[2] - state[4]) + (
            self.suspension_damping * (state[3] - state[5])
        )
        tyre = self._tyre_force(state, road_height, road_velocity)
        w = self.angular_frequency
        return jnp.stack(
            [
                state[1],
                (self.engine_force(state) - damper_force) / self.engine_mass,
                state[3],
                (damper_force - suspension) / self.body_mass,
                state[5],
                (suspension + tyre) / self.unsprung_mass,
                w * state[7],
                -w * state[6],
            ]
        )

    def measurements(self, state, road_height):
        x, v = self.damper_motion(state)
        return Measurements(state[1], state[3], x, v, state[4] - road_height)

    def outputs(self, state, dstate, damper_force, road_height, road_velocity):
        x, _ = self.damper_motion(state)
        a = dstate[1] if self.acceleration_output == "engine" else dstate[3]
        return Responses(a, x, self._tyre_force(state, road_height, road_velocity))


def _softplus_integral(u):
    r"""$G(u) = \int_{-\infty}^{u} \log(1 + e^w)\,\mathrm{d}w = -\mathrm{Li}_2(-e^u)$.

    For $u > 0$ the inversion formula $G(u) = \pi^2/6 + u^2/2 - G(-u)$ keeps $e^u$ from
    overflowing; both branches are finite, so the gradient is too.
    """
    positive = u > 0
    g = -jss.spence(1.0 + jnp.exp(jnp.where(positive, -u, u)))
    return jnp.where(positive, math.pi**2 / 6 + 0.5 * u * u - g, g)


class ImpactRig(AbstractVehicle):
    r"""A moving mass stopped by an impact absorber (seed 003 §4, eqs. 10–11, Fig. 8).

    The moving mass $m_1$ (the wagon, displacement $x_1$) arrives with velocity $v_0$ at
    the piston rod and piston $m_2$ ($x_2$), at rest at full extension; the contact has
    the stiffness $k_1$ of the rod (and of the contact face) and a dissipation $b_r$; the
    absorber force $F$ acts on $m_2$; the end stop $k_2$ acts beyond the stroke
    $x_{max}$; $m_1$ feels a viscous friction $b_m$ and the pull $m_1 g\sin\theta$ of an
    inclined plane:

    $$m_1 \ddot x_1 = -P - b_m \dot x_1 + m_1 g \sin\theta,\qquad
      m_2 \ddot x_2 = P - F - k_2\,\mathrm{softplus}(x_2 - x_{max}),$$
    $$P = k_1\,\mathrm{softplus}(\delta) + b_r\,\sigma(\delta)\,\dot\delta,
      \qquad \delta = x_1 - x_2,$$

    with $\mathrm{softplus}(u) = s\log(1 + e^{u/s})$ and $\sigma(u) = \tfrac12(1 +
    \tanh(u/s))$ at the widths `contact_smoothing` and `stop_smoothing`.
    Differences from seed 003 eqs. 10–11, on purpose:
    - eq. 10 writes the impact loss as $-b_r|\dot x_1 - \dot x_2|$ on $m_1$ only. With the
      absolute value the force is not dissipative (it always pushes $m_1$ back), and it
      breaks action and reaction. The text says the force is proportional to the
      velocity difference and dissipates only while $\dot x_1 \ne \dot x_2$; it is taken
      here as a dashpot $b_r\dot\delta$ acting on both masses, so $b_r\dot\delta^2 \ge 0$.
    - eqs. 10–11 join $m_1$ and $m_2$ with a spring that can pull. Here the contact is
      one-sided (smoothly), so the rod can leave the mass when the absorber pushes it
      back (the bounces of seed 003 Fig. 17). Its damping is gated by $\sigma(\delta)$ and
      is the linear Kelvin–Voigt law: it can pull briefly just before separation.
    - eq. 11's end stop $k_2 f(x_2)$ is a step from 0 to $k_2$ at $x_{max}$ (seed 003 §4:
      100 000 N/mm beyond 70 mm), smoothed here by the softplus.
    - eq. 11 adds $F_b$; here the absorber force $F$ is the force against the motion
      (DESIGN.md §3), hence $-F$.

    **Sign convention.** `damper_motion` returns the piston stroke $x_2$ and its velocity
    $\dot x_2$: positive *into* the absorber (compression), zero at full extension, where
    the stopping starts. DESIGN.md §3's travel is extension-positive; here the absorber's
    fixed housing is the lower end and the rod is pushed towards it, so
    $x = x_2$ counts the other way round. What §3 requires of the force still holds: $F$
    resists the motion, $F\dot x_2 \ge 0$ for a dissipative absorber, and a spring term
    $k x$ resists compression. Position-dependent dampers see $x \in [0, x_{max}]$.

    **Controllers.** `measurements`: `travel` $= x_2$, `relative_velocity` $= \dot x_2$,
    `sprung_velocity` $= \dot x_2$ (the rod end), `unsprung_velocity` $= 0$ (the housing).
    Seed 003 §6's laws $i = K_p x$, $i = K_p x^2$ are `jaxmr.control.PositionProportional`
    with the gain of `jaxmr.control.impact_gain`.

    **Outputs.** `sprung_acceleration` is the acceleration $\ddot x_1$ of the moving mass
    (its deceleration, the load on the stopped goods), `suspension_travel` the stroke
    $x_2$, and `tyre_force` the force on the foundation, $F$ + end-stop force. The road
    inputs are ignored (give `simulate` a zero road on the time grid).
    `static_tyre_load` is the weight $m_1 g$, so `tyre_load_ratio` reads as the RMS base
    force in units of that weight.

    **Energy.** Two extra states integrate the work absorbed by the damper,
    $W_F = \int F \dot x_2\,\mathrm{d}t$ (its own springs included), and the contact and
    friction losses $W_L = \int (b_r\sigma\dot\delta^2 + b_m\dot x_1^2)\,\mathrm{d}t$.
    `mechanical_energy(state)` (kinetic + contact + end-stop potential − gravity work) plus
    $W_F + W_L$ is conserved exactly by the equations.

    **Stiffness.** The contact and the end stop make the system stiff: with the defaults
    `highest_frequency` bounds the rates by $\sqrt{(2k_1 + k_2)/m_2} + 2b_r/m_2 \approx
    2.6\cdot10^4$ s⁻¹, and `jaxmr.simulate.stable_substeps` gives 14 RK4 sub-steps per
    1 ms sample (71 µs); the damper's own slope at rest may ask for more.

    **Fields** (defaults: seed 003 Fig. 10, $E_k \approx 40$ J at 0.35 m/s, see
    `energy_to_absorb`):
    - `moving_mass` $m_1$ = 134 kg (seed 003 §6: wagons of 88 or 134 kg);
    - `rod_mass` $m_2$ = 0.7 kg (not given: a steel rod of 18 mm diameter and 310 mm
      length, 0.62 kg, plus the 25 mm piston);
    - `rod_stiffness` $k_1$ = 1e8 N/m (not given: the axial stiffness $EA/L$ of that
      rod is 1.7e8 N/m, in series with the contact face);
    - `contact_damping` $b_r$ = 2000 N·s/m (not given: a contact damping ratio of about
      0.12, restitution ≈ 0.7);
    - `friction_damping` $b_m$ = 0 N·s/m (not given);
    - `slope_angle` $\theta$ = 20° = 0.349 rad (seed 003 §6: 0–20°);
    - `impact_velocity` $v_0$ = 0.35 m/s (seed 003 Figs. 10, 17, 19a);
    - `stroke` $x_{max}$ = 0.07 m, `stop_stiffness` $k_2$ = 1e8 N/m (seed 003 §4);
    - `stop_smoothing` = 1e-5 m, `contact_smoothing` = 1e-6 m: the softplus widths. The
      stop pushes with 0.05 N 0.1 mm before the end of the stroke; the contact force is
      $k_1 s\ln 2$ = 69 N at first touch ($\delta = 0$) and within 0.005 N of the linear
      law from $\delta$ = 10 µm (1 kN) on.

    State: `[x_1, ẋ_1, x_2, ẋ_2, W_F, W_L]` [m, m/s, m, m/s, J, J], starting at
    `[0, v0, 0, 0, 0, 0]`.
    """

    moving_mass: float = 134.0
    rod_mass: float = 0.7
    rod_stiffness: float = 1e8
    contact_damping: float = 2000.0
    friction_damping: float = 0.0
    slope_angle: float = 20.0 * math.pi / 180.0
    impact_velocity: float = 0.35
    stroke: float = 0.07
    stop_stiffness: float = 1e8
    stop_smoothing: float = 1e-5
    contact_smoothing: float = 1e-6

    def __check_init__(self):
        check_positive("moving_mass", self.moving_mass, unit="kg")
        check_positive("rod_mass", self.rod_mass, unit="kg")
        check_positive("rod_stiffness", self.rod_stiffness, unit="N/m")
        check_nonnegative("contact_damping", self.contact_damping, unit="N·s/m")
        check_nonnegative("friction_damping", self.friction_damping, unit="N·s/m")
        check_range("slope_angle", self.slope_angle, -math.pi / 2, math.pi / 2, unit="rad")
        check_range("impact_velocity", self.impact_velocity, unit="m/s")
        check_positive("stroke", self.stroke, unit="m")
        check_nonnegative("stop_stiffness", self.stop_stiffness, unit="N/m")
        check_positive("stop_smoothing", self.stop_smoothing, unit="m")
        check_positive("contact_smoothing", self.contact_smoothing, unit="m")

    @property
    def static_tyre_load(self):
        return self.moving_mass * GRAVITY

    @property
    def damper_mass(self):
        return self.rod_mass

    @property
    def highest_frequency(self):
        # Gershgorin bounds of M⁻¹K and M⁻¹C (contact, stop, friction), added so that the
        # bound also covers the damped contact mode.
        m1, m2 = self.moving_mass, self.rod_mass
        k1, br = self.rod_stiffness, self.contact_damping
        k_rate = jnp.maximum(2 * k1 / m1, (2 * k1 + self.stop_stiffness) / m2)
        c_rate = jnp.maximum((2 * br + self.friction_damping) / m1, 2 * br / m2)
        return jnp.sqrt(k_rate) + c_rate

    @property
    def travel_scale(self):
        return self.stroke

    @property
    def travel_centre(self):
        # the absorber works over 0 ≤ x₂ ≤ stroke
        return 0.5 * self.stroke

    @property
    def gravity_force(self):
        """Pull of the inclined plane on the moving mass, $m_1 g \\sin\\theta$ [N]."""
        return self.moving_mass * GRAVITY * jnp.sin(self.slope_angle)

    @property
    def energy_to_absorb(self):
        r"""$E_k = \tfrac12 m_1 v_0^2 + m_1 g\sin\theta\, x_{max}$ [J]: the impact energy
        plus the gravity work over the stroke.

        This is what the absorber must dissipate to stop the mass at the end of the
        stroke, the $E_k$ of seed 003 eqs. 13–14. The seed's quoted energies (11–125 J at
        0.3–1.0 m/s with 88 or 134 kg) are far above $\tfrac12 m v^2$ alone, so they
        include the gravity work: 134 kg at 0.35 m/s on 20° gives 8.2 + 31.5 = 39.7 J,
        Fig. 10's "$E_k \approx 40$ J at 0.35 m/s".
        """
        v0 = self.impact_velocity
        return 0.5 * self.moving_mass * v0 * v0 + self.gravity_force * self.stroke

    def init_state(self):
        v0 = jnp.asarray(self.impact_velocity, jnp.result_type(float, self.impact_velocity))
        zero = jnp.zeros_like(v0)
        return jnp.stack([zero, v0, zero, zero, zero, zero])

    def damper_motion(self, state):
        return state[2], state[3]

    def contact_force(self, state):
        """Force [N] between the moving mass and the rod (pushing them apart when > 0)."""
        s = self.contact_smoothing
        delta, ddelta = state[0] - state[2], state[1] - state[3]
        gate = smooth_step(delta, s)
        return self.rod_stiffness * softplus(delta, s) + self.contact_damping * gate * ddelta

    def stop_force(self, x):
        """End-stop force [N] at stroke `x` [m] (resisting compression)."""
        return self.stop_stiffness * softplus(x - self.stroke, self.stop_smoothing)

    def derivative(self, state, damper_force, road_height, road_velocity):
        s = self.contact_smoothing
        p = self.contact_force(state)
        ddelta = state[1] - state[3]
        loss = self.contact_damping * smooth_step(state[0] - state[2], s) * ddelta**2
        loss = loss + self.friction_damping * state[1] ** 2
        return jnp.stack(
            [
                state[1],
                (self.gravity_force - p - self.friction_damping * state[1]) / self.moving_mass,
                state[3],
                (p - damper_force - self.stop_force(state[2])) / self.rod_mass,
                damper_force * state[3],
                loss,
            ]
        )

    def mechanical_energy(self, state):
        r"""Kinetic + contact + end-stop potential energy − gravity work [J].

        The potentials are the exact integrals of the smoothed forces,
        $k s^2 G(u/s)$ with $G(u) = -\mathrm{Li}_2(-e^u)$, so that
        `mechanical_energy + W_F + W_L` is constant along any solution.
        """
        m1, m2 = self.moving_mass, self.rod_mass
        sc, ss = self.contact_smoothing, self.stop_smoothing
        kinetic = 0.5 * m1 * state[1] ** 2 + 0.5 * m2 * state[3] ** 2
        contact = self.rod_stiffness * sc**2 * _softplus_integral((state[0] - state[2]) / sc)
        stop = self.stop_stiffness * ss**2 * _softplus_integral((state[2] - self.stroke) / ss)
        return kinetic + contact + stop - self.gravity_force * state[0]

    def measurements(self, state, road_height):
        x, v = self.damper_motion(state)
        return Measurements(v, 0.0 * v, x, v, 0.0 * v)

    def outputs(self, state, dstate, damper_force, road_height, road_velocity):
        x, _ = self.damper_motion(state)
        return Responses(dstate[1], x, damper_force + self.stop_force(x))
