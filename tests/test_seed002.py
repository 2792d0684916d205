"""Seed 002 (the railway twin-tube bypass damper): shear thinning, check-valve flow, the
valve's field dynamics (eddy currents, inductance, hysteresis), the compressible damper
and the reproduction script in quick mode."""

from __future__ import annotations

import json
import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import integrate

from jaxmr import flow, hydraulics
from jaxmr.dampers import TwinTubeBypass
from jaxmr.dampers.compressible_twin_tube import (
    SEED002_COMPRESSIBLE,
    CompressibleTwinTube,
    with_current,
)
from jaxmr.engines import RK4Scan
from jaxmr.fluids import CarreauThinning
from jaxmr.magnetics import MU0, GapElement, LinearMaterial, SeriesCircuit, dynamics, rail_valve
from jaxmr.magnetics.circuit import incremental_inductance
from jaxmr.magnetics.dynamics import FieldDynamics

from .helpers import experiment, finite_difference

STATUSES = {"reproduced", "calibrated", "not reproduced", "jaxmr only"}


# ------------------------------------------------------------------ shear thinning


def test_carreau_factor_is_its_closed_form_and_stress_still_rises():
    law = CarreauThinning(critical_shear_rate=800.0, flow_index=0.6)
    rate = np.array([0.0, 10.0, 800.0, 5e3, 5e4])
    expected = (1 + (rate / 800.0) ** 2) ** (-0.2)
    np.testing.assert_allclose(np.asarray(law.factor(rate)), expected, rtol=1e-14)
    np.testing.assert_allclose(np.asarray(law.factor(-rate)), expected, rtol=1e-14)  # even
    newton = CarreauThinning(critical_shear_rate=800.0, flow_index=1.0)
    np.testing.assert_allclose(np.asarray(newton.factor(rate)), 1.0, rtol=0, atol=0)
    dense = np.linspace(0.0, 1e5, 2001)
    stress = np.asarray(law.viscosity(0.7, dense)) * dense
    assert np.all(np.diff(stress) > 0)  # a monotone flow curve


@pytest.mark.parametrize("n", [0.5, 0.85])
def test_thinning_disk_integral_matches_the_power_law_closed_form(n):
    """Deep in the power-law range (γ̇ ≫ γ̇_c) the viscous term of one disk is
    (6qη/πh³)·C^(n−1)(r2^(1−n) − r1^(1−n))/(1−n), C = 6q/(2πh²γ̇_c)."""
    q, h, r1, r2, eta, rc = 1e-4, 0.8e-3, 8e-3, 0.05, 0.7, 1e-3
    law = CarreauThinning(critical_shear_rate=rc, flow_index=n)
    got = float(flow.radial_disk_pressure_drop(q, h, r1, r2, eta, 0.0, thinning=law))
    c = 6 * q / (2 * math.pi * h**2 * rc)
    exact = (
        6 * q * eta / (math.pi * h**3) * c ** (n - 1) * (r2 ** (1 - n) - r1 ** (1 - n)) / (1 - n)
    )
    assert got == pytest.approx(exact, rel=1e-9)
    # the yield term is the seed's eq. 3 whatever the thinning; n = 1 is eq. 1
    tau = 2e4
    with_yield = float(flow.radial_disk_pressure_drop(q, h, r1, r2, eta, tau, thinning=law))
    assert with_yield - got == pytest.approx(2.85 * tau * (r2 - r1) / h, rel=1e-12)
    newton = CarreauThinning(critical_shear_rate=rc, flow_index=1.0)
    plain = float(flow.radial_disk_pressure_drop(q, h, r1, r2, eta, tau))
    assert float(flow.radial_disk_pressure_drop(q, h, r1, r2, eta, tau, thinning=newton)) == (
        pytest.approx(plain, rel=1e-13)
    )


# ------------------------------------------------------------------ check valves


