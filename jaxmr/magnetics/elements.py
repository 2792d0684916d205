r"""Reluctance elements of MR-damper magnetic circuits: lumped flux tubes of steel and fluid.

Each element holds its material (an `AbstractMagneticMaterial` of
`jaxmr.magnetics.materials`) and its geometry [m], and gives, for a flux $\Phi$ [Wb]
through it, its magnetomotive-force (MMF) drop $F(\Phi) = \int H\,\mathrm{d}l$ [A] with the
material's nonlinear law, its small-flux reluctance $\mathcal{R}$ [A/Wb] and its
representative flux density $B$ [T]. A `SeriesCircuit` (`jaxmr.magnetics.circuit`) sums
them around one flux path.

| element | flux path | linear reluctance |
|---|---|---|
| `GapElement` | uniform fluid gap, length $h$, area $A$ | $h/(\mu A)$ |
| `AxialShell` | axial flux in a tube | $l/(\mu\pi(r_2^2-r_1^2))$ |
| `AxialCylinder` | axial flux in a solid core | $l/(\mu\pi r^2)$ |
| `RadialDisk` | radial flux in a disk, flange or pole | $\ln(r_2/r_1)/(2\pi\mu t)$ |
| `ConicalGap` | cylindrical pole in a conical bore (NDS-MRD) | see the class |

Here $\mu = \mu_0\mu_{r,0}$ is the material's initial permeability; for a `LinearMaterial`
the reluctance is exact at every flux (seed 004 eq. 26).
"""

from __future__ import annotations

import abc
import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .._fields import AbstractModel, FloatLike, check_fields, nonnegative, positive, quantity
from .._validation import check_less, check_positive, check_range, concrete
from .materials import MU0, AbstractMagneticMaterial


def _mu(material):
    """Initial (small-field) absolute permeability $\\mu_0\\mu_{r,0}$ [H/m]."""
    return MU0 * material.initial_relative_permeability


def _all_concrete(*values):
    """The values as NumPy arrays, or `None` if any is a tracer."""
    arrays = [concrete(v) for v in values]
    return None if any(a is None for a in arrays) else arrays


def _check_gap_below_radius(gap, radius, name="gap"):
    """`gap` > 0 and smaller than `radius` (the thin-gap model)."""
    check_positive(name, gap, unit="m")
    check_less(name, gap, "the radius", radius, unit="m")


def _tan_ratio(angle):
    r"""$\tan\theta/\theta$, smooth and NaN-free at $\theta = 0$ (where it is 1)."""
    small = jnp.abs(angle) < 1e-3
    a = jnp.where(small, 1.0, angle)
    return jnp.where(small, 1.0 + angle**2 / 3.0 + 2.0 * angle**4 / 15.0, jnp.tan(a) / a)


def _atanh_ratio(x):
    r"""$\operatorname{artanh}(x)/x$, smooth and NaN-free at $x = 0$ (where it is 1)."""
    small = jnp.abs(x) < 1e-3
    xs = jnp.where(small, 0.5, x)
    return jnp.where(small, 1.0 + x**2 / 3.0 + x**4 / 5.0, jnp.arctanh(xs) / xs)


class AbstractElement(AbstractModel):
    """A flux tube of a series magnetic circuit.

    Concrete elements provide, for a flux $\\Phi$ [Wb] through them:

    - `mmf_drop(flux)`: $F = \\int H\\,\\mathrm{d}l$ [A] with the material's nonlinear law;
    - `reluctance()`: the small-flux reluctance $\\mathcal{R}$ [A/Wb] (initial permeability;
      exact at every flux for a `LinearMaterial`), so $F \\approx \\mathcal{R}\\Phi$;
    - `flux_density(flux)`: the element's representative flux density $B$ [T].
    """

    material: eqx.AbstractVar[AbstractMagneticMaterial]

    @abc.abstractmethod
    def mmf_drop(self, flux):
        """MMF drop [A] at `flux` [Wb]."""

    @abc.abstractmethod
    def reluctance(self):
        """Small-flux reluctance [A/Wb]."""

    @abc.abstractmethod
    def flux_density(self, flux):
        """Flux density [T] at `flux` [Wb]."""


