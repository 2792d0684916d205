r"""Design problems: bounded physical parameters, the simulated system, the loss.

`BoundedParameters` maps a vector of *unconstrained* numbers $u \in \mathbb{R}^n$ to
physical parameters, each in its own interval,

$$p = p_{lo} + (p_{hi} - p_{lo})\,\sigma(u), \qquad \sigma(u) = 1/(1 + e^{-u}),$$

so an optimiser moves freely in $u$ and every design it visits is physical.

An `AbstractDesignProblem` builds the system to simulate from $p$ (`build`), simulates it
over a batch of roads with the fixed-step engine, and reduces the responses to an
objective $J(p)$ (`objective`, e.g. the expected ISO 2631-1 Wk-weighted RMS sprung
acceleration) and normalised constraint values $g_k(p) \le 0$ (`constraints`). Its loss is

$$L(u) = \frac{J(p)}{J_0} + \mu \sum_k \operatorname{softplus}_s(g_k(p))^2 ,$$

the objective normalised by its value $J_0$ at the initial design plus smooth quadratic
penalties of the violations (a softplus of width $s$ replaces $\max(g, 0)$, so $L$ is
smooth). Every piece is a plain JAX function: `problem.loss` is a plain function of `u`,
so `jax.jit(problem.loss)`, `jax.grad(problem.loss)` and `jax.vmap(problem.loss)` work
as written.
"""

import abc
import collections
import collections.abc
import functools
import keyword

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import control, parallel
from .._fields import AbstractModel, FloatLike, as_float_array
from .._numerics import softplus
from .._validation import concrete
from ..dampers.base import AbstractDamper
from ..montecarlo import simulate_batch
from ..roads import Road
from ..vehicles import AbstractVehicle
from .optimize import loss_and_grad


@functools.cache
def _values_type(names):
    """One named-tuple class per tuple of parameter names (a JAX pytree)."""
    return collections.namedtuple("DesignValues", names)


class BoundedParameters(eqx.Module):
    r"""A vectorised map between unconstrained numbers $u$ and bounded physical parameters.

    **Fields:** `names` (identifiers, static), `units` (static), `low`, `high` (arrays of
    shape `(n,)`, in each parameter's unit, `low < high`).

    `to_physical(u)` gives a named tuple (`values.cylinder_gap`, `values._asdict()`, a
    JAX pytree) of the physical values; `to_unconstrained(values)` is its inverse.
    """

    names: tuple = eqx.field(static=True)
    units: tuple = eqx.field(static=True)
    low: FloatLike = eqx.field(converter=as_float_array)
    high: FloatLike = eqx.field(converter=as_float_array)

    def __check_init__(self):
        n = len(self.names)
        for name in self.names:
            if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
                raise ValueError(f"parameter names must be Python identifiers; got {name!r}")
        if len(set(self.names)) != n:
            raise ValueError(f"parameter names must be unique; got {self.names}")
        if len(self.units) != n or np.shape(self.low) != (n,) or np.shape(self.high) != (n,):
            raise ValueError(
                f"units, low and high must have one entry per parameter ({n}); got "
                f"{len(self.units)} units, low of shape {np.shape(self.low)} and high of "
                f"shape {np.shape(self.high)}"
            )
        lo, hi = concrete(self.low), concrete(self.high)
        if lo is not None and hi is not None:
            for k, name in enumerate(self.names):
                if not (np.isfinite(lo[k]) and np.isfinite(hi[k]) and lo[k] < hi[k]):
                    raise ValueError(
                        f"parameter {name}: bounds must be finite with low < high; got "
                        f"({lo[k]:g}, {hi[k]:g}) {self.units[k]}"
                    )

    @classmethod
    def of(cls, **bounds):
        """`BoundedParameters.of(name=(low, high, unit), ...)`, in the order given."""
        names = tuple(bounds)
        rows = [tuple(bounds[n]) for n in names]
        if any(len(r) != 3 for r in rows):
            raise ValueError("each parameter must be given as (low, high, unit)")
        return cls(
            names=names,
            units=tuple(r[2] for r in rows),
            low=np.array([r[0] for r in rows], dtype=float),
            high=np.array([r[1] for r in rows], dtype=float),
        )

    def __len__(self):
        return len(self.names)

    def named(self, vector):
        """The `(n,)` vector of physical values as a named tuple (one scalar per name)."""
        return _values_type(self.names)(*(vector[k] for k in range(len(self.names))))

    def vector(self, values):
        """Physical values (a named tuple, a mapping name → value, or a sequence in the
        order of `names`) as one `(n,)` array."""
        if hasattr(values, "_asdict"):
            values = values._asdict()
        if isinstance(values, collections.abc.Mapping):
            missing = [n for n in self.names if n not in values]
            extra = [k for k in values if k not in self.names]
            if missing or extra:
                raise ValueError(
                    f"design values must name exactly {', '.join(self.names)}; missing "
                    f"{missing}, unknown {extra}"
                )
            values = [values[n] for n in self.names]
        if len(values) != len(self.names):
            raise ValueError(f"expected {len(self.names)} values; got {len(values)}")
        return jnp.stack([jnp.asarray(v, dtype=float) for v in values])

    def physical_vector(self, u):
        r"""$p_{lo} + (p_{hi} - p_{lo})\,\sigma(u)$, shape `(n,)`."""
        return self.low + (self.high - self.low) * jax.nn.sigmoid(u)

    def to_physical(self, u):
        """Unconstrained vector `u` (n,) → named tuple of physical values."""
        return self.named(self.physical_vector(u))

    def derivative(self, u):
        r"""$\mathrm{d}p/\mathrm{d}u = (p_{hi} - p_{lo})\,\sigma(u)(1 - \sigma(u))$, `(n,)`."""
        s = jax.nn.sigmoid(u)
        return (self.high - self.low) * s * (1.0 - s)

    def to_unconstrained(self, values):
        """Physical values (see `vector`) → unconstrained vector `u` (n,).

        **Raises:** `ValueError` naming the parameter, its value, its bounds and unit when a
        concrete value is not strictly inside its bounds (the map never reaches them)."""
        p = self.vector(values)
        s = (p - self.low) / (self.high - self.low)
        arr, lo, hi = concrete(p), concrete(self.low), concrete(self.high)
        if arr is not None and lo is not None and hi is not None:
            for k, name in enumerate(self.names):
                if not lo[k] < arr[k] < hi[k]:
                    unit = self.units[k]
                    raise ValueError(
                        f"{name} = {arr[k]:g} {unit} is outside its bounds "
                        f"({lo[k]:g}, {hi[k]:g}) {unit}"
                    )
        return jnp.log(s / (1.0 - s))