def test_check_valve_flow_inverts_laminar_plus_orifice_losses():
    area, cd, rho, eta, length = 1.2e-4, 0.7, 3000.0, 0.7, 0.02
    laminar = 8 * math.pi * eta * length / area**2
    k = rho / (2 * (cd * area) ** 2)
    dp = np.array([1e3, 1e4, 1e5, 3e6])
    q = np.asarray(hydraulics.check_valve_flow(dp, area, cd, rho, eta, length))
    np.testing.assert_allclose(laminar * q + k * q * q, dp, rtol=1e-12)
    shut = hydraulics.check_valve_flow(-dp, area, cd, rho, eta, length)
    np.testing.assert_array_equal(np.asarray(shut), 0.0)
    # a port of zero length is the seed's orifice law, whose inverse it is
    q0 = hydraulics.check_valve_flow(dp, area, cd, rho, eta, 0.0)
    back = hydraulics.orifice_pressure_drop(q0, area, cd, rho)
    np.testing.assert_allclose(np.asarray(back), dp, rtol=1e-12)
    g = jax.grad(lambda p: hydraulics.check_valve_flow(p, area, cd, rho, eta, length))(0.0)
    assert np.isfinite(float(g))
    g0 = jax.grad(lambda p: hydraulics.check_valve_flow(p, area, cd, rho, eta, 0.0))(-500.0)
    assert float(g0) == 0.0


# ------------------------------------------------------------------ field dynamics


def test_eddy_conductances_equal_their_dissipated_power():
    """G_e Φ̇² is the ohmic power ∫σE²dV of the azimuthal field E = Φ̇·(linked share)/(2πr)."""
    sigma, length, a = 1.0e7, 0.04, 0.05
    core = integrate.quad(lambda r: sigma * (r / (2 * a * a * math.pi)) ** 2 * 2 * math.pi * r
                          * length, 0, a)[0]  # fmt: skip
    assert float(dynamics.solid_core_eddy_conductance(sigma, length)) == pytest.approx(
        core, rel=1e-10
    )
    ri, ro = 0.058, 0.0775
    share = lambda r: (ro**2 - r**2) / (ro**2 - ri**2)  # noqa: E731
    shell = integrate.quad(lambda r: sigma * (share(r) / (2 * math.pi * r)) ** 2 * 2 * math.pi
                           * r * length, ri, ro)[0]  # fmt: skip
    got = float(dynamics.return_shell_eddy_conductance(sigma, length, ri, ro))
    assert got == pytest.approx(shell, rel=1e-10)
    t, rc = 0.02, 0.05

    def linked(r):
        return (r / rc) ** 2 if r < rc else (1.0 if r < ri else share(r))

    yoke = integrate.dblquad(
        lambda z, r: sigma * (linked(r) * (1 - z / t) / (2 * math.pi * r)) ** 2 * 2 * math.pi * r,
        1e-9, ro, 0, t, epsabs=0, epsrel=1e-11,
    )[0]  # fmt: skip
    got = float(dynamics.yoke_eddy_conductance(sigma, t, rc, ri, ro))
    assert got == pytest.approx(yoke, rel=1e-7)


def _linear_dynamics(**kwargs):
    area, h, g = 7.65e-3, 0.8e-3, 0.5e-3
    circuit = SeriesCircuit(
        (GapElement(LinearMaterial(5.0), 2 * h, area), GapElement(LinearMaterial(1.0), g, area))
    )
    reluctance = (2 * h / 5.0 + g) / (MU0 * area)  # written out by hand
    fields = dict(turns=450.0, resistance=10.0, eddy_conductance=2.0e4)
    fields.update(kwargs)
    return FieldDynamics(circuit, **fields), reluctance


def test_inductance_is_turns_squared_over_the_hand_reluctance():
    dyn, reluctance = _linear_dynamics()
    for current in (0.0, 0.7, 1.5):
        assert float(dyn.inductance(current)) == pytest.approx(450.0**2 / reluctance, rel=1e-12)
    tau = 450.0**2 / reluctance / 10.0 + 2.0e4 / reluctance
    assert float(dyn.time_constant(1.0)) == pytest.approx(tau, rel=1e-12)
    # the seed 002 valve: N²/R_m equals N dΦ/dI of the implicit circuit solve
    valve = rail_valve.rail_valve_dynamics()
    for current in (0.0, 1.0, 1.6):
        oracle = incremental_inductance(valve.circuit, valve.turns, current)
        assert float(valve.inductance(current)) == pytest.approx(float(oracle), rel=1e-8)
    assert float(valve.inductance(0.0)) == pytest.approx(
        450.0**2 / float(valve.circuit.reluctance()), rel=1e-10
    )


