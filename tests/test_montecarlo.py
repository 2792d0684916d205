"""Monte Carlo studies (`jaxmr.montecarlo`): statistics against direct simulation,
the realisation count, sharded vs unsharded batches, argument checks and the outputs."""

import json
import subprocess
import sys
import textwrap

import equinox as eqx
import jax
import numpy as np
import pytest
from scipy import stats

import jaxmr
from jaxmr import montecarlo
from jaxmr.dampers import Linear
from jaxmr.engines import RK4Scan
from jaxmr.road_grid import RoadGrid, synthesise

from .helpers import forced_cpu_devices_env

CLASSES = ("B", "D")
SPEEDS = (10.0, 25.0)
R = 3
DURATION = 1.0
DT = 1e-3


@pytest.fixture(scope="module")
def configurations():
    nds, skyhook = montecarlo.nds_skyhook()
    return {
        "passive": (Linear(damping=montecarlo.PASSIVE_DAMPING), None),
        "nds": (nds.tabulated(n_travel=9, n_current=6), skyhook),
    }


@pytest.fixture(scope="module")
def result(configurations):
    return jaxmr.study(configurations, classes=CLASSES, speeds=SPEEDS, realisations=R,
                       duration=DURATION, dt=DT, seed=3, sharded=False)  # fmt: skip


def test_statistics_match_direct_simulation(result, configurations):
    vehicle = jaxmr.QuarterCar()
    assert result.grid == RoadGrid(CLASSES, SPEEDS, R, DURATION, DT, seed=3)
    assert (result.classes, result.speeds, result.realisations) == (CLASSES, SPEEDS, R)
    batch = result.grid.roads()
    for name, (damper, ctrl) in configurations.items():
        n_sub = result.substeps[name]
        assert n_sub == jaxmr.stable_substeps(vehicle, damper, DT, ctrl)
        run = eqx.filter_jit(lambda r, d=damper, c=ctrl, n=n_sub: jaxmr.simulate(
            vehicle, d, r, c, engine=RK4Scan(n), save=False))  # fmt: skip
        per_road = {m: [] for m in montecarlo.METRICS}
        for k in range(batch.t.shape[0]):
            out = run(jax.tree_util.tree_map(lambda x, k=k: x[k], batch))
            for m in montecarlo.METRICS:
                per_road[m].append(float(getattr(out, m)))
        for m in montecarlo.METRICS:
            x = np.asarray(per_road[m]).reshape(len(CLASSES), len(SPEEDS), R)
            np.testing.assert_allclose(result.samples[name][m], x, rtol=1e-10, atol=0)
            st = result.statistics[name][m]
            np.testing.assert_allclose(st["mean"], x.mean(-1), rtol=1e-10)
            np.testing.assert_allclose(st["std"], x.std(-1, ddof=1), rtol=1e-9)
            np.testing.assert_allclose(st["p50"], np.median(x, -1), rtol=1e-10)
            np.testing.assert_allclose(st["p5"], np.percentile(x, 5, -1), rtol=1e-10)
            np.testing.assert_allclose(st["p95"], np.percentile(x, 95, -1), rtol=1e-10)
            t = stats.t.ppf(0.975, R - 1)
            np.testing.assert_allclose(st["half_width"], t * x.std(-1, ddof=1) / np.sqrt(R),
                                       rtol=1e-9)  # fmt: skip
            assert np.all(np.isfinite(x)) and np.all(x > 0)
    # rougher roads shake more (class D vs B, passive, every speed)
    wk = result.stat("passive", "weighted_rms_acceleration")
    assert np.all(wk[1] > wk[0])