class System(eqx.Module):
    """What a design problem simulates: a `vehicle` carrying a `damper` commanded by a
    `controller` (`None` for zero current)."""

    vehicle: AbstractVehicle
    damper: AbstractDamper
    controller: control.Controller | None


class AbstractDesignProblem(AbstractModel):
    """A gradient-based design problem over a batch of roads (module docstring).

    A subclass provides the fields
    - `parameters` (`BoundedParameters`), `initial` (the initial design, physical values
      `(n,)` in the parameters' units),
    - `roads`, `heldout_roads` (batched `jaxmr.roads.Road`: the training set and one the
      optimiser never sees),
    - `engine` (static: the fixed-step engine of `jaxmr.montecarlo.stable_engine`),
    - `penalty` μ [-], `violation_smoothing` s [-], `reference_comfort` $J_0$ (in the
      objective's unit; arrays, so that changing them reuses the compiled loss),
    - `sharded` (static: run the per-road simulations with the road batch sharded over all
      devices, `jaxmr.parallel.batch_map`; the loss and its gradient are then both sharded),

    and the methods `build`, `objective`, `constraints`, `design_quantities`, `describe`
    and `comparisons`.
    """

    parameters: eqx.AbstractVar[BoundedParameters]
    initial: eqx.AbstractVar[FloatLike]
    roads: eqx.AbstractVar[Road]
    heldout_roads: eqx.AbstractVar[Road]
    engine: eqx.AbstractVar[int]
    penalty: eqx.AbstractVar[FloatLike]
    violation_smoothing: eqx.AbstractVar[FloatLike]
    reference_comfort: eqx.AbstractVar[FloatLike]
    sharded: eqx.AbstractVar[bool]

    @abc.abstractmethod
    def build(self, p) -> System:
        """The `System` of the design `p` (named tuple of physical values)."""

    @abc.abstractmethod
    def objective(self, p, system, responses):
        """The scalar objective J (lower is better) of the batched `responses`
        (`SimulationResult`, no time series) of `system` on a road batch."""

    @abc.abstractmethod
    def constraints(self, p, system, responses) -> dict:
        """Normalised constraint values g_k (≤ 0 is feasible), a dict name → scalar."""

    @abc.abstractmethod
    def design_quantities(self, p) -> dict:
        """Scalar functions of the design alone (no road simulation), name → scalar, whose
        normalised sensitivities `sensitivities` reports beside the objective's (may be
        empty)."""

    @abc.abstractmethod
    def describe(self, p, system) -> dict:
        """Derived numbers of the design `p` and its built `system` for the design summary,
        name → float (each name ending in its unit)."""

    @abc.abstractmethod
    def comparisons(self, u) -> dict:
        """The configurations a report compares on the held-out roads, name →
        `(System, engine)`, the design `u` among them."""

    # --- parameter maps ----------------------------------------------------------------

    @property
    def names(self):
        """The parameter names."""
        return self.parameters.names

    @property
    def init_params(self):
        """The initial design in the unconstrained space, shape (n,)."""
        return self.to_unconstrained(self.initial)

    def physical_vector(self, u):
        """Unconstrained vector → the `(n,)` vector of physical values
        (`BoundedParameters.physical_vector`; a subclass may hold some of them)."""
        return self.parameters.physical_vector(u)

    def to_physical(self, u):
        """Unconstrained vector → named tuple of physical values (`physical_vector`)."""
        return self.parameters.named(self.physical_vector(u))

    def to_unconstrained(self, values):
        """Physical values → unconstrained vector (`BoundedParameters.to_unconstrained`)."""
        return self.parameters.to_unconstrained(values)

    def system(self, u):
        """The `System` of the unconstrained design `u`."""
        return self.build(self.to_physical(u))

    # --- evaluation -----------------------------------------------------------------------

    def evaluate(self, u, road_batch=None, system=None):
        """Per-road responses (`SimulationResult` with a batch axis, no time series) of the
        design `u` (or of `system`, when given) on `road_batch` (default: the training
        roads). With `sharded` the road batch is split over all devices (padded when it
        does not divide among them, the padding dropped from the result)."""
        road_batch = self.roads if road_batch is None else road_batch
        system = self.system(u) if system is None else system
        mesh = parallel.batch_mesh() if self.sharded else None
        return simulate_batch(road_batch, system.vehicle, system.damper, system.controller,
                              self.engine, mesh=mesh)  # fmt: skip

    def comfort(self, u, road_batch=None):
        """The objective J of the design `u` on `road_batch` (default: the training roads)."""
        p = self.to_physical(u)
        system = self.build(p)
        return self.objective(p, system, self.evaluate(u, road_batch, system))

    def parts(self, u):
        """(objective J, constraints dict, loss) in one evaluation."""
        p = self.to_physical(u)
        system = self.build(p)
        out = self.evaluate(u, system=system)
        j = self.objective(p, system, out)
        g = self.constraints(p, system, out)
        s = self.violation_smoothing
        pen = sum(softplus(v, s) ** 2 for v in g.values())
        return j, g, j / self.reference_comfort + self.penalty * pen

    @property
    def loss(self):
        """The scalar loss L(u) of an unconstrained design `u` (module docstring), as a
        plain function of `u`: `jax.jit(problem.loss)`, `jax.grad(problem.loss)` and
        `jax.vmap(problem.loss)` work as written (as does `eqx.filter_jit`).

        It is a `jax.tree_util.Partial` of `jaxmr.design.problem_loss` over this problem,
        hashed by identity (an equinox bound method hashes its array fields, so `jax.jit`
        refuses it). Under `jax.jit(problem.loss)` the problem's arrays are constants of
        that compiled function; to reuse one compiled loss across problems that differ only
        in their float fields (a penalty weight, a reference comfort), pass the problem as
        an argument: `eqx.filter_jit(jaxmr.design.problem_loss)(problem, u)`."""
        return jax.tree_util.Partial(problem_loss, self)

    def sensitivities(self, u):
        r"""Normalised sensitivities $(\partial J/\partial p)\,p/J$ of the objective (key
        `"comfort"`) and of each of `design_quantities` (its own key), one entry per
        parameter (dicts of floats).

        The objective's gradient is `loss_and_grad` of this problem with the penalty set to
        0 (the same compiled function as the optimiser's step), mapped from the
        unconstrained to the physical parameters (`BoundedParameters.derivative`)."""
        free = eqx.tree_at(lambda pb: pb.penalty, self, jnp.zeros_like(self.penalty))
        _, j, _, grad_u = loss_and_grad(free, u)
        dj_dp = grad_u * self.reference_comfort / self.parameters.derivative(u)
        pvec = self.physical_vector(u)
        out = {"comfort": self._normalised(dj_dp * pvec / j)}
        for key, (f, df) in _quantity_gradients(self, pvec).items():
            out[key] = self._normalised(df * pvec / f)
        return out

    def _normalised(self, vector):
        return {n: float(vector[k]) for k, n in enumerate(self.names)}