class AbstractUniformElement(AbstractElement):
    r"""An element with a uniform flux density $B = \Phi/A$ over a path of length $l$:
    $F = l\,H(B)$, $\mathcal{R} = l/(\mu_0\mu_{r,0}A)$. Subclasses give `path()`."""

    @abc.abstractmethod
    def path(self):
        """(path length [m], cross-section [m²]) of the flux tube."""

    def mmf_drop(self, flux):
        """`length · H(flux/area)` [A]."""
        length, area = self.path()
        return length * self.material.field_strength(flux / area)

    def reluctance(self):
        """`length / (μ0 μr0 area)` [A/Wb]."""
        length, area = self.path()
        return length / (_mu(self.material) * area)

    def flux_density(self, flux):
        """`flux / area` [T]."""
        return flux / self.path()[1]


class GapElement(AbstractUniformElement):
    r"""A uniform fluid (or air) gap: flux crosses `gap` [m] through the face `area` [m²].

    $B = \Phi/A$, $F = h\,H(B)$, $\mathcal{R} = h/(\mu_0\mu_{r,0}A)$ (seed 004 eq. 26).
    Build annular and inclined gaps with `GapElement.annular` and `GapElement.inclined`.

    **Arguments:**
    - `material`: the gap's B–H law (e.g. `materials.MRF_132DG_BH`).
    - `gap`: flux path length across the gap, $h > 0$ [m].
    - `area`: face area normal to the flux, $A > 0$ [m²].
    """

    material: AbstractMagneticMaterial
    gap: FloatLike = positive(unit="m")
    area: FloatLike = positive(unit="m²")

    @classmethod
    def annular(cls, material, radius, gap, pole_length) -> GapElement:
        r"""The annular gap between a pole of `radius` $r$ [m] and a bore $r + h$.

        Flux crosses the clearance `gap` $h$ [m] radially over the axial `pole_length`
        $L$ [m]; the face is taken at the mid-gap radius, $A = 2\pi(r + h/2)L$. The exact
        cylindrical reluctance $\ln(1 + h/r)/(2\pi\mu L)$ is larger by the relative
        amount $(h/(2r + h))^2/3$ (0.08 % at $h/r = 0.1$). Requires $h < r$.
        """
        check_positive("radius", radius, unit="m")
        check_positive("pole_length", pole_length, unit="m")
        _check_gap_below_radius(gap, radius)
        return cls(material, gap, 2.0 * math.pi * (radius + 0.5 * gap) * pole_length)

    @classmethod
    def inclined(cls, material, radius, clearance, pole_length, cone_angle) -> GapElement:
        r"""A uniform gap between two parallel conical faces inclined at `cone_angle`.

        A conical pole face in a conical bore of the same half-angle $\theta$ [rad]
        (measured from the axis), offset radially by `clearance` $h_r$ [m], over the
        axial `pole_length` $L$ [m], at pole `radius` $r$ [m]. In the $r$–$z$ plane the
        faces are parallel lines along $(\sin\theta, \cos\theta)$; their normal
        separation is $h_n = h_r\cos\theta$ and the slant face length is $L/\cos\theta$,
        so flux crosses $h_n$ through $A = 2\pi(r + h_r/2)L/\cos\theta$ and
        $\mathcal{R} = h_r\cos^2\theta/(2\pi\mu(r + h_r/2)L)$: inclining the faces
        shortens the gap and widens the face. $\theta = 0$ gives `annular`. Requires
        $|\theta| < \pi/2$ and $h_r < r$.
        """
        check_positive("radius", radius, unit="m")
        check_positive("pole_length", pole_length, unit="m")
        lim = math.pi / 2
        check_range("cone_angle", cone_angle, -lim, lim, low_open=True, high_open=True, unit="rad")
        _check_gap_below_radius(clearance, radius, name="clearance")
        cos = jnp.cos(cone_angle)
        area = 2.0 * math.pi * (radius + 0.5 * clearance) * pole_length / cos
        return cls(material, clearance * cos, area)

    def path(self):
        return self.gap, self.area


