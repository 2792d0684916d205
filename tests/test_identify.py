"""Parameter identification (`jaxmr.identify`): the CSV reader's checks, the bounded
space, the loss gradient against finite differences, multi-start under vmap, synthetic
recovery within the reported standard errors, polynomial current laws and the command."""

import json

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from helpers import assert_grad_matches_fd

import jaxmr as mr
from jaxmr import cli, identify
from jaxmr.identify.fit import _objective
from jaxmr.identify.loss import engines_for, force_variance, model_forces

STATELESS = mr.engines.RK4Scan(substeps=1)


def _bingham_histories(model, currents, noise=0.0, seed=0):
    m = mr.rig.sine_motion(0.004, 2.0, 1.0, 4e-3)
    return identify.synthetic(model, m, currents, noise=noise, seed=seed, engine=STATELESS)


# ------------------------------------------------------------------ data


def test_csv_round_trip(tmp_path):
    h = _bingham_histories(mr.hysteresis.Bingham(), [1.0])[0]
    path = tmp_path / "loop.csv"
    identify.write_csv(path, h)
    back = identify.read_csv(path)
    assert back.name == "loop.csv" and back.size == h.size
    for a in ("t", "x", "v", "current", "force"):
        np.testing.assert_allclose(getattr(back, a), getattr(h, a), rtol=1e-11, atol=1e-14)
    # renamed columns, no velocity (finite difference), extra columns ignored
    (tmp_path / "b.csv").write_text(
        "Time, x_m, F_N, I_A, note\n" + "".join(f"{0.1 * k},{0.01 * k * k},{k},0.5,z\n"
                                                for k in range(6))  # fmt: skip
    )
    names = {"displacement": "x_m", "force": "F_N", "current": "I_A"}
    b = identify.read_csv(tmp_path / "b.csv", columns=names)
    np.testing.assert_allclose(b.v, 0.2 * np.arange(6) * 1.0, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(b.current, 0.5)


@pytest.mark.parametrize(
    "text, message",
    [
        ("time,displacement,force\n0,0,0\n", "missing column(s) current"),
        ("time,displacement,force,current\n" + "0,0,0,0\n0.2,0,0,0\n0.1,0,0,0\n0.3,0,0,0\n",
         "time must be strictly increasing; row 2"),
        ("time,displacement,force,current\n" + "0,0,0,0\n0.1,0,nan,0\n0.2,0,0,0\n0.3,0,0,0\n",
         "force has 1 NaN"),
        ("time,displacement,force,current\n0,0,0,0\n0.1,0,0,0\n", "at least 4 samples"),
        ("time,displacement,force,current\n0,0,x,0\n", "'x' is not a number"),
        ("", "empty file"),
    ],
)  # fmt: skip
def test_csv_errors(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        identify.read_csv(path)


def test_from_arrays_errors():
    t = np.linspace(0.0, 1.0, 10)
    with pytest.raises(ValueError, match="force has 9 samples"):
        identify.from_arrays(t, t, t[:9], 0.0)
    with pytest.raises(ValueError, match=r"displacement has 5 NaN .*, first at row 5"):
        identify.from_arrays(t, np.where(t > 0.5, np.nan, t), t, 0.0)
    with pytest.raises(ValueError, match="non-empty sequence"):
        identify.fit(mr.hysteresis.Bingham(), [], ("c0_a",))


# ------------------------------------------------------------------ space


def test_space_maps_into_the_box_and_back():
    model = mr.hysteresis.SpencerBoucWen.spencer1997()
    space = identify.ParameterSpace.build(model, ("c0_a", "x0", "beta"),
                                          {"x0": (-0.2, 0.3), "beta": (-4e6, 4e6)})  # fmt: skip
    np.testing.assert_array_equal(space.log, [1.0, 0.0, 0.0])  # a decade each side: log
    theta = np.array([2100.0, 0.143, -1e6])
    np.testing.assert_allclose(space.to_physical(space.to_unconstrained(theta)), theta,
                               rtol=1e-12)  # fmt: skip
    inside = space.to_physical(jnp.array([-40.0, 40.0, 0.0]))
    tol = 1e-12 * np.abs(space.high)  # exp(log(low)) is low to rounding
    assert np.all(inside >= space.low - tol) and np.all(inside <= space.high + tol)
    fitted = space.set(model, jnp.asarray(theta))
    assert float(fitted.beta) == -1e6  # outside the passive region: searched when asked
    mount = identify.ParameterSpace.build(mr.dampers.ElastomerMount(), ("alpha", "A"))
    assert mount.size == 10 and mount.labels()[:2] == ["alpha[0]", "alpha[1]"]
    with pytest.raises(ValueError, match="x0 = .* no default bounds|k0 = 0.0 has no default"):
        identify.ParameterSpace.build(mr.hysteresis.BoucWen(), ("k0",))
    with pytest.raises(ValueError, match="has no field 'nope'"):
        identify.ParameterSpace.build(model, ("nope",))
    with pytest.raises(ValueError, match="not in params"):
        identify.ParameterSpace.build(model, ("c0_a",), {"k0": (0.0, 1.0)})
    with pytest.raises(ValueError, match="low < high"):
        identify.ParameterSpace.build(model, ("c0_a",), {"c0_a": (2.0, 1.0)})


# ------------------------------------------------------------------ loss gradient


def test_loss_gradient_matches_finite_differences():
    truth = mr.hysteresis.BoucWen(gamma=3e5, beta=1e5)
    m = mr.rig.sine_motion(0.003, 2.0, 0.5, 5e-3)
    engine = mr.engines.RK4Scan(substeps=4)
    h = mr.rig.prescribed_motion(truth, m.t, m.x, 0.5, v=m.v, engine=engine)
    data = [identify.from_history(h, force=np.asarray(h.force) * 1.05 + 3.0)]
    start = mr.hysteresis.BoucWen(c0_a=1000.0, alpha_a=2e5, gamma=4e5, beta=2e5)
    space = identify.ParameterSpace.build(start, ("c0_a", "alpha_a", "gamma", "beta"),
                                          {"beta": (-5e5, 5e5)})  # fmt: skip
    engines = engines_for(data, engine)
    f = lambda u: _objective(u, space, start, data, engines, force_variance(data))
    # off the box centres (u = 0 there, and the helper's step is relative to u)
    u0 = space.to_unconstrained(np.asarray(space.get(start))) + np.array([0.3, -0.4, 0.5, 0.2])
    g, _ = assert_grad_matches_fd(f, u0, rtol=1e-5, atol=1e-9)
    assert np.all(np.abs(g) > 0)


def test_model_forces_batches_equal_grids_and_keeps_the_order():
    """Histories of one length and engine run as one vmapped rig run: each force equals
    that history's own `prescribed_motion`, in the order given, with a history of
    another length and one with another engine in between (Dahl: a model with state)."""
    model = mr.hysteresis.Dahl()
    short = _bingham_histories(model, [0.5, 1.5])
    m = mr.rig.sine_motion(0.004, 2.0, 1.5, 4e-3)
    long = identify.synthetic(model, m, [1.0], engine=STATELESS)
    histories = [short[0], long[0], short[1], short[0]]
    engines = [STATELESS, STATELESS, STATELESS, mr.engines.RK4Scan(substeps=2)]
    got = model_forces(model, histories, engines)
    for f, h, e in zip(got, histories, engines, strict=True):
        ref = mr.rig.prescribed_motion(model, h.t, h.x, h.current, v=h.v, engine=e,
                                       throw=False).force  # fmt: skip
        np.testing.assert_allclose(f, ref, rtol=1e-12, atol=1e-9)
    assert got[0].shape == got[2].shape != got[1].shape
    assert not np.allclose(got[0], got[2])  # two currents, two forces
    assert not np.array_equal(got[0], got[3])  # one more sub-step, another engine


# ------------------------------------------------------------------ fits


def test_multistart_under_vmap_finds_the_truth():
    truth = mr.hysteresis.Bingham(f_c_a=150.0, f_c_b=500.0, c0_a=1800.0)
    data = _bingham_histories(truth, [0.0, 1.0])
    start = mr.hysteresis.Bingham(f_c_a=50.0, f_c_b=900.0, c0_a=700.0)
    res = identify.fit(start, data, ("f_c_a", "f_c_b", "c0_a"), steps=150, polish=20,
                       multistart=4, key=jax.random.key(1), engine=STATELESS,
                       progress=False)  # fmt: skip
    assert res.history.shape == (170, 4) and res.start_losses.shape == (4,)
    assert res.start_params["c0_a"].shape == (4,)
    assert res.converged == 4  # every start reaches the optimum
    for name, value in (("f_c_a", 150.0), ("f_c_b", 500.0), ("c0_a", 1800.0)):
        np.testing.assert_allclose(res.params[name], value, rtol=1e-5)
        np.testing.assert_allclose(res.start_params[name], value, rtol=1e-3)
        assert res.spread[name] < 1e-3 * value
    assert res.nrmse < 1e-6 and res.history[-1].max() < 1e-3 * res.history[0].max()
    assert isinstance(res.model, mr.hysteresis.Bingham) and float(res.model.f_c_a) > 149


def test_polynomial_current_law_joint_fit():
    base = mr.hysteresis.Bingham(f_c_b=0.0)
    truth = identify.CurrentPolynomial(base=base, names=("f_c_a",),
                                       coefficients=[[100.0, 300.0, -80.0]])  # fmt: skip
    data = _bingham_histories(truth, [0.0, 0.5, 1.0, 1.5], noise=0.02)
    start = identify.CurrentPolynomial.from_model(base, ("f_c_a",), degree=2)
    np.testing.assert_array_equal(start.coefficients, [[126.0, 0.0, 0.0]])
    res = identify.fit(start, data, ("coefficients",),
                       {"coefficients": (np.array([[0.0, -1e3, -1e3]]), 1e3)}, steps=200,
                       polish=20, multistart=2, engine=STATELESS, progress=False)  # fmt: skip
    se = res.uncertainty.standard_errors["coefficients"]
    assert np.all(np.abs(res.params["coefficients"] - [[100.0, 300.0, -80.0]]) < 4 * se)
    assert np.all(se < [[10.0, 30.0, 20.0]])
    np.testing.assert_allclose(res.model.values(1.0), [320.0], rtol=0.05)


def test_spencer_recovery_with_noise_within_standard_errors():
    truth = mr.hysteresis.SpencerBoucWen.spencer1997()
    engine = mr.engines.RK4Scan(substeps=8)  # 0.31 ms sub-steps: stable at 5 mm, 2 Hz
    m = mr.rig.sine_motion(0.005, 2.0, 1.0, 2.5e-3)
    data = identify.synthetic(truth, m, (0.0, 1.5), noise=0.02, seed=3, engine=engine)
    names = ("c0_a", "alpha_a", "alpha_b")
    start = eqx.tree_at(lambda s: [s.c0_a, s.alpha_a, s.alpha_b], truth,
                        [np.float64(2800.0), np.float64(1e4), np.float64(9e4)])  # fmt: skip
    res = identify.fit(start, data, names, steps=10, polish=20, multistart=1,
                       engine=engine, progress=False)  # fmt: skip
    unc = res.uncertainty
    assert 0.015 < res.nrmse < 0.025  # the 2 % noise, nothing more
    for name in names:
        err = (res.params[name] - float(getattr(truth, name))) / unc.standard_errors[name]
        assert abs(err) < 4.0, (name, res.params[name], unc.standard_errors[name])
        assert unc.standard_errors[name] < 0.05 * float(getattr(truth, name))
    np.testing.assert_allclose(np.diag(unc.correlation), 1.0, rtol=1e-12)
    assert np.all(np.abs(unc.correlation) <= 1.0 + 1e-12)
    assert unc.labels == names and unc.dof == sum(h.size for h in data) - 3


# ------------------------------------------------------------------ command


def test_identify_command_quick(tmp_path, capsys):
    truth = mr.hysteresis.Bingham(f_c_a=150.0, f_c_b=500.0, c0_a=1800.0)
    files = []
    for k, h in enumerate(_bingham_histories(truth, [0.0, 1.0], noise=0.02)):
        files.append(str(tmp_path / f"loop{k}.csv"))
        identify.write_csv(files[-1], h)
    out = tmp_path / "out"
    rc = cli.main(["identify", *files, "--model", "bingham", "--quick", "--out", str(out),
                   "--no-progress"])  # fmt: skip
    assert rc == 0
    report = json.loads((out / "identify.json").read_text())
    assert set(report["parameters"]) == {"f_c_a", "f_c_b", "c0_a"}
    assert set(report["nrmse_per_history"]) == {"loop0.csv", "loop1.csv"}
    assert report["starts"]["count"] == 2 and len(report["correlation"]["matrix"]) == 3
    assert (out / "identify.png").stat().st_size > 1000
    assert "NRMSE" in capsys.readouterr().out
    bad = tmp_path / "bad.csv"
    bad.write_text("time,force\n0,0\n")
    assert cli.main(["identify", str(bad), "--out", str(out)]) == 2
    assert "missing column(s) displacement, current" in capsys.readouterr().err
    assert cli.main(["identify", files[0], "--model", "bingham", "--params", "f_c_a,nope"]) == 2
    assert "Bingham has no field 'nope'" in capsys.readouterr().err
