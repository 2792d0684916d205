"""One travel origin for every damper in every system (issue 12, D1).

Every damper constructor of the package is driven at zero current through every system it
can be put in: the quarter car, the half car, the engine mount and the impact rig (a mass
stopped from full extension) at the travels each feeds its damper, and the
prescribed-motion rig over time; the absorber, the damper with end stops, is integrated in
every system. The force must stay finite, and no end stop may fire inside the stroke: every damper
sees its travel from mid-stroke, extension positive (`jaxmr.dampers.base`).

The compressible twin tube (seed 002) is stiff (its check valves tie two chambers with
microsecond time constants), so wherever it is integrated it takes implicit Kvaerno3
steps (`IMPLICIT`), as its docstring prescribes, instead of explicit RK4.
"""

from __future__ import annotations

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import hysteresis, rig
from jaxmr.dampers import (
    BypassAbsorber,
    CompressibleTwinTube,
    DisplacementSensitive,
    ElastomerMount,
    FlowMode,
    Linear,
    MixedMode,
    TwinTubeBypass,
)
from jaxmr.engines import RESULTS, Diffrax, RK4Scan
from jaxmr.roads import Road, bump
from jaxmr.simulate import probe_motion, simulate, stable_substeps
from jaxmr.vehicles import EngineMount3DOF, HalfCar, ImpactRig, QuarterCar

DT = 1e-3

DAMPERS = {
    "BypassAbsorber": BypassAbsorber,
    "CompressibleTwinTube": CompressibleTwinTube,
    "TwinTubeBypass": TwinTubeBypass,
    "DisplacementSensitive": lambda: DisplacementSensitive().tabulated(),
    "MixedMode": lambda: MixedMode().tabulated(),
    "FlowMode": lambda: FlowMode().tabulated(),
    "ElastomerMount": ElastomerMount,
    "Linear": Linear,
    "Bingham": hysteresis.Bingham,
    "Dahl": hysteresis.Dahl,
    "BoucWen": hysteresis.BoucWen,
    "SpencerBoucWen": hysteresis.SpencerBoucWen.spencer1997,
}


def _implicit_engine():
    """Kvaerno3 with a PI step controller (diffrax's advice for stiff problems)."""
    controller = diffrax.PIDController(rtol=1e-4, atol=1e-4, pcoeff=0.3, icoeff=0.3, dtmax=0.01)
    return Diffrax(solver=diffrax.Kvaerno3(), stepsize_controller=controller, max_steps=200_000)


IMPLICIT = {"CompressibleTwinTube"}  # dampers integrated with `_implicit_engine`


def _zero_road(duration):
    t = jnp.arange(int(round(duration / DT)) + 1, dtype=float) * DT
    return Road(t=t, height=jnp.zeros_like(t), velocity=jnp.zeros_like(t), dt=DT)


SYSTEMS = {
    "QuarterCar": (QuarterCar, lambda: bump(0.03, 1.0, 10.0, 0.15, DT, t_start=0.01)),
    "HalfCar": (HalfCar, lambda: bump(0.03, 1.0, 10.0, 0.15, DT, t_start=0.01)),
    "EngineMount3DOF": (EngineMount3DOF, lambda: _zero_road(0.08)),
    "ImpactRig": (ImpactRig, lambda: _zero_road(0.12)),
}


def _inside_stroke(damper, x, margin=5e-4):
    """Samples strictly inside the damper's own stroke (all of them if it has none)."""
    stroke = getattr(damper, "stroke", None)
    if stroke is None:
        return np.ones(x.shape, bool)
    return np.abs(x) < 0.5 * float(stroke) - margin


def _check_no_stop_inside(damper, x, force):
    assert np.all(np.isfinite(force)) and np.all(np.isfinite(x))
    inside = _inside_stroke(damper, x)
    if hasattr(damper, "end_stop_force"):
        stop = np.asarray(damper.end_stop_force(jnp.asarray(x)))
        assert np.max(np.abs(stop[inside]), initial=0.0) < 1.0, "end stop fired inside the stroke"


def _travels(vehicle):
    """Damper travels [m] and rates [m/s] a system gives its damper over its working range:
    at rest and over the sine `stable_substeps` probes with; for the impact rig, along
    the whole stroke from full extension (x₂ = 0) to the end (x₂ = S)."""
    y0 = vehicle.init_state()
    x0, v0 = vehicle.damper_motion(y0)
    if isinstance(vehicle, ImpactRig):
        x2 = jnp.linspace(0.0, vehicle.stroke, 141)
        ys = jnp.tile(y0, (x2.size, 1)).at[:, 2].set(x2).at[:, 3].set(0.3)
        x, v = jax.vmap(vehicle.damper_motion)(ys)
    else:
        m = probe_motion(vehicle.step_limits())
        x, v = jnp.asarray(m.x), jnp.asarray(m.v)
    return jnp.concatenate([jnp.ravel(x0), x]), jnp.concatenate([jnp.ravel(v0), v])


