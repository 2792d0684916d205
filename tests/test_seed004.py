"""Seed 004 (Zambare et al.): the experiment in quick mode, and oracles of its new code
(the analytical valve law, the band-limited white-noise road, the general design problem)."""

import json
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import experiment
from scipy import signal

import jaxmr as mr
from jaxmr.design import BoundedParameters, FieldDesign

MU0 = 4e-7 * math.pi


# ---------------------------------------------------------------------------------------
# the experiment


def test_experiment_quick(tmp_path):
    exp = experiment("seed004_zambare")
    report = exp.main(["--quick", "--out", str(tmp_path)])
    saved = json.loads((tmp_path / "seed004.json").read_text())
    assert len(saved["rows"]) == len(report["rows"])
    rows = report["rows"]
    sections = {r["section"] for r in rows}
    for s in ("circuit", "fluid", "flow", "force", "Table 2 (0 A)", "Table 3 (2 A)",
              "Table 4 (step, 0 A)", "Table 5 (step, 2 A)", "sensitivity", "design"):  # fmt: skip
        assert s in sections, s
    for table in ("Table 2 (0 A)", "Table 3 (2 A)"):
        got = [r for r in rows if r["section"] == table and r["quantity"].startswith("row ")]
        assert len(got) == 12  # the valve law and the saturating FlowMode, six rows each
    assert sum(r["section"] == "Table 4 (step, 0 A)" for r in rows) == 9
    assert sum(r["section"] == "Table 5 (step, 2 A)" for r in rows) == 6
    for r in rows:
        assert r["status"], r
        for key in ("paper", "jaxmr", "difference_percent"):
            assert r[key] is None or math.isfinite(r[key]), r
        if r["jaxmr"] is None:  # a row without a number says why in its status
            assert r["section"] in ("sensitivity", "Table 5 (step, 2 A)"), r
            assert "reproduced" in r["status"], r
    # five roads × four dampers at 0 A, and the MR dampers at 2 A
    roads = {(x["damper"], x["current"], x["road"]) for x in report["roads"]}
    assert len(roads) == 5 * 4 + 5 * 3
    for x in report["roads"]:
        assert math.isfinite(x["rms_acceleration"]) and x["rms_acceleration"] > 0
    design = report["design"]
    for name in ("pattern search", "gradient (Adam)"):
        d = design[name]
        assert d["loss_evaluations_to_target"] is not None, name
        assert d["final_objective"] <= design["target"] * 1.0000001 or d["final_objective"] < 1e-4
    for key in ("0 A", "2 A"):
        s = design["sensitivity"][key]
        assert set(s["rank_absolute"]) == set(exp.BOUNDS)


# ---------------------------------------------------------------------------------------
# the analytical valve law (seed 004 eqs. 26–34), by hand


def _hand_force(r, rc, length, g, z, mu, tau, v, annulus=True):
    ap = math.pi * (r * r - rc * rc) if annulus else math.pi * (r * r + rc * rc / 4)
    q = ap * v
    w = 2 * math.pi * r
    fv = (1 + w * g * v / (2 * q)) * 12 * mu * q * (2 * length + z) * ap / (w * g**3)
    c = 2 + 12 * q * mu / (12 * q * mu + 0.4 * w * g * g * tau)
    return fv + c * tau * length * ap / g


@pytest.mark.parametrize("area", ["annulus", "printed"])
def test_force_law_against_hand_calculation(area):
    geom = dict(piston_radius=0.019, core_radius=0.008, pole_length=0.013, gap=1.1e-3,
                coil_length=0.010)  # fmt: skip
    tau = 41.0e3  # a constant yield stress (c1), so the hand value does not need the circuit
    valve = mr.dampers.AnalyticValve(**geom, viscosity=0.11, c1=tau, c2=0.0, area=area)
    for v in (0.5, 1.3):
        expected = _hand_force(0.019, 0.008, 0.013, 1.1e-3, 0.010, 0.11, tau, v,
                               annulus=area == "annulus")  # fmt: skip
        got = float(valve.force(0.0, v, 2.0, valve.init_state())[0])
        assert got == pytest.approx(expected, rel=1e-10)
        assert float(valve.force(0.0, -v, 2.0, valve.init_state())[0]) == pytest.approx(-got)
    # zero field, zero yield stress: eq. 32 alone, linear in v
    plain = mr.dampers.AnalyticValve(**geom, viscosity=0.11, c1=0.0, c2=0.0, area=area)
    assert float(plain.field_force(0.5, 2.0)) == pytest.approx(
        _hand_force(0.019, 0.008, 0.013, 1.1e-3, 0.010, 0.11, 0.0, 0.5, annulus=area == "annulus"),
        rel=1e-10)  # fmt: skip


