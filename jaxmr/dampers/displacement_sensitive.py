r"""The novel displacement-sensitive MR damper (NDS-MRD) of seed 000.

A mixed-mode (shear-valve) MR piston in a variable-bore cylinder: the clearance is largest
in the central cylindrical zone and narrows in the conical zones towards both stroke ends
(seed 000 §2), so both the narrowing gap and the rising flux density in it
(0.84 T at the centre, 1.48 T at the stroke end, seed 000 §3.3) raise the force away from
the centre with zero delay. The physics is the shared annular piston valve
(`jaxmr.dampers.piston`); the gap profile is a `ConeProfile` (cylinder + cones of angle θ)
or, for shape optimisation, a `KnotProfile`.

**Reference geometry (calibrated).** Seed 000 gives no complete geometry. The defaults
below are a documented reference design: a Ø44 mm piston on a Ø20 mm rod, a 10 mm coil
window between two 6 mm poles on a Ø29 mm core, 6 mm housing wall, AISI 1010 steel and
MRF-132DG. Four numbers were then calibrated to the seed's measurements at 0.016 m/s
(constant-velocity triangle, ±60 mm, seed 000 §4.1): the cylindrical-zone clearance, the
cone angle, the wire diameter (hence turns) and the seal friction, by least squares on
(i) 76 N at 0 A in the cylindrical zone, (ii) 1437 N at 3 A at the stroke end, (iii) the
reported position gains (+36.8 % at 0 A, +87.1 % at 3 A between centre and end) and
(iv) B ≈ 0.84 T at the centre and ≈ 1.48 T at the stroke end at 3 A (weight 0.3). The
calibration is `experiments/nds_mrd_calibration.py` (Levenberg–Marquardt on the exact
Jacobian); its result, rounded, is the default: clearance 1.97 mm, cone angle 1.56°
(0.94 mm at the outer pole at full stroke), 0.384 mm wire (389 turns), 61.8 N Coulomb
friction. The fit reproduces 76 N (model 75.0 N), 1437 N (model 1471 N), the centre
field 0.84 T (model 0.86 T) and the position gains at 1–3 A within 6 %; two targets it
cannot meet, stated rather than hidden: the 0 A position gain (model +9 %, seed +36.8 %:
at 0 A the model's force is almost all seal friction, which does not depend on position)
and the end-of-stroke field (model 1.12 T, seed 1.48 T: with the MRF-132DG B–H law the
fluid's polarisation saturates near 0.6 T, so 1.48 T in the gap would need far more
ampere-turns than this coil window holds). `tests/test_dampers.py` checks that the
defaults reproduce these values.
"""

import math

import equinox as eqx

from ..fluids import MRF_132DG
from ..magnetics.materials import STEEL_1010
from .friction import SealFriction
from .gap_profile import ConeProfile
from .piston import AbstractPistonValve


class DisplacementSensitive(AbstractPistonValve):
    """NDS-MRD (seed 000): mixed-mode MR piston in a cylinder + cones bore.

    **Fields** (SI; defaults = the calibrated reference design, module docstring):
    `fluid`, `steel`, `gap_profile` (clearance h(z) [m]), `piston_radius`, `rod_radius`,
    `core_radius`, `pole_length`, `coil_length`, `housing_thickness` [m],
    `wire_diameter` [m], `fill_factor` [-], `entry_loss`, `exit_loss` [-] (minor-loss
    coefficients, seed 000 §3.2), `velocity_smoothing` [m/s], `driver`
    (`CurrentDynamics` settings, or `None` for a current input applied directly; the coil's
    own R and L replace the driver's), `friction` (`SealFriction`), `shear_mode` (static),
    `slices_per_pole` (static).
    """

    fluid: object = MRF_132DG
    steel: object = STEEL_1010
    gap_profile: object = ConeProfile(
        cylinder_gap=1.97e-3, cylinder_half_length=0.03, cone_angle=math.radians(1.56)
    )
    piston_radius: float = 0.022
    rod_radius: float = 0.010
    core_radius: float = 0.0145
    pole_length: float = 0.006
    coil_length: float = 0.010
    housing_thickness: float = 0.006
    wire_diameter: float = 0.384e-3
    fill_factor: float = 0.6
    entry_loss: float = 0.5
    exit_loss: float = 1.0
    velocity_smoothing: float = 2e-3
    driver: object = None
    friction: object = SealFriction(coulomb=61.8, static=72.1, stribeck_decay=20.0)
    shear_mode: bool = eqx.field(static=True, default=True)
    field_map: object = None
    slices_per_pole: int = eqx.field(static=True, default=4)

    def __check_init__(self):
        self._check_geometry()
