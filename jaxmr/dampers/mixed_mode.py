r"""Conventional mixed-mode (shear-valve) MR damper with a constant gap.

Poiseuille flow through the annulus plus the Couette drag of the sliding piston, the law
of seed 001 eq. 2 and seed 000 §3.1, with the exact Bingham plate solution in the valve
part (`jaxmr.dampers.piston.PistonValve`; `jaxmr.flow.mixed_mode_force` is the seeds'
closed form).

**Reference geometry.** The conventional damper the NDS-MRD is compared with (seed 000
§4.2): the same piston, coil and fluid as the `DisplacementSensitive` reference, in a
straight bore whose clearance is the NDS-MRD's cylindrical-zone clearance, so the two are
identical at the stroke centre and differ only in the displacement sensitivity.
"""

import dataclasses

from .displacement_sensitive import DisplacementSensitive
from .gap_profile import UniformGap
from .piston import PistonValve


def MixedMode(**overrides) -> PistonValve:  # noqa: N802 — a reference design
    """Constant-gap shear-valve MR damper: the `DisplacementSensitive` reference design in
    a straight bore (`UniformGap` of its cylindrical-zone clearance, 1.97 mm).

    **Arguments:** any `PistonValve` field by name, replacing its reference value.
    """
    nds = DisplacementSensitive()
    reference = dataclasses.replace(nds, gap_profile=UniformGap(nds.gap_profile.cylinder_gap))
    return dataclasses.replace(reference, **overrides)