def _step(dyn, command, state0, duration, dt=1e-3, substeps=4):
    ts = np.arange(round(duration / dt) + 1) * dt
    traj = RK4Scan(substeps).integrate(lambda t, y: dyn.derivative(command, y), state0,
                                       jnp.asarray(ts), save=True)  # fmt: skip
    return ts, traj.states


def test_first_order_field_lag_matches_its_closed_form():
    """Linear materials, no hysteresis, voltage drive: Φ = (N i/R_m)(1 − e^(−t/τ)),
    τ = L/R + G_e/R_m (module docstring of jaxmr.magnetics.dynamics)."""
    dyn, _ = _linear_dynamics()
    ts, states = _step(dyn, 1.0, dyn.init_state(), 1.0)
    flux = np.asarray(jax.vmap(dyn.flux)(states))
    exact = np.asarray(dyn.step_response(ts, 1.0))
    np.testing.assert_allclose(flux, exact, rtol=1e-9, atol=1e-12 * exact[-1])
    coil = np.asarray(jax.vmap(lambda s: dyn.coil_current(1.0, s))(states))
    # i = i_cmd [1 − (N²/R)/(N²/R + G_e) e^(−t/τ)]: it jumps to the eddy currents' share
    coil_share = 450.0**2 / 10.0 / (450.0**2 / 10.0 + float(dyn.eddy_conductance))
    tau = float(dyn.time_constant(0.0))
    np.testing.assert_allclose(coil, 1.0 - coil_share * np.exp(-ts / tau), rtol=1e-9)


def test_current_drive_holds_the_command_within_its_compliance():
    dyn, reluctance = _linear_dynamics(drive="current", max_voltage=1e4)
    ts, states = _step(dyn, 1.0, dyn.init_state(), 0.5)
    coil = np.asarray(jax.vmap(lambda s: dyn.coil_current(1.0, s))(states))
    np.testing.assert_allclose(coil, 1.0, rtol=1e-6)  # the regulator holds i = i_cmd
    flux = np.asarray(jax.vmap(dyn.flux)(states))
    exact = 450.0 / reluctance * -np.expm1(-ts * reluctance / 2.0e4)  # eddy lag only
    np.testing.assert_allclose(flux, exact, rtol=1e-6, atol=1e-9)


def test_remanence_after_switching_off_is_the_closed_form():
    """From 1 A to 0 A the flux decays onto the descending branch: F(Φ_r) = ℓ_Fe H_c."""
    valve = rail_valve.rail_valve_dynamics(eddy_conductance=0.0)
    state0 = valve.steady_state(1.0)
    _, states = _step(valve, 0.0, state0, 4.0, dt=4e-3, substeps=2)
    final = states[-1]
    assert float(final[1]) == pytest.approx(-1.0, abs=1e-3)  # z relaxes at rate_smoothing
    assert float(valve.flux(final)) == pytest.approx(float(valve.remanent_flux()), rel=2e-3)
    lhc = float(valve.iron_length * valve.coercive_field)
    assert float(valve.circuit.mmf_drop(valve.remanent_flux())) == pytest.approx(lhc, rel=1e-9)


def test_gradient_of_the_field_lag_matches_finite_differences():
    valve = rail_valve.rail_valve_dynamics()

    @jax.jit
    def flux_at(g):
        dyn = eqx.tree_at(lambda d: d.eddy_conductance, valve, g)
        _, states = _step(dyn, 1.0, dyn.init_state(), 0.3, dt=5e-3, substeps=2)
        return dyn.flux(states[-1])

    g0 = jnp.asarray(float(valve.eddy_conductance))
    grad = float(jax.grad(flux_at)(g0))
    assert grad < 0  # more eddy current, slower flux
    assert grad == pytest.approx(float(finite_difference(flux_at, g0)), rel=1e-6)