def test_realisations_needed(result):
    z = stats.norm.ppf(0.975)
    for m in montecarlo.METRICS:
        s = result.stat("nds", m, "std")
        w = 0.1 * float(np.median(s))
        n = result.realisations_needed(m, w)["nds"]
        np.testing.assert_array_equal(n, np.maximum(np.ceil((z * s / w) ** 2), 1))
        widths = w * np.array([0.25, 0.5, 1.0, 2.0, 4.0])
        counts = np.stack([result.realisations_needed(m, x)["nds"] for x in widths])
        assert np.all(np.diff(counts, axis=0) <= 0)  # wider interval, fewer roads
        assert np.all(counts[0] >= counts[-1]) and np.any(counts[0] > counts[-1])
    with pytest.raises(ValueError, match="metric"):
        result.realisations_needed("comfort", 0.1)
    with pytest.raises(ValueError, match="half_width"):
        result.realisations_needed("vdv", 0.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"classes": ("B", "Z")}, "classes"),
        ({"classes": ()}, "classes"),
        ({"realisations": 0}, "realisations"),
        ({"realisations": -2}, "realisations"),
        ({"realisations": 2.5}, "realisations"),
        ({"speeds": (10.0, -1.0)}, "speeds"),
        ({"duration": 0.0}, "duration"),
        ({"dt": -1e-3}, "dt"),
        ({"confidence": 1.0}, "confidence"),
        ({"sharded": "yes"}, "sharded"),
        ({"seed": 1.5}, "seed"),
    ],
)
def test_bad_arguments(kwargs, name):
    cfg = {"passive": (Linear(damping=1500.0), None)}
    with pytest.raises(ValueError, match=name):
        jaxmr.study(cfg, **kwargs)


def test_grid_arguments_replace_fields_of_the_grid():
    grid = RoadGrid(classes=("c ",), speeds=(20,), realisations=2, duration=1.0, dt=1e-3)
    assert grid.classes == ("C",) and grid.speeds == (20.0,) and grid.shape == (1, 1, 2)
    assert grid.updated(realisations=None, seed=4) == RoadGrid(("C",), (20.0,), 2, 1.0, 1e-3, 4)
    assert montecarlo.default_grid() == RoadGrid(realisations=8, duration=10.0)
    roads = grid.roads()
    assert roads.height.shape == (2, 1001)
    np.testing.assert_allclose(roads.speed, [20.0, 20.0])


def test_bad_configurations():
    with pytest.raises(ValueError, match="configurations"):
        jaxmr.study({})
    with pytest.raises(ValueError, match="configurations"):
        jaxmr.study({"x": Linear(damping=1500.0)})


def test_outputs(result, tmp_path):
    text = result.table()
    assert "passive" in text and "nds" in text and "Wk RMS" in text
    report = result.failure_report()
    n_rows = 2 * len(CLASSES) * len(SPEEDS)
    assert len(text.splitlines()) == 3 + n_rows + (len(report.splitlines()) if report else 0)
    result.to_csv(tmp_path / "s.csv")
    lines = (tmp_path / "s.csv").read_text().splitlines()
    assert lines[0].startswith("configuration,road_class,speed,metric")
    assert len(lines) == 1 + 2 * len(CLASSES) * len(SPEEDS) * len(montecarlo.METRICS)
    result.to_json(tmp_path / "s.json")
    data = json.loads((tmp_path / "s.json").read_text())
    got = data["configurations"]["nds"]["vdv"]["mean"]
    np.testing.assert_allclose(got, result.stat("nds", "vdv"), rtol=1e-12)
    assert np.asarray(data["configurations"]["passive"]["travel_rms"]["samples"]).shape == (
        len(CLASSES), len(SPEEDS), R)  # fmt: skip
    # the failed roads per cell, in the results, the table rows, the CSV rows and the JSON
    assert np.all(result.results["passive"] == "successful")  # no field, no divergence
    assert "failed" in text.splitlines()[1]
    rows = iter(text.splitlines()[3:])
    for name in ("passive", "nds"):
        codes = result.results[name]
        assert codes.shape == (len(CLASSES), len(SPEEDS), R)
        failed = np.sum(codes != "successful", axis=-1)
        np.testing.assert_array_equal(result.failed(name), failed)
        assert data["configurations"][name]["failed"] == failed.tolist()
        assert sum(result.failures(name).values()) == failed.sum()
        for k in failed.ravel():
            assert next(rows).endswith(f" {k}/{R}")
    assert ("FAILED" in text) == (result.failed("nds").sum() > 0)