class AxialShell(AbstractUniformElement):
    r"""Axial flux along a tube (housing or cylinder wall) of `length` $l$ [m].

    Cross-section $A = \pi(r_2^2 - r_1^2)$, $B = \Phi/A$, $F = l\,H(B)$,
    $\mathcal{R} = l/(\mu_0\mu_{r,0}A)$ (seed 000 §3.2 $R_c$; seed 004 eq. 26).

    **Arguments:**
    - `material`: the steel's B–H law.
    - `length`: mean axial flux path length [m] (> 0).
    - `inner_radius`, `outer_radius`: $0 \le r_1 < r_2$ [m].
    """

    material: AbstractMagneticMaterial
    length: FloatLike = positive(unit="m")
    inner_radius: FloatLike = nonnegative(unit="m")
    outer_radius: FloatLike = positive(unit="m")

    def __check_init__(self):
        check_fields(self)  # declared ranges first (equinox runs this before AbstractModel)
        check_less("inner_radius", self.inner_radius, "outer_radius", self.outer_radius, unit="m")

    @property
    def area(self):
        """Cross-section $\\pi(r_2^2 - r_1^2)$ [m²]."""
        return math.pi * (self.outer_radius**2 - self.inner_radius**2)

    def path(self):
        return self.length, self.area


class AxialCylinder(AbstractUniformElement):
    r"""Axial flux along a solid core of `radius` $r$ [m] and `length` $l$ [m].

    $A = \pi r^2$, $F = l\,H(\Phi/A)$, $\mathcal{R} = l/(\mu_0\mu_{r,0}\pi r^2)$ (the piston
    core $R_p$ of seed 000 §3.2).
    """

    material: AbstractMagneticMaterial
    length: FloatLike = positive(unit="m")
    radius: FloatLike = positive(unit="m")

    @property
    def area(self):
        """Cross-section $\\pi r^2$ [m²]."""
        return math.pi * self.radius**2

    def path(self):
        return self.length, self.area


class RadialDisk(AbstractElement):
    r"""Radial flux through a disk, flange or pole of `thickness` $t$ between two radii.

    At radius $r$ the flux crosses the cylinder $2\pi r t$, so $B(r) = \Phi/(2\pi r t)$
    falls off outwards and

    $$F = \int_{r_1}^{r_2} H\!\left(\frac{\Phi}{2\pi r t}\right)\mathrm{d}r
        = \int_0^{\ln(r_2/r_1)} H\!\left(\frac{\Phi}{2\pi t r_1 e^u}\right) r_1 e^u\,
          \mathrm{d}u ,$$

    evaluated with a fixed `quadrature_order`-point Gauss–Legendre rule in $u = \ln(r/r_1)$
    (the integrand is constant for a linear material, so the rule is exact there, and
    smooth for a saturating one). Linear reluctance $\ln(r_2/r_1)/(2\pi\mu_0\mu_{r,0}t)$
    (seed 000 §3.2 $R_{p1}, R_{p2}$).

    **Arguments:**
    - `material`: the steel's B–H law.
    - `thickness`: axial extent $t$ of the flux path [m] (> 0), e.g. the pole length.
    - `inner_radius`, `outer_radius`: $0 < r_1 < r_2$ [m].
    - `quadrature_order`: Gauss–Legendre points (static, default 16: relative error of
      $F$ below 1e-5 with `STEEL_1010` up to 2.0 T at the inner radius, 1e-3 at 2.3 T).
    """

    material: AbstractMagneticMaterial
    thickness: FloatLike = positive(unit="m")
    inner_radius: FloatLike = positive(unit="m")
    outer_radius: FloatLike = positive(unit="m")
    quadrature_order: int = eqx.field(static=True, default=16)

    def __check_init__(self):
        check_fields(self)  # declared ranges first (equinox runs this before AbstractModel)
        check_less("inner_radius", self.inner_radius, "outer_radius", self.outer_radius, unit="m")
        if int(self.quadrature_order) < 1:
            raise ValueError(f"quadrature_order must be >= 1; got {self.quadrature_order}")

    def mmf_drop(self, flux):
        """$\\int_{r_1}^{r_2} H(\\Phi/(2\\pi r t))\\,dr$ [A] (Gauss–Legendre in $\\ln r$)."""
        nodes, weights = np.polynomial.legendre.leggauss(self.quadrature_order)
        dtype = jnp.result_type(flux, self.thickness, self.inner_radius, self.outer_radius, float)
        nodes = jnp.asarray(nodes, dtype=dtype)
        weights = jnp.asarray(weights, dtype=dtype)
        span = jnp.log(self.outer_radius / self.inner_radius)
        flux = jnp.asarray(flux)
        lead = (1,) * flux.ndim  # explicit broadcasting over any batch shape of `flux`
        r = jnp.reshape(self.inner_radius * jnp.exp(0.5 * span * (nodes + 1.0)), lead + (-1,))
        weights = jnp.reshape(weights, lead + (-1,))
        h = self.material.field_strength(flux[..., None] / (2.0 * math.pi * self.thickness * r))
        return 0.5 * span * jnp.sum(weights * r * h, axis=-1)

    def reluctance(self):
        """$\\ln(r_2/r_1)/(2\\pi\\mu_0\\mu_{r,0}t)$ [A/Wb]."""
        span = jnp.log(self.outer_radius / self.inner_radius)
        return span / (2.0 * math.pi * _mu(self.material) * self.thickness)

    def flux_density(self, flux):
        """The largest flux density, at the inner radius: $\\Phi/(2\\pi r_1 t)$ [T]."""
        return flux / (2.0 * math.pi * self.inner_radius * self.thickness)