def test_calibrated_air_gap_is_the_stored_constant():
    assert rail_valve.calibrate_air_gap() == pytest.approx(rail_valve.EQUIVALENT_AIR_GAP, rel=1e-4)


# ------------------------------------------------------------------ compressible damper


def _incompressible():
    """The damper with a rigid fluid, pure-orifice check valves and no field lag."""
    d = eqx.tree_at(lambda d: d.field, SEED002_COMPRESSIBLE, None)
    return eqx.tree_at(lambda d: (d.bulk_modulus, d.tube_modulus, d.foot_port_length,
                                  d.piston_port_length), d, (1e16, 1e22, 0.0, 0.0))  # fmt: skip


@pytest.mark.parametrize("v", [0.05, 0.1, 0.3, -0.05, -0.1, -0.3])
@pytest.mark.parametrize("current", [0.0, 1.0])
def test_incompressible_equilibrium_is_the_quasi_static_law(v, current):
    """With β → ∞ the quasi-static pressures of seed 002 eqs. 6–9 make every rate vanish,
    and the force there is `TwinTubeBypass`'s (the incompressible limit)."""
    d = _incompressible()
    qs = d.valve
    b = qs.gap_flux_density(current)
    drop = lambda q, area: float(hydraulics.orifice_pressure_drop(q, area, 0.7, 3000.0))  # noqa: E731
    if v > 0:  # rebound: piston valve shut
        q = qs.annulus_area * v
        p_reb, p_com = (
            float(qs.valve_pressure_drop_at_field(q, b)),
            -drop(qs.piston_area * v, qs.foot_valve_area),
        )
    else:  # compression: foot valve shut
        q = -qs.rod_area * v
        p_reb = float(qs.valve_pressure_drop_at_field(q, b))
        p_com = p_reb + drop(-qs.piston_area * v, qs.piston_valve_area)
    state = jnp.array([p_reb / 1e6, p_com / 1e6, q / 1e-4])
    force, rate = d.force(0.0, v, current, state)
    q_mr, q_f, q_p = d.flows(0.0, current, state)
    assert float(q_mr) == pytest.approx(q, rel=1e-12)
    # the chambers' volume balances of the rigid fluid (to the gas's 1e-5 Pa response)
    assert float(q_p - q_mr + qs.annulus_area * v) == pytest.approx(0.0, abs=1e-7 * abs(q))
    assert float(q_f - q_p - qs.piston_area * v) == pytest.approx(0.0, abs=1e-7 * abs(q))
    imbalance = float(rate[2]) * 1e-4 * float(d.valve_inertance)  # P_reb − P_res − ΔP_MR [Pa]
    assert abs(imbalance) < 1e-9 * abs(p_reb) + 1e-3
    reference = qs.force(0.0, v, current, qs.init_state())[0]
    assert float(force) == pytest.approx(float(reference), rel=1e-9)


def test_mass_conservation_is_exact_in_the_state_equations():
    """d/dt of the chambers' fluid (as volumes at P0) is the net inflow Q_f − Q, and the gas
    volume grows by the same amount, at any state (jvp along the motion and the rates)."""
    d = with_current(SEED002_COMPRESSIBLE, 0.8)
    rng = np.random.default_rng(2)
    for _ in range(4):
        x, v = rng.uniform(-0.05, 0.05), rng.uniform(-0.2, 0.2)
        state = jnp.asarray(np.concatenate([rng.uniform(-0.05, 5.0, 2), rng.uniform(-1, 1, 1),
                                            np.asarray(d.init_state()[3:])]))  # fmt: skip
        _, rate = d.force(x, v, 0.8, state)
        fluid = lambda x, s: sum(d.fluid_volumes(x, s))  # noqa: E731
        _, dfluid = jax.jvp(fluid, (jnp.asarray(x), state), (jnp.asarray(v), rate))
        q, q_f, _ = d.flows(x, 0.8, state)
        assert float(dfluid) == pytest.approx(float(q_f - q), rel=1e-10, abs=1e-16)

        def gas(x, s):
            beta, p0 = d.effective_bulk_modulus, d.reservoir_pressure
            p_reb, p_com, _ = d.pressures(x, s)
            reb, com = d.volumes(x)
            return d.gas_volume + d.valve.rod_area * x + ((p_reb - p0) * reb
                                                          + (p_com - p0) * com) / beta  # fmt: skip

        _, dgas = jax.jvp(gas, (jnp.asarray(x), state), (jnp.asarray(v), rate))
        assert float(dgas) == pytest.approx(float(dfluid), rel=1e-10, abs=1e-16)


