"""The design layer and the main job: gradients, optimisation, resume, held-out roads, CLI."""

import dataclasses
import json
import math
import sys

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxmr as mr
from jaxmr import cli, design

from .helpers import finite_difference


@pytest.fixture(scope="module")
def small():
    """A small problem: one class, one speed, two 1 s realisations (train and held-out)."""
    grid = design.RoadGrid(classes=("C",), speeds=(20.0,), realisations=2, duration=1.0)
    return design.default_problem(grid, heldout=grid.updated(seed=grid.seed + 1))


def test_parameters_round_trip_and_bounds(small):
    u = small.init_params
    values = small.to_physical(u)
    pars = small.parameters
    for k, name in enumerate(pars.names):
        value = float(getattr(values, name))
        assert value == pytest.approx(float(small.initial[k]), rel=1e-9)
        assert float(pars.low[k]) < value < float(pars.high[k])
    np.testing.assert_allclose(small.to_unconstrained(values), u, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(small.to_unconstrained(values._asdict()), u, rtol=1e-9)
    with pytest.raises(ValueError, match=r"cylinder_gap = 0.005 m .*\(0.0008, 0.003\) m"):
        small.to_unconstrained(values._replace(cylinder_gap=5e-3))
    with pytest.raises(ValueError, match="skyhook_gain = 80 A·s/m"):
        small.to_unconstrained(values._replace(skyhook_gain=80.0))


def test_cone_angle_is_in_radians_inside():
    pars = design.nds_parameters()
    k = pars.names.index("cone_angle")
    assert pars.units[k] == "rad"
    assert float(pars.low[k]) == 0.0
    assert float(pars.high[k]) == pytest.approx(math.radians(2.4), rel=1e-15)
    assert design.nds_initial_design()[k] == pytest.approx(math.radians(1.56), rel=1e-15)
    assert design.report.display(math.radians(1.56), "rad") == pytest.approx((1.56, "deg"))
    assert design.report.display(2e-3, "m") == (2e-3, "m")


def test_bounded_parameters_map_is_vectorised_and_checked():
    pars = design.BoundedParameters.of(a=(0.0, 2.0, "m"), b=(-1.0, 1.0, "N"))
    u = jnp.array([0.0, 1.0])
    p = pars.to_physical(u)
    assert float(p.a) == pytest.approx(1.0)
    assert float(p.b) == pytest.approx(2 * float(jax.nn.sigmoid(1.0)) - 1)
    batch = jax.vmap(pars.physical_vector)(jnp.stack([u, -u]))
    assert batch.shape == (2, 2)
    np.testing.assert_allclose(jax.jacfwd(pars.physical_vector)(u),
                               np.diag(pars.derivative(u)), rtol=1e-14)  # fmt: skip
    np.testing.assert_allclose(pars.to_unconstrained(p), u, atol=1e-12)
    np.testing.assert_allclose(pars.to_unconstrained([1.0, 0.0]), [0.0, 0.0], atol=1e-15)
    with pytest.raises(ValueError, match=r"b = 1 N is outside its bounds \(-1, 1\) N"):
        pars.to_unconstrained({"a": 1.0, "b": 1.0})
    with pytest.raises(ValueError, match="missing"):
        pars.to_unconstrained({"a": 1.0})
    with pytest.raises(ValueError, match="low < high"):
        design.BoundedParameters.of(a=(1.0, 1.0, "m"))
    with pytest.raises(ValueError, match="identifiers"):
        design.BoundedParameters.of(**{"not a name": (0.0, 1.0, "m")})


def test_default_problem_trains_on_the_road_grid(small):
    grid = design.RoadGrid(classes=("C",), speeds=(20.0,), realisations=2, duration=1.0)
    # one default road set: the design's and the study's grids share classes and speeds
    study = mr.montecarlo.default_grid()
    assert (study.classes, study.speeds) == (design.RoadGrid().classes, design.RoadGrid().speeds)
    train, held = grid.roads(), grid.roads(jax.random.key(grid.seed + 1))
    np.testing.assert_array_equal(small.roads.height, train.height)
    np.testing.assert_array_equal(small.heldout_roads.height, held.height)
    assert small.roads.t.shape[0] == grid.size == 2
    with pytest.raises(ValueError, match="realisations"):
        design.RoadGrid(realisations=0)


def test_heldout_grid_adds_a_rougher_class_and_speeds_between_the_trained_ones():
    grid = design.RoadGrid()
    assert grid.size >= 100 and grid.duration >= 10.0
    held = grid.heldout()
    assert held.classes == ("B", "C", "D", "E") and held.speeds == (10.0, 15.0, 20.0, 25.0, 30.0)
    assert held.size >= 200 and held.seed == grid.seed + 1
    assert (held.duration, held.dt) == (grid.duration, grid.dt)
    assert design.RoadGrid(classes=("H",), speeds=(10.0,)).heldout(5).classes == ("H",)
    small = design.RoadGrid(classes=("C",), speeds=(20.0,), realisations=1).heldout(3)
    assert (small.classes, small.speeds, small.size) == (("C", "D"), (20.0,), 4)


def test_conventional_baseline_is_the_same_valve_in_a_straight_bore(small):
    conv = design.conventional_problem(small)
    assert conv.names == small.names
    assert tuple(n for n, f in zip(conv.names, conv.free, strict=True) if f) == (
        "skyhook_gain", "max_current")  # fmt: skip
    np.testing.assert_allclose(conv.initial, [1.97e-3, 0.0, 6e-3, 22e-3, 0.384e-3, 20.0, 2.5])
    assert float(conv.to_physical(conv.init_params).cone_angle) == 0.0  # on its bound, exact
    system = conv.system(conv.init_params)
    z = jnp.linspace(-0.07, 0.07, 15)
    np.testing.assert_allclose(system.damper.gap_profile.gap(z), 1.97e-3, rtol=1e-6)
    # its comfort equals an independently built MixedMode (the reference valve in a
    # straight bore) on the same roads, within the surfaces' interpolation
    mixed = mr.dampers.MixedMode(velocity_smoothing=0.01, slices_per_pole=2).force_surface()
    run = eqx.filter_jit(mr.montecarlo.simulate_batch)
    direct = run(small.roads, small.vehicle, mixed, system.controller, small.engine)
    via = run(small.roads, system.vehicle, system.damper, system.controller, small.engine)
    np.testing.assert_allclose(via.weighted_rms_acceleration,
                               direct.weighted_rms_acceleration, rtol=1e-3)  # fmt: skip
    # the optimiser moves the gain and the current limit only: the held parameters'
    # gradient is exactly 0, so Adam leaves the straight bore and its geometry as they are
    grad = np.asarray(design.loss_and_grad(conv, conv.init_params)[3])
    assert np.all(grad[:5] == 0.0) and np.all(np.isfinite(grad[5:])) and np.all(grad[5:] != 0)
    result = design.optimize(conv, steps=2, progress=False)
    assert [result.design[n] for n in conv.names[:5]] == [float(x) for x in conv.initial[:5]]
    assert result.design["skyhook_gain"] != 20.0
    with pytest.raises(ValueError, match=r"held parameter cone_angle = -0.01 rad"):
        dataclasses.replace(conv, initial=conv.initial.at[1].set(-0.01))
    with pytest.raises(ValueError, match="free must hold one flag per parameter"):
        dataclasses.replace(conv, free=conv.free[:2])


def test_training_steps_match_the_stable_sub_steps(small):
    """The design's training engine (`TRAINING_SUBSTEPS` RK4 steps per road sample)
    against the sub-steps `stable_substeps` asks for, at the initial design and at a
    design near the bounds' corner of the strongest valve (narrow gap, wide cone, long
    poles, high current)."""
    assert small.engine.substeps == 2 < small.reference_engine.substeps
    strong = small.to_unconstrained(small.to_physical(small.init_params)._replace(
        cylinder_gap=0.9e-3, cone_angle=math.radians(2.3), pole_length=9.5e-3,
        skyhook_gain=55.0, max_current=2.9))  # fmt: skip
    run = eqx.filter_jit(mr.montecarlo.simulate_batch)
    for u in (small.init_params, strong):
        s = small.system(u)
        fast = run(small.roads, s.vehicle, s.damper, s.controller, small.engine)
        ref = run(small.roads, s.vehicle, s.damper, s.controller, small.reference_engine)
        np.testing.assert_allclose(fast.weighted_rms_acceleration,
                                   ref.weighted_rms_acceleration, rtol=5e-3)  # fmt: skip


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


def test_jax_jit_of_the_bound_loss_works_as_written(small):
    # `jax.jit(problem.loss)` used to fail: an equinox bound method hashes its arrays.
    u = small.init_params + 0.05
    loss, grad = jax.jit(jax.value_and_grad(small.loss))(u)
    ref_loss, _, _, ref_grad = design.loss_and_grad(small, u)
    assert float(loss) == pytest.approx(float(ref_loss), rel=1e-12)
    np.testing.assert_allclose(grad, ref_grad, rtol=1e-9, atol=1e-14)


def test_problem_loss_compiles_once_for_new_designs_and_penalties(small):
    loss = eqx.filter_jit(eqx.debug.assert_max_traces(design.problem_loss, max_traces=1))
    u = small.init_params
    heavier = eqx.tree_at(lambda p: p.penalty, small, 2.0 * small.penalty)
    # the report's problem, with the optimised conventional baseline, is the same structure
    baseline = dataclasses.replace(small, conventional_design=(17.6, 2.3))
    # and so is the conventional baseline, its geometry held (`free`)
    conv = design.conventional_problem(small)
    values = [float(loss(small, u)), float(loss(small, u + 0.1)), float(loss(heavier, u)),
              float(loss(baseline, u)), float(loss(conv, conv.init_params))]  # fmt: skip
    assert all(math.isfinite(v) for v in values)
    assert values[3] == values[0]
    with pytest.raises(ValueError, match="conventional_design"):
        dataclasses.replace(small, conventional_design=(17.6,))
    assert values[0] == pytest.approx(float(design.loss_and_grad(small, u)[0]), rel=1e-12)
    assert values[2] > values[0] or values[2] == values[0]


def test_reference_comfort_is_the_initial_comfort_and_compiles_the_optimisers_step(caplog):
    """J0 is the initial design's comfort, and computing it compiles `loss_and_grad` for the
    problem, so the optimiser's first step does not compile again (`with_reference_comfort`).
    A road grid of its own, so no other test has compiled this shape."""
    grid = design.RoadGrid(classes=("B",), speeds=(15.0,), realisations=3, duration=0.9)
    problem = design.default_problem(grid, heldout=grid.updated(seed=grid.seed + 1))
    u = problem.init_params
    with jax.log_compiles(), caplog.at_level("WARNING"):
        _, j, _, _ = design.loss_and_grad(problem, u)
    compiled = [r.getMessage() for r in caplog.records if "loss_and_grad" in r.getMessage()]
    assert compiled == []
    forward = jax.jit(lambda u: problem.comfort(u))(u)  # an independent, forward-only path
    assert float(problem.reference_comfort) == pytest.approx(float(forward), rel=1e-10)
    assert float(j) == pytest.approx(float(forward), rel=1e-10)


def test_optimize_lowers_loss_and_beats_initial_design_on_heldout_roads(small):
    result = design.optimize(small, steps=8, progress=False)
    h = result.history
    assert h["loss"][-1] < h["loss"][0]
    assert max(h["worst_violation"][-3:]) <= max(h["worst_violation"][0], 0.0) + 1e-3
    comfort = eqx.filter_jit(lambda u, r: small.comfort(u, r))
    held_init = float(comfort(small.init_params, small.heldout_roads))
    held_opt = float(comfort(result.params, small.heldout_roads))
    assert held_opt < held_init


def test_optimize_stops_when_the_loss_settles(small):
    assert not design.converged([1.0, 1.0], 1e-4, window=2)
    # the last loss against the one `window` steps before it (here the first)
    assert design.converged([1.0, 2.0, 1.00005], 1e-4, window=2)
    assert not design.converged([1.0, 2.0, 1.001], 1e-4, window=2)
    result = design.optimize(small, steps=12, progress=False, tolerance=0.5, window=2)
    assert result.converged and result.steps == len(result.history["loss"]) < 12
    h = result.history["loss"]
    assert abs(h[-1] - h[-3]) < 0.5 * abs(h[-1])
    capped = design.optimize(small, steps=2, progress=False, tolerance=1e-12, window=2)
    assert not capped.converged and capped.steps == 2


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
    h = 1e-6 * float(values.cylinder_gap)

    comfort = eqx.filter_jit(lambda uu: small.comfort(uu))

    def comfort_at(gap):
        return float(comfort(small.to_unconstrained(values._replace(cylinder_gap=gap))))

    g0 = float(values.cylinder_gap)
    fd = (comfort_at(g0 + h) - comfort_at(g0 - h)) / (2 * h) * g0 / comfort_at(g0)
    assert sens["comfort"]["cylinder_gap"] == pytest.approx(fd, rel=1e-3, abs=1e-6)


def test_design_smoothing_changes_comfort_by_under_one_percent():
    roads = design.RoadGrid(classes=("B",), speeds=(10.0,), duration=2.0).roads()
    car = mr.QuarterCar()
    values = []
    for vs in (0.002, 0.01):
        d, sky = mr.montecarlo.nds_skyhook(velocity_smoothing=vs)
        d = d.tabulated(n_travel=17, n_current=9)
        engine = mr.montecarlo.stable_engine(car, d, 1e-3, sky)
        out = eqx.filter_jit(mr.montecarlo.simulate_batch)(roads, car, d, sky, engine)
        values.append(float(out.weighted_rms_acceleration[0]))
    assert values[1] == pytest.approx(values[0], rel=0.01)


def _tiny_design_run(tmp_path):
    """`jaxmr design` on the `small` fixture's road grid (so its compiled loss is reused),
    2 steps and 2 held-out roads; asserts exit code 0 and returns the output folder."""
    cfg = tmp_path / "tiny.toml"
    cfg.write_text('steps = 2\nduration = 1.0\nclasses = ["C"]\nspeeds = [20.0]\nroads = 2\n'
                   'heldout_roads = 2\n')
    out = tmp_path / "results"
    code = cli.main(["design", "--config", str(cfg), "--out", str(out), "--no-progress"])
    assert code == 0
    return out


def test_cli_quick_run_writes_every_file(tmp_path):
    out = _tiny_design_run(tmp_path)
    for name in ("design.json", "history.csv", "report.txt", "report.json", "checkpoint.npz",
                 "checkpoint_conventional.npz", "loss_history.png", "gap_profile_and_field.png",
                 "force_displacement_loops.png", "acceleration_psd.png",
                 "sensitivities.png"):  # fmt: skip
        assert (out / name).is_file(), name
    rep = json.loads((out / "report.json").read_text())
    names = {"passive", "conventional MR + skyhook", "initial NDS-MRD + skyhook",
             "optimised NDS-MRD + skyhook"}  # fmt: skip
    assert set(rep["heldout"]) == names
    for row in rep["heldout"].values():  # every held-out road's outcome is counted
        assert row["roads"] == len(row["comfort_per_road"])
        assert row["failed"] == sum(row["failures"].values())
    d = json.loads((out / "design.json").read_text())
    cone = d["parameters"]["cone_angle"]
    assert cone["unit"] == "deg" and cone["si_unit"] == "rad"
    assert cone["value"] == pytest.approx(math.degrees(cone["si_value"]), rel=1e-12)
    assert cone["bounds"] == pytest.approx([0.0, 2.4])
    assert d["parameters"]["cylinder_gap"]["unit"] == "m"
    text = (out / "report.txt").read_text()
    assert "cone_angle" in text and "deg" in text and "on_force" in text
    assert "NOT converged" in text and "conventional MR baseline" in text
    assert "failed roads (runs that did not succeed" in text
    assert len((out / "history.csv").read_text().strip().splitlines()) == 3


def test_cli_without_matplotlib_prints_the_table_and_skips_figures(tmp_path, capsys,
                                                                   monkeypatch):  # fmt: skip
    # `pip install -e .` without matplotlib used to crash in the report (exit 1, no table)
    for name in ["matplotlib", *(m for m in sys.modules if m.startswith("matplotlib."))]:
        monkeypatch.setitem(sys.modules, name, None)  # every matplotlib import now fails
    out = _tiny_design_run(tmp_path)
    printed = capsys.readouterr().out
    assert "held-out roads" in printed and "optimised NDS-MRD + skyhook" in printed
    assert printed.count(design.report.MISSING_MATPLOTLIB) == 1
    for name in ("design.json", "history.csv", "report.txt", "report.json"):
        assert (out / name).is_file(), name
    assert not list(out.glob("*.png"))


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


def test_heldout_intervals_are_student_t_of_the_paired_differences():
    from scipy import stats

    rng = np.random.default_rng(3)
    base = rng.uniform(0.5, 1.5, 40)
    other = base * (1.0 - rng.normal(0.03, 0.02, 40))
    table = {"conventional MR + skyhook": {"comfort_per_road": list(base)},
             "optimised NDS-MRD + skyhook": {"comfort_per_road": list(other)}}  # fmt: skip
    r = design.report.comfort_intervals(table)["optimised NDS-MRD + skyhook"]
    d = other - base
    d_lo, d_hi = stats.t.interval(0.95, d.size - 1, loc=d.mean(), scale=stats.sem(d))
    assert r["difference"] == pytest.approx(d.mean(), rel=1e-12)
    assert r["difference_half_width"] == pytest.approx(0.5 * (d_hi - d_lo), rel=1e-10)
    lo, hi = stats.t.interval(0.95, 39, loc=other.mean(), scale=stats.sem(other))
    assert r["half_width"] == pytest.approx(0.5 * (hi - lo), rel=1e-10) and r["n"] == 40
    text = design.report.format_intervals(design.report.comfort_intervals(table))
    assert d_hi < 0 and "): better" in text  # a 3 % mean gain on 40 roads is resolved
