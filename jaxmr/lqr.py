r"""Linear-quadratic regulators: the continuous algebraic Riccati equation and the quarter-car
LQR that `jaxmr.control.ClippedOptimal` clips to the semi-active constraint (DESIGN.md §7).

For $\dot y = A y + B u$ and the cost
$J = \int_0^\infty y^\top Q y + 2 y^\top N u + u^\top R u\,\mathrm{d}t$, the optimal
full-state feedback is $u = -K y$, $K = R^{-1}(B^\top X + N^\top)$, where $X$ is the
stabilising solution of the continuous algebraic Riccati equation (CARE)

$$A^\top X + X A - (X B + N) R^{-1} (B^\top X + N^\top) + Q = 0.$$

`solve_care` finds it in two stages:

1. an initial guess (no gradient) from the matrix sign function of the Hamiltonian
   $H = \begin{bmatrix}\tilde A & -G\\ -\tilde Q & -\tilde A^\top\end{bmatrix}$,
   $\tilde A = A - B R^{-1} N^\top$, $\tilde Q = Q - N R^{-1} N^\top$,
   $G = B R^{-1} B^\top$, by the Newton iteration
   $Z \leftarrow \tfrac12(Z/c + c Z^{-1})$ with determinant scaling
   $c = |\det Z|^{1/2n}$ (Roberts 1980; Byers 1987). With $W = \operatorname{sign}(H)$
   the stable invariant subspace is the null space of $W + I$, and $X$ solves the
   overdetermined $[W_{12}; W_{22} + I]\,X = -[W_{11} + I; W_{21}]$ (least squares);
2. Newton's method (`optimistix.Newton`) on the Riccati residual from that guess. Its step
   is the Newton–Kleinman Lyapunov solve (Kleinman 1968), so it converges quadratically
   to the stabilising solution; it is differentiated implicitly
   (`optimistix.ImplicitAdjoint`, DESIGN.md §3): gradients of $X$ and $K$ with respect to
   $A, B, Q, R, N$ come from the implicit function theorem, not from the iterations.

The refinement works in the balanced unknown $U = D^{-1} X D^{-1}$,
$D = \operatorname{diag}(\sqrt{|X_{0,ii}|})$, with the residual divided by the size of
its terms, so states in different units (m and m/s, stiffnesses of 1e5 N/m) converge to
the same relative tolerance. The result is checked: the Newton solve must converge and
$A - BK$ must be Hurwitz (the Lyapunov equation
$(A - BK)^\top P + P (A - BK) = -I$ must have a positive definite solution).

??? cite
    J. D. Roberts, "Linear model reduction and solution of the algebraic Riccati equation
    by use of the sign function", Int. J. Control 32 (1980) 677–687.
    R. Byers, "Solving the algebraic Riccati equation with the matrix sign function",
    Linear Algebra Appl. 85 (1987) 267–279.
    D. Kleinman, "On an iterative technique for Riccati equation computations",
    IEEE Trans. Autom. Control 13 (1968) 114–115.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np
import optimistix as optx
from jax import lax

from ._validation import check_nonnegative, concrete, float_array
from .vehicles import QuarterCar

__all__ = [
    "QuarterCarStateSpace",
    "lqr_gain",
    "quarter_car_lqr",
    "quarter_car_state_space",
    "solve_care",
]


# ---------------------------------------------------------------------------------------
# Validation


def _check_shape(name, arr, shape):
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}; got {arr.shape}")


def _check_symmetric(name, arr):
    a = concrete(arr)
    if a is None:
        return
    scale = max(float(np.max(np.abs(a))), np.finfo(float).tiny)
    tol = 1e3 * float(np.finfo(np.dtype(arr.dtype)).eps) * scale
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite; got {np.array2string(a, precision=6)}")
    if np.max(np.abs(a - a.T)) > tol:
        raise ValueError(f"{name} must be symmetric; got {np.array2string(a, precision=6)}")


def _check_positive_definite(name, arr):
    a = concrete(arr)
    if a is None:
        return
    _check_symmetric(name, arr)
    if np.min(np.linalg.eigvalsh(0.5 * (a + a.T))) <= 0:
        raise ValueError(
            f"{name} must be positive definite; got eigenvalues "
            f"{np.array2string(np.linalg.eigvalsh(0.5 * (a + a.T)), precision=6)}"
        )


def _validate(A, B, Q, R, N):
    A, B, Q, R = (float_array(v) for v in (A, B, Q, R))
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise ValueError(f"A must be a non-empty square matrix (n, n); got shape {A.shape}")
    n = A.shape[0]
    if B.ndim != 2 or B.shape[0] != n or B.shape[1] == 0:
        raise ValueError(f"B must have shape (n, m) = ({n}, m), m ≥ 1; got shape {B.shape}")
    m = B.shape[1]
    _check_shape("Q", Q, (n, n))
    _check_shape("R", R, (m, m))
    N = jnp.zeros((n, m), A.dtype) if N is None else float_array(N)
    _check_shape("N", N, (n, m))
    for name, arr in zip("ABN", (A, B, N), strict=True):
        a = concrete(arr)
        if a is not None and not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite; got {np.array2string(a, precision=6)}")
    _check_symmetric("Q", Q)
    _check_positive_definite("R", R)
    dtype = jnp.result_type(A, B, Q, R, N)
    return tuple(x.astype(dtype) for x in (A, B, Q, R, N))


# ---------------------------------------------------------------------------------------
# The Riccati equation


def _sym(X):
    """`X` (symmetric up to rounding) made exactly symmetric: its upper triangle mirrored.

    A selection, not the average $(X + X^T)/2$: XLA may fuse the average into each
    consumer with different multiply-add contractions, which leaves it asymmetric in the
    last bit. It is the identity on symmetric matrices and tangents, so derivatives of a
    symmetric result are unchanged.
    """
    n = X.shape[0]
    upper = jnp.arange(n)[:, None] <= jnp.arange(n)[None, :]
    return jnp.where(upper, X, X.T)


def _riccati_residual(X, A, B, Q, R, N):
    """$A^T X + X A - (X B + N) R^{-1} (B^T X + N^T) + Q$."""
    # Written with BᵀX (not (XB)ᵀ): then for any X its derivative is the closed-loop
    # Lyapunov operator Δ ↦ (A − BK)ᵀΔ + Δ(A − BK), invertible at the stabilising solution,
    # also along non-symmetric directions.
    cho = jsl.cho_factor(R, lower=True)
    return A.T @ X + X @ A - (X @ B + N) @ jsl.cho_solve(cho, B.T @ X + N.T) + Q


def _sign_guess(A, B, Q, R, N, iterations):
    """Stabilising CARE solution from the matrix sign function of the Hamiltonian."""
    n = A.shape[0]
    cho = jsl.cho_factor(R, lower=True)
    At = A - B @ jsl.cho_solve(cho, N.T)
    Qt = _sym(Q - N @ jsl.cho_solve(cho, N.T))
    G = _sym(B @ jsl.cho_solve(cho, B.T))
    H = jnp.block([[At, -G], [-Qt, -At.T]])

    def body(_, Z):
        _, logdet = jnp.linalg.slogdet(Z)
        c = jnp.exp(logdet / (2 * n))
        c = jnp.where(jnp.isfinite(c) & (c > 0), c, 1.0)
        return 0.5 * (Z / c + c * jnp.linalg.inv(Z))

    W = lax.fori_loop(0, iterations, body, H)
    eye = jnp.eye(n, dtype=A.dtype)
    lhs = jnp.concatenate([W[:n, n:], W[n:, n:] + eye], axis=0)
    rhs = -jnp.concatenate([W[:n, :n] + eye, W[n:, :n]], axis=0)
    X0 = jnp.linalg.lstsq(lhs, rhs)[0]
    return _sym(X0), At, G, Qt


def _hurwitz(M):
    """True where $M$ is Hurwitz: $M^T P + P M = -I$ has a positive definite solution."""
    n = M.shape[0]
    eye = jnp.eye(n, dtype=M.dtype)
    # vec(Mᵀ P + P M) = (I ⊗ Mᵀ + Mᵀ ⊗ I) vec(P) (column-major vec; Mᵀ⊗I acts on rows)
    op = jnp.kron(eye, M.T) + jnp.kron(M.T, eye)
    p = jnp.linalg.solve(op, -eye.reshape(-1))
    P = _sym(p.reshape(n, n))
    chol = jnp.linalg.cholesky(P)
    return jnp.all(jnp.isfinite(chol))


def solve_care(A, B, Q, R, N=None, *, sign_iterations=40, max_steps=32, throw=True):
    r"""The stabilising solution $X$ of the continuous algebraic Riccati equation

    $$A^\top X + X A - (X B + N) R^{-1} (B^\top X + N^\top) + Q = 0$$

    (module docstring: sign-function guess, then Newton refinement with implicit
    differentiation). Equivalent to `scipy.linalg.solve_continuous_are(A, B, Q, R, s=N)`.

    **Arguments:**
    - `A`: state matrix, shape `(n, n)`.
    - `B`: input matrix, shape `(n, m)`.
    - `Q`: state weight, shape `(n, n)`, symmetric (with `N`, the cost
      $[Q, N; N^\top, R]$ should be positive semidefinite for $X \ge 0$).
    - `R`: input weight, shape `(m, m)`, symmetric positive definite.
    - `N`: cross weight, shape `(n, m)`, or `None` (zero).
    - `sign_iterations`: iterations of the sign function (static); 40 converges far
      beyond need for the eigenvalue spreads of vehicle models (quadratic convergence
      after a few scaled steps).
    - `max_steps`: Newton step limit of the refinement (static).
    - `throw`: raise if the solve fails (`eqx.error_if`); with `False`, a failed solve
      returns $X$ filled with NaN (prefer it under `vmap` when failures are handled
      downstream).

    **Returns:** $X$, shape `(n, n)`, symmetric, in the dtype of the inputs;
    differentiable (implicitly) in `A`, `B`, `Q`, `R`, `N`.

    **Raises:** `ValueError` naming the argument for wrong shapes, non-finite entries, a
    non-symmetric `Q` or `R` or an `R` that is not positive definite (values known before
    tracing). At run time, if no stabilising solution is found ($(A, B)$ not stabilisable,
    or imaginary-axis modes unobservable from the cost): an error (`throw=True`) or NaN.
    """
    A, B, Q, R, N = _validate(A, B, Q, R, N)
    return _solve_care(A, B, Q, R, N, sign_iterations, max_steps, throw)


@eqx.filter_jit  # compiled once per shape and dtype, also when called outside `jit`
def _solve_care(A, B, Q, R, N, sign_iterations, max_steps, throw):
    dtype = A.dtype
    eps = float(np.finfo(np.dtype(dtype)).eps)
    tol = eps**0.75

    # 1. initial guess and scalings, without gradient
    X0, At, G, Qt = lax.stop_gradient(_sign_guess(A, B, Q, R, N, sign_iterations))
    diag = jnp.abs(jnp.diagonal(X0))
    floor = jnp.maximum(jnp.max(diag), jnp.finfo(dtype).tiny) * eps
    d = lax.stop_gradient(jnp.sqrt(jnp.maximum(diag, floor)))
    d = jnp.where(jnp.all(jnp.isfinite(d)) & (jnp.max(diag) > 0), d, jnp.ones_like(d))
    outer = d[:, None] * d[None, :]
    U0 = X0 / outer
    Ah = At * d[:, None] / d[None, :]  # D Ã D⁻¹
    Gh = G * outer
    Qh = Qt / outer
    terms = jnp.abs(Ah.T @ U0) + jnp.abs(U0 @ Ah) + jnp.abs(U0 @ Gh @ U0) + jnp.abs(Qh)
    scale = lax.stop_gradient(jnp.maximum(jnp.max(terms), jnp.finfo(dtype).tiny))
    U0 = jnp.where(jnp.isfinite(U0), U0, 0.0)

    # 2. Newton refinement on the scaled residual, differentiated implicitly
    def residual(U, args):
        A, B, Q, R, N, outer, scale = args
        return _riccati_residual(U * outer, A, B, Q, R, N) / (outer * scale)

    sol = optx.root_find(
        residual,
        optx.Newton(rtol=tol, atol=tol),
        U0,
        args=(A, B, Q, R, N, outer, scale),
        max_steps=max_steps,
        throw=False,
    )
    X = _sym(sol.value * outer)

    # 3. checks: converged, and the closed loop A − BK is Hurwitz (in balanced coordinates)
    cho = jsl.cho_factor(R, lower=True)
    K = jsl.cho_solve(cho, B.T @ X + N.T)
    closed = lax.stop_gradient((A - B @ K) * d[:, None] / d[None, :])
    converged = sol.result == optx.RESULTS.successful
    ok = converged & jnp.all(jnp.isfinite(X)) & _hurwitz(closed)
    if throw:
        X = eqx.error_if(
            X,
            jnp.invert(ok),
            "solve_care: no stabilising solution of the Riccati equation was found (the "
            "Newton refinement did not converge or A − BK is not Hurwitz). Check that "
            "(A, B) is stabilisable and that no imaginary-axis mode of A is unobserved by Q.",
        )
    else:
        X = jnp.where(ok, X, jnp.nan)
    return X


def lqr_gain(A, B, Q, R, N=None, **kwargs):
    r"""LQR gain of $\dot y = Ay + Bu$ with cost $\int y^\top Q y + 2 y^\top N u
    + u^\top R u\,\mathrm{d}t$: the optimal feedback is $u = -K y$.

    **Arguments:** as `solve_care` (keyword arguments are passed on to it).

    **Returns:** `(K, X)`: $K = R^{-1}(B^\top X + N^\top)$, shape `(m, n)`, and the
    Riccati solution $X$, shape `(n, n)` (the optimal cost from $y_0$ is $y_0^\top X y_0$).
    """
    A, B, Q, R, N = _validate(A, B, Q, R, N)
    X = solve_care(A, B, Q, R, N, **kwargs)
    K = jsl.cho_solve(jsl.cho_factor(R, lower=True), B.T @ X + N.T)
    return K, X


# ---------------------------------------------------------------------------------------
# The quarter car


class QuarterCarStateSpace(eqx.Module):
    r"""The linear quarter car $\dot y = A y + B F + E \dot z_r$,
    $z = C y + D F$ (`quarter_car_state_space`).

    - `A` (4, 4), `B` (4, 1), `E` (4, 1): state, damper-force and road-velocity matrices
      on $y = [x, \dot z_s, z_u - z_r, \dot z_u]$ [m, m/s, m, m/s].
    - `C` (3, 4), `D` (3, 1): the outputs $z = [\ddot z_s, x, z_u - z_r]$
      [m/s², m, m] (body acceleration, suspension travel, tyre deflection).
    """

    A: jax.Array
    B: jax.Array
    E: jax.Array
    C: jax.Array
    D: jax.Array


def quarter_car_state_space(car: QuarterCar, *, passive_damping=0.0) -> QuarterCarStateSpace:
    r"""The quarter car (`jaxmr.vehicles.QuarterCar`, linear: no bump stops) as a state space
    with the controlled damper force $F$ [N] as input and the road velocity $\dot z_r$
    [m/s] as disturbance.

    With $x = z_s - z_u$, $x_t = z_u - z_r$ and a passive viscous damper $c_p$
    (`passive_damping`) in parallel with $F$, both against the motion (DESIGN.md §3),

    $$m_s \ddot z_s = -k_s x - c_p \dot x - F,\qquad
      m_u \ddot z_u = k_s x + c_p \dot x + F - k_t x_t - c_t(\dot z_u - \dot z_r),$$

    on the state $y = [x, \dot z_s, x_t, \dot z_u]$ (the usual choice in the LQ
    suspension literature surveyed by Hrovat 1997, with the road velocity as the white-noise
    input).

    **Arguments:**
    - `car`: its `sprung_mass` $m_s$ [kg], `unsprung_mass` $m_u$ [kg],
      `spring_stiffness` $k_s$ [N/m], `tyre_stiffness` $k_t$ [N/m] and `tyre_damping`
      $c_t$ [N·s/m] are used; bump stops are ignored (linear model).
    - `passive_damping`: $c_p$ [N·s/m], ≥ 0.

    **Returns:** a `QuarterCarStateSpace`, differentiable in the car's fields.
    """
    check_nonnegative("passive_damping", passive_damping, unit="N·s/m")
    ms, mu = car.sprung_mass, car.unsprung_mass
    ks, kt, ct = car.spring_stiffness, car.tyre_stiffness, car.tyre_damping
    cp = passive_damping
    dtype = jnp.result_type(*(jnp.asarray(v) for v in (ms, mu, ks, kt, ct, cp)), float)
    z = jnp.zeros((), dtype)
    one = jnp.ones((), dtype)
    f = lambda v: jnp.asarray(v, dtype)
    ms, mu, ks, kt, ct, cp = (f(v) for v in (ms, mu, ks, kt, ct, cp))
    accel = jnp.stack([-ks / ms, -cp / ms, z, cp / ms])  # z̈_s = accel·y − F/m_s
    A = jnp.stack(
        [
            jnp.stack([z, one, z, -one]),
            accel,
            jnp.stack([z, z, z, one]),
            jnp.stack([ks / mu, cp / mu, -kt / mu, -(cp + ct) / mu]),
        ]
    )
    B = jnp.stack([z, -one / ms, z, one / mu])[:, None]
    E = jnp.stack([z, z, -one, ct / mu])[:, None]
    C = jnp.stack([accel, jnp.stack([one, z, z, z]), jnp.stack([z, z, one, z])])
    D = jnp.stack([-one / ms, z, z])[:, None]
    return QuarterCarStateSpace(A=A, B=B, E=E, C=C, D=D)


def quarter_car_lqr(
    car: QuarterCar,
    *,
    acceleration_weight=1.0,
    travel_weight=2.5e3,
    tyre_weight=4e4,
    force_weight=1e-6,
    passive_damping=0.0,
    **kwargs,
):
    r"""LQR gains of the active quarter car for the classical comfort / road-holding cost.

    The linear quarter car of `quarter_car_state_space` (state
    $y = [x, \dot z_s, z_u - z_r, \dot z_u]$, input the damper force $F$ against the
    motion) and the cost (Hrovat 1997)

    $$J = \int_0^\infty \rho_a \ddot z_s^2 + \rho_x x^2 + \rho_t (z_u - z_r)^2
          + r F^2 \,\mathrm{d}t.$$

    The body acceleration $\ddot z_s = C_a y - F/m_s$ depends on $F$, so with the outputs
    $z = C y + D F$ and $W = \operatorname{diag}(\rho_a, \rho_x, \rho_t)$ the weights are
    $Q = C^\top W C$, $N = C^\top W D$, $R = r + D^\top W D$ (positive even at $r = 0$).
    The optimal force is $F = -K y$; for white-noise road velocity it minimises the
    expected cost rate among all state feedbacks, passive dampers included
    ($F = c\,\dot x$ is $K = [0, -c, 0, c]$).

    The defaults follow Bryson's rule, each weight the inverse square of an acceptable
    value: 1 m/s² of body acceleration, 20 mm of travel, 5 mm of tyre deflection and
    1 kN of force. On the default `QuarterCar` they give
    $K \approx$ [4.5e3 N/m, −2.9e3 N·s/m, 2.1e3 N/m, 8.0e2 N·s/m]: mostly skyhook
    damping on $\dot z_s$. Under white-noise road velocity (covariance analysis) the active
    car has 32 % less RMS body acceleration than with a passive 1500 N·s/m damper, 4 % more
    RMS travel and 22 % more RMS tyre deflection. No seed paper gives LQR weights or gains;
    these are illustrative, not calibrated.

    **Arguments:**
    - `car`: a `jaxmr.vehicles.QuarterCar` (its linear part).
    - `acceleration_weight`: $\rho_a$ [s⁴/m²], ≥ 0.
    - `travel_weight`: $\rho_x$ [1/m²], ≥ 0.
    - `tyre_weight`: $\rho_t$ [1/m²] on the tyre deflection $z_u - z_r$, ≥ 0.
    - `force_weight`: $r$ [1/N²], ≥ 0 (with `acceleration_weight` = 0 it must be > 0).
    - `passive_damping`: $c_p$ [N·s/m] of a passive viscous damper in parallel with the
      controlled force (e.g. an MR damper's zero-field viscous part), ≥ 0. It is part of
      the plant; $F$ and its weight $r$ are then the controlled part only.
    - further keyword arguments go to `solve_care`.

    **Returns:** $K$ [N/m, N·s/m, N/m, N·s/m], shape `(4,)`, in the order of $y$, with
    $F = -K y$; differentiable (implicitly through the Riccati solve) in the weights and in
    the car's fields.

    **Raises:** `ValueError` naming the argument for negative weights, or when no weight
    makes $R$ positive.

    ??? cite
        D. Hrovat, "Survey of advanced suspension developments and related optimal control
        applications", Automatica 33(10) (1997) 1781–1817 (the quarter-car LQ design with
        the acceleration, travel and tyre-deflection cost).
        A. E. Bryson, Y.-C. Ho, "Applied Optimal Control" (1975) (the weight choice).
    """
    for name, value, unit in [
        ("acceleration_weight", acceleration_weight, "s⁴/m²"),
        ("travel_weight", travel_weight, "1/m²"),
        ("tyre_weight", tyre_weight, "1/m²"),
        ("force_weight", force_weight, "1/N²"),
    ]:
        check_nonnegative(name, value, unit=unit)
    a, r = concrete(acceleration_weight), concrete(force_weight)
    if a is not None and r is not None and float(a) == 0.0 and float(r) == 0.0:
        raise ValueError(
            "force_weight must be positive when acceleration_weight is 0 (R = 0 otherwise); got 0"
        )
    sys = quarter_car_state_space(car, passive_damping=passive_damping)
    dtype = sys.A.dtype
    weights = (acceleration_weight, travel_weight, tyre_weight)
    w = jnp.stack([jnp.asarray(v, dtype) for v in weights])
    Q = sys.C.T @ (w[:, None] * sys.C)
    N = sys.C.T @ (w[:, None] * sys.D)
    R = jnp.asarray(force_weight, dtype).reshape(1, 1) + sys.D.T @ (w[:, None] * sys.D)
    K, _ = lqr_gain(sys.A, sys.B, _sym(Q), R, N, **kwargs)
    return K[0]