@pytest.mark.parametrize("system", sorted(SYSTEMS))
@pytest.mark.parametrize("name", sorted(DAMPERS))
def test_every_damper_over_every_systems_travel_at_zero_current(name, system):
    """Every damper at the travels each system feeds it (no time integration)."""
    damper = DAMPERS[name]().prepare()
    vehicle = SYSTEMS[system][0]()
    x, v = _travels(vehicle)
    state = damper.init_state()
    force = jax.vmap(lambda a, b: damper.force(a, b, 0.0, state)[0])(x, v)
    _check_no_stop_inside(damper, np.asarray(x), np.asarray(force))
    if system == "ImpactRig":
        half = 0.5 * float(vehicle.stroke)
        # the stopping starts at full extension, x = +S/2, and ends at −S/2
        np.testing.assert_allclose(np.asarray(x)[[0, 1, -1]], [half, half, -half], atol=1e-12)


@pytest.mark.parametrize("system", sorted(SYSTEMS))
def test_absorber_simulated_in_every_system_at_zero_current(system):
    """The one damper with end stops, integrated in every system (zero current)."""
    damper = BypassAbsorber()
    make_vehicle, make_road = SYSTEMS[system]
    vehicle, road = make_vehicle(), make_road()
    substeps = stable_substeps(vehicle, damper, DT)
    out = eqx.filter_jit(simulate)(vehicle, damper, road, engine=RK4Scan(substeps))
    assert out.result == RESULTS.successful
    x = np.asarray(out.suspension_travel).reshape(out.t.shape[0], -1)
    _check_no_stop_inside(damper, x, np.asarray(out.damper_force).reshape(x.shape))
    assert np.all(np.isfinite(np.asarray(out.sprung_acceleration)))
    if system == "ImpactRig":
        half = 0.5 * float(vehicle.stroke)
        assert x[0, 0] == pytest.approx(half, abs=1e-12)
        assert np.all(x <= half + 1e-3) and x.min() < 0.5 * half  # compressed from +S/2


@pytest.mark.parametrize("name", sorted(DAMPERS))
def test_every_damper_on_the_prescribed_motion_rig(name):
    """A sine of ±30 mm about mid-stroke (the travel origin), 1 Hz, zero current."""
    damper = DAMPERS[name]()
    m = rig.sine_motion(0.03, 1.0, 1.0, 2e-3)
    engine = _implicit_engine() if name in IMPLICIT else None
    hist = rig.prescribed_motion(damper, m.t, m.x, 0.0, v=m.v, engine=engine)
    _check_no_stop_inside(damper, np.asarray(hist.x), np.asarray(hist.force))


def test_absorber_in_the_impact_rig_uses_the_whole_stroke():
    """The D1 bug: with stops at ±S/2 about mid-stroke fed a stroke in [0, S], the default
    absorber at 0 A stopped at half stroke (peak 35.3 mm, 27.6 kN spike). Now the mass
    (39.7 J, far above the 0 A absorber's ≈ 0.47 kN × 70 mm) runs to the end of the stroke
    with the force of the open valve, and only the stops at the stroke end fire."""
    rig_ = ImpactRig()
    damper = BypassAbsorber()
    substeps = stable_substeps(rig_, damper, DT)
    out = eqx.filter_jit(simulate)(rig_, damper, _zero_road(0.3), engine=RK4Scan(substeps))
    stroke = 0.5 * float(rig_.stroke) - np.asarray(out.suspension_travel)  # x₂
    force = -np.asarray(out.damper_force)  # against the compression
    assert stroke.max() > float(rig_.stroke)  # bottoms (seed 003: uncontrolled, it bounces)
    mid = (stroke > 1e-3) & (stroke < float(rig_.stroke) - 1e-3)
    assert mid.sum() > 50
    assert np.all((force[mid] > 150.0) & (force[mid] < 600.0)), force[mid].max()


@pytest.mark.parametrize("system", ["QuarterCar", "ImpactRig"])
def test_compressible_twin_tube_simulated_at_zero_current(system):
    """The stiff damper, integrated (implicit steps) in the car over the bump and in the
    impact rig from full extension: it stays inside its 114 mm stroke, its force stays
    finite, and in the rig the travel starts at +S/2 of the rig and compresses (its
    1 kN open-valve force brakes the mass within a few millimetres, so only the start of
    the stroke is asserted)."""
    damper = CompressibleTwinTube()
    make_vehicle, make_road = SYSTEMS[system]
    vehicle, road = make_vehicle(), make_road()
    out = eqx.filter_jit(simulate)(vehicle, damper, road, engine=_implicit_engine())
    assert out.result == RESULTS.successful
    x = np.asarray(out.suspension_travel)
    assert np.all(np.isfinite(np.asarray(out.damper_force))) and np.all(np.isfinite(x))
    assert np.all(np.abs(x) < 0.5 * float(damper.stroke))
    if system == "ImpactRig":
        half = 0.5 * float(vehicle.stroke)
        assert x[0] == pytest.approx(half, abs=1e-12)
        assert np.all(x <= half + 1e-6) and x.min() < half - 5e-3  # compressed from +S/2
    else:
        assert np.ptp(x) > 1e-3  # the bump moved the damper