def test_linear_circuit_against_hand_reluctance():
    """Seed 004 eqs. 26–28 by hand: the eight links with constant μ (thin-gap form)."""
    r, rc, length, g, t, z, n = 0.021, 0.010, 0.0145, 1.3e-3, 0.009, 0.012, 350.0
    mus, muf = 1600.0, 5.5
    path = z + length
    r1, rm = r + g, r + g / 2
    core = path / (MU0 * mus * math.pi * rc**2)
    pole = math.log(r / rc) / (2 * math.pi * MU0 * mus * length)
    a2 = 2 * math.pi * rm * length
    gap = g / (MU0 * muf * a2)
    ring = math.log((r1 + t / 2) / r1) / (2 * math.pi * MU0 * mus * length)
    shell = path / (MU0 * mus * math.pi * ((rm + t) ** 2 - rm**2))
    total = core + 2 * pole + 2 * gap + 2 * ring + shell
    valve = mr.dampers.AnalyticValve()
    assert float(valve.reluctance()) == pytest.approx(total, rel=2e-3)
    assert float(valve.paper_reluctance()) == pytest.approx(MU0 * total, rel=2e-3)
    b = n * 2.0 / total / a2
    assert float(valve.gap_flux_density(2.0)) == pytest.approx(b, rel=2e-3)
    # τ = C1 + C2 B + C3 B² + C4 B³ (eq. 31)
    cubic = mr.dampers.AnalyticValve(c1=300.0, c2=4.2e4, c3=-2e3, c4=-5e3)
    bb = float(cubic.gap_flux_density(1.0))
    assert float(cubic.yield_stress(1.0)) == pytest.approx(
        300 + 4.2e4 * bb - 2e3 * bb**2 - 5e3 * bb**3, rel=1e-12)  # fmt: skip


def test_analytic_valve_validation():
    with pytest.raises(ValueError, match="core_radius"):
        mr.dampers.AnalyticValve(core_radius=0.03)
    with pytest.raises(ValueError, match="gap"):
        mr.dampers.AnalyticValve(gap=-1e-3)
    with pytest.raises(ValueError, match="area"):
        mr.dampers.AnalyticValve(area="hexagon")


# ---------------------------------------------------------------------------------------
# band-limited white noise


def test_white_noise_spectrum_against_scipy():
    lo, hi, amp, dt, duration = 1.0, 10.0, 0.02, 1e-3, 20.0
    keys = jax.random.split(jax.random.key(3), 16)
    roads = jax.jit(jax.vmap(lambda k, a: mr.roads.band_limited_white_noise(
        a, (lo, hi), duration, dt, k), (0, None)))(keys, amp)  # fmt: skip
    h = np.asarray(roads.height)
    np.testing.assert_allclose(np.sqrt(np.mean(h**2, axis=1)), amp, rtol=1e-12)
    f, p = signal.welch(h, fs=1 / dt, nperseg=4096, axis=-1)
    p = p.mean(axis=0)
    inside = (f > lo + 0.5) & (f < hi - 0.5)
    outside = f > hi + 1.0  # (below the band, the Hann window's leakage from 1 Hz dominates)
    level = amp**2 / (hi - lo)
    assert np.mean(p[inside]) == pytest.approx(level, rel=0.05)
    assert np.std(p[inside]) / np.mean(p[inside]) < 0.2  # flat (16 records × Welch)
    assert np.max(p[outside]) < 1e-5 * level
    # the exact periodogram of one record (numpy): no power outside the band at all
    spec = np.abs(np.fft.rfft(h[0])) ** 2
    fk = np.fft.rfftfreq(h.shape[1], dt)
    assert np.max(spec[(fk < lo) | (fk > hi)]) < 1e-20 * np.max(spec)
    # velocity: the derivative of the same record
    v = np.asarray(roads.velocity[0])
    np.testing.assert_allclose(np.gradient(h[0], dt)[1:-1], v[1:-1], atol=5e-3 * np.max(np.abs(v)))