def test_force_jit_vmap_and_gradient():
    d = with_current(SEED002_COMPRESSIBLE, 1.0)
    s0 = d.init_state() + jnp.array([2.0, 0.1, 0.5, 0.0, 0.0])
    currents = jnp.array([0.0, 0.5, 1.0])
    batched = jax.jit(jax.vmap(lambda c: d.force(0.01, 0.05, c, s0)))(currents)
    for k, c in enumerate(currents):
        f, r = d.force(0.01, 0.05, c, s0)
        assert float(batched[0][k]) == pytest.approx(float(f), rel=1e-13)
        np.testing.assert_allclose(np.asarray(batched[1][k]), np.asarray(r), rtol=1e-9)
    rate = lambda beta: eqx.tree_at(lambda m: m.bulk_modulus, d, beta).force(  # noqa: E731
        0.01, 0.05, 1.0, s0
    )[1][0]
    b0 = jnp.asarray(float(d.bulk_modulus))
    assert float(jax.grad(rate)(b0)) == pytest.approx(float(finite_difference(rate, b0)),
                                                      rel=1e-7)  # fmt: skip


@pytest.mark.slow
def test_short_run_gradient_through_the_stiff_states_matches_finite_differences():
    """5 ms of a 0.1 m/s stroke at 1 A, explicit RK4 below the check valves' time scale:
    d(force)/d(bulk modulus) against central differences."""
    from jaxmr import rig

    t = np.arange(11) * 5e-4
    x, v = 0.1 * t, np.full(t.shape, 0.1)
    base = with_current(SEED002_COMPRESSIBLE, 1.0)

    @jax.jit
    def final_force(beta):
        d = eqx.tree_at(lambda m: m.bulk_modulus, base, beta)
        return rig.prescribed_motion(d, t, x, 1.0, v=v, engine=RK4Scan(2000)).force[-1]

    b0 = jnp.asarray(float(base.bulk_modulus))
    g = float(jax.grad(final_force)(b0))
    assert g > 0  # a stiffer fluid builds the pressure faster
    assert g == pytest.approx(float(finite_difference(final_force, b0)), rel=1e-5)


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="rebound_length"):
        CompressibleTwinTube(rebound_length=0.05)
    with pytest.raises(ValueError, match="bulk_modulus"):
        CompressibleTwinTube(bulk_modulus=-1.0)
    with pytest.raises(ValueError, match="x must stay within"):
        SEED002_COMPRESSIBLE.check_travel(np.array([0.0, 0.06]))
    circuit = rail_valve.rail_valve_circuit()
    with pytest.raises(ValueError, match="drive"):
        FieldDynamics(circuit, turns=450.0, resistance=10.0, drive="pwm")
    with pytest.raises(ValueError, match="eddy_conductance"):
        FieldDynamics(circuit, turns=450.0, resistance=10.0, drive="current")
    with pytest.raises(ValueError, match="flow_index"):
        CarreauThinning(critical_shear_rate=1e3, flow_index=1.5)
    with pytest.raises(ValueError, match="port_length"):
        hydraulics.check_valve_flow(1e3, 1e-4, 0.7, 3000.0, 0.7, -1e-3)
    with pytest.raises(ValueError, match="unknown geometry"):
        rail_valve.rail_valve_circuit(disk_radius=0.05)
    assert isinstance(SEED002_COMPRESSIBLE.valve, TwinTubeBypass)


