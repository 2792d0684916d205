r"""The series magnetic circuit of an MR damper: the nonlinear flux solve and its uses.

**The circuit law.** Ampère's law around the closed flux path, with the flux continuous
through every element (no leakage; seed 001 eqs. 3–4, seed 000 §3.2):

$$N I = \sum_i \int_{\text{element } i} H\,\mathrm{d}l = \sum_i F_i(\Phi),
\qquad B_i = \Phi / A_i ,$$

where $F_i(\Phi)$ [A] is the magnetomotive-force (MMF) drop of element $i$ at flux $\Phi$
[Wb] (`jaxmr.magnetics.elements`). For linear materials $F_i = \Phi\,l_i/(\mu_0\mu_i A_i)$
and the law is the series reluctance formula $\Phi = N I / \sum_i l_i/(\mu_0 \mu_i A_i)$
(seed 004 eqs. 26–27; there $\mu_i$ is the absolute permeability, and eq. 28's
$B = \mu_0\Phi/A_2$ carries a spurious $\mu_0$: dimensionally $B = \Phi/A$). Seed 001
eq. 4, $B_0 = \mu_0 N I / (\xi l/\mu_r + h/\mu_{r1})$ with $\xi = S_0/S$, is the same law
for one steel path and one gap.

Steel saturates (≈ 2 T), so with the saturating laws of `jaxmr.magnetics.materials` each
$F_i(\Phi) = l_i\,H_i(\Phi/A_i)$ is nonlinear, increasing and convex in $|\Phi|$.
`SeriesCircuit.solve` finds $\Phi$ with Newton's method (`optimistix.root_find`) started at
the linear solution of the same initial permeabilities, which brackets the root (a
saturating law needs at least the linear $H$). The root find itself is not differentiated:
from its converged root $\hat u$, held fixed, one Chebyshev step of the residual $r$,

$$u = \hat u - \delta - \tfrac12\,\frac{r''}{r'}\,\delta^2, \qquad
\delta = r(\hat u)/r'(\hat u),$$

is taken in the differentiated program. At the root ($r = 0$) its first derivative is the
implicit-function theorem's, $u_\theta = -r_\theta/r_u$ (the Newton part), and its
second is exact too: the Newton part alone gives
$-r_{\theta\theta}/r_u + 2 r_\theta r_{u\theta}/r_u^2$ and misses the
$-r_{uu} r_\theta^2/r_u^3$ of the implicit second derivative, which the $\delta^2$ term
supplies ($\delta_\theta = u_\theta$). So the force surface's current slope, built with
`jax.jvp`, has exact design gradients, from one residual evaluated to second order in $u$
instead of two Newton steps in sequence (whose second step differentiates through the
first: a longer program to compile). Unlike `optimistix.ImplicitAdjoint`, whose linear
solve checks its result through a host callback, this keeps the compiled design loss free
of host callbacks, so JAX's persistent compilation cache can store it.

`piston_circuit` assembles the usual single-coil piston path (core, poles, gaps, housing;
the element list of seed 000 §3.2); `gap_flux_density` and `incremental_inductance` read
the solution.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.lax as lax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optimistix as optx

from .._fields import AbstractModel, FloatLike
from .._validation import check_less, check_positive, float_array
from .elements import (
    AbstractElement,
    AxialCylinder,
    AxialShell,
    ConicalGap,
    GapElement,
    RadialDisk,
)

_GAP_TYPES = (GapElement, ConicalGap)

class CircuitSolution(eqx.Module):
    """The solved circuit (a result, not a model: its arrays are not validated).

    - `flux`: $\\Phi$ [Wb], the same in every element.
    - `flux_density`: $B$ [T] of each element (its `flux_density`), shape `(n,)`.
    - `mmf_drop`: MMF drop [A] of each element, shape `(n,)`; sums to $N I$.
    - `result`: `optimistix.RESULTS` of the root find (`successful` unless it failed).
    - `num_steps`: Newton steps taken.
    """

    flux: FloatLike
    flux_density: FloatLike
    mmf_drop: FloatLike
    result: optx.RESULTS
    num_steps: FloatLike


def _scaled_residual(u, args):
    """The flux solve's residual in the scaled unknown (`SeriesCircuit.solve`); a module-level
    function, so that eager solves reuse optimistix's compiled solver."""
    circuit, mmf, scale, flux_scale = args
    return (circuit.mmf_drop(u * flux_scale) - mmf) / scale