def test_chunked_study_resumes_from_its_checkpoint_to_the_one_chunk_result(
        result, configurations, tmp_path):  # fmt: skip
    # 12 roads per configuration in chunks of 5 (the last padded from 2): interrupted by
    # Ctrl-C before the second configuration's second chunk, then resumed
    ck, calls = tmp_path / "study.npz", []
    kw = dict(classes=CLASSES, speeds=SPEEDS, realisations=R, duration=DURATION, dt=DT, seed=3,
              sharded=False, chunk=5, checkpoint=ck)  # fmt: skip

    def interrupt(done, total, name):
        calls.append((done, total, name))
        if (done, name) == (17, "nds"):
            raise KeyboardInterrupt

    with pytest.raises(montecarlo.StudyInterrupted) as info:
        jaxmr.study(configurations, progress=interrupt, **kw)
    assert isinstance(info.value, KeyboardInterrupt)
    assert (info.value.roads, info.value.checkpoint) == (17, ck)
    assert calls == [(0, 24, "passive"), (5, 24, "passive"), (10, 24, "passive"),
                     (12, 24, "nds"), (17, 24, "nds")]  # fmt: skip
    calls.clear()
    resumed = jaxmr.study(configurations, progress=lambda *a: calls.append(a), resume=True, **kw)
    assert calls == [(17, 24, "nds"), (22, 24, "nds"), (24, 24, "nds")]  # the 2 chunks left
    assert resumed.substeps == result.substeps and resumed.devices == 1
    for name in configurations:
        np.testing.assert_array_equal(resumed.results[name], result.results[name])
        for m in montecarlo.METRICS:
            np.testing.assert_allclose(resumed.samples[name][m], result.samples[name][m],
                                       rtol=1e-12, atol=0)  # fmt: skip
            np.testing.assert_allclose(resumed.stat(name, m), result.stat(name, m), rtol=1e-12)
    # a checkpoint of other settings, or an unreadable one, is refused naming the file
    with pytest.raises(jaxmr.design.CheckpointError, match="other settings") as info:
        jaxmr.study(configurations, resume=True, **{**kw, "seed": 4})
    assert str(ck) in str(info.value)
    ck.write_bytes(b"not a checkpoint")
    with pytest.raises(jaxmr.design.CheckpointError, match="unreadable"):
        jaxmr.study(configurations, resume=True, **kw)


def test_chunk_size_and_the_grid_cells():
    grid = RoadGrid(realisations=200, duration=10.0, dt=1e-3)
    assert montecarlo.default_chunk(grid) == 2**23 // 10_001 == 838
    assert montecarlo.default_chunk(grid, devices=4) == 840
    small = RoadGrid(classes=("C",), speeds=(20.0,), realisations=3, duration=1.0, dt=1e-3)
    assert montecarlo.default_chunk(small) == 3 and montecarlo.default_chunk(small, 2) == 4
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="chunk"):
            jaxmr.study({"p": (Linear(damping=1500.0), None)}, small, chunk=bad)
    # a slice of the cells synthesises the same roads as that slice of the grid's roads
    grid = RoadGrid(classes=("B", "D"), speeds=(10.0, 30.0), realisations=2, duration=0.5)
    whole = grid.roads()
    cells = grid.cells()
    part = synthesise(*(a[3:7] for a in cells), grid.duration, grid.dt)
    for field in ("height", "velocity", "speed", "t"):
        np.testing.assert_array_equal(getattr(part, field), getattr(whole, field)[3:7])


