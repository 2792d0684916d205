"""Seed 001 (the MR fluid–elastomer mount): the re-derived current law, the mount's
magnetic circuit, the on–off body law, polynomial laws of array fields, the joint refit
of Table 3 laws and the reproduction script in quick mode."""

import json
import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import experiment
from scipy.integrate import solve_ivp

import jaxmr as mr
from jaxmr import identify
from jaxmr.control import Controller, OnOffGroundhook
from jaxmr.dampers import mount_field_law as law
from jaxmr.engines import RK4Scan
from jaxmr.magnetics import MU0
from jaxmr.magnetics.mount_circuit import MOUNT_TURNS, mount_circuit
from jaxmr.vehicles import Measurements

# ------------------------------------------------------------------ circuit


def test_mount_circuit_small_current_is_the_series_reluctance_law():
    """At 1 µA every material is linear: B_gap = N I / (Σ R · A_gap), with the
    reluctances written out here from Table 2's geometry (independent of the elements)."""
    c = mount_circuit()
    steel = mr.magnetics.STEEL_10.initial_relative_permeability
    fluid = mr.fluids.MRF_J25T.magnetic.initial_relative_permeability
    mu_s, mu_f = MU0 * float(steel), MU0 * float(fluid)
    rod, rc, rp, h, pole, wall, path = 5e-3, 17e-3, 25e-3, 0.6e-3, 10e-3, 5e-3, 30e-3
    a_gap = 2 * math.pi * (rp + h / 2) * pole
    rel = (path / (mu_s * math.pi * (rc**2 - rod**2))
           + 2 * math.log(rp / rc) / (2 * math.pi * mu_s * pole)
           + 2 * h / (mu_f * a_gap)
           + 2 * math.log((rp + h + wall / 2) / (rp + h)) / (2 * math.pi * mu_s * pole)
           + path / (mu_s * math.pi * ((rp + h + wall) ** 2 - (rp + h) ** 2)))  # fmt: skip
    i = 1e-6
    b = float(c.solve(MOUNT_TURNS * i).flux_density[2])
    assert b == pytest.approx(MOUNT_TURNS * i / (rel * a_gap), rel=1e-5)
    # saturating: doubling the current from 1 A to 2 A raises the gap field by far less
    b1, b2 = (float(c.solve(MOUNT_TURNS * x).flux_density[2]) for x in (1.0, 2.0))
    assert b1 < b2 < 1.5 * b1


def test_field_fraction_ends_and_monotone():
    s = law.field_fraction([0.0, 0.2, 0.4, 0.8, 1.2, 1.6, 2.0])
    assert s[0] == pytest.approx(0.0, abs=1e-12) and s[5] == pytest.approx(1.0, rel=1e-12)
    assert np.all(np.diff(s) > 0)


def test_valve_damping_is_eq2():
    """Seed 001 eq. 2's viscous terms by hand: 3πηL(D²−d²)²/(4Dh³) + πηDL/h."""
    eta, big_d, d, length, h = 0.8, 0.05, 0.01, 0.02, 6e-4
    hand = (3 * math.pi * eta * length * (big_d**2 - d**2) ** 2 / (4 * big_d * h**3)
            + math.pi * eta * big_d * length / h)  # fmt: skip
    assert law.valve_damping() == pytest.approx(hand, rel=1e-14)


# ------------------------------------------------------------------ the mount on the rig


def _numpy_mount_force(p, amplitude, t):
    """The mount ODE (seed 001 eqs. 16–23) integrated by SciPy at fixed parameters."""
    w = 2 * math.pi

    def rhs(tt, s):
        x, v = amplitude * math.sin(w * tt), amplitude * w * math.cos(w * tt)
        k1 = p["ku1"] + p["ku2"] * x
        dx2 = (k1 * (x - s[0]) - p["ck"] * k1 * s[0]) / p["c1"]
        dz = -p["gamma"] * abs(v) * s[1] * abs(s[1]) + p["A"] * v
        return [dx2, dz]

    sol = solve_ivp(rhs, (t[0], t[-1]), [0.0, 0.0], t_eval=t, method="LSODA", rtol=1e-10,
                    atol=1e-14)  # fmt: skip
    x = amplitude * np.sin(w * t)
    k1 = p["ku1"] + p["ku2"] * x
    return k1 * (x - sol.y[0]) + p["c2"] * amplitude * w * np.cos(w * t) + p["alpha"] * sol.y[1]