def _bump_run(engine, duration=0.08):
    import warnings

    import jaxmr as mr
    from jaxmr.roads import bump

    car = mr.QuarterCar(sprung_mass=300.0, unsprung_mass=40.0, spring_stiffness=20e3,
                        tyre_stiffness=200e3)  # fmt: skip
    road = bump(0.02, 1.0, 10.0, duration, 1e-3, t_start=0.01)
    ctrl = mr.control.Controller(mr.control.Constant(current=1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a road shorter than the body mode
        return mr.simulate(car, with_current(SEED002_COMPRESSIBLE, 1.0), road, ctrl,
                           engine=engine)  # fmt: skip


def test_runs_in_the_quarter_car():
    """The damper's five states ride in `jaxmr.simulate` (explicit RK4 below the check
    valves' microsecond scale); at 1 A a 20 mm bump stays below the valve's yield force,
    so the chambers' hydraulic stiffness carries it with well under a millimetre."""
    from jaxmr.engines import RESULTS

    out = _bump_run(RK4Scan(4000), duration=0.05)
    assert out.result == RESULTS.successful
    force, travel = np.asarray(out.damper_force), np.asarray(out.suspension_travel)
    assert np.all(np.isfinite(force)) and np.max(np.abs(force)) > 100.0
    valve = SEED002_COMPRESSIBLE.valve
    b = SEED002_COMPRESSIBLE.field.gap_flux_density(SEED002_COMPRESSIBLE.field.steady_state(1.0))
    yield_force = float(valve.valve_pressure_drop_at_field(1e-6, b)) * float(valve.rod_area)
    assert np.max(np.abs(force)) < yield_force
    assert np.max(np.abs(travel)) < 1e-3


@pytest.mark.slow
def test_quarter_car_explicit_and_implicit_engines_agree():
    import diffrax

    from jaxmr.engines import Diffrax

    controller = diffrax.PIDController(rtol=1e-7, atol=1e-7, pcoeff=0.3, icoeff=0.3, dtmax=1e-3)
    implicit = _bump_run(Diffrax(solver=diffrax.Kvaerno3(), stepsize_controller=controller))
    explicit = _bump_run(RK4Scan(8000))  # 0.125 µs: RK4 is stable below 0.3 µs here
    for name in ("damper_force", "suspension_travel"):
        a, b = np.asarray(getattr(implicit, name)), np.asarray(getattr(explicit, name))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-4 * np.max(np.abs(b)))


# ------------------------------------------------------------------ the script


def test_experiment_quick(tmp_path):
    report = experiment("seed002_rail").main(["--quick", "--out", str(tmp_path)])
    saved = json.loads((tmp_path / "seed002.json").read_text())
    assert saved["quick"] is True and len(saved["rows"]) == len(report["rows"])
    rows = {r["key"]: r for r in report["rows"]}
    for key in ("B_1.75A", "L_0A", "peak_0A_15mm", "peak_1.6A_15mm", "k_ratio_15mm",
                "c_ratio_25mm", "asym_0A_15mm", "asym_1.6A_25mm", "order_1.6A", "up_time90",
                "down_time90", "down_final", "up_time90_no_lag", "residual_remanence"):  # fmt: skip
        assert key in rows, key
    for r in report["rows"]:
        assert r["status"] in STATUSES, r
        assert r["jaxmr"] is not None and math.isfinite(r["jaxmr"]), r
        if r["status"] == "not reproduced" and r["paper"] is not None:
            assert r["why"], r
    assert rows["B_1.75A"]["status"] == "calibrated"
    assert rows["peak_0A_15mm"]["status"] == "calibrated"
    for loop in report["loops"]:
        assert loop["energy"] > 0.0, loop  # every loop dissipates
    by = {(m["current"], m["amplitude"]): m for m in report["loops"]}
    for a in (0.015, 0.025):
        # the field makes the loops oblique: k_eff grows by orders of magnitude
        assert by[(1.6, a)]["k_eff"] > 50 * by[(0.0, a)]["k_eff"] > 0
        assert by[(1.6, a)]["energy"] > by[(0.8, a)]["energy"] > by[(0.0, a)]["energy"]
    steps = report["steps"]
    assert steps["up"]["final"] > steps["up"]["initial"]
    assert steps["down"]["final"] < steps["down"]["initial"]
    assert steps["up_no_lag"]["time90"] < steps["up_no_eddy"]["time90"] < steps["up"]["time90"]