def problem_loss(problem, u):
    """The scalar loss L(u) of `problem` (an `AbstractDesignProblem`) at the unconstrained
    design `u`, shape `(n,)` (module docstring); `problem.loss` is this function bound to
    the problem."""
    return problem.parts(u)[2]


@eqx.filter_jit
def _quantity_gradients(problem, pvec):
    """name → (value, gradient with respect to the physical vector) of every design
    quantity of `problem` at `pvec`."""

    def quantities(pv):
        return problem.design_quantities(problem.parameters.named(pv))

    names = jax.eval_shape(quantities, pvec)
    return {k: jax.value_and_grad(lambda pv, k=k: quantities(pv)[k])(pvec) for k in names}


def with_reference_comfort(problem):
    """`problem` with `reference_comfort` $J_0$ set to its objective at the initial design
    (so that the normalised objective starts at 1).

    $J_0$ comes from `loss_and_grad`, the optimiser's own compiled loss and gradient (the
    objective does not depend on $J_0$, an array field, so the compiled function is the
    one the optimiser then calls): a run of `jaxmr design` compiles that one program
    before its first step. A forward-only comfort compiled a second one: on the main job's
    problem (cache off, 2 CPU devices) the wait before the first step was 40.5 s with it
    and 33.9 s without, measured in one window."""
    j0 = float(loss_and_grad(problem, problem.init_params)[1])
    return eqx.tree_at(lambda p: p.reference_comfort, problem, jnp.asarray(j0, dtype=float))
