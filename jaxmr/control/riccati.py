r"""Linear-quadratic regulators: the continuous algebraic Riccati equation (`solve_care`) and
the LQR gain (`lqr_gain`), differentiable implicitly; `jaxmr.control.quarter_car_lqr` builds
the quarter-car design on them.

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
   (`optimistix.ImplicitAdjoint`): gradients of $X$ and $K$ with respect to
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
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np
import optimistix as optx
from jax import lax

from .._validation import concrete, float_array

__all__ = ["lqr_gain", "solve_care"]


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
