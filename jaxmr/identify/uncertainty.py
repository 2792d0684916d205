r"""Local uncertainty of fitted parameters: the Gauss–Newton covariance at the optimum.

With residuals $r(\theta) = F_{\mathrm{model}}(\theta) - F_{\mathrm{meas}}$ over all $N$
samples, Jacobian $J = \partial r/\partial\theta$ ($N \times P$, by forward-mode
differentiation through the rig) and the residual variance
$s^2 = \lVert r\rVert^2/(N - P)$, the covariance of the least-squares estimate is

$$\operatorname{Cov}\theta \approx s^2\,(J^\top J)^{-1}$$

(independent, equal-variance force errors; Bates & Watts, Nonlinear Regression Analysis,
1988, §2.3). The standard errors are the square roots of its diagonal and the correlations
$C_{jk}/(\sigma_j\sigma_k)$. $J$ is formed in relative coordinates $\theta_j(1 + s_j)$
so that parameters of very different size are conditioned alike; a (near-)singular
$J^\top J$ — an unidentifiable combination — is inverted by pseudo-inverse and gives large
standard errors and correlations near ±1. The estimate ignores the box: for a parameter
on a bound it is not meaningful. Samples are not independent when the measurement noise
is coloured (filtered signals); the standard errors are then too small.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from .loss import residuals


@dataclasses.dataclass(frozen=True)
class Uncertainty:
    """Gauss–Newton uncertainty of the fitted scalars (module docstring).

    **Attributes:**
    - `labels`: one name per fitted scalar (`name` or `name[k]`), length P.
    - `covariance`: `(P, P)`, in the fields' units (squared / products).
    - `standard_errors`: dict name → array of the field's shape, in the field's unit.
    - `correlation`: `(P, P)`, dimensionless.
    - `residual_std`: $s$ [N]; `dof`: $N - P$.
    """

    labels: tuple
    covariance: np.ndarray
    standard_errors: dict
    correlation: np.ndarray
    residual_std: float
    dof: int


def gauss_newton(model, histories, space, engines) -> Uncertainty:
    """The Gauss–Newton uncertainty of the fields of `space` (`ParameterSpace`) of `model`
    at its current values, from the force histories `histories` driven with `engines`."""
    theta0 = np.asarray(space.get(model), dtype=np.float64)
    scale = np.where(theta0 != 0, np.abs(theta0), 1.0)

    def r(s):
        return residuals(space.set(model, jnp.asarray(theta0) + s * scale), histories, engines)

    zero = jnp.zeros_like(jnp.asarray(theta0))
    jac = np.asarray(jax.jit(jax.jacfwd(r))(zero))
    res = np.asarray(r(zero))
    n, p = jac.shape
    dof = max(n - p, 1)
    s2 = float(res @ res) / dof
    cov_rel = s2 * np.linalg.pinv(jac.T @ jac, rcond=1e-13, hermitian=True)
    cov = cov_rel * np.outer(scale, scale)
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    denom = np.outer(se, se)
    corr = np.where(denom > 0, cov / np.where(denom > 0, denom, 1.0), 0.0)
    return Uncertainty(
        labels=tuple(space.labels()),
        covariance=cov,
        standard_errors={k: np.asarray(v) for k, v in space.split(se).items()},
        correlation=corr,
        residual_std=float(np.sqrt(s2)),
        dof=dof,
    )