class SeriesCircuit(AbstractModel):
    r"""Elements in series around one flux path: $N I = \sum_i F_i(\Phi)$ (module docstring).

    **Arguments:**
    - `elements`: a non-empty tuple (or list) of `AbstractElement`s; their numbers are
      PyTree leaves, so `jax.grad` reaches every geometric and material parameter.
    """

    elements: tuple[AbstractElement, ...] = eqx.field(converter=tuple)

    def __check_init__(self):
        if len(self.elements) == 0:
            raise ValueError("elements must hold at least one element; got none")
        for i, e in enumerate(self.elements):
            if not isinstance(e, AbstractElement):
                raise ValueError(
                    f"elements[{i}] must be an AbstractElement; got {type(e).__name__}"
                )

    def reluctance(self):
        """Total small-flux reluctance $\\sum_i \\mathcal{R}_i$ [A/Wb] (seed 004 eq. 26)."""
        return sum(e.reluctance() for e in self.elements)

    def mmf_drop(self, flux):
        """Total MMF drop $\\sum_i F_i(\\Phi)$ [A] at `flux` [Wb]."""
        return sum(e.mmf_drop(flux) for e in self.elements)

    def solve(self, mmf, *, max_steps: int = 64, throw: bool = True) -> CircuitSolution:
        r"""Flux and flux densities for the magnetomotive force `mmf` $= N I$ [A].

        Solves $\sum_i F_i(\Phi) = N I$ by Newton's method (`optimistix.Newton`) in the
        scaled unknown $u = \Phi/\Phi_s$, $\Phi_s = M_s/\mathcal{R}_{lin}$,
        $M_s = \max(|NI|, 1\,\mathrm{A})$, from the linear solution $u_0 = NI/M_s$, with
        iterates kept in $[\min(0, u_0), \max(0, u_0)]$ (the root lies there for
        saturating materials). Tolerances are $\epsilon^{3/4}$ of the input dtype
        (≈ 2e-12 in float64). Differentiated by one Chebyshev step from the root (module
        docstring: exact first and second derivatives); works under `jit`, `vmap` and
        `grad`, and at `mmf = 0` ($\Phi = 0$).

        **Arguments:**
        - `mmf`: $N I$ [A] (ampere-turns), any sign.
        - `max_steps`: Newton step limit (static).
        - `throw`: raise if the solve fails (else see `result`; prefer `False` under
          `vmap` when failures are handled downstream).

        **Returns:** a `CircuitSolution`.
        """
        mmf = float_array(mmf)
        dtype = jnp.result_type(mmf, *jax.tree_util.tree_leaves(self))
        tol = float(np.finfo(dtype).eps) ** 0.75
        scale = lax.stop_gradient(jnp.maximum(jnp.abs(mmf), 1.0))
        flux_scale = lax.stop_gradient(scale / self.reluctance())
        u0 = lax.stop_gradient(mmf / scale)

        args = (self, mmf, scale, flux_scale)
        frozen = jax.tree_util.tree_map(
            lambda a: lax.stop_gradient(a) if eqx.is_inexact_array(a) else a, args
        )
        sol = optx.root_find(
            _scaled_residual,
            optx.Newton(rtol=tol, atol=tol),
            u0,
            args=frozen,
            options=dict(lower=jnp.minimum(u0, 0.0), upper=jnp.maximum(u0, 0.0)),
            max_steps=max_steps,
            throw=throw,
            tags=frozenset({lx.diagonal_tag}),  # elementwise in the flux, also for arrays
        )
        u = sol.value
        one = jnp.ones_like(u)
        r_and_slope = lambda w: jax.jvp(lambda w: _scaled_residual(w, args), (w,), (one,))
        (r, slope), (_, curvature) = jax.jvp(r_and_slope, (u,), (one,))
        step = r / slope
        u = u - step - 0.5 * (curvature / slope) * step**2
        flux = u * flux_scale
        return CircuitSolution(
            flux=flux,
            flux_density=jnp.stack([e.flux_density(flux) for e in self.elements], axis=-1),
            mmf_drop=jnp.stack([e.mmf_drop(flux) for e in self.elements], axis=-1),
            result=sol.result,
            num_steps=sol.stats["num_steps"],
        )

    def gap_index(self) -> int:
        """Index of the first gap element (`GapElement` or `ConicalGap`)."""
        for i, e in enumerate(self.elements):
            if isinstance(e, _GAP_TYPES):
                return i
        raise ValueError("the circuit has no gap element (GapElement or ConicalGap)")


def gap_flux_density(circuit: SeriesCircuit, mmf, *, index: int | None = None, throw: bool = True):
    """Flux density [T] in a gap of `circuit` at magnetomotive force `mmf` = N·I [A].

    `index` selects the element (default: the first `GapElement` or `ConicalGap`); for a
    `ConicalGap` this is the face-mean $\\Phi/A$ (use its `local_flux_density` with the
    solution's `mmf_drop[index]` for the profile along the pole).
    """
    i = circuit.gap_index() if index is None else index
    return circuit.solve(mmf, throw=throw).flux_density[..., i]


