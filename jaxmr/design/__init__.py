"""Gradient-based design: bounded parameters, design problems, optimisation, reports.

- `problem`: `BoundedParameters` (the sigmoid map between unconstrained numbers and bounded
  physical parameters), `System`, `AbstractDesignProblem` (build, objective, constraints;
  the loss, evaluation and sensitivities), `problem_loss(problem, u)`.
- `fields`: `FieldDesign`, a general problem over any model's fields (objective and
  constraints from any jaxmr quantity; absolute and normalised sensitivities).
- `nds`: the main job's problem, the NDS-MRD with skyhook on a quarter car
  (`default_problem()`, `NDSProblem`, `Limits`).
- `optimize`: `optimize`, `loss_and_grad`, checkpoints and exact resume (`fingerprint`,
  `CheckpointError`, `OptimizationInterrupted`).
- `report`: the held-out comparison, tables and figures of a run (`write_report`), and
  the study figure (`plot_study`).
- `study`: the `jaxmr study` run (`read_design` of a `design.json`, `run_study`).

```python
problem = jaxmr.design.default_problem()
loss, grad = jax.jit(jax.value_and_grad(problem.loss))(problem.init_params)
result = jaxmr.design.optimize(problem, steps=20)
```
"""

from .._checkpoint import CheckpointError as CheckpointError
from ..road_grid import RoadGrid as RoadGrid
from . import report as report
from . import study as study
from .fields import FieldDesign as FieldDesign
from .nds import Limits as Limits
from .nds import NDSProblem as NDSProblem
from .nds import conventional_problem as conventional_problem
from .nds import default_problem as default_problem
from .nds import nds_initial_design as nds_initial_design
from .nds import nds_parameters as nds_parameters
from .optimize import OptimizationInterrupted as OptimizationInterrupted
from .optimize import OptimizeResult as OptimizeResult
from .optimize import converged as converged
from .optimize import default_optimizer as default_optimizer
from .optimize import fingerprint as fingerprint
from .optimize import loss_and_grad as loss_and_grad
from .optimize import optimize as optimize
from .problem import AbstractDesignProblem as AbstractDesignProblem
from .problem import BoundedParameters as BoundedParameters
from .problem import System as System
from .problem import problem_loss as problem_loss