def test_accurate_engine_is_the_fewest_substeps_within_tolerance_of_the_stable_count(
        configurations):  # fmt: skip
    # the oracle: each candidate engine's metrics on the probe roads by jaxmr.simulate,
    # road by road, against the stable count's
    vehicle = jaxmr.QuarterCar()
    damper, controller = configurations["nds"]
    damper = damper.prepare()
    grid = RoadGrid(classes=("A", "C", "D"), speeds=(10.0, 20.0, 30.0), realisations=3,
                    duration=1.0, dt=2e-3, seed=5)  # fmt: skip
    keys, roughness, speeds = montecarlo.probe_cells(grid)
    # the first two roads of the smoothest, slowest cell and of the roughest, fastest one
    assert roughness.tolist() == [grid.cells()[1][0]] * 2 + [grid.cells()[1][-1]] * 2
    assert speeds.tolist() == [10.0, 10.0, 30.0, 30.0]
    roads = synthesise(keys, roughness, speeds, grid.duration, grid.dt)
    stable = jaxmr.stable_substeps(vehicle, damper, grid.dt, controller)

    def metrics(n):
        run = eqx.filter_jit(jax.vmap(lambda r: jaxmr.simulate(
            vehicle, damper, r, controller, engine=RK4Scan(n), save=False)))  # fmt: skip
        out = run(roads)
        return np.stack([np.asarray(getattr(out, m)) for m in montecarlo.METRICS], -1)

    engine, error = montecarlo.accurate_engine(vehicle, damper, grid, controller)
    n = engine.substeps
    assert 1 <= n < stable and not engine.flat
    reference = metrics(stable)
    measured = np.max(np.abs(metrics(n) - reference) / reference)
    np.testing.assert_allclose(error, measured, rtol=1e-9)
    assert error <= montecarlo.STEP_TOLERANCE
    if n > 1:  # one sub-step fewer is outside the tolerance
        assert np.max(np.abs(metrics(n - 1) - reference) / reference) > montecarlo.STEP_TOLERANCE
    # a tolerance no count below the stable one meets gives the stable engine, error 0
    engine, error = montecarlo.accurate_engine(vehicle, damper, grid, controller,
                                               tolerance=1e-12)  # fmt: skip
    assert (engine.substeps, error) == (stable, 0.0)
    with pytest.raises(ValueError, match="tolerance"):
        montecarlo.accurate_engine(vehicle, damper, grid, controller, tolerance=0.0)
    for bad in (0, "fast", 1.5, True):
        with pytest.raises(ValueError, match="substeps"):
            jaxmr.study(configurations, grid, substeps=bad)


def test_failed_roads_are_counted_named_and_reported():
    # the tabulated field holds currents up to 3 A: a constant 4 A leaves it on every road
    # (the code `field_beyond_fit`), the passive damper has no field to leave
    nds, _ = montecarlo.nds_skyhook()
    over = jaxmr.control.Controller(jaxmr.control.Constant(current=4.0), max_current=5.0)
    cfg = {"passive": (Linear(damping=montecarlo.PASSIVE_DAMPING), None),
           "4 A": (nds.tabulated(n_travel=9, n_current=6), over)}  # fmt: skip
    res = jaxmr.study(cfg, classes=("C",), speeds=(20.0,), realisations=2, duration=1.0,
                      dt=2e-3, sharded=False)  # fmt: skip
    assert res.failed("passive").tolist() == [[0]] and res.failed("4 A").tolist() == [[2]]
    assert res.failures("4 A") == {"field_beyond_fit": 2}
    text = res.table()
    rows = text.splitlines()
    assert rows[3].endswith(" 0/2") and rows[4].endswith(" 2/2")
    assert "FAILED: 2 of 2 roads of '4 A'; the statistics include them:" in text
    assert "field_beyond_fit (2): The damper's field left its fitted range" in text
    assert [r["failed"] for r in res.rows() if r["metric"] == "vdv"] == [0, 2]


