"""Honest failures of long runs and the command line: checkpoints refused with a message,
Ctrl-C with a resume command, `--out` checked first, figures skipped without matplotlib."""

import collections
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import types
import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxmr as mr
from jaxmr import cli, design
from jaxmr.simulate import failure_counts

_Values = collections.namedtuple("_Values", ["a", "b"])


class Quadratic(eqx.Module):
    """A tiny stand-in for a design problem (what `optimize` uses of one): the loss
    |u − target|² with one constraint."""

    target: jax.Array
    init_params: jax.Array

    def parts(self, u):
        j = jnp.sum((u - self.target) ** 2)
        return j, {"a_below_ten": u[0] - 10.0}, j

    def to_physical(self, u):
        return _Values(u[0], u[1])


def _quadratic(target=(1.0, -2.0)):
    return Quadratic(target=jnp.asarray(target), init_params=jnp.zeros(2))


def _interrupt_at(step):
    def callback(k, params, record):
        if k == step:
            raise KeyboardInterrupt

    return callback


def test_ctrl_c_writes_the_last_step_and_resumes_byte_identically(tmp_path):
    problem, ck = _quadratic(), tmp_path / "ck.npz"
    full = design.optimize(problem, steps=7, progress=False)
    # interrupted at step 3, between two regular checkpoints (every 5 steps)
    with pytest.raises(design.OptimizationInterrupted) as info:
        design.optimize(problem, steps=7, checkpoint=ck, checkpoint_every=5, progress=False,
                        callback=_interrupt_at(3))  # fmt: skip
    assert isinstance(info.value, KeyboardInterrupt)
    assert (info.value.step, info.value.checkpoint) == (3, ck)
    resumed = design.optimize(problem, steps=7, checkpoint=ck, resume=True, progress=False)
    np.testing.assert_array_equal(np.asarray(resumed.params), np.asarray(full.params))
    assert resumed.history == full.history
    # without a checkpoint file: nothing to resume
    with pytest.raises(design.OptimizationInterrupted) as info:
        design.optimize(problem, steps=7, progress=False, callback=_interrupt_at(2))
    assert (info.value.step, info.value.checkpoint) == (2, None)


