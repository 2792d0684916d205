"""The `jaxmr study` run: its configurations, a design read back from `design.json`, and
the Monte Carlo study with a progress bar.

`read_design` reads the design that `jaxmr design` writes (`design.json`: every parameter
of `jaxmr.design.nds_parameters` with its value and unit; angles in degrees with their
radian `si_value` beside them) and checks it; `design_configuration` builds that design's
NDS-MRD (field tabulated, as in the design problem) and skyhook controller;
`study_configurations` adds it to the study's reference pair
(`jaxmr.montecarlo.default_configurations`). `run_study` runs `jaxmr.montecarlo.study`
with a progress bar over the roads, checkpointed after every chunk of roads.
"""

import json
import pathlib
import time

import jax.numpy as jnp
import numpy as np

from .. import montecarlo
from ..engines import RK4Scan
from ..roads import Road
from ..vehicles import QuarterCar
from .nds import NDSProblem, nds_initial_design, nds_parameters


class DesignFileError(ValueError):
    """A `design.json` that cannot be read or does not hold a valid NDS-MRD design."""


def read_design(path):
    """The design of a `design.json` written by `jaxmr design`: a named tuple of the
    physical values (SI units, angles in radians) in the order of `nds_parameters()`.

    **Raises:** `DesignFileError` naming the file and what is wrong: missing, not JSON, no
    `parameters` table, a parameter missing or unknown, a unit that is not the
    parameter's, or a value that is not a number inside the parameter's bounds.
    """
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise DesignFileError(f"design file not found: {path}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DesignFileError(f"design file {path} is not readable JSON ({e})") from None
    entries = data.get("parameters") if isinstance(data, dict) else None
    if not isinstance(entries, dict):
        raise DesignFileError(f"design file {path} has no 'parameters' table (write it with "
                              f"jaxmr design)")  # fmt: skip
    pars = nds_parameters()
    missing = [n for n in pars.names if n not in entries]
    unknown = [n for n in entries if n not in pars.names]
    if missing or unknown:
        raise DesignFileError(f"design file {path} must hold the parameters "
                              f"{', '.join(pars.names)}; missing {missing}, "
                              f"unknown {unknown}")  # fmt: skip
    values = []
    for k, name in enumerate(pars.names):
        entry, unit = entries[name], pars.units[k]
        entry = entry if isinstance(entry, dict) else {}
        value = entry.get("si_value", entry.get("value"))
        got_unit = entry.get("si_unit", entry.get("unit"))
        low, high = float(pars.low[k]), float(pars.high[k])
        if got_unit != unit:
            raise DesignFileError(f"design file {path}: {name} must be given in {unit}; got "
                                  f"unit {got_unit!r}")  # fmt: skip
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not ok or not low <= value <= high:
            raise DesignFileError(f"design file {path}: {name} must be a number in "
                                  f"[{low:g}, {high:g}] {unit}; got {value!r}")  # fmt: skip
        values.append(float(value))
    return pars.named(jnp.asarray(values))


def design_configuration(values, vehicle=None):
    """`(damper, controller)` of the design `values` (`read_design`): the design problem's
    NDS-MRD (`jaxmr.montecarlo.nds_skyhook` with the design's geometry, its field
    as the force surface `NDSProblem.build` makes) and its skyhook controller."""
    damper, controller = montecarlo.nds_skyhook()
    vehicle = QuarterCar() if vehicle is None else vehicle
    # `build` reads only the base damper and controller: a two-sample road and a one-step
    # engine fill the problem's simulation fields, which are not used here
    road = Road(t=np.array([0.0, 1e-3]), height=np.zeros(2), velocity=np.zeros(2), dt=1e-3)
    problem = NDSProblem(parameters=nds_parameters(), initial=nds_initial_design(),
                         vehicle=vehicle, base_damper=damper, base_controller=controller,
                         roads=road, heldout_roads=road, engine=RK4Scan(substeps=1))  # fmt: skip
    system = problem.build(values)
    return system.damper, system.controller


def study_configurations(design=None, name="design + skyhook"):
    """The `jaxmr study` configurations: the reference pair
    (`jaxmr.montecarlo.default_configurations`) and, when `design` (values from
    `read_design`) is given, that design under `name`."""
    configurations = montecarlo.default_configurations()
    if design is not None:
        configurations[name] = design_configuration(design)
    return configurations


def run_study(configurations, grid, *, progress=True, checkpoint=None, resume=False,
              substeps=None):  # fmt: skip
    """`jaxmr.montecarlo.study(configurations, grid)` with a tqdm bar over the roads of
    every configuration when `progress` (it says "compiling" while each configuration
    probes its sub-steps and compiles its first chunk), writing `checkpoint` after every
    chunk and resuming from it when `resume`, with the RK4 `substeps` of
    `jaxmr.montecarlo.study`.

    **Returns:** its `StudyResult`."""
    options = {"checkpoint": checkpoint, "resume": resume, "substeps": substeps}
    if not progress:
        return montecarlo.study(configurations, grid, **options)
    from tqdm.auto import tqdm

    bar = tqdm(total=len(configurations) * grid.size, desc="jaxmr study", unit="road")
    state = {"name": None}

    def show(done, total, name):
        bar.update(done - bar.n)
        now = time.perf_counter()
        if name != state["name"]:  # its first chunk compiles the simulation
            state.update(name=name, since=None)
            bar.set_postfix_str(f"{name}: compiling ...")
        elif state["since"] is None:  # the rate counts from the end of the first chunk
            state["since"] = (now, done)
            bar.set_postfix_str(f"{name}: compiled")
        else:
            t0, d0 = state["since"]
            bar.set_postfix_str(f"{name}: {(done - d0) / (now - t0):.0f} roads/s")

    try:
        return montecarlo.study(configurations, grid, progress=show, **options)
    finally:
        bar.close()
