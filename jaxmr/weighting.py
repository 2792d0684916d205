r"""ISO 2631-1 frequency weightings as linear state-space filters.

A weighting is a `WeightingFilter` $\dot x = Ax + Ba$, $a_w = Cx + Da$ built from the
transfer functions of ISO 2631-1 Annex A (`weighting_filter("Wk")`; parameters in
`WEIGHTINGS`). A simulation integrates it as extra ODE states next to the vehicle
(`init_state`, `derivative`, `output`), so the weighted comfort integrals
$\int a_w^2\,\mathrm{d}t$, $\int a_w^4\,\mathrm{d}t$ are differentiable and need no stored
time series; `apply_weighting` filters a sampled record exactly between samples (matrix
exponential of the filter, first- or zero-order hold). Input and output are accelerations
[m/s²]; frequencies in Hz. The comfort metrics built on it (`weighted_rms`, `vdv`) are in
`jaxmr.metrics`.

This module builds no model: it depends only on JAX and NumPy.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ._fields import AbstractModel, FloatLike, quantity
from ._validation import check_positive

__all__ = ["WEIGHTINGS", "WeightingFilter", "apply_weighting", "weighting_filter"]


_INF = math.inf
_R2 = 1.0 / math.sqrt(2.0)
WEIGHTINGS = {
    # name: (f1, Q1, f2, Q2, f3, f4, Q4, f5, Q5, f6, Q6, K)
    "Wb": (0.4, _R2, 100.0, _R2, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
    "Wc": (0.4, _R2, 100.0, _R2, 8.0, 8.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0),
    "Wd": (0.4, _R2, 100.0, _R2, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0),
    "We": (0.4, _R2, 100.0, _R2, 1.0, 1.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0),
    "Wf": (0.08, _R2, 0.63, _R2, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
    "Wh": (10**0.8, _R2, 10**3.1, _R2, 50 / math.pi, 50 / math.pi, 0.64, _INF, 1.0, _INF, 1.0, 1.0),
    "Wj": (0.4, _R2, 100.0, _R2, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wk": (0.4, _R2, 100.0, _R2, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wm": (10**-0.1, _R2, 100.0, _R2, 1 / (0.056 * math.pi), 1 / (0.056 * math.pi), 0.5,
           _INF, 1.0, _INF, 1.0, 1.0),
}  # fmt: skip
r"""Parameters $(f_1, Q_1, f_2, Q_2, f_3, f_4, Q_4, f_5, Q_5, f_6, Q_6, K)$ [Hz] of the
frequency weightings of ISO 2631-1:1997 Annex A (Wc, Wd, We, Wf, Wj, Wk), ISO 2631-4 (Wb),
ISO 5349-1 (Wh) and ISO 2631-2 (Wm), as collected in ISO 8041-1. `inf` drops a factor."""


def _section(omega, q):
    """Scaled 2nd-order section: x1 = p, x2 = p'/ω with p'' + (ω/q)p' + ω² p = ω² u."""
    a = [[0.0, omega], [-omega, -omega / q]]
    return a, [0.0, omega]


def _cascade(sections):
    """Series connection of SISO state-space sections [(A, B, C, D), ...] (plain floats)."""
    a, b, c, d = [], [], [], 1.0
    for a2, b2, c2, d2 in sections:
        n2 = len(a2)
        new_a = [row + [0.0] * n2 for row in a]
        for i in range(n2):
            new_a.append([b2[i] * cj for cj in c] + list(a2[i]))
        b = list(b) + [b2[i] * d for i in range(n2)]
        c = [d2 * cj for cj in c] + list(c2)
        d = d2 * d
        a = new_a
    return a, b, c, d


class WeightingFilter(AbstractModel):
    r"""A frequency weighting as a linear state-space filter $\dot x = Ax + Ba$, $a_w = Cx + Da$.

    Built by `weighting_filter("Wk")` from the transfer functions of ISO 2631-1 Annex A
    ($s = j2\pi f$, $\omega_i = 2\pi f_i$):

    - band limiting, high pass $H_h = s^2/(s^2 + \omega_1 s/Q_1 + \omega_1^2)$ and low
      pass $H_l = \omega_2^2/(s^2 + \omega_2 s/Q_2 + \omega_2^2)$;
    - acceleration–velocity transition
      $H_t = (1 + s/\omega_3)/(1 + s/(Q_4\omega_4) + s^2/\omega_4^2)$;
    - upward step $H_s = (s^2 + \omega_5 s/Q_5 + \omega_5^2)/(s^2 + \omega_6 s/Q_6 +
      \omega_6^2)$ (gain $(f_5/f_6)^2$ at low, 1 at high frequency);

    $W = K H_h H_l H_t H_s$, each factor a second-order section with states scaled as
    $(p, \dot p/\omega)$ so that all entries are $O(\omega)$ (8 states for Wk, 6 for Wd).
    Input and output are accelerations [m/s²].

    **Fields:** `A` `(n, n)` [1/s], `B` `(n,)` [1/s], `C` `(n,)` [-], `D` `()` [-]: the
    state-space matrices (finite arrays).

    ??? cite
        ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
        whole-body vibration — Part 1: General requirements, Annex A (definition of the
        weightings) and Table 3 (Wk, Wd factors); ISO 8041-1:2017 (parameters, Annex B).
    """

    A: FloatLike = quantity(unit="1/s")
    B: FloatLike = quantity(unit="1/s")
    C: FloatLike = quantity(unit="")
    D: FloatLike = quantity(unit="")

    def init_state(self):
        """The filter at rest, zeros of shape `(n,)` (the dtype of `B` as JAX uses it)."""
        return jnp.zeros_like(jnp.asarray(self.B))

    def derivative(self, state, a):
        r"""$\dot x = A x + B a$ for state `(n,)` and input acceleration `a` (scalar)."""
        dtype = jnp.result_type(state, a)
        return jnp.asarray(self.A, dtype) @ state + jnp.asarray(self.B, dtype) * a

    def output(self, state, a):
        r"""The weighted acceleration $a_w = C x + D a$."""
        dtype = jnp.result_type(state, a)
        return jnp.asarray(self.C, dtype) @ state + jnp.asarray(self.D, dtype) * a

    def frequency_response(self, frequency):
        r"""Complex $W(j2\pi f) = C(j\omega I - A)^{-1}B + D$ at `frequency` [Hz] (any shape)."""
        a, b, c, d = (jnp.asarray(x) for x in (self.A, self.B, self.C, self.D))
        f = jnp.asarray(frequency, a.dtype)
        eye = jnp.eye(a.shape[0], dtype=a.dtype)
        cplx = lambda x: jax.lax.complex(x, jnp.zeros_like(x))

        def one(fi):
            m = jax.lax.complex(-a, 2.0 * jnp.pi * fi * eye)
            return cplx(c) @ jnp.linalg.solve(m, cplx(b)) + cplx(d)

        return jnp.vectorize(one)(f)

    def gain(self, frequency):
        """The weighting factor $|W(j2\\pi f)|$ at `frequency` [Hz]."""
        return jnp.abs(self.frequency_response(frequency))


def weighting_filter(name="Wk"):
    """The `WeightingFilter` of ISO weighting `name` (a key of `WEIGHTINGS`, e.g. "Wk").

    **Raises:** `ValueError` for an unknown name.
    """
    if name not in WEIGHTINGS:
        raise ValueError(f"weighting must be one of {sorted(WEIGHTINGS)} or None; got {name!r}")
    f1, q1, f2, q2, f3, f4, q4, f5, q5, f6, q6, k = WEIGHTINGS[name]
    w = lambda f: 2.0 * math.pi * f
    sections = []
    a, b = _section(w(f1), q1)
    sections.append((a, b, [-1.0, -1.0 / q1], 1.0))  # high pass: p''/ω²
    a, b = _section(w(f2), q2)
    sections.append((a, b, [1.0, 0.0], 0.0))  # low pass: p
    if math.isfinite(f4):
        a, b = _section(w(f4), q4)
        r = 0.0 if not math.isfinite(f3) else f4 / f3
        sections.append((a, b, [1.0, r], 0.0))  # a-v transition: p + p'/ω3
    if math.isfinite(f5):
        a, b = _section(w(f6), q6)
        r = f5 / f6
        c = [r * r - 1.0, r / q5 - 1.0 / q6]
        sections.append((a, b, c, 1.0))  # upward step: (p'' + ω5 p'/Q5 + ω5² p)/ω6²
    a, b, c, d = _cascade(sections)
    return WeightingFilter(A=np.asarray(a), B=np.asarray(b), C=k * np.asarray(c), D=k * d)


def _as_filter(weighting):
    if isinstance(weighting, WeightingFilter):
        return weighting
    return weighting_filter(weighting)


def _discretise(filt, dt, dtype, method):
    """Exact discretisation over one step by the matrix exponential of an augmented system.

    With $u$ linear on the step (first-order hold) the state advances as
    $x_{k+1} = \\Phi x_k + \\Gamma_0 u_k + \\Gamma_1 (u_{k+1} - u_k)$ (returned as
    $(\\Phi - I, \\Gamma_0, \\Gamma_1)$), where
    $\\exp\\begin{pmatrix} Ah & Bh & 0\\\\ 0 & 0 & 1\\\\ 0&0&0\\end{pmatrix}
    = \\begin{pmatrix}\\Phi & \\Gamma_0 & \\Gamma_1\\\\ \\cdot\\end{pmatrix}$; zero-order
    hold drops $\\Gamma_1$.
    """
    a, b = jnp.asarray(filt.A, dtype), jnp.asarray(filt.B, dtype)
    n = a.shape[0]
    m = jnp.zeros((n + 2, n + 2), dtype)
    m = m.at[:n, :n].set(a * dt).at[:n, n].set(b * dt).at[n, n + 1].set(1.0)
    r = _expm_minus_identity(m)
    gamma1 = r[:n, n + 1] if method == "foh" else jnp.zeros((n,), dtype)
    return r[:n, :n], r[:n, n], gamma1  # Φ - I, Γ0, Γ1


_SQUARINGS = 24
_TAYLOR_DEGREE = 6


def _expm_minus_identity(m):
    r"""$e^M - I$ by scaling and squaring on $R = e^{M/2^s} - I$, $R \leftarrow 2R + R^2$.

    A fixed $s = 24$ and a degree-6 Taylor series keep the error at rounding level for
    $\|M\| \lesssim 10^6$ (here $\|M\| \approx \omega_{max}\,\mathrm{d}t$); carrying
    $R$ rather than $e^M$ keeps the small entries' relative precision, also in float32.
    Plain matmuls: compiles fast and differentiates exactly.
    """
    eye = jnp.eye(m.shape[0], dtype=m.dtype)
    a = m / 2.0**_SQUARINGS
    term, r = eye, jnp.zeros_like(m)
    for k in range(1, _TAYLOR_DEGREE + 1):
        term = term @ a / k
        r = r + term
    return jax.lax.fori_loop(0, _SQUARINGS, lambda _, r: 2.0 * r + r @ r, r)


def apply_weighting(signal, dt, weighting="Wk", method="foh"):
    r"""The frequency-weighted signal $a_w(t)$ [m/s²] of `signal` [m/s²] sampled at `dt` [s].

    The `WeightingFilter` starts at rest and is advanced exactly between samples
    (`method="foh"`: input linear between samples, no delay; `"zoh"`: input held, half a
    step of delay). Against the analogue weighting, the gain error on a sampled sine is
    about $(\omega\,\mathrm{d}t)^2/12$ (FOH) or $/24$ (ZOH): 0.13 % at 80 Hz and
    `dt` = 0.25 ms. Differentiable; batched over leading axes; `dt` may be traced.

    **Arguments:** `signal` `(..., N)`, `dt` [s], `weighting`: a name of `WEIGHTINGS`, a
    `WeightingFilter`, or `None` (no weighting), `method`: `"foh"` or `"zoh"`.
    """
    if weighting is None:
        return jnp.asarray(signal)
    if method not in ("foh", "zoh"):
        raise ValueError(f"method must be 'foh' or 'zoh'; got {method!r}")
    check_positive("dt", dt, unit="s")
    return _filter_signal(_as_filter(weighting), jnp.asarray(signal), dt, method)


@eqx.filter_jit
def _filter_signal(filt, signal, dt, method):
    """The scan of `apply_weighting` (compiled once per shape, also when called eagerly)."""
    dtype = jnp.result_type(signal, dt, float)
    signal = signal.astype(dtype)
    batch, n_samples = signal.shape[:-1], signal.shape[-1]
    u = signal.reshape((-1, n_samples)).T  # (N, M)
    phi_m1, g0, g1 = _discretise(filt, jnp.asarray(dt, dtype), dtype, method)
    c, d = jnp.asarray(filt.C, dtype), jnp.asarray(filt.D, dtype)

    def body(x, inputs):
        uk, duk = inputs
        y = x @ c + d * uk
        # x + (Φ - I) x: keeps the small increments exact in float32 at small steps
        x_next = x + (x @ phi_m1.T + uk[:, None] * g0[None, :] + duk[:, None] * g1[None, :])
        return x_next, y

    x0 = jnp.zeros((u.shape[1], phi_m1.shape[0]), dtype)
    x_last, ys = jax.lax.scan(body, x0, (u[:-1], u[1:] - u[:-1]))
    y = jnp.concatenate([ys, (x_last @ c + d * u[-1])[None]], axis=0)
    return y.T.reshape(batch + (n_samples,))