def incremental_inductance(circuit: SeriesCircuit, turns, current):
    r"""Incremental inductance $L_d = N\,\mathrm{d}\Phi/\mathrm{d}I$ [H] at `current` [A].

    With `turns` $N$ on the circuit, $L_d = N^2\,\mathrm{d}\Phi/\mathrm{d}(NI)$; at zero
    current it equals the linear $N^2/\mathcal{R}_{lin}$ (`Coil.inductance`) and it falls
    as the steel saturates. The derivative is the implicit one of the flux solve.
    """
    mmf = turns * current
    _, dflux = jax.jvp(lambda m: circuit.solve(m).flux, (mmf,), (jnp.ones_like(mmf),))
    return turns**2 * dflux


def piston_circuit(
    steel,
    fluid,
    *,
    core_radius,
    piston_radius,
    pole_length,
    coil_length,
    gap,
    housing_thickness,
    cone_angle=0.0,
    housing_steel=None,
) -> SeriesCircuit:
    r"""The flux path of a single-coil MR piston in its housing, as a `SeriesCircuit`.

    The coil sits on the core between two poles (flanges) of axial length `pole_length`;
    flux runs axially along the core, radially out through the first pole, across the
    first gap, radially into the housing wall, axially along it, back across the second
    gap and in through the second pole (seed 000 §3.2's element list
    $R_p, R_{p1}, R_{LMRF}, R_{c1}, R_c, R_{c2}, R_{RMRF}, R_{p2}$; seed 004 §IV's eight
    links). Lumped flux tubes, no leakage:

    | # | element | geometry |
    |---|---|---|
    | 0 | `AxialCylinder` core | radius $r_c$, length $L_{coil} + L_p$ (pole to pole centre) |
    | 1 | `RadialDisk` first pole | $r_c \to r_p$, thickness $L_p$ |
    | 2 | `ConicalGap` first gap | pole radius $r_p$, clearance $h_1$, angle $\theta_1$ |
    | 3 | `RadialDisk` housing | $R_1 \to R_1 + t/2$, $R_1 = r_p + h_1$, thickness $L_p$ |
    | 4 | `AxialShell` housing | $\bar R \to \bar R + t$, $\bar R = r_p + (h_1+h_2)/2$, as 0 |
    | 5 | `RadialDisk` housing | $R_2 \to R_2 + t/2$, $R_2 = r_p + h_2$ |
    | 6 | `ConicalGap` second gap | clearance $h_2$, angle $\theta_2$ |
    | 7 | `RadialDisk` second pole | $r_p \to r_c$ (same as 1) |

    **Arguments** (m, rad):
    - `steel`, `fluid`: B–H laws of the piston steel and the MR fluid; `housing_steel`
      (default `steel`) for the cylinder.
    - `core_radius` $r_c$, `piston_radius` $r_p$ ($r_c < r_p$), `pole_length` $L_p$,
      `coil_length` $L_{coil}$ (axial coil window), `housing_thickness` $t$.
    - `gap`: clearance at the pole centres, one number or a pair $(h_1, h_2)$.
    - `cone_angle`: bore half-angle at each pole, one number or a pair (NDS-MRD conical
      zone; 0 for a cylindrical bore).
    """
    housing_steel = steel if housing_steel is None else housing_steel
    h1, h2 = gap if isinstance(gap, tuple | list) else (gap, gap)
    a1, a2 = cone_angle if isinstance(cone_angle, tuple | list) else (cone_angle, cone_angle)
    check_less("core_radius", core_radius, "piston_radius", piston_radius, unit="m")
    check_positive("coil_length", coil_length, unit="m")
    check_positive("housing_thickness", housing_thickness, unit="m")
    path = coil_length + pole_length
    t = housing_thickness
    r1, r2 = piston_radius + h1, piston_radius + h2
    r_mean = piston_radius + 0.5 * (h1 + h2)
    return SeriesCircuit(
        (
            AxialCylinder(steel, path, core_radius),
            RadialDisk(steel, pole_length, core_radius, piston_radius),
            ConicalGap(fluid, piston_radius, h1, pole_length, a1),
            RadialDisk(housing_steel, pole_length, r1, r1 + 0.5 * t),
            AxialShell(housing_steel, path, r_mean, r_mean + t),
            RadialDisk(housing_steel, pole_length, r2, r2 + 0.5 * t),
            ConicalGap(fluid, piston_radius, h2, pole_length, a2),
            RadialDisk(steel, pole_length, core_radius, piston_radius),
        )
    )
