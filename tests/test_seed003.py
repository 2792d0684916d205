"""experiments/seed003_absorber.py (seed 003 reproduction): quick run, rows, oracles."""

from __future__ import annotations

import json
import math

import jax.numpy as jnp
import numpy as np
import pytest
from helpers import experiment

from jaxmr.control import PositionProportional
from jaxmr.vehicles import GRAVITY, Measurements

braking = experiment("seed003_braking")
absorber_script = experiment("seed003_absorber")

ROWS = [
    "F_tau_c2_h=0.5mm", "F_tau_c3_h=0.5mm", "F_tau_c2_h=0.25mm", "F_tau_c3_h=0.25mm",
    "F_mu_1mps_h=0.5mm", "F_mu_1mps_h=0.25mm", "window_10J", "window_125J",
    "window_low_reach", "window_high_reach", "Kp_eq14_fig17", "Kp_excess_fig18b",
    "fig13a_0A", "fig13a_1A", "fig13b_0A", "fig13b_1A", "k_muf_h=0.5mm", "k_muf_h=0.25mm",
    "delay_h=0.5mm", "rise90_h=0.5mm", "delay_h=0.25mm", "rise90_h=0.25mm",
    "bottom_fig10_19a_none", "bottom_fig10_19a_Kp*x", "bottom_fig10_19a_Kp*x^2",
    "bottom_fig10_19a_schedule", "time_fig17_none", "time_fig17_Kp*x (4 A/m)",
    "flatness_fig10_19a_Kp*x", "flatness_fig10_19a_Kp*x^2", "flatness_fig10_19a_schedule",
    "distance_fig10_19a_schedule", "flatness_mean_schedule", "flatness_mean_Kp*x",
    "objective_schedule", "objective_Kp*x", "objective_Kp*x^2", "distance_mean_schedule",
    "peak_max_Kp*x^2", "bottomed_count_schedule",
]  # fmt: skip
STATUSES = {"reproduced", "calibrated", "not reproduced", "jaxmr only"}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("seed003")
    absorber_script.main(["--quick", "--out", str(out)])
    return json.loads((out / "seed003.json").read_text()), out


def test_quick_run_writes_every_row_with_finite_numbers(report):
    data, out = report
    rows = {r["key"]: r for r in data["rows"]}
    missing = [k for k in ROWS if k not in rows]
    assert not missing, missing
    for r in data["rows"]:
        assert r["status"] in STATUSES, r
        assert r["jaxmr"] is not None and math.isfinite(r["jaxmr"]), r
        if r["paper"] is not None:
            assert math.isfinite(r["paper"]) and math.isfinite(r["difference"]), r
        if r["status"] == "not reproduced" and r["paper"] is not None:
            assert r["why"], r  # every miss says why
        if r["key"].startswith(("bottom_", "distance_", "time_", "flatness_", "energy_")):
            assert r["energy_definition"], r
    # calibrated rows never count as reproductions
    assert rows["fig13a_1A"]["status"] == "calibrated"
    assert rows["delay_h=0.5mm"]["status"] == "calibrated"
    # the paper's 0.25 mm Kp case is inconsistent: negative energy excess, shown
    assert rows["Kp_excess_fig18b"]["jaxmr"] < 0.0
    assert (out / "seed003.json").exists()


def test_energy_balance_of_every_run_that_stops_inside_the_stroke(report):
    """Dissipated work (absorber + contact) + the kinetic energy left = ½ m v0² + m g sinθ x1
    at the end of a run that stayed inside the stroke (nothing left in the end stop; a
    0.25 mm run can still creep down the plane at the end of the short quick run)."""
    data, _ = report
    inside = [r for r in data["braking_runs"] if not r["bottomed"]]
    assert inside
    for r in inside:
        left = 0.5 * r["mass"] * r["final_speed_mps"] ** 2
        assert r["energy_absorbed_J"] + left == pytest.approx(r["energy_supplied_J"], rel=5e-3)
        # and the supplied energy is at least the impact energy of the rig's definition
        assert r["energy_supplied_J"] > 0.5 * r["mass"] * r["speed"] ** 2


