"""jaxmr: differentiable physics for designing magnetorheological (MR) dampers.

Layers (DESIGN.md §1): `fluids` → `flow`, `magnetics` → `dampers`, `hysteresis` →
`vehicles`, `roads`, `control` → `simulate` → `metrics`; `rig` is the virtual test rig.
"""

from . import control as control
from . import dampers as dampers
from . import design as design
from . import flow as flow
from . import fluids as fluids
from . import hysteresis as hysteresis
from . import magnetics as magnetics
from . import materials as materials
from . import metrics as metrics
from . import montecarlo as montecarlo
from . import parallel as parallel
from . import rig as rig
from . import roads as roads
from . import systems as systems
from . import vehicles as vehicles
from .montecarlo import StudyResult as StudyResult
from .montecarlo import study as study
from .simulate import SimulationResult as SimulationResult
from .simulate import simulate as simulate
from .simulate import stable_substeps as stable_substeps
from .vehicles import HalfCar as HalfCar
from .vehicles import QuarterCar as QuarterCar
