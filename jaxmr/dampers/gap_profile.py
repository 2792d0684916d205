r"""Gap profiles $h(z)$ of an MR piston valve along the cylinder bore.

The NDS-MRD (seed 000 §2) has a variable-bore cylinder: the radial gap between piston and
bore is largest in a central cylindrical zone and narrows in conical zones towards both
stroke ends, so the damping rises with the piston's distance from the centre. $z$ [m] is
the axial position in the bore measured from its centre (the piston's centre is at
$z = x$, the suspension travel); every profile gives the clearance `gap(z)` [m] and its
slope `slope(z)` = dh/dz [-], which the magnetic circuit turns into the local taper angle
of the pole faces (`jaxmr.magnetics.ConicalGap`).

- `UniformGap`: constant clearance (conventional MR damper).
- `ConeProfile`: the NDS-MRD shape: $h = h_0$ for $|z| \le z_c$, then
  $h = h_0 - (|z| - z_c)\tan\theta$; the corner at $z_c$ is rounded by a softplus of width
  `corner_smoothing` and $|z|$ by a smooth absolute value, so $h$ is $C^\infty$.
- `KnotProfile`: the general form for optimisation: clearances at uniformly spaced knots
  over $[-z_{max}, z_{max}]$, joined by a Catmull–Rom cubic (continuous slope), held to
  $[h_{min}, h_{max}]$ by a smooth clip. Beyond the end knots the profile is flat.
"""

import abc
import math

import jax
import jax.numpy as jnp
import numpy as np

from .._fields import AbstractModel, FloatLike, check_fields, positive, quantity
from .._numerics import catmull_rom, smooth_abs, smooth_clip, softplus
from .._validation import check_less, check_range, concrete


class AbstractGapProfile(AbstractModel):
    """A clearance profile h(z) [m] along the bore (module docstring)."""

    @abc.abstractmethod
    def gap(self, z):
        """Clearance h [m] at bore position `z` [m]."""

    def slope(self, z):
        """dh/dz [-] at `z` [m]."""
        z = jnp.asarray(z, dtype=jnp.result_type(z, float))
        return jax.jvp(self.gap, (z,), (jnp.ones_like(z),))[1]


class UniformGap(AbstractGapProfile):
    """Constant clearance `clearance` [m]."""

    clearance: FloatLike = positive(1.0e-3, "m")

    def gap(self, z):
        return self.clearance + 0.0 * z


class ConeProfile(AbstractGapProfile):
    r"""Cylindrical central zone plus two conical zones (NDS-MRD, seed 000 §2).

    **Fields:**
    - `cylinder_gap` $h_0$ [m]: clearance in the cylindrical zone.
    - `cylinder_half_length` $z_c$ [m]: the cylindrical zone is $|z| \le z_c$.
    - `cone_angle` θ [rad]: half-angle of the conical bore, in $[0, \theta_{max}]$ where
      $\theta_{max}$ closes the gap to `min_gap` at `stroke_half_length`.
    - `stroke_half_length` [m]: largest |z| the piston centre reaches (plus its half
      length); validation ensures $h \ge$ `min_gap` there.
    - `min_gap` [m]: the smallest admissible clearance.
    - `corner_smoothing` [m]: rounding width of the zone corner.
    """

    cylinder_gap: FloatLike = positive(1.5e-3, "m")
    cylinder_half_length: FloatLike = positive(0.03, "m")
    cone_angle: FloatLike = quantity(math.radians(1.1), "rad", low=0.0, high=math.pi / 4)
    stroke_half_length: FloatLike = positive(0.075, "m")
    min_gap: FloatLike = positive(0.3e-3, "m")
    corner_smoothing: FloatLike = positive(2e-3, "m")

    def __check_init__(self):
        check_fields(self)  # the bound below needs valid lengths
        values = [concrete(v) for v in (self.cylinder_gap, self.cylinder_half_length,
                                        self.stroke_half_length, self.min_gap)]  # fmt: skip
        if any(v is None for v in values):
            return
        h0, zc, zs, hmin = values
        run = np.maximum(zs - zc, 1e-12)
        theta_max = float(np.min(np.arctan(np.maximum(h0 - hmin, 0.0) / run)))
        check_range("cone_angle", self.cone_angle, 0.0, theta_max, unit="rad")

    def gap(self, z):
        depth = softplus(smooth_abs(z, 1e-4) - self.cylinder_half_length, self.corner_smoothing)
        return self.cylinder_gap - jnp.tan(self.cone_angle) * depth

    @property
    def end_gap(self):
        """Clearance at `stroke_half_length` [m]."""
        return self.gap(self.stroke_half_length)


class KnotProfile(AbstractGapProfile):
    r"""Clearance knots on a uniform grid over $[-z_{max}, z_{max}]$ (module docstring).

    **Fields:** `knots` [m] (shape (n,), n ≥ 2, each in [`min_gap`, `max_gap`]),
    `half_span` $z_{max}$ [m], `min_gap`, `max_gap` [m] (`min_gap` < `max_gap`),
    `clip_smoothing` [m].
    """

    knots: FloatLike = positive(unit="m")
    half_span: FloatLike = positive(0.075, "m")
    min_gap: FloatLike = positive(0.3e-3, "m")
    max_gap: FloatLike = positive(3.0e-3, "m")
    clip_smoothing: FloatLike = positive(2e-5, "m")

    def __check_init__(self):
        if jnp.ndim(self.knots) != 1 or jnp.shape(self.knots)[0] < 2:
            raise ValueError(f"knots must be a 1-D array of ≥ 2 values; got shape "
                             f"{jnp.shape(self.knots)}")  # fmt: skip
        check_less("min_gap", self.min_gap, "max_gap", self.max_gap, unit="m")
        hmin, hmax = concrete(self.min_gap), concrete(self.max_gap)
        if hmin is not None and hmax is not None:
            check_range("knots", self.knots, float(np.max(hmin)), float(np.min(hmax)),
                        unit="m")  # fmt: skip

    @property
    def knot_positions(self):
        """z of the knots [m]."""
        n = self.knots.shape[0]
        return jnp.linspace(-self.half_span, self.half_span, n)

    def gap(self, z):
        n = self.knots.shape[0]
        u = (z + self.half_span) * ((n - 1) / (2.0 * self.half_span))
        h = catmull_rom(self.knots, u)
        return smooth_clip(h, self.min_gap, self.max_gap, self.clip_smoothing)