def test_white_noise_fade_and_validation():
    key = jax.random.key(0)
    road = mr.roads.band_limited_white_noise(0.01, (0.5, 5.0), 4.0, 1e-3, key, fade_in=0.5)
    assert float(road.height[0]) == 0.0 and float(road.velocity[0]) == 0.0
    h, v = np.asarray(road.height), np.asarray(road.velocity)
    np.testing.assert_allclose(np.gradient(h, 1e-3)[1:-1], v[1:-1], atol=1e-2 * np.max(np.abs(v)))
    bad = [
        (dict(amplitude=-0.01), "amplitude"),
        (dict(band=(5.0, 1.0)), r"band\[0\]"),
        (dict(band=(1.0, 900.0)), r"band\[1\]"),
        (dict(band=(1.01, 1.02), duration=2.0), "no FFT bin"),
        (dict(fade_in=20.0), "fade_in"),
        (dict(key=None), "key"),
    ]
    for kwargs, match in bad:
        args = dict(amplitude=0.01, band=(0.5, 5.0), duration=4.0, dt=1e-3, key=key) | kwargs
        with pytest.raises(ValueError, match=match):
            mr.roads.band_limited_white_noise(**args)


# ---------------------------------------------------------------------------------------
# the general design problem


def _window(model):
    f0, f2 = model.field_force(0.5, 0.0), model.field_force(0.5, 2.0)
    return (f0 / 826.0 - 1.0) ** 2 + (f2 / 2150.0 - 1.0) ** 2


def test_field_design_gradient_against_central_differences():
    bounds = BoundedParameters.of(
        piston_radius=(0.015, 0.022, "m"), core_radius=(0.006, 0.0105, "m"),
        pole_length=(0.012, 0.015, "m"), gap=(1.0e-3, 1.4e-3, "m"),
        housing_thickness=(0.007, 0.010, "m"),
    )  # fmt: skip
    valve = mr.dampers.AnalyticValve(viscosity=1.1, c2=3e4)
    design = FieldDesign(valve, bounds, objective=_window,
                         constraints=lambda m: {"B": m.gap_flux_density(2.0) / 1.2 - 1.0},
                         violation_smoothing=1e-2)  # fmt: skip
    u = jnp.asarray([0.3, -0.7, 0.1, 0.5, -0.2])
    grad = np.asarray(jax.grad(design.loss)(u))
    loss = jax.jit(design.loss)
    eps = 1e-6
    fd = np.array([(float(loss(u.at[k].add(eps))) - float(loss(u.at[k].add(-eps)))) / (2 * eps)
                   for k in range(5)])  # fmt: skip
    np.testing.assert_allclose(grad, fd, rtol=1e-6, atol=1e-9 * np.max(np.abs(fd)))
    # the physical build writes every field; the unconstrained loss is the physical one
    p = bounds.physical_vector(u)
    built = design.build(p)
    assert float(built.gap) == pytest.approx(float(p[3]))
    assert float(design.loss(u)) == pytest.approx(float(design.loss_physical(p)))
    # absolute and normalised sensitivities agree with each other and with the gradient
    s = design.sensitivities(lambda m: m.field_force(0.5, 2.0), p)
    for k, name in enumerate(bounds.names):
        expected = s["absolute"][name] * float(p[k]) / s["value"]
        assert s["normalised"][name] == pytest.approx(expected)
    dq = jax.grad(lambda pv: design.build(pv).field_force(0.5, 2.0))(p)
    assert s["absolute"]["gap"] == pytest.approx(float(dq[3]))


def test_field_design_nested_and_bad_names():
    base = mr.dampers.FlowMode()
    bounds = BoundedParameters.of(friction__coulomb=(10.0, 80.0, "N"),
                                  pole_length=(0.01, 0.02, "m"))  # fmt: skip
    design = FieldDesign(base, bounds, objective=lambda m: m.friction.coulomb * 0.0)
    built = design.build(jnp.asarray([55.0, 0.015]))
    assert float(built.friction.coulomb) == 55.0 and float(built.pole_length) == 0.015
    np.testing.assert_allclose(design.initial(), [40.0, 0.0145])
    with pytest.raises(ValueError, match="no field 'radius'"):
        FieldDesign(base, BoundedParameters.of(radius=(0.0, 1.0, "m")), objective=lambda m: 0.0)
