"""`jaxmr study` options (classes, speeds, progress, a design from design.json) and the
figures' statistics (PSD resolution and axes; error bars with Student t and n), all fast:
the Monte Carlo study and the NDS-MRD tabulation are replaced by stand-ins."""

import json
import math
import re
import shlex

import numpy as np
import pytest
from scipy import stats

import jaxmr as mr
from jaxmr import cli, design, montecarlo


def _fake_study(configurations, grid, **kwargs):
    """A `StudyResult` of positive random metrics on `grid` (no simulation)."""
    rng = np.random.default_rng(len(grid.classes) * 7 + grid.realisations)
    samples = {name: {m: 1.0 + rng.random(grid.shape) for m in montecarlo.METRICS}
               for name in configurations}  # fmt: skip
    statistics = {name: {m: montecarlo.sample_statistics(x, 0.95) for m, x in s.items()}
                  for name, s in samples.items()}  # fmt: skip
    if kwargs.get("progress") is not None:  # as the real study reports its last chunk
        kwargs["progress"](len(configurations) * grid.size, len(configurations) * grid.size,
                           list(configurations)[-1])  # fmt: skip
    return montecarlo.StudyResult(configurations=tuple(configurations), grid=grid,
                                  confidence=0.95, samples=samples, statistics=statistics,
                                  substeps={n: 1 for n in configurations}, devices=1)  # fmt: skip


def _design_json(path, **changes):
    """A design.json in the format `jaxmr design` writes (angles in degrees, radians
    beside them) holding the initial design, with `changes` to its entries."""
    pars = design.nds_parameters()
    entries = {}
    for k, (name, value) in enumerate(zip(pars.names, design.nds_initial_design(),
                                          strict=True)):  # fmt: skip
        unit = pars.units[k]
        entry = {"value": value, "unit": unit, "bounds": [float(pars.low[k]), float(pars.high[k])]}
        if unit == "rad":
            entry = {"value": math.degrees(value), "unit": "deg", "si_value": value,
                     "si_unit": "rad"}  # fmt: skip
        entries[name] = {**entry, **changes.get(name, {})}
    path.write_text(json.dumps({"parameters": entries, "derived": {}}))
    return path


@pytest.fixture
def fast_study(monkeypatch):
    """Stand-ins for the study and the NDS-MRD: records what the CLI asked for."""
    seen = {}
    monkeypatch.setattr(montecarlo, "study", _fake_study)
    monkeypatch.setattr(montecarlo, "default_configurations",
                        lambda: {"passive": (mr.dampers.Linear(damping=1500.0), None)})  # fmt: skip

    def configuration(values, vehicle=None):
        seen["design"] = values
        return mr.dampers.Linear(damping=1000.0), None

    monkeypatch.setattr(design.study, "design_configuration", configuration)
    return seen