def test_law_reduces_to_the_papers_laws():
    """ImpactLaw with only K1 or only K2 is PositionProportional (order 1 or 2)."""
    x2 = jnp.linspace(0.0, 0.07, 8)
    m = Measurements(0.3 + 0 * x2, 0 * x2, x2, 0.3 + 0 * x2, 0 * x2)
    zero = jnp.zeros(6)
    one = braking.ImpactLaw(jnp.asarray(5.0), jnp.asarray(0.0), jnp.asarray(0.0), zero)
    two = braking.ImpactLaw(jnp.asarray(0.0), jnp.asarray(80.0), jnp.asarray(0.0), zero)
    p1 = PositionProportional(gain=5.0, order=1, position_smoothing=1e-4)
    p2 = PositionProportional(gain=80.0, order=2)
    np.testing.assert_allclose(one.demand(m), p1.demand(m), atol=1e-12)
    np.testing.assert_allclose(two.demand(m), p2.demand(m), rtol=1e-12)
    sched = braking.ImpactLaw(jnp.asarray(0.0), jnp.asarray(0.0), jnp.asarray(1.0), zero)
    np.testing.assert_allclose(sched.demand(m), 0.5 * braking.MAX_CURRENT, rtol=1e-12)


def test_metrics_of_a_constant_deceleration_stop():
    """x₂ = v0 t − a t²/2 under a constant force: distance v0²/2a, time v0/a, flat."""
    t = np.arange(0, 0.4, braking.DT)
    v0, a = 0.4, 2.0  # stops at 0.2 s after 40 mm
    x2 = np.where(t < v0 / a, v0 * t - 0.5 * a * t * t, v0**2 / (2 * a))
    force = np.full(t.shape, 300.0)
    mass = 100.0
    gravity = mass * GRAVITY * math.sin(braking.SLOPE)
    final = np.array([x2[-1], 0.0, x2[-1], 0.0, 0.5 * mass * v0**2 + gravity * x2[-1], 0.0])
    m = braking.braking_metrics(t, 0.5 * braking.STROKE - x2, force, final, mass, v0)
    assert m["stopping_distance_mm"] == pytest.approx(40.0, rel=1e-3)
    assert m["stopping_time_s"] == pytest.approx(v0 / a - 1e-2 / a, abs=2 * braking.DT)
    assert m["flatness_cv"] == pytest.approx(0.0, abs=1e-12) and not m["bottomed"]
    assert m["energy_absorbed_J"] == pytest.approx(m["energy_supplied_J"], rel=1e-12)


def test_schedule_beats_both_paper_laws_on_the_same_cases(report):
    """The objective (mean `flatness_loss`) of the fitted schedule over the 11–125 J range
    cases is below that of i = K_p x and of i = K_p x² (eq. 14 gains per case), computed
    here from the per-run losses of the same cases."""
    data, _ = report
    runs = [r for r in data["braking_runs"] if r["in_range"]]
    by_law = {}
    for r in runs:
        by_law.setdefault(r["law"], {})[r["case"]] = r["objective"]
    cases = set(by_law["schedule"])
    assert {88.0, 134.0} <= {r["mass"] for r in runs}  # both masses of the paper
    energies = [r["e_paper"] for r in runs if r["e_paper"] is not None]
    assert min(energies) == 11.0 and max(energies) == 125.0
    laws = ("schedule", "Kp*x", "Kp*x^2")
    mean = {law: np.mean([by_law[law][c] for c in sorted(cases)]) for law in laws}
    for law in ("Kp*x", "Kp*x^2"):
        assert set(by_law[law]) == cases
        assert mean["schedule"] < mean[law], (law, mean)
        assert data["schedule_comparison"][law]["objective"] == pytest.approx(mean[law])
    history = data["schedule"]["objective_history"]
    assert mean["schedule"] == pytest.approx(min(history))
    # the quick run starts from the schedule the full mode optimised over all 8 range
    # cases; before its own step it already beats both laws on the quick cases
    assert data["schedule"]["start_name"] == "stored"
    np.testing.assert_allclose(data["schedule"]["start"], braking.OPTIMISED_SCHEDULE)
    assert all(history[0] < mean[law] for law in ("Kp*x", "Kp*x^2")), (history, mean)


def test_schedule_objective_gradient_matches_finite_difference(report):
    """d objective / d c_1 (the stroke coefficient) by reverse mode through the batched
    braking runs = the central float64 finite difference of the same objective, at the
    fitted schedule (the quick run evaluates the runs at c ± h e_1)."""
    check = report[0]["gradient_check"]
    assert check["parameter"] == 1 and abs(check["finite_difference"]) > 1e-6
    assert check["reverse"] == pytest.approx(check["finite_difference"], rel=1e-5)