@pytest.mark.parametrize("damage", ["garbage", "empty", "truncated"])
def test_unreadable_checkpoint_is_refused_naming_the_file_and_the_fix(tmp_path, damage):
    problem, ck = _quadratic(), tmp_path / "checkpoint.npz"
    design.optimize(problem, steps=2, checkpoint=ck, progress=False)
    data = ck.read_bytes()
    ck.write_bytes({"garbage": b"not a checkpoint at all" * 10, "empty": b"",
                    "truncated": data[: len(data) // 2]}[damage])  # fmt: skip
    with pytest.raises(design.CheckpointError) as info:
        design.optimize(problem, steps=2, checkpoint=ck, resume=True, progress=False)
    msg = str(info.value)
    assert str(ck) in msg and "unreadable" in msg and "delete it" in msg
    assert "without --resume" in msg and "allow_pickle" not in msg


@pytest.mark.parametrize(
    "change",
    [
        {"problem": _quadratic((1.0, -3.0))},
        {"steps": 5},
        {"settings": {"learning_rate": 0.2}},
    ],
    ids=["problem", "steps", "learning_rate"],
)
def test_checkpoint_from_other_settings_is_refused(tmp_path, change):
    ck = tmp_path / "checkpoint.npz"
    run = dict(problem=_quadratic(), steps=3, settings={"learning_rate": 0.1})
    design.optimize(**run, checkpoint=ck, progress=False)
    with pytest.raises(design.CheckpointError, match="other settings") as info:
        design.optimize(**{**run, **change}, checkpoint=ck, resume=True, progress=False)
    assert str(ck) in str(info.value)
    # the same settings resume (here: already finished, nothing left to do)
    again = design.optimize(**run, checkpoint=ck, resume=True, progress=False)
    assert len(again.history["loss"]) == 3


def test_fingerprint_is_stable_and_sensitive():
    a = design.fingerprint(_quadratic(), 3)
    assert a == design.fingerprint(_quadratic(), 3)
    assert a != design.fingerprint(_quadratic((1.0, -2.0 + 1e-15)), 3)
    assert a != design.fingerprint(_quadratic(), 4)


# ---------------------------------------------------------------------------------------
# the command line


def _no_problem(*args, **kwargs):
    raise AssertionError("the problem must not be built")


@pytest.mark.parametrize("command", ["design", "study"])
@pytest.mark.parametrize("where", ["file", "proc"])
def test_bad_out_exits_2_before_any_work(tmp_path, capsys, monkeypatch, command, where):
    monkeypatch.setattr(design, "default_problem", _no_problem)
    monkeypatch.setattr(cli.montecarlo, "study", _no_problem)
    if where == "file":
        out = tmp_path / "results"
        out.write_text("an existing file")
    else:
        out = "/proc/jaxmr-not-writable/results"
    code = cli.main([command, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"jaxmr: error: --out {out}")
    assert ("existing file" if where == "file" else "not a writable folder") in err


class _FakeProblem(types.SimpleNamespace):
    pass


def _fake_problem(*args, **kwargs):
    steps = types.SimpleNamespace(substeps=4)
    return _FakeProblem(engine=steps, reference_engine=steps, sharded=False)


def test_ctrl_c_prints_one_line_with_the_resume_command(tmp_path, capsys, monkeypatch):
    out = tmp_path / "my results"

    def interrupted(problem, optimizer, **kw):
        kw["checkpoint"].write_bytes(b"x")
        raise design.OptimizationInterrupted(3, kw["checkpoint"])

    monkeypatch.setattr(design, "default_problem", _fake_problem)
    monkeypatch.setattr(design, "optimize", interrupted)
    argv = ["design", "--steps", "9", "--out", str(out), "--no-progress"]
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"interrupted after 3 steps (checkpoint {out / 'checkpoint.npz'})" in err
    assert f"resume with: jaxmr design --steps 9 --out '{out}' --no-progress --resume" in err


def test_bad_checkpoint_in_the_cli_exits_2_with_one_line(tmp_path, capsys, monkeypatch):
    def refused(problem, optimizer, **kw):
        raise design.CheckpointError(f"checkpoint {kw['checkpoint']} is unreadable; delete it")

    monkeypatch.setattr(design, "default_problem", _fake_problem)
    monkeypatch.setattr(design, "optimize", refused)
    assert cli.main(["design", "--resume", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "checkpoint.npz is unreadable; delete it" in err


def test_optional_figures_skips_without_matplotlib(tmp_path, monkeypatch):
    def draw(path):
        from matplotlib.figure import Figure

        Figure().savefig(path)

    assert design.report.optional_figures(draw, tmp_path / "a.png") is None
    assert (tmp_path / "a.png").is_file()
    for name in ["matplotlib", *(m for m in sys.modules if m.startswith("matplotlib."))]:
        monkeypatch.setitem(sys.modules, name, None)  # every matplotlib import now fails
    note = design.report.optional_figures(draw, tmp_path / "b.png")
    assert note == design.report.MISSING_MATPLOTLIB and "pip install matplotlib" in note
    assert not (tmp_path / "b.png").exists()

    def other_missing(path):
        import jaxmr_no_such_module  # noqa: F401

    with pytest.raises(ModuleNotFoundError):
        design.report.optional_figures(other_missing, tmp_path / "c.png")


_SIGINT_SCRIPT = """
import signal, sys, time
# a child inherits an ignored SIGINT (as a pytest-xdist worker may have it), and Python
# then installs no KeyboardInterrupt handler: give it the default one, as a terminal would
signal.signal(signal.SIGINT, signal.default_int_handler)
import jax
jax.config.update("jax_enable_x64", True)
from jaxmr import cli, design
from tests.test_reliability import _fake_problem, _quadratic

real = design.optimize

def slow(problem, optimizer, **kw):
    def tick(k, params, record):
        print("step", k, flush=True)
        time.sleep(0.3)
    return real(_quadratic(), optimizer, **kw, callback=tick)

design.default_problem = _fake_problem
design.optimize = slow
sys.exit(cli.main(["design", "--steps", "1000", "--out", sys.argv[1], "--no-progress"]))
"""


def test_sigint_in_a_subprocess_exits_130_with_the_resume_command(tmp_path):
    out = tmp_path / "results"
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(_SIGINT_SCRIPT), str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        cwd=pathlib.Path(__file__).parents[1],
        # the user's compilation cache is not the test's to read or write
        env={**os.environ, "JAX_PLATFORMS": "cpu", "JAXMR_COMPILATION_CACHE": "off"},
    )  # fmt: skip
    try:
        for line in proc.stdout:
            if line.strip() == "step 3":
                break
        proc.send_signal(signal.SIGINT)
        try:
            _, err = proc.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            proc.kill()
            out_tail, err_tail = proc.communicate()
            pytest.fail("the run did not exit within 120 s of SIGINT; its last output: "
                        f"{out_tail[-1500:]!r}; its errors: {err_tail[-3000:]!r}")  # fmt: skip
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert "Traceback" not in err and last.startswith("jaxmr: interrupted after")
    assert "resume with: jaxmr design --steps 1000 --out" in err and "--resume" in err
    assert (out / "checkpoint.npz").is_file()


# ---------------------------------------------------------------------------------------
# roads too coarse or too short


def test_iso8608_refuses_a_grid_without_the_band_and_warns_when_dt_cuts_it():
    key = jax.random.key(0)
    with pytest.raises(ValueError, match=r"dt = 30 s with duration = 60 s carries none"):
        mr.roads.iso8608("C", speed=20.0, duration=60.0, dt=30.0, key=key)
    with pytest.warns(UserWarning, match=r"dt = 1 s keeps 56.2 % .* dt <= 0.00883 s"):
        road = mr.roads.iso8608("C", speed=20.0, duration=2.0, dt=1.0, key=key)
    assert road.t.shape == (3,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mr.roads.iso8608("C", speed=20.0, duration=2.0, dt=1e-2, key=key)  # 99.95 % kept
        # a traced speed is not checked (and not refused)
        jax.vmap(lambda u: mr.roads.iso8608("C", u, 2.0, 1.0, key).height)(jnp.ones(2))


def test_modal_frequencies_of_the_default_quarter_car():
    f = mr.vehicles.modal_frequencies(mr.vehicles.QuarterCar())
    assert f == pytest.approx([1.238, 11.81], abs=5e-3)  # body mode and wheel hop
    assert mr.vehicles.modal_frequencies(mr.vehicles.HalfCar()).shape == (4,)


def test_a_road_too_coarse_for_the_wheel_hop_is_refused_and_a_short_one_warned():
    car = mr.vehicles.QuarterCar()
    coarse = mr.roads.sine(0.01, 1.0, 3.0, dt=0.05)
    msg = r"road dt must lie in \(0, 0.0212\] s for this QuarterCar: .*11.8 Hz.* got dt = 0.05 s"
    with pytest.raises(ValueError, match=msg):
        mr.vehicles.check_road_sampling(car, coarse)
    with pytest.raises(ValueError, match="HalfCar"):
        mr.vehicles.check_road_sampling(mr.vehicles.HalfCar(speed=20.0), coarse)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mr.vehicles.check_road_sampling(car, mr.roads.sine(0.01, 1.0, 3.0, dt=0.02))
        mr.vehicles.check_road_sampling(mr.vehicles.ImpactRig(), coarse)  # not a road vehicle
    two = mr.roads.Road(t=jnp.array([0.0, 1e-3]), height=jnp.zeros(2), velocity=jnp.zeros(2),
                        dt=1e-3)  # fmt: skip
    with pytest.warns(UserWarning, match=r"lasts 0.001 s \(2 samples\), less than one period"):
        mr.vehicles.check_road_sampling(car, two)
    # a traced vehicle is passed through
    jax.jit(lambda m: mr.vehicles.check_road_sampling(
        mr.vehicles.QuarterCar(sprung_mass=m), coarse))(300.0)  # fmt: skip


# ---------------------------------------------------------------------------------------
# messages that name the real cause


@pytest.mark.parametrize("name", ["DisplacementSensitive", "MixedMode", "FlowMode",
                                  "TwinTubeBypass"])  # fmt: skip
def test_a_nan_current_is_named_as_such(name):
    damper = getattr(mr.dampers, name)().prepare()
    with pytest.raises(ValueError, match=r"^current \[A\] must be a finite number; got nan$"):
        damper.force(0.0, 0.1, float("nan"), damper.init_state())
    with pytest.raises(ValueError, match=r"^v \[m/s\] must be a finite number; got inf$"):
        damper.force(0.0, float("inf"), 1.0, damper.init_state())


def test_a_travel_beyond_the_stroke_is_named_as_such():
    damper = mr.dampers.DisplacementSensitive().prepare()
    damper.force(0.09, 0.1, 1.0, damper.init_state())  # inside: a finite force
    msg = (r"^travel x = -1 m is beyond the stroke of this valve: the gap profile closes under "
           r"the piston there \(clearance -0.0247 m\); the travel must lie within 0.092\d* m")
    with pytest.raises(ValueError, match=msg):
        damper.force(-1.0, 0.1, 1.0, damper.init_state())


def test_the_rig_names_a_nan_input_not_a_divergence():
    damper = mr.hysteresis.Bingham()
    motion = mr.rig.sine_motion(0.01, 1.0, 1.0, 1e-2)
    current = np.ones(motion.t.shape)
    current[7] = np.nan
    with pytest.raises(ValueError, match=r"^current \[A\] must be a finite number; got nan at "
                                         r"index 7$"):  # fmt: skip
        mr.rig.prescribed_motion(damper, motion.t, motion.x, current, v=motion.v)
    # only known inside jit: the run-time check names the input too
    run = jax.jit(lambda i: mr.rig.prescribed_motion(damper, motion.t, motion.x, i,
                                                     v=motion.v).force)  # fmt: skip
    with pytest.raises(Exception, match="the input x, v or current has NaN"):
        run(jnp.asarray(current))
    with pytest.raises(ValueError, match=r"travel x = 1.01 m is beyond the stroke"):
        mr.rig.prescribed_motion(mr.dampers.DisplacementSensitive(), motion.t,
                                 motion.x + 1.0, 1.0, v=motion.v)  # fmt: skip


# ---------------------------------------------------------------------------------------
# result codes of the field


def test_field_status_flags_a_field_beyond_the_fitted_range_and_the_rig_raises():
    valve = mr.dampers.DisplacementSensitive().prepare()
    converged, within = valve.field_status(jnp.array([0.0, 0.02]), jnp.array([1.0, 40.0]))
    assert converged.tolist() == [True, True] and within.tolist() == [True, False]
    motion = mr.rig.sine_motion(0.005, 1.0, 0.5, 1e-2)
    ok = mr.rig.prescribed_motion(valve, motion.t, motion.x, 1.0, v=motion.v)
    assert np.all(np.isfinite(ok.force))
    with pytest.raises(Exception, match="exceeds the fluid's fitted yield-law range"):
        mr.rig.prescribed_motion(valve, motion.t, motion.x, 40.0, v=motion.v)
    quiet = mr.rig.prescribed_motion(valve, motion.t, motion.x, 40.0, v=motion.v, throw=False)
    assert np.all(np.isfinite(quiet.force))


def _tabulated_nds(**grid):
    nds = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01, slices_per_pole=2)
    return nds.tabulated(n_travel=9, n_current=6, **grid)


def _constant(current):
    return mr.control.Controller(mr.control.Constant(current=current), max_current=5.0)


@pytest.fixture(scope="module")
def tabulated():
    """A prepared tabulated NDS-MRD (its table holds 0–3 A) and the RK4 sub-steps of the
    quarter car carrying it on roads of 2 ms samples."""
    nds = _tabulated_nds().prepare()
    return nds, mr.stable_substeps(mr.QuarterCar(), nds, 2e-3, _constant(1.0))


def test_simulate_names_each_roads_failure_under_jit_and_vmap(tabulated):
    car, (nds, n), duration = mr.QuarterCar(), tabulated, 1.0
    keys = jax.random.split(jax.random.key(4), 3)
    roads = jax.vmap(lambda k: mr.roads.iso8608("B", speed=10.0, duration=duration, dt=2e-3,
                                                key=k))(keys)  # fmt: skip
    roads = eqx.tree_at(lambda r: r.height, roads, roads.height.at[2, 200].set(jnp.nan))

    @jax.jit
    @jax.vmap
    def run(road, current):
        return mr.simulate(car, nds, road, _constant(current), engine=mr.engines.RK4Scan(n),
                           save=False)  # fmt: skip

    # 1 A inside the table, 4 A beyond it, 1 A on a road with a NaN sample
    out = run(roads, jnp.array([1.0, 4.0, 1.0]))
    names = mr.result_names(out.result)
    assert names.tolist() == ["successful", "field_beyond_fit", "nonfinite_state"]
    # beyond the 3 A table the fit ratio is the current's, 4/3, all the time (where the
    # field stays below its fitted range): RK4 integrates the constant excess exactly
    excess = np.asarray(out.integrals.field_excess)
    assert excess[0] == 0.0 and excess[1] == pytest.approx((4.0 / 3.0 - 1.0) * duration,
                                                           rel=1e-12)  # fmt: skip
    assert np.all(np.asarray(out.integrals.unconverged_time)[:2] == 0.0)
    assert failure_counts(names) == {"nonfinite_state": 1, "field_beyond_fit": 1}
    # a model without a field carries no field states and costs nothing extra
    lin = mr.simulate(car, mr.dampers.Linear(damping=1500.0), jax.tree.map(lambda a: a[0],
                      roads), engine=mr.engines.RK4Scan(n), save=False)  # fmt: skip
    assert lin.integrals.field_excess is None and lin.integrals.unconverged_time is None
    assert lin.result == mr.engines.RESULTS.successful


def test_an_unconverged_table_gives_circuit_not_converged_and_raises(tabulated):
    nds, n = tabulated
    assert float(nds.field.unconverged_nodes) == 0.0
    # a table whose construction had a failed node solve (set by hand: the reference
    # valve's circuit converges at every sane current)
    bad = eqx.tree_at(lambda d: d.field.unconverged_nodes, nds, jnp.asarray(1.0))
    car, road = mr.QuarterCar(), mr.roads.sine(0.01, 1.5, 1.0, dt=2e-3)
    engine = mr.engines.RK4Scan(n)

    @eqx.filter_jit
    def sim(damper, current, throw):
        return mr.simulate(car, damper, road, _constant(current), engine=engine, save=False,
                           throw=throw)  # fmt: skip

    assert sim(nds, 1.0, False).result == mr.engines.RESULTS.successful
    out = sim(bad, 4.0, False)  # beyond the fit too: the circuit code comes first
    assert out.result == mr.engines.RESULTS.circuit_not_converged
    assert float(out.integrals.unconverged_time) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(Exception, match="circuit solve behind the damper's field did not"):
        jax.block_until_ready(sim(bad, 1.0, True).integrals.travel_sq)
    # the count of a real failure: above 1e300 A no solve converges (the flux overflows),
    # so every node but those at 0 A fails (the table of the same sizes: no new compile)
    huge = _tabulated_nds(current_limit=5e300).prepare()
    assert float(huge.field.unconverged_nodes) == 9 * 5


def test_the_force_surface_checks_its_field_at_its_nodes_and_its_current_range():
    exact = mr.dampers.DisplacementSensitive(velocity_smoothing=0.01, slices_per_pole=2)
    surface = exact.force_surface(n_travel=9, n_current=6, n_velocity=9).prepare()
    s = surface.field
    # the surface's nodes: travel uniform on ±75 mm, current uniform in asinh(i / 0.3 A)
    nodes_x = np.linspace(-0.075, 0.075, 9)
    nodes_i = 0.3 * np.sinh(np.linspace(0.0, np.arcsinh(3.0 / 0.3), 6))
    # three nodes, then a point between nodes, then a current beyond the surface's range
    x = jnp.array([nodes_x[4], nodes_x[8], nodes_x[1], 0.031, 0.0])
    i = jnp.array([nodes_i[3], nodes_i[5], nodes_i[1], 1.7, 3.6])
    ratio, converged = jax.jit(jax.vmap(surface.field_fit))(x, i)
    solved, solved_ok = jax.jit(jax.vmap(exact.field_fit))(x, i)
    assert np.all(converged) and np.all(solved_ok)
    # at the nodes the peak field is the solve's (or the current's ratio, if larger)
    np.testing.assert_allclose(ratio[:3], np.maximum(solved[:3], i[:3] / 3.0), rtol=1e-9)
    # between the nodes: the bilinear read of the peak field, near the exact one
    assert float(ratio[3]) == pytest.approx(float(solved[3]), rel=0.03)
    # beyond its current range the surface holds its edge: the current's ratio
    assert float(ratio[4]) == pytest.approx(1.2, rel=1e-12)
    assert float(s.unconverged_nodes) == 0.0 and s.peak_field.shape == (9, 6)


# ---------------------------------------------------------------------------------------
# the command line: usage, config, table


def test_an_unknown_option_shows_the_command_usage(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["design", "--bogus"])
    err = capsys.readouterr().err
    assert info.value.code == 2
    assert err.startswith("usage: jaxmr design ") and "unrecognized arguments: --bogus" in err
    with pytest.raises(SystemExit):
        cli.main(["study", "--bogus", "1"])
    assert capsys.readouterr().err.startswith("usage: jaxmr study ")


def test_config_accepts_integral_floats_and_says_integer(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("steps = 3.0\nroads = 2\nduration = 2\n")
    cfg = cli.load_config(path)
    assert cfg == {"steps": 3, "roads": 2, "duration": 2.0} and type(cfg["steps"]) is int
    path.write_text("steps = 3.5\n")
    with pytest.raises(cli.ConfigError, match=r"'steps' must be an integer in \[1, 100000\]; "
                                              r"got 3.5"):  # fmt: skip
        cli.load_config(path)


def test_report_table_fits_100_columns_and_names_its_statistics():
    row = {"comfort_wk_rms": 1.2345, "vdv": 2.5, "tyre_load_ratio": 0.25, "travel_rms": 12.0,
           "peak_force": 1234.5}  # fmt: skip
    table = design.report.format_table({"passive": row, "optimised NDS-MRD + skyhook": row})
    lines = table.splitlines()
    assert max(len(line) for line in lines) <= 100
    assert "max |F|, N" in lines[1] and "mean, m/s²" in lines[1]
    assert lines[4].startswith("optimised NDS-MRD + skyhook ") and "1234" in lines[4]


def test_report_counts_failed_heldout_roads_and_says_why():
    row = {"comfort_wk_rms": 1.2, "vdv": 2.5, "tyre_load_ratio": 0.25, "travel_rms": 12.0,
           "peak_force": 1234.5, "roads": 200}  # fmt: skip
    table = {"passive": {**row, "failed": 0, "failures": {}},
             "optimised NDS-MRD + skyhook": {**row, "failed": 3, "failures": {
                 "nonfinite_state": 1, "field_beyond_fit": 2}}}  # fmt: skip
    text = design.report.format_table(table)
    lines = text.splitlines()[5:]  # below the table's rows
    assert lines[:3] == ["failed roads (runs that did not succeed; the means above include "
                         "them):", "  passive: 0 of 200",
                         "  optimised NDS-MRD + skyhook: 3 of 200"]  # fmt: skip
    assert lines[3] == "FAILED: 3 of 200 held-out roads of optimised NDS-MRD + skyhook:"
    assert lines[4].startswith("  nonfinite_state (1): The state became NaN or infinite")
    assert "\n  field_beyond_fit (2): The damper's field left its fitted" in text
    assert max(len(line) for line in text.splitlines()) <= 100
    ok = design.report.format_table({"passive": table["passive"]})
    assert "FAILED" not in ok and ok.endswith("  passive: 0 of 200")