def test_study_classes_speeds_and_a_design_from_design_json(tmp_path, capsys, fast_study):
    path = _design_json(tmp_path / "design.json")
    out = tmp_path / "results"
    argv = ["study", "--classes", "b,D", "--speeds", "12.5, 25", "--realisations", "3",
            "--design", str(path), "--out", str(out), "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    captured = capsys.readouterr()
    assert "classes B, D at 12.5, 25 m/s" in captured.out and "jaxmr study:" in captured.out
    assert "configuration/s" not in captured.err  # no progress bar
    data = json.loads((out / "study.json").read_text())
    assert "design (design.json) + skyhook" in json.dumps(data)
    values = fast_study["design"]
    assert values._fields == design.nds_parameters().names
    assert np.allclose([float(v) for v in values], design.nds_initial_design(), rtol=1e-12)
    assert (out / "study.png").is_file() and (out / "study.csv").is_file()


def test_study_shows_a_progress_bar_unless_asked_not_to(tmp_path, capsys, fast_study):
    argv = ["study", "--classes", "C", "--speeds", "20", "--realisations", "2",
            "--out", str(tmp_path)]  # fmt: skip
    assert cli.main(argv) == 0
    assert "jaxmr study: 100%" in capsys.readouterr().err


def test_study_checkpoints_resumes_and_prints_the_resume_command(tmp_path, capsys, fast_study,
                                                                 monkeypatch):  # fmt: skip
    seen = []

    def study(configurations, grid, **kwargs):
        seen.append(kwargs)
        return _fake_study(configurations, grid, **kwargs)

    monkeypatch.setattr(montecarlo, "study", study)
    argv = ["study", "--classes", "C", "--realisations", "2", "--out", str(tmp_path),
            "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0 and cli.main([*argv, "--resume"]) == 0
    assert [(k["checkpoint"], k["resume"]) for k in seen] == [
        (tmp_path / "study_checkpoint.npz", False), (tmp_path / "study_checkpoint.npz", True)]
    assert "RK4 sub-steps per road sample: passive 1" in capsys.readouterr().out
    for value, passed in (("stable", "stable"), ("accurate", "accurate"), ("2", 2)):
        assert cli.main([*argv, "--substeps", value]) == 0
        assert seen[-1]["substeps"] == passed
    assert seen[0]["substeps"] is None
    for bad in ("0", "fast", "-1", "1.5"):
        assert cli.main([*argv, "--substeps", bad]) == 2
        assert f"--substeps must be stable, accurate or a positive integer; got '{bad}'" in (
            capsys.readouterr().err)
    capsys.readouterr()

    def interrupted(configurations, grid, **kwargs):
        raise montecarlo.StudyInterrupted(5, kwargs["checkpoint"])

    monkeypatch.setattr(montecarlo, "study", interrupted)
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    ck = tmp_path / "study_checkpoint.npz"
    assert f"interrupted after 5 road simulations (checkpoint {ck})" in err
    assert err.rstrip().endswith("resume with: jaxmr " + shlex.join([*argv, "--resume"]))


@pytest.mark.parametrize("option, value, message", [
    ("--classes", "B,Z", r"--classes must be a non-empty list of 'A'…'H'; got \['B', 'Z'\]"),
    ("--speeds", "10,fast", r"--speeds must be a comma-separated list; got '10,fast'"),
    ("--speeds", "10,200", r"--speeds must be a non-empty list of speeds in \[0.5, 100\] m/s"),
    ("--design", "missing.json", r"design file not found: missing.json"),
])  # fmt: skip
def test_bad_study_options_exit_2_before_any_work(tmp_path, capsys, monkeypatch, option, value,
                                                  message):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(montecarlo, "study", lambda *a, **k: pytest.fail("study ran"))
    assert cli.main(["study", option, value, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert re.search(message, err), err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("changes, message", [
    ({"pole_length": {"value": 0.5}}, r"pole_length must be a number in \[0.004, 0.01\] m; "
                                      r"got 0.5"),
    ({"cone_angle": {"si_unit": "deg"}}, r"cone_angle must be given in rad; got unit 'deg'"),
    ({"max_current": {"value": "2"}}, r"max_current must be a number"),
])  # fmt: skip
def test_read_design_names_the_file_and_the_bad_entry(tmp_path, changes, message):
    path = _design_json(tmp_path / "d.json", **changes)
    with pytest.raises(design.study.DesignFileError, match=rf"design file {path}: {message}"):
        design.study.read_design(path)
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(design.study.DesignFileError, match="is not readable JSON"):
        design.study.read_design(tmp_path / "bad.json")
    (tmp_path / "other.json").write_text('{"parameters": {"cylinder_gap": {}}}')
    with pytest.raises(design.study.DesignFileError, match=r"missing \['cone_angle'"):
        design.study.read_design(tmp_path / "other.json")


def test_run_study_counts_roads_in_its_bar_and_checkpoints_them(tmp_path, capsys):
    grid = mr.RoadGrid(classes=("C",), speeds=(20.0,), realisations=3, duration=0.5, dt=1e-3)
    pairs = {"a": (mr.dampers.Linear(damping=1000.0), None), "b": (mr.dampers.Linear(), None)}
    ck = tmp_path / "study_checkpoint.npz"
    result = design.study.run_study(pairs, grid, checkpoint=ck)
    err = capsys.readouterr().err
    assert "jaxmr study: 100%" in err and "6/6" in err and "road" in err
    assert result.configurations == ("a", "b") and ck.exists()
    again = design.study.run_study(pairs, grid, progress=False, checkpoint=ck, resume=True)
    for name in pairs:
        for m in montecarlo.METRICS:
            np.testing.assert_array_equal(again.samples[name][m], result.samples[name][m])


# ---------------------------------------------------------------------------------------
# figures: error bars, PSD


def test_study_error_bars_are_student_t_clipped_at_zero_and_captioned():
    grid = mr.RoadGrid(classes=("C",), speeds=(10.0, 20.0), realisations=2)
    x = np.array([[[1.0, 3.0], [0.1, 0.2]]])  # two roads per cell
    stats_ = {m: montecarlo.sample_statistics(x, 0.95) for m in montecarlo.METRICS}
    result = montecarlo.StudyResult(("p",), grid, 0.95, {"p": dict.fromkeys(stats_, x)},
                                    {"p": stats_}, {"p": 1}, 1)  # fmt: skip
    mean, lower, upper = design.report.study_error_bars(result, "p", "vdv")
    half = stats.t.ppf(0.975, 1) * np.std(x, axis=-1, ddof=1) / math.sqrt(2)  # 12.7 s/√2
    assert upper == pytest.approx(mean + half, rel=1e-12)
    assert lower.tolist() == [[0.0, 0.0]]  # mean − half < 0 for both cells: clipped
    caption = design.report.study_caption(result)
    assert "n = 2 roads" in caption and "95 % confidence interval of the mean" in caption
    assert "Student t, 1 degree of freedom" in caption and "clipped at 0" in caption
    one = montecarlo.StudyResult(("p",), grid.updated(realisations=1), 0.95, {}, {}, {}, 1)
    assert "no error bars" in design.report.study_caption(one)


def test_study_figure_states_its_bars(tmp_path):
    result = _fake_study({"passive": None}, mr.RoadGrid(realisations=3))
    fig = design.report.plot_study(result, tmp_path / "study.png")
    assert (tmp_path / "study.png").is_file()
    assert "n = 3 roads" in fig._suptitle.get_text()


def test_acceleration_psd_resolves_the_body_mode_from_half_a_hertz():
    dt, rng = 1e-3, np.random.default_rng(0)
    t = np.arange(3001) * dt  # 3 s held-out roads
    phases = rng.uniform(0, 2 * np.pi, (9, 2))
    acc = (np.sin(2 * np.pi * 1.2 * t + phases[:, :1]) +
           0.3 * np.sin(2 * np.pi * 11.8 * t + phases[:, 1:]))  # fmt: skip
    f, p, df = design.report.acceleration_psd(acc, dt)
    assert f[0] >= 0.5 and f[0] < 0.5 + df and f[-1] <= 30.0
    assert df == pytest.approx(1 / 3, rel=1e-3)  # the whole 3 s record (512 samples: 2 Hz)
    assert abs(f[np.argmax(p)] - 1.2) <= df
    _, _, df10 = design.report.acceleration_psd(np.tile(acc, 4)[:, :10_000], dt)
    assert df10 == pytest.approx(0.125)


def test_psd_axes_hold_the_data_that_matter():
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    f = np.linspace(0.5, 30.0, 100)
    curves = {"a": (f, 1e-2 / f**2), "b": (f, np.full_like(f, 1e-16))}
    design.report.plot_psd(ax, curves, modes=(1.24, 11.8))
    assert ax.get_xlim() == pytest.approx((0.5, 30.0))
    top = 1e-2 / 0.25
    assert ax.get_ylim() == pytest.approx((top * 1e-4, 2 * top))
    assert [text.get_text().strip() for text in ax.texts] == ["body mode 1.2 Hz",
                                                              "wheel hop 12 Hz"]  # fmt: skip
