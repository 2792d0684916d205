r"""Identification of model parameters from force histories by gradient descent.

`fit` minimises seed 001's fitness, the mean squared force error over all samples of all
histories,

$$\mathrm{MSE} = \frac{1}{N}\sum_{h}\sum_{n} \bigl(F_{\mathrm{model},h}(t_n) -
F_{\mathrm{meas},h}(t_n)\bigr)^2 \quad [\mathrm{N}^2],$$

where each model force history is the model driven through the measured motion and
current from rest by `jaxmr.rig.prescribed_motion`. It reports the normalised RMS error
$\mathrm{NRMSE} = \sqrt{\mathrm{MSE}}/\operatorname{std}(F_{\mathrm{meas}})$ (0 for a
perfect fit, 1 for the best constant). Several histories (tests at several currents or
amplitudes) are fitted jointly: one call gives one model for all of them (with
`jaxmr.identify.CurrentPolynomial` for parameters that vary with current).

The fitted fields are mapped into an unconstrained space (`ParameterSpace`); the
optimiser minimises $\mathrm{MSE}/\operatorname{var}(F_{\mathrm{meas}})$ there: optax Adam
for `steps` steps, then `polish` steps of L-BFGS with its zoom line search
(`optax.lbfgs`). `multistart` starts run together under `jax.vmap` — the model's own
values and `multistart - 1` guesses drawn uniformly in the box (log-uniformly for
log-scaled parameters) — and the best final point is returned, with the spread of the
others. The local uncertainty at the optimum is the Gauss–Newton covariance
(`jaxmr.identify.uncertainty`).
"""

from __future__ import annotations

import dataclasses
import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax

from .data import as_list
from .loss import engines_for, force_variance, residuals
from .space import ParameterSpace
from .uncertainty import Uncertainty, gauss_newton


def _objective(u, space, model, histories, engines, variance):
    r = residuals(space.set(model, space.to_physical(u)), histories, engines)
    return jnp.mean(r**2) / variance


@eqx.filter_jit
def _adam_steps(us, states, opt, space, model, histories, engines, variance):
    def one(u, s):
        loss, g = jax.value_and_grad(_objective)(u, space, model, histories, engines, variance)
        g = jnp.where(jnp.isfinite(g), g, 0.0)
        updates, s = opt.update(g, s, u)
        return optax.apply_updates(u, updates), s, loss

    return jax.vmap(one)(us, states)


@eqx.filter_jit
def _lbfgs_steps(us, states, opt, space, model, histories, engines, variance):
    def one(u, s):
        f = lambda w: _objective(w, space, model, histories, engines, variance)
        loss, g = optax.value_and_grad_from_state(f)(u, state=s)
        updates, s = opt.update(g, s, u, value=loss, grad=g, value_fn=f)
        return optax.apply_updates(u, updates), s, loss

    return jax.vmap(one)(us, states)


@eqx.filter_jit
def _final_losses(us, space, model, histories, engines, variance):
    f = lambda u: _objective(u, space, model, histories, engines, variance)
    return jax.vmap(f)(us)


@functools.cache
def _polisher():
    """L-BFGS with optax's zoom line search (strong Wolfe), built once so that its
    compiled steps are reused across calls of `fit` on histories of the same shapes."""
    return optax.lbfgs()


@dataclasses.dataclass(frozen=True)
class FitResult:
    """The result of `fit`.

    **Attributes:**
    - `model`: the fitted model (the input model with the fitted fields replaced).
    - `params`: dict name → fitted value (NumPy, the field's unit and shape).
    - `loss`: the MSE [N²] at the optimum (seed 001's fitness); `nrmse` [-] its normalised
      RMS error; `nrmse_per_history`: one NRMSE per history (each by its own force std).
    - `history`: MSE [N²] at the start of each optimiser step, shape `(steps + polish, K)`
      for the `K` starts.
    - `start_losses`: final MSE [N²] of each start, `(K,)`; `start_params`: dict name →
      `(K, *shape)` final values of each start; `converged`: how many starts ended within
      1 % of the best MSE (or with NRMSE below 1e-3); `spread`: dict name → standard
      deviation over those starts.
    - `space`: the `ParameterSpace`; `uncertainty`: the Gauss–Newton `Uncertainty` at the
      optimum (`None` with `uncertainty=False`).
    """

    model: object
    params: dict
    loss: float
    nrmse: float
    nrmse_per_history: tuple
    history: np.ndarray
    start_losses: np.ndarray
    start_params: dict
    converged: int
    spread: dict
    space: ParameterSpace
    uncertainty: Uncertainty | None


def _initial_guesses(space, model, multistart, key):
    u0 = space.to_unconstrained(np.asarray(space.get(model)))
    if multistart == 1:
        return jnp.asarray(u0)[None]
    s = jax.random.uniform(key, (multistart - 1, space.size), minval=0.02, maxval=0.98)
    return jnp.concatenate([jnp.asarray(u0)[None], jnp.log(s) - jnp.log1p(-s)])


