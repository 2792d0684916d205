r"""Vehicle and test-system models that carry a damper.

Every model is an `equinox.Module` implementing `AbstractVehicle`:

- `init_state()`: state at static equilibrium, shape `(n,)`;
- `damper_motion(state) -> (x, v)`: the damper's relative displacement and velocity
  (extension positive, DESIGN.md §3);
- `derivative(state, damper_force, road_height, road_velocity)`: $\dot y$;
- `measurements(state, road_height)`: what a controller may read (`Measurements`);
- `outputs(state, dstate, damper_force, road_height, road_velocity)`: the responses
  (`Responses`: sprung acceleration [m/s²], suspension travel [m], dynamic tyre force [N]);
- `road_input(road, time)`: the road height and velocity under the wheels at `time`.

A vehicle with several damped corners (`n_corners > 1`, e.g. `HalfCar`) returns one
entry per corner from `damper_motion`, `measurements` and the travel and tyre force of
`outputs`, takes one damper force and road input per corner, and carries the same damper
model (and controller) at every corner; `jaxmr.simulate` maps them over the corners.

Displacements are measured from static equilibrium, so gravity and the static spring
preload cancel; the static tyre load is reported through `static_tyre_load`.
"""

import abc
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp

from ._numerics import softplus
from ._validation import check_nonnegative, check_positive

GRAVITY = 9.80665
"""Standard gravity [m/s²]."""


class Measurements(eqx.Module):
    """Signals a controller may use (all SI): sprung and unsprung absolute velocity [m/s],
    suspension travel x [m], relative velocity v [m/s] and tyre deflection
    $z_u - z_r$ [m] (zero for systems without a tyre, `None` where not given). The tyre
    deflection is not measured on a real car; full-state feedback
    (`jaxmr.control.ClippedOptimal`) assumes an ideal observer of it."""

    sprung_velocity: jnp.ndarray
    unsprung_velocity: jnp.ndarray
    travel: jnp.ndarray
    relative_velocity: jnp.ndarray
    tyre_deflection: jnp.ndarray | None = None


class Responses(eqx.Module):
    """Per-instant responses: sprung acceleration [m/s²], suspension travel [m], dynamic tyre
    force [N] (positive in compression of the tyre, zero at static equilibrium)."""

    sprung_acceleration: jnp.ndarray
    suspension_travel: jnp.ndarray
    tyre_force: jnp.ndarray


class AbstractVehicle(eqx.Module):
    """Interface of the systems that carry a damper (module docstring)."""

    n_corners: ClassVar[int] = 1
    """Number of damped corners (each with its own damper state and current command)."""

    @abc.abstractmethod
    def init_state(self): ...

    @abc.abstractmethod
    def damper_motion(self, state): ...

    @abc.abstractmethod
    def derivative(self, state, damper_force, road_height, road_velocity): ...

    @abc.abstractmethod
    def measurements(self, state, road_height) -> Measurements: ...

    @abc.abstractmethod
    def outputs(self, state, dstate, damper_force, road_height, road_velocity) -> Responses: ...

    @property
    @abc.abstractmethod
    def static_tyre_load(self):
        """Static wheel load [N] (the reference of dynamic tyre load metrics)."""

    @property
    @abc.abstractmethod
    def damper_mass(self):
        """The smallest mass the damper force accelerates [kg] (explicit-step limit)."""

    @property
    @abc.abstractmethod
    def highest_frequency(self):
        """An upper bound of the undamped natural frequencies [rad/s]."""

    @property
    @abc.abstractmethod
    def travel_scale(self):
        """A typical damper travel [m] (where the step limit samples the damper)."""

    @property
    def travel_centre(self):
        """The middle of the damper's working travel [m] (0: it works about equilibrium)."""
        return 0.0

    def road_input(self, road, time):
        """Road height [m] and velocity [m/s] under the wheel at `time` [s]."""
        return road.at(time)


def _bump_stop_force(vehicle, x):
    """Smooth bump/rebound stops beyond ±`bump_stop_clearance` [N] (damper sign convention)."""
    s, c = vehicle.bump_stop_smoothing, vehicle.bump_stop_clearance
    return vehicle.bump_stop_stiffness * (softplus(x - c, s) - softplus(-x - c, s))