class ConicalGap(AbstractElement):
    r"""A tapered gap: a cylindrical pole inside a conical bore (NDS-MRD, seed 000 §3.2).

    The pole face is the cylinder $r$ = `radius`; the bore is a cone of half-angle
    $\theta$ = `cone_angle` (from the axis), so over the pole, $-L/2 \le z \le L/2$ with
    $L$ = `pole_length`, the radial clearance varies linearly,
    $h(z) = h_c + z\tan\theta$, $h_c$ = `gap` (the clearance at the pole's axial centre).
    Both steel faces are nearly equipotential ($\mu_{steel} \gg \mu_{fluid}$), so the
    field lines in the wedge are arcs centred on the apex where the two faces' lines meet;
    an arc leaving the pole where the clearance is $h$ has radius $h/\tan\theta$ and
    length $g(z) = h(z)\,\theta/\tan\theta$ (slightly shorter than $h$, longer than the
    normal distance to the cone $h\cos\theta$), and meets both faces at right angles.
    The slices of the gap are in parallel, each with permeance
    $\mathrm{d}P = \mu\,2\pi\,(r + h/2)\,\mathrm{d}z/g(z)$ (face at mid-gap radius), so
    with $\mathrm{d}h = \tan\theta\,\mathrm{d}z$

    $$P = \mu\,2\pi L\,\frac{\tan\theta}{\theta}\left(\frac{r}{\bar h} + \frac12\right),
    \qquad \frac{1}{\bar h} = \frac{\ln(h_2/h_1)}{h_2 - h_1}
    = \frac{\operatorname{artanh}x}{x\,h_c},\quad x = \frac{L\tan\theta}{2h_c},$$

    with $h_{1,2} = h_c \mp (L/2)\tan\theta$ the end clearances and $\bar h$ their
    logarithmic mean. $\mathcal{R} = 1/P$; $\theta = 0$ gives `GapElement.annular`. Seed
    000's $R_{LMRF} = (d_1 - \tfrac12 L_{a1}\tan\theta)/(2\pi\mu_0\mu_2(r_1 - \tfrac12 d_1 -
    \tfrac12 L_{a1}\tan\theta)L_{a1})$ is the midpoint rule of the same integral (the
    clearance and mid-gap radius at the pole centre); the expression above is exact for a
    linear fluid and differs from it at second order in the taper.

    With a saturating fluid the slices carry different $B$. `mmf_drop` uses the
    equivalent uniform gap of the same linear reluctance, $F = g_{eff}\,H(\Phi/A)$ with
    $A = 2\pi(r + h_c/2)L$ and $g_{eff} = \mu A/P$: exact for a linear fluid, within 0.1 %
    of the exact parallel-slice MMF for a 1.2:1 taper and within 2.5 % for a 3:1 taper
    with MRF-132DG (see the tests). Given the MMF drop across the gap (from
    `SeriesCircuit.solve`), `local_flux_density` returns the local $B(z) = B(F/g(z))$,
    larger where the gap is narrower.

    **Arguments:**
    - `material`: the fluid's B–H law.
    - `radius`: pole (cylindrical face) radius $r$ [m].
    - `gap`: radial clearance at the pole centre $h_c$ [m]; $h_c + (L/2)|\tan\theta| < r$.
    - `pole_length`: axial pole length $L$ [m].
    - `cone_angle`: bore half-angle $\theta$ [rad], signed: the clearance grows towards
      $+z$ for $\theta > 0$; the narrowest clearance $h_c - (L/2)|\tan\theta|$ must stay
      positive. Default 0 (cylindrical bore).
    """

    material: AbstractMagneticMaterial
    radius: FloatLike = positive(unit="m")
    gap: FloatLike = positive(unit="m")
    pole_length: FloatLike = positive(unit="m")
    cone_angle: FloatLike = quantity(
        0.0, "rad", low=-math.pi / 2, high=math.pi / 2, low_open=True, high_open=True
    )

    def __check_init__(self):
        check_fields(self)  # declared ranges first (equinox runs this before AbstractModel)
        vals = _all_concrete(self.radius, self.gap, self.pole_length, self.cone_angle)
        if vals is None:
            return
        r, h, length, theta = vals
        taper = 0.5 * length * np.abs(np.tan(theta))
        if not np.all(h - taper > 0):
            raise ValueError(
                f"cone_angle {float(np.max(np.abs(theta))):.6g} rad closes the gap: the "
                f"narrowest clearance gap - pole_length/2·|tan(cone_angle)| must be > 0; "
                f"got {float(np.min(h - taper)):.6g} m"
            )
        if not np.all(h + taper < r):
            raise ValueError(
                f"gap must be smaller than the radius ({float(np.min(r)):.6g} m) for the "
                f"thin-gap model; the widest clearance is {float(np.max(h + taper)):.6g} m"
            )

    @property
    def clearances(self):
        """End clearances $(h_1, h_2) = h_c \\mp (L/2)\\tan\\theta$ [m]."""
        taper = 0.5 * self.pole_length * jnp.tan(self.cone_angle)
        return self.gap - taper, self.gap + taper

    @property
    def area(self):
        """Projected face area at mid-gap radius, $2\\pi(r + h_c/2)L$ [m²]."""
        return 2.0 * math.pi * (self.radius + 0.5 * self.gap) * self.pole_length

    def _shape(self):
        # (tanθ/θ, r/h̄ + 1/2): the permeance is μ·2πL·(first)·(second).
        x = 0.5 * self.pole_length * jnp.tan(self.cone_angle) / self.gap
        inv_mean_gap = _atanh_ratio(x) / self.gap
        return _tan_ratio(self.cone_angle), self.radius * inv_mean_gap + 0.5

    @property
    def effective_gap(self):
        """Uniform gap over `area` with the same linear reluctance, $g_{eff}$ [m]."""
        tan_ratio, shape = self._shape()
        return (self.radius + 0.5 * self.gap) / (tan_ratio * shape)

    def local_clearance(self, z):
        """Radial clearance $h(z) = h_c + z\\tan\\theta$ [m] at axial position `z` [m]
        from the pole centre."""
        return self.gap + z * jnp.tan(self.cone_angle)

    def local_path_length(self, z):
        """Field-line length across the wedge, $h(z)\\,\\theta/\\tan\\theta$ [m]."""
        return self.local_clearance(z) / _tan_ratio(self.cone_angle)

    def local_flux_density(self, mmf_drop, z):
        """Local $B$ [T] in the gap at `z` [m] for the MMF drop `mmf_drop` [A] across it."""
        return self.material.flux_density(mmf_drop / self.local_path_length(z))

    def mmf_drop(self, flux):
        """$g_{eff}\\,H(\\Phi/A)$ [A] (equivalent uniform gap; exact for a linear fluid)."""
        return self.effective_gap * self.material.field_strength(flux / self.area)

    def reluctance(self):
        """$1/P$ [A/Wb] (class docstring)."""
        tan_ratio, shape = self._shape()
        return 1.0 / (_mu(self.material) * 2.0 * math.pi * self.pole_length * tan_ratio * shape)

    def flux_density(self, flux):
        """Mean flux density over the face, $\\Phi/A$ [T]."""
        return flux / self.area


_GAP_TYPES = (GapElement, ConicalGap)
