"""The design layer and the main job: gradients, optimisation, resume, held-out roads, CLI."""

import json

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxmr as mr
from jaxmr import cli, design
from jaxmr.engines import RK4Scan

from .helpers import finite_difference


@pytest.fixture(scope="module")
def small():
    """A small problem: one class, one speed, two 1 s realisations (train and held-out)."""
    return design.default_problem(classes=("C",), speeds=(20.0,), realisations=2, duration=1.0)


def test_parameters_round_trip_and_bounds(small):
    u = small.init_params
    values = small.to_physical(u)
    for p in small.parameters:
        assert float(values[p.name]) == pytest.approx(p.value, rel=1e-9)
        assert p.low < float(values[p.name]) < p.high
    np.testing.assert_allclose(small.to_unconstrained(values), u, rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match="cylinder_gap"):
        small.to_unconstrained({**values, "cylinder_gap": 5e-3})
    with pytest.raises(ValueError, match="skyhook_gain"):
        design.Parameter("skyhook_gain", "A·s/m", 1.0, 60.0, 80.0)


def test_loss_gradient_matches_finite_differences_along_random_directions(small):
    # the optimiser's own compiled loss and gradient
    grad = lambda u: design.loss_and_grad(small, u)[3]
    loss = lambda u: design.loss_and_grad(small, u)[0]
    rng = np.random.default_rng(0)
    for _ in range(3):
        u = small.init_params + jnp.asarray(rng.normal(0.0, 0.3, small.init_params.shape))
        d = rng.normal(size=u.shape)
        d /= np.linalg.norm(d)
        exact = float(jnp.dot(grad(u), jnp.asarray(d)))
        fd = finite_difference(loss, u, direction=d, rel_step=1e-6)
        assert exact == pytest.approx(fd, rel=2e-4, abs=1e-7)


def test_loss_is_vmappable_over_designs(small):
    us = jnp.stack([small.init_params, small.init_params + 0.1])
    losses = eqx.filter_jit(jax.vmap(lambda u: small.loss(u)))(us)
    assert losses.shape == (2,) and np.all(np.isfinite(np.asarray(losses)))
    assert float(losses[0]) == pytest.approx(
        float(eqx.filter_jit(lambda u: small.loss(u))(us[0])), rel=1e-9
    )


def test_optimize_lowers_loss_and_beats_initial_design_on_heldout_roads(small):
    result = design.optimize(small, steps=8, progress=False)
    h = result.history
    assert h["loss"][-1] < h["loss"][0]
    assert max(h["worst_violation"][-3:]) <= max(h["worst_violation"][0], 0.0) + 1e-3
    comfort = eqx.filter_jit(lambda u, r: small.comfort(u, r))
    held_init = float(comfort(small.init_params, small.heldout_roads))
    held_opt = float(comfort(result.params, small.heldout_roads))
    assert held_opt < held_init


def test_interrupted_run_resumes_to_the_same_result(small, tmp_path):
    ck = tmp_path / "ck.npz"
    full = design.optimize(small, steps=4, progress=False)
    stop = {"at": 2}

    class Interrupt(Exception):
        pass

    def cb(step, params, record):
        if step == stop["at"]:
            raise Interrupt

    with pytest.raises(Interrupt):
        design.optimize(small, steps=4, checkpoint=ck, checkpoint_every=1, progress=False,
                        callback=cb)  # fmt: skip
    resumed = design.optimize(small, steps=4, checkpoint=ck, resume=True, progress=False)
    np.testing.assert_allclose(resumed.params, full.params, rtol=1e-12, atol=1e-12)
    assert resumed.history["loss"] == pytest.approx(full.history["loss"], rel=1e-12)


@pytest.mark.slow
def test_sensitivities_are_normalised_gradients(small):
    sens = small.sensitivities(small.init_params)
    assert set(sens) == {"comfort", "on_force"}
    # The on-state force does not depend on the controller gain, and rises with turns.
    assert abs(sens["on_force"]["skyhook_gain"]) < 1e-9
    assert sens["on_force"]["max_current"] > 0
    # Cross-check one entry against a finite difference in physical units.
    values = small.to_physical(small.init_params)
    h = 1e-6 * float(values["cylinder_gap"])

    comfort = eqx.filter_jit(lambda uu: small.comfort(uu))

    def comfort_at(gap):
        return float(comfort(small.to_unconstrained({**values, "cylinder_gap": gap})))

    g0 = float(values["cylinder_gap"])
    fd = (comfort_at(g0 + h) - comfort_at(g0 - h)) / (2 * h) * g0 / comfort_at(g0)
    assert sens["comfort"]["cylinder_gap"] == pytest.approx(fd, rel=1e-3, abs=1e-6)


def test_design_smoothing_changes_comfort_by_under_one_percent():
    roads = design.road_batch(("B",), (10.0,), 1, 2.0, 1e-3, jax.random.key(0))
    car = mr.QuarterCar()
    sky = mr.control.Controller(mr.control.Skyhook(gain=20.0), max_current=2.5)
    values = []
    for vs in (0.002, 0.01):
        d = mr.dampers.DisplacementSensitive(velocity_smoothing=vs, slices_per_pole=2)
        d = d.tabulated(n_travel=17, n_current=9)
        n = mr.stable_substeps(car, d, 1e-3, sky)
        run = jax.vmap(
            lambda r, d=d, n=n: mr.simulate(car, d, r, sky, engine=RK4Scan(n), save=False)
        )
        out = eqx.filter_jit(run)(roads)
        values.append(float(out.weighted_rms_acceleration[0]))
    assert values[1] == pytest.approx(values[0], rel=0.01)


def test_cli_quick_run_writes_every_file(tmp_path):
    cfg = tmp_path / "tiny.toml"
    # the same road grid as the `small` fixture, so the compiled loss is reused
    cfg.write_text('steps = 2\nduration = 1.0\nclasses = ["C"]\nspeeds = [20.0]\nroads = 2\n')
    out = tmp_path / "results"
    code = cli.main(["design", "--config", str(cfg), "--out", str(out), "--no-progress"])
    assert code == 0
    for name in ("design.json", "history.csv", "report.txt", "report.json", "checkpoint.npz",
                 "loss_history.png", "gap_profile_and_field.png",
                 "force_displacement_loops.png", "acceleration_psd.png",
                 "sensitivities.png"):  # fmt: skip
        assert (out / name).is_file(), name
    rep = json.loads((out / "report.json").read_text())
    names = {"passive", "conventional MR + skyhook", "initial NDS-MRD + skyhook",
             "optimised NDS-MRD + skyhook"}  # fmt: skip
    assert set(rep["heldout"]) == names
    d = json.loads((out / "design.json").read_text())
    assert d["parameters"]["cone_angle"]["unit"] == "deg"
    assert len((out / "history.csv").read_text().strip().splitlines()) == 3


@pytest.mark.parametrize(
    "text, key",
    [
        ("stepz = 3\n", "stepz"),
        ("steps = 0\n", "steps"),
        ("dt = 1.0\n", "dt"),
        ('classes = ["Z"]\n', "classes"),
        ("[limits]\nmax_powr = 3.0\n", "limits.max_powr"),
        ("[limits]\nmax_power = -1.0\n", "limits.max_power"),
    ],
)
def test_bad_config_exits_2_naming_the_key_and_writes_nothing(tmp_path, capsys, text, key):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "results"
    code = cli.main(["design", "--config", str(cfg), "--out", str(out)])
    assert code == 2
    assert f"'{key}'" in capsys.readouterr().err
    assert not out.exists()