def _tyre_force(vehicle, z_u, v_u, road_height, road_velocity):
    r"""Dynamic tyre force [N], positive in compression:
    $k_t(z_r - z_u) + c_t(\dot z_r - \dot z_u)$."""
    return vehicle.tyre_stiffness * (road_height - z_u) + vehicle.tyre_damping * (
        road_velocity - v_u
    )


def _check_suspension(vehicle):
    check_positive("tyre_stiffness", vehicle.tyre_stiffness, unit="N/m")
    check_nonnegative("tyre_damping", vehicle.tyre_damping, unit="N·s/m")
    check_nonnegative("bump_stop_stiffness", vehicle.bump_stop_stiffness, unit="N/m")
    check_positive("bump_stop_clearance", vehicle.bump_stop_clearance, unit="m")
    check_positive("bump_stop_smoothing", vehicle.bump_stop_smoothing, unit="m")


class QuarterCar(AbstractVehicle):
    r"""Two-degree-of-freedom quarter car (seed 000 §4.2, seed 004 eqs. 1–8).

    $$m_s \ddot z_s = -k_s x - F - F_{bs}(x),\qquad
      m_u \ddot z_u = k_s x + F + F_{bs}(x) - k_t (z_u - z_r) - c_t(\dot z_u - \dot z_r),$$

    with $x = z_s - z_u$ and the damper force $F(x, \dot x)$ against the motion. The
    optional bump stops act beyond $|x| >$ `bump_stop_clearance` with stiffness
    `bump_stop_stiffness`, smoothed by a softplus of width `bump_stop_smoothing`.
    The tyre stays in contact (a linear spring that can pull): the dynamic tyre load ratio
    metric tells when a real tyre would lift off.

    Defaults: a mid-size passenger car corner, $m_s = 300$ kg, $m_u = 40$ kg,
    $k_s = 20$ kN/m, $k_t = 200$ kN/m (body mode ≈ 1.2 Hz, wheel hop ≈ 11.7 Hz), within the
    typical ranges collected in DESIGN.md §5.

    State: `[z_s, ż_s, z_u, ż_u]` [m, m/s].
    """

    sprung_mass: float = 300.0
    unsprung_mass: float = 40.0
    spring_stiffness: float = 20e3
    tyre_stiffness: float = 200e3
    tyre_damping: float = 0.0
    bump_stop_stiffness: float = 0.0
    bump_stop_clearance: float = 0.06
    bump_stop_smoothing: float = 1e-3

    def __check_init__(self):
        check_positive("sprung_mass", self.sprung_mass, unit="kg")
        check_positive("unsprung_mass", self.unsprung_mass, unit="kg")
        check_positive("spring_stiffness", self.spring_stiffness, unit="N/m")
        _check_suspension(self)

    @property
    def static_tyre_load(self):
        return (self.sprung_mass + self.unsprung_mass) * GRAVITY

    @property
    def damper_mass(self):
        # relative motion of the two masses: the reduced mass
        return self.sprung_mass * self.unsprung_mass / (self.sprung_mass + self.unsprung_mass)

    @property
    def highest_frequency(self):
        k = self.spring_stiffness + self.tyre_stiffness + self.bump_stop_stiffness
        return jnp.sqrt(k / self.unsprung_mass)

    @property
    def travel_scale(self):
        return self.bump_stop_clearance

    def init_state(self):
        return jnp.zeros((4,))

    def damper_motion(self, state):
        return state[0] - state[2], state[1] - state[3]

    def bump_stop_force(self, x):
        """Bump/rebound stop force [N] (same sign convention as the damper)."""
        return _bump_stop_force(self, x)

    def _tyre_force(self, state, road_height, road_velocity):
        return _tyre_force(self, state[2], state[3], road_height, road_velocity)

    def derivative(self, state, damper_force, road_height, road_velocity):
        x, _ = self.damper_motion(state)
        suspension = self.spring_stiffness * x + damper_force + self.bump_stop_force(x)
        tyre = self._tyre_force(state, road_height, road_velocity)
        return jnp.stack(
            [
                state[1],
                -suspension / self.sprung_mass,
                state[3],
                (suspension + tyre) / self.unsprung_mass,
            ]
        )

    def measurements(self, state, road_height):
        x, v = self.damper_motion(state)
        return Measurements(state[1], state[3], x, v, state[2] - road_height)

    def outputs(self, state, dstate, damper_force, road_height, road_velocity):
        x, _ = self.damper_motion(state)
        return Responses(dstate[1], x, self._tyre_force(state, road_height, road_velocity))

    @property
    def body_frequency(self):
        """Undamped body-mode frequency [Hz] of the series springs on the sprung mass."""
        k = (
            self.spring_stiffness
            * self.tyre_stiffness
            / (self.spring_stiffness + self.tyre_stiffness)
        )
        return jnp.sqrt(k / self.sprung_mass) / (2 * jnp.pi)

    @property
    def wheel_hop_frequency(self):
        """Undamped wheel-hop frequency [Hz]."""
        return jnp.sqrt((self.spring_stiffness + self.tyre_stiffness) / self.unsprung_mass) / (
            2 * jnp.pi
        )


