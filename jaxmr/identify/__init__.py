"""Parameter identification: from measured force–displacement histories to a calibrated
model, by gradient, with multi-start and Gauss–Newton uncertainty.

- `data`: `ForceHistory`, `read_csv`, `from_arrays`, `from_history`, `synthetic`,
  `write_csv`.
- `space`: `ParameterSpace`, the bounded fields and their logistic (unconstrained) map.
- `loss`: the residual (model minus measured force through `jaxmr.rig.prescribed_motion`).
- `fit`: `fit` (Adam, then L-BFGS, over vmapped starts) and `FitResult`.
- `uncertainty`: `gauss_newton` and `Uncertainty` (covariance, standard errors,
  correlations).
- `laws`: `CurrentPolynomial`, parameters polynomial in current for joint fits.
- `report`: `write_json`, `plot_loops` (the `jaxmr identify` command's outputs).

```python
import jax
jax.config.update("jax_enable_x64", True)
import jaxmr as mr
from jaxmr import identify

data = identify.read_csv("loops.csv")
res = identify.fit(mr.hysteresis.SpencerBoucWen.spencer1997(), data,
                   params=("c0_a", "c1_a", "alpha_a"),
                   engine=mr.engines.RK4Scan(substeps=10))
print(res.params, res.nrmse, res.uncertainty.standard_errors)
```
"""

from .data import ForceHistory as ForceHistory
from .data import from_arrays as from_arrays
from .data import from_history as from_history
from .data import read_csv as read_csv
from .data import synthetic as synthetic
from .data import write_csv as write_csv
from .fit import FitResult as FitResult
from .fit import fit as fit
from .laws import CurrentPolynomial as CurrentPolynomial
from .loss import residuals as residuals
from .space import ParameterSpace as ParameterSpace
from .uncertainty import Uncertainty as Uncertainty
from .uncertainty import gauss_newton as gauss_newton