def fit(
    model,
    data,
    params,
    bounds=None,
    *,
    optimizer=None,
    steps: int = 200,
    polish: int = 30,
    multistart: int = 4,
    key=None,
    engine=None,
    uncertainty: bool = True,
    progress: bool = True,
) -> FitResult:
    """Fit the fields `params` of `model` to the force histories `data`.

    **Arguments:**
    - `model`: any damper or hysteresis model (`jaxmr.dampers.base.AbstractDamper`).
    - `data`: a `ForceHistory` or a sequence of them (fitted jointly).
    - `params`: the names of the fields to fit (scalar or array fields; others are kept).
    - `bounds`: dict name → `(low, high)` in the field's unit; default a factor of 10
      about the model's value, inside the field's declared range (`ParameterSpace.build`).
    - `optimizer`: the optax transformation of the first phase; default
      `optax.adam(0.05)` (the unconstrained coordinates are logistic: a unit step moves a
      parameter across about a quarter of its box).
    - `steps`: first-phase steps; `polish`: L-BFGS steps after it (0 for none).
    - `multistart`: number K of starts, run together under `vmap`; `key`: the PRNG key of
      the random starts (default `jax.random.key(0)`).
    - `engine`: the rig engine (`jaxmr.engines.RK4Scan(substeps=...)`); default each
      history's `jaxmr.rig.default_engine` (accurate but slow for stiff models: choose
      sub-steps so that a sub-step is ≲ 1e-4 s for fits).
    - `uncertainty`: compute the Gauss–Newton covariance at the optimum.
    - `progress`: show a tqdm progress bar with the best NRMSE.

    **Returns:** a `FitResult`.

    **Raises:** `ValueError` for bad data, unknown fields or bounds, `multistart < 1`
    or negative step counts.
    """
    histories = as_list(data)
    if int(multistart) < 1 or int(steps) < 0 or int(polish) < 0:
        raise ValueError(f"multistart must be ≥ 1 and steps, polish ≥ 0; got {multistart}, "
                         f"{steps}, {polish}")  # fmt: skip
    space = ParameterSpace.build(model, params, bounds)
    engines = engines_for(histories, engine)
    variance = force_variance(histories)
    if variance <= 0:
        raise ValueError("the measured force is constant: nothing to fit")
    key = jax.random.key(0) if key is None else key
    us = _initial_guesses(space, model, int(multistart), key)
    args = (space, model, histories, engines, variance)
    record = []
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=steps + polish, desc="jaxmr identify", unit="step")
    phases = [(optimizer or optax.adam(0.05), _adam_steps, steps)]
    if polish:
        phases.append((_polisher(), _lbfgs_steps, polish))
    # optax mixes its integer step count with floats; allow that under strict promotion.
    with jax.numpy_dtype_promotion("standard"):
        for opt, stepper, count in phases:
            # optax's initial states hold weakly typed scalars that its updates return
            # strongly typed: made strong here, the first step's compiled program serves
            # every later step (it was compiled twice, about 40 s each for a mount)
            states = jax.tree.map(lambda a: jnp.asarray(a, dtype=a.dtype),
                                  jax.vmap(opt.init)(us))  # fmt: skip
            for _ in range(count):
                us, states, losses = stepper(us, states, opt, *args)
                record.append(np.asarray(losses))
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(nrmse=f"{np.sqrt(np.nanmin(record[-1])):.4g}")
    if bar is not None:
        bar.close()
    final = np.asarray(_final_losses(us, *args))
    final = np.where(np.isfinite(final), final, np.inf)
    best = int(np.argmin(final))
    thetas = np.asarray(jax.vmap(space.to_physical)(us))
    fitted = space.set(model, jnp.asarray(thetas[best]))
    ok = final <= final[best] * 1.01 + 1e-6  # within 1 % of the best MSE, or NRMSE ≤ 1e-3
    start_params = {n: np.asarray(v) for n, v in jax.vmap(space.split)(thetas).items()}
    r = np.asarray(residuals(fitted, histories, engines))
    cuts = np.cumsum([h.size for h in histories])[:-1]
    per = tuple(float(np.sqrt(np.mean(ri**2) / np.var(h.force)))
                for ri, h in zip(np.split(r, cuts), histories, strict=True))  # fmt: skip
    return FitResult(
        model=fitted,
        params={n: np.asarray(v) for n, v in space.split(thetas[best]).items()},
        loss=float(np.mean(r**2)),
        nrmse=float(np.sqrt(np.mean(r**2) / variance)),
        nrmse_per_history=per,
        history=np.stack(record) * variance if record else np.zeros((0, len(final))),
        start_losses=final * variance,
        start_params=start_params,
        converged=int(np.sum(ok)),
        spread={n: np.std(v[ok], axis=0) for n, v in start_params.items()},
        space=space,
        uncertainty=gauss_newton(fitted, histories, space, engines) if uncertainty else None,
    )