@pytest.mark.parametrize("current,amplitude", [(0.0, 2e-3), (0.6, 3e-3), (1.6, 2e-3)])
def test_rig_k_storage_and_damping_match_numpy_least_squares(current, amplitude):
    """k′ and C_eq of the rig's loop (jaxmr metrics) against an independent SciPy
    integration and a NumPy least-squares fit F ≈ F₀ + k′x + (k″/ω)ẋ on the last cycle."""
    mount = law.field_driven_mount()
    p = {k: float(v) for k, v in mount.parameters(current).items()}
    mo = mr.rig.sine_motion(amplitude, 1.0, 2, 1e-3)
    hist = mr.rig.prescribed_motion(mount, mo.t, mo.x, current, v=mo.v, engine=RK4Scan(20))
    last = mo.t >= 1.0
    kp, kl = mr.metrics.complex_stiffness(mo.t[last], mo.x[last], hist.force[last], 1.0)
    t = mo.t[last]
    f = _numpy_mount_force(p, amplitude, mo.t)[last]
    w = 2 * math.pi
    basis = np.stack([np.ones_like(t), amplitude * np.sin(w * t),
                      amplitude * np.cos(w * t)], axis=1)  # fmt: skip
    _, k_ref, loss_ref = np.linalg.lstsq(basis, f, rcond=None)[0]
    assert float(kp) == pytest.approx(k_ref, rel=2e-4)
    assert float(kl) / w == pytest.approx(loss_ref / w, rel=2e-3)


def test_rederived_mount_small_amplitude_is_linear_closed_form():
    """At 10 µm the MR element is its pre-yield spring k_p (u|u| ~ 1e-4): k′ and k″ equal
    the Zener rubber + k_p + iωc₂ of the node values, at a node and between nodes."""
    mount = law.field_driven_mount()
    w, amp = 2 * math.pi, 1e-5
    mo = mr.rig.sine_motion(amp, 1.0, 2, 1e-3)
    for current in (0.0, 0.7, 1.6):
        hist = mr.rig.prescribed_motion(mount, mo.t, mo.x, current, v=mo.v,
                                        engine=RK4Scan(20))  # fmt: skip
        last = mo.t >= 1.0
        kp, kl = mr.metrics.complex_stiffness(mo.t[last], mo.x[last], hist.force[last], 1.0)
        p = {k: float(v) for k, v in mount.parameters(current).items()}
        k1, k2, c1 = p["ku1"], p["ck"] * p["ku1"], p["c1"]
        zener = k1 * (k2 + 1j * w * c1) / (k1 + k2 + 1j * w * c1)
        k_ref = zener + p["alpha"] * p["A"] + 1j * w * p["c2"]
        assert float(kp) == pytest.approx(k_ref.real, rel=1e-3)
        assert float(kl) == pytest.approx(k_ref.imag, rel=1e-3)


def test_rederived_mount_rubber_is_current_independent_and_mr_grows():
    mount = law.field_driven_mount()
    lo, hi = mount.parameters(0.0), mount.parameters(1.6)
    for n in ("ku1", "ku2", "ck", "c1", "c2", "A"):
        assert float(lo[n]) == pytest.approx(float(hi[n]), rel=1e-12), n
    yield_force = lambda p: float(p["alpha"] * jnp.sqrt(p["A"] / p["gamma"]))
    assert yield_force(hi) > yield_force(lo) and float(hi["alpha"]) > float(lo["alpha"])


# ------------------------------------------------------------------ control, laws