_SHARDED = textwrap.dedent(
    """
    import jax
    jax.config.update("jax_enable_x64", True)
    import numpy as np
    import jaxmr
    from jaxmr.dampers import Linear
    assert jax.device_count() == 4, jax.devices()
    cfg = {"passive": (Linear(damping=1500.0), None),
           "stiff": (Linear(damping=3000.0), None)}
    worst = 0.0
    # 2 x 2 x 2 = 8 roads (divides 4), 2 x 1 x 3 = 6 roads (padded to 8)
    for speeds, n in (((10.0, 20.0), 2), ((15.0,), 3)):
        kw = dict(classes=("B", "C"), speeds=speeds, realisations=n, duration=1.0,
                  dt=1e-3, seed=1)
        a = jaxmr.study(cfg, sharded=True, **kw)
        b = jaxmr.study(cfg, sharded=False, **kw)
        assert a.devices == 4 and b.devices == 1
        if n == 2:
            c = jaxmr.study(cfg, sharded=None, **kw)
            assert c.devices == 4
        for name in cfg:
            for m, x in a.samples[name].items():
                y = b.samples[name][m]
                assert x.shape == y.shape == (2, len(speeds), n)
                worst = max(worst, float(np.max(np.abs(x - y) / np.abs(y))))
    print("MAXDIFF", worst)
    assert worst < 1e-10, worst
    """
)


def test_sharded_matches_unsharded():
    env = forced_cpu_devices_env(4)
    out = subprocess.run([sys.executable, "-c", _SHARDED], env=env, check=True,
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert "MAXDIFF" in out.stdout


_SHARDED_TABLE = textwrap.dedent(
    """
    import jax
    jax.config.update("jax_enable_x64", True)
    import numpy as np
    import jaxmr
    from jaxmr import montecarlo
    assert jax.device_count() == 2, jax.devices()
    nds, skyhook = montecarlo.nds_skyhook()
    unprepared = nds.tabulated(n_travel=9, n_current=6)
    prepared = unprepared.prepare()
    assert unprepared.field is not prepared.field  # the table is built by prepare
    # 3 roads: padded to 4 for the 2 devices
    kw = dict(classes=("D",), speeds=(25.0,), realisations=3, duration=1.0, dt=2e-3, seed=3)
    runs = {
        "sharded, unprepared": jaxmr.study({"nds": (unprepared, skyhook)}, sharded=True, **kw),
        "sharded, prepared": jaxmr.study({"nds": (prepared, skyhook)}, sharded=True, **kw),
        "unsharded, unprepared": jaxmr.study({"nds": (unprepared, skyhook)}, sharded=False,
                                             **kw),
    }
    ref = runs["unsharded, unprepared"]
    assert ref.devices == 1
    worst = 0.0
    for label, res in runs.items():
        assert res.devices == (2 if label.startswith("sharded") else 1), label
        assert (res.results["nds"] == ref.results["nds"]).all(), label
        for m, x in res.samples["nds"].items():
            y = ref.samples["nds"][m]
            assert x.shape == y.shape == (1, 1, 3) and np.all(np.isfinite(y))
            worst = max(worst, float(np.max(np.abs(x - y) / np.abs(y))))
    print("MAXDIFF", worst, "RESULTS", ref.results["nds"].ravel().tolist())
    assert worst < 1e-10, worst
    """
)


@pytest.mark.slow
def test_sharded_study_builds_an_unprepared_table_outside_the_shard_map():
    # slow: three compilations of the tabulated NDS-MRD with skyhook (70 s of CPU here).
    # `simulate_batch` prepares the damper before `shard_map` (a table built inside it
    # fails to trace): an unprepared tabulated damper gives the prepared one's result, the
    # unsharded run's too, road by road, result codes included
    env = forced_cpu_devices_env(2)
    out = subprocess.run([sys.executable, "-c", _SHARDED_TABLE], env=env, check=True,
                         capture_output=True, text=True, timeout=600)  # fmt: skip
    print(out.stdout)
    assert "MAXDIFF" in out.stdout