class HalfCar(AbstractVehicle):
    r"""Four-degree-of-freedom half car: body heave and pitch on two damped wheels.

    With the body heave $z$ at the centre of gravity, the pitch $\theta$ (nose up
    positive, small angles), the front and rear axles at distances $a$, $b$ ahead of and
    behind the centre of gravity and the suspension forces
    $S_i = k_i x_i + F_i + F_{bs}(x_i)$ on the travels $x_f = z + a\theta - z_{uf}$,
    $x_r = z - b\theta - z_{ur}$:

    $$M\ddot z = -S_f - S_r,\qquad I\ddot\theta = -a S_f + b S_r,\qquad
      m_{ui}\ddot z_{ui} = S_i - k_t(z_{ui} - z_{ri}) - c_t(\dot z_{ui} - \dot z_{ri}).$$

    The rear wheel follows the front wheel's track with the delay $(a + b)/u$ at the
    speed $u$ (`speed`, or the road's own `speed` when `None`); until it reaches the start
    of the road it stands at the road's start height. The comfort output
    (`sprung_acceleration`) is the vertical acceleration $\ddot z + p\,\ddot\theta$ of
    the body at `comfort_position` $p$ [m] ahead of the centre of gravity (the seat);
    travel and tyre force are per axle, `[front, rear]`. Both axles carry the same damper
    model and controller; each has its own damper state and current command.

    When $I = M a b$ (a dynamic index of 1) the two axles decouple into two quarter cars
    of sprung masses $M b/(a+b)$ and $M a/(a+b)$, the classical check of the model.

    Defaults: one side of a mid-size passenger car, $M = 600$ kg, $I = 1000$ kg·m²
    (dynamic index $I/(M a b)$ = 0.93), $a = 1.2$ m, $b = 1.5$ m, $m_{uf} = m_{ur} = 40$
    kg, $k_f = 22$ kN/m, $k_r = 20$ kN/m, $k_t = 200$ kN/m (front body mode ≈ 1.2 Hz).

    State: `[z, ż, θ, θ̇, z_uf, ż_uf, z_ur, ż_ur]` [m, m/s, rad, rad/s, ...].
    """

    n_corners: ClassVar[int] = 2

    sprung_mass: float = 600.0
    pitch_inertia: float = 1000.0
    front_distance: float = 1.2
    rear_distance: float = 1.5
    front_unsprung_mass: float = 40.0
    rear_unsprung_mass: float = 40.0
    front_spring_stiffness: float = 22e3
    rear_spring_stiffness: float = 20e3
    tyre_stiffness: float = 200e3
    tyre_damping: float = 0.0
    bump_stop_stiffness: float = 0.0
    bump_stop_clearance: float = 0.06
    bump_stop_smoothing: float = 1e-3
    comfort_position: float = 0.0
    speed: float | None = None

    def __check_init__(self):
        check_positive("sprung_mass", self.sprung_mass, unit="kg")
        check_positive("pitch_inertia", self.pitch_inertia, unit="kg·m²")
        check_positive("front_distance", self.front_distance, unit="m")
        check_positive("rear_distance", self.rear_distance, unit="m")
        check_positive("front_unsprung_mass", self.front_unsprung_mass, unit="kg")
        check_positive("rear_unsprung_mass", self.rear_unsprung_mass, unit="kg")
        check_positive("front_spring_stiffness", self.front_spring_stiffness, unit="N/m")
        check_positive("rear_spring_stiffness", self.rear_spring_stiffness, unit="N/m")
        _check_suspension(self)
        if self.speed is not None:
            check_positive("speed", self.speed, unit="m/s")

    @property
    def wheelbase(self):
        """$a + b$ [m]."""
        return self.front_distance + self.rear_distance

    def _axles(self):
        """Per axle `[front, rear]`: lever arm ahead of the centre of gravity [m], unsprung
        mass [kg], spring stiffness [N/m]."""
        return (
            jnp.stack([self.front_distance, -self.rear_distance]),
            jnp.stack([self.front_unsprung_mass, self.rear_unsprung_mass]),
            jnp.stack([self.front_spring_stiffness, self.rear_spring_stiffness]),
        )

    @property
    def static_tyre_load(self):
        """Static wheel loads `[front, rear]` [N]."""
        arm, m_u, _ = self._axles()
        share = self.sprung_mass * jnp.flip(jnp.abs(arm)) / self.wheelbase
        return (share + m_u) * GRAVITY

    @property
    def damper_mass(self):
        # a point force at the axle accelerates the body there as the mass 1/(1/M + d²/I);
        # the damper acts between it and the wheel: their reduced mass, the smaller axle's
        arm, m_u, _ = self._axles()
        body = 1.0 / (1.0 / self.sprung_mass + arm**2 / self.pitch_inertia)
        return jnp.min(body * m_u / (body + m_u))

    @property
    def highest_frequency(self):
        _, m_u, k = self._axles()
        return jnp.max(jnp.sqrt((k + self.tyre_stiffness + self.bump_stop_stiffness) / m_u))

    @property
    def travel_scale(self):
        return self.bump_stop_clearance

    def init_state(self):
        return jnp.zeros((8,))

    def road_input(self, road, time):
        """`([front, rear] height [m], [front, rear] velocity [m/s])` at `time` [s]."""
        speed = self.speed if self.speed is not None else road.speed
        if speed is None:
            raise ValueError(
                "HalfCar needs the vehicle speed for the rear-wheel delay: set "
                "HalfCar(speed=...) or use a road generated at a speed (roads.iso8608, bump)"
            )
        delay = self.wheelbase / speed
        zf, vf = road.at(time)
        zr, vr = road.at(time - delay)
        vr = jnp.where(time - delay >= road.t[0], vr, 0.0)
        return jnp.stack([zf, zr]), jnp.stack([vf, vr])

    def damper_motion(self, state):
        arm, _, _ = self._axles()
        x = state[0] + arm * state[2] - jnp.stack([state[4], state[6]])
        v = state[1] + arm * state[3] - jnp.stack([state[5], state[7]])
        return x, v

    def _tyre_forces(self, state, road_height, road_velocity):
        z_u, v_u = jnp.stack([state[4], state[6]]), jnp.stack([state[5], state[7]])
        return _tyre_force(self, z_u, v_u, road_height, road_velocity)

    def derivative(self, state, damper_force, road_height, road_velocity):
        arm, m_u, k = self._axles()
        x, _ = self.damper_motion(state)
        suspension = k * x + damper_force + _bump_stop_force(self, x)
        wheel = (suspension + self._tyre_forces(state, road_height, road_velocity)) / m_u
        return jnp.stack(
            [
                state[1],
                -jnp.sum(suspension) / self.sprung_mass,
                state[3],
                -jnp.sum(arm * suspension) / self.pitch_inertia,
                state[5],
                wheel[0],
                state[7],
                wheel[1],
            ]
        )

    def measurements(self, state, road_height):
        arm, _, _ = self._axles()
        x, v = self.damper_motion(state)
        z_u = jnp.stack([state[4], state[6]])
        return Measurements(
            state[1] + arm * state[3],
            jnp.stack([state[5], state[7]]),
            x,
            v,
            z_u - road_height,
        )

    def outputs(self, state, dstate, damper_force, road_height, road_velocity):
        x, _ = self.damper_motion(state)
        seat = dstate[1] + self.comfort_position * dstate[3]
        return Responses(seat, x, self._tyre_forces(state, road_height, road_velocity))