def test_on_off_groundhook_switches_on_the_body_law():
    law_ = OnOffGroundhook(on_current=2.0, switch_scale=1e-4)
    ctrl = Controller(law_, max_current=1.6, current_smoothing=0.01)
    m = lambda vb, v: Measurements(jnp.asarray(0.3), jnp.asarray(vb), jnp.asarray(0.0),
                                   jnp.asarray(v))  # fmt: skip
    # seed 001 §5.1: on while ẋ_b (ẋ_e − ẋ_b) ≤ 0
    assert float(ctrl(m(0.01, -0.02))) == pytest.approx(1.6, abs=1e-6)
    assert float(ctrl(m(-0.01, 0.02))) == pytest.approx(1.6, abs=1e-6)
    assert float(ctrl(m(0.01, 0.02))) == pytest.approx(0.0, abs=1e-9)


def test_current_polynomial_sets_every_node_of_an_array_field():
    base = mr.dampers.ElastomerMount(currents=(0.0, 1.6), **{
        n: (float(getattr(mr.dampers.ElastomerMount(), n)[0]),) * 2
        for n in mr.dampers.ElastomerMount._NAMES})  # fmt: skip
    poly = identify.CurrentPolynomial(base=base, names=("alpha",),
                                      coefficients=[[7e5, 2e5, -5e4]])  # fmt: skip
    at = poly.at(0.9)
    np.testing.assert_allclose(at.alpha, [7e5 + 2e5 * 0.9 - 5e4 * 0.81] * 2, rtol=1e-14)
    s = base.init_state()
    f_poly, _ = poly.force(1e-3, 0.01, 0.9, s + 1e-4)
    f_ref, _ = at.force(1e-3, 0.01, 0.9, s + 1e-4)
    assert float(f_poly) == pytest.approx(float(f_ref), rel=1e-14)
    start = identify.CurrentPolynomial.from_model(base, ("alpha", "gamma"))
    np.testing.assert_allclose(start.coefficients[:, 0], [7.634e5, 9.840e5])


def test_joint_refit_of_table3_laws_recovers_within_uncertainty():
    """Loops from the paper's (sign-restored) γ law at Table 3's five currents, 2 % noise:
    the joint fit of its four coefficients lands within 4 Gauss–Newton standard errors."""
    truth = experiment("seed001_mount").truth_laws()
    gamma_only = identify.CurrentPolynomial(base=truth.at(0.8), names=("gamma",),
                                            coefficients=truth.coefficients[:1])  # fmt: skip
    engine = RK4Scan(8)
    motion = mr.rig.sine_motion(4e-3, 1.0, 1.0, 5e-3)
    hist = identify.synthetic(gamma_only, motion, (0.0, 0.4, 0.8, 1.2, 1.6), noise=0.02,
                              seed=11, engine=engine)  # fmt: skip
    true = np.asarray(gamma_only.coefficients)
    start = eqx.tree_at(lambda m: m.coefficients, gamma_only, 1.1 * true)
    bounds = {"coefficients": (true - 0.5 * np.abs(true), true + 0.5 * np.abs(true))}
    res = identify.fit(start, hist, ("coefficients",), bounds, steps=0, polish=25,
                       multistart=1, engine=engine, progress=False)  # fmt: skip
    se = res.uncertainty.standard_errors["coefficients"]
    assert np.all(np.abs(res.params["coefficients"] - true) < 4 * se)
    assert 0.015 < res.nrmse < 0.025


# ------------------------------------------------------------------ the script


def test_experiment_quick(tmp_path):
    report = experiment("seed001_mount").main(["--quick", "--out", str(tmp_path)])
    saved = json.loads((tmp_path / "seed001_mount.json").read_text())
    assert saved["quick"] is True and len(saved["rows"]) == len(report["rows"])
    names = [r["quantity"] for r in report["rows"]]
    for key in ("k′ at 0 A", "C_eq at 1.6 A", "dynamic range", "gap flux density at 2 A",
                "isolation at 35 Hz", "Table 5 35 Hz on-off", "joint fit gamma",
                "end-to-end mount fit", "engine force amplitude"):
        assert any(key in n for n in names), key
    statuses = {"reproduced", "calibrated", "not reproduced", "assumed", "derived",
                "predicted"}
    for r in report["rows"]:
        assert r["status"] in statuses, r
        assert r["jaxmr"] is not None and np.isfinite(r["jaxmr"]), r
    assert all(r["status"] == "calibrated" for r in report["rows"]
               if r["quantity"].startswith("re-derived: k′ at"))  # fmt: skip
