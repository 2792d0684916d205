r"""Flow-mode MR damper with a constant annular gap (seed 004 §IV).

The valve of seed 004: fluid pushed through the annular gap between the piston poles and
the cylinder, the field across the gap set by one coil in the piston. The physics is the
shared annular piston valve (`jaxmr.dampers.piston`) without the wall-drag (Couette) term
and with a `UniformGap`.

**Reference geometry.** Seed 004 §V.C's optimum: piston radius R = 21 mm, pole length
L = 14.5 mm, gap g = 1.3 mm, cylinder (housing) thickness t = 9 mm, piston core
("internal piston") radius R_c = 10 mm, designed for 826–2150 N at 0.5 m/s over 0–2 A.
The seed does not give the rod, the coil window or the wire; they are chosen here (rod
radius 10 mm, 12 mm coil window, 0.5 mm wire at fill 0.6). Seed 004's own force numbers
(eqs. 29–34) are not self-consistent (DESIGN.md §5), so this model is not calibrated to
them: with these inputs its 0 A force at 0.5 m/s is far below 826 N, because the viscous
force of a 1.3 mm gap with MRF-122EG is small; `tests/test_dampers.py` records the
values it gives.
"""

import equinox as eqx

from ..fluids import MRF_122EG
from ..magnetics.materials import STEEL_1010
from .friction import SealFriction
from .gap_profile import UniformGap
from .piston import AbstractPistonValve


class FlowMode(AbstractPistonValve):
    """Constant-gap flow-mode MR damper (seed 004). Fields as `DisplacementSensitive`."""

    fluid: object = MRF_122EG
    steel: object = STEEL_1010
    gap_profile: object = UniformGap(1.3e-3)
    piston_radius: float = 0.021
    rod_radius: float = 0.010
    core_radius: float = 0.010
    pole_length: float = 0.0145
    coil_length: float = 0.012
    housing_thickness: float = 0.009
    wire_diameter: float = 0.5e-3
    fill_factor: float = 0.6
    entry_loss: float = 0.5
    exit_loss: float = 1.0
    velocity_smoothing: float = 2e-3
    driver: object = None
    friction: object = SealFriction(coulomb=40.0, static=50.0, stribeck_decay=20.0)
    shear_mode: bool = eqx.field(static=True, default=False)
    field_map: object = None
    slices_per_pole: int = eqx.field(static=True, default=2)

    def __check_init__(self):
        self._check_geometry()
