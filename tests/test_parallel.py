"""Batch-axis parallelism (`jaxmr.parallel`): padding, the batch map with and without a
mesh, and the design loss and gradient sharded over 4 forced CPU devices against the
unsharded ones and a finite difference."""

import json
import subprocess
import sys
import textwrap

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import design, parallel

from .helpers import forced_cpu_devices_env


def test_pad_batch_repeats_the_last_element():
    tree = {"a": jnp.arange(15.0).reshape(5, 3), "b": jnp.arange(5)}
    padded, n = parallel.pad_batch(tree, 4)
    assert n == 5
    assert padded["a"].shape == (8, 3) and padded["b"].shape == (8,)
    np.testing.assert_array_equal(padded["a"][:5], tree["a"])
    np.testing.assert_array_equal(padded["a"][5:], jnp.broadcast_to(tree["a"][4], (3, 3)))
    np.testing.assert_array_equal(padded["b"], [0, 1, 2, 3, 4, 4, 4, 4])
    same, n = parallel.pad_batch(tree, 5)
    assert same is tree and n == 5
    with pytest.raises(ValueError, match="multiple"):
        parallel.pad_batch(tree, 0)
    with pytest.raises(ValueError, match="leading size"):
        parallel.pad_batch({"a": jnp.zeros(3), "b": jnp.zeros(4)}, 2)
    with pytest.raises(ValueError, match="leading batch axis"):
        parallel.pad_batch(jnp.float64(1.0), 2)


def test_batch_mesh():
    mesh = parallel.batch_mesh()
    assert mesh.axis_names == (parallel.AXIS,)
    assert mesh.axis_types == (jax.sharding.AxisType.Auto,)
    assert mesh.size == jax.device_count()
    with pytest.raises(ValueError, match="devices"):
        parallel.batch_mesh([])


class _Shared(eqx.Module):
    weight: jax.Array
    power: int = eqx.field(static=True)
    scale: float = 2.0  # a non-array leaf, closed over


def _element(x, shared, offset):
    return {"y": shared.scale * jnp.sin(shared.weight * x) ** shared.power + offset}


@pytest.mark.parametrize("mesh", [None, "one device"])
def test_batch_map_is_vmap_and_differentiates_shared_arguments(mesh):
    mesh = None if mesh is None else parallel.batch_mesh(jax.devices()[:1])
    xs = jnp.linspace(0.1, 1.0, 5)
    shared = _Shared(weight=jnp.asarray(1.3), power=3)

    @eqx.filter_jit
    def loss(s, offset):
        return jnp.mean(parallel.batch_map(_element, mesh)(xs, s, offset)["y"])

    def reference(s, offset):
        return jnp.mean(jax.vmap(lambda x: _element(x, s, offset))(xs)["y"])

    offset = jnp.asarray(0.25)
    assert float(loss(shared, offset)) == pytest.approx(float(reference(shared, offset)), 1e-14)
    g = eqx.filter_jit(eqx.filter_grad(loss))(shared, offset)
    g_ref = eqx.filter_grad(reference)(shared, offset)
    assert float(g.weight) == pytest.approx(float(g_ref.weight), rel=1e-13)


def test_default_problem_rejects_a_bad_sharded_option():
    with pytest.raises(ValueError, match="sharded"):
        design.default_problem(sharded="yes")


def _run_on_4_devices(script, *modes, fast_compile=False):
    """Run `script` (Python source; argv[1] = mode) in one subprocess per mode with 4
    forced CPU devices, in parallel; return {mode: the JSON it printed after RESULT}."""
    env = forced_cpu_devices_env(4, fast_compile=fast_compile)
    pipe = subprocess.PIPE
    start = lambda mode: subprocess.Popen(
        [sys.executable, "-c", script, mode], env=env, text=True, stdout=pipe, stderr=pipe
    )
    procs = {mode: start(mode) for mode in modes}
    res = {}
    try:
        for mode, proc in procs.items():
            stdout, stderr = proc.communicate(timeout=600)
            assert proc.returncode == 0, stderr[-4000:]
            line = [x for x in stdout.splitlines() if x.startswith("RESULT ")][-1]
            res[mode] = json.loads(line[len("RESULT ") :])
    finally:
        for proc in procs.values():
            proc.kill()
    return res


_HEADER = textwrap.dedent(
    """
    import json, sys
    import jax
    jax.config.update("jax_enable_x64", True)
    jax.config.update("jax_numpy_rank_promotion", "raise")
    jax.config.update("jax_numpy_dtype_promotion", "strict")
    import equinox as eqx
    import jax.numpy as jnp
    import numpy as np
    import jaxmr as mr
    from jaxmr import design, parallel

    mode = sys.argv[1]
    assert jax.device_count() == 4, jax.devices()
    """
)

# A comfort loss of 6 roads (padded to 8) simulated with a hysteretic damper and skyhook,
# its gradient with respect to a damper and a controller parameter through the sharded
# batch map, against the same loss unsharded, in one process; and a toy batch map with
# vmap over its shared argument.
_SIMULATE = _HEADER + textwrap.dedent(
    """
    keys = jax.random.split(jax.random.key(2), 6)
    roads = jax.vmap(lambda k: mr.roads.iso8608("C", speed=20.0, duration=0.5, dt=1e-3,
                                                key=k))(keys)
    car, base = mr.QuarterCar(), mr.hysteresis.Bingham()
    sky = mr.control.Controller(mr.control.Skyhook(gain=20.0), max_current=2.0)
    n_sub = mr.stable_substeps(car, base, 1e-3, sky)

    def one(road, damper, ctrl):
        return mr.simulate(car, damper, road, ctrl, engine=mr.engines.RK4Scan(n_sub),
                           save=False)

    def loss(p, mesh):
        damper = eqx.tree_at(lambda d: d.c0_a, base, p[0])
        ctrl = eqx.tree_at(lambda c: c.law.gain, sky, p[1])
        out = parallel.batch_map(one, mesh)(roads, damper, ctrl)
        return jnp.mean(out.weighted_rms_acceleration + out.tyre_load_ratio)

    mesh = parallel.batch_mesh()
    p = jnp.array([1400.0, 20.0])
    a = eqx.filter_jit(jax.value_and_grad(loss))(p, mesh)
    b = eqx.filter_jit(jax.value_and_grad(loss))(p, None)
    xs = jnp.linspace(0.1, 1.0, 6)
    def toy(w, mesh):
        ys = parallel.batch_map(lambda x, w: jnp.sin(w[0] * x) * w[1], mesh)(xs, w)
        return jnp.mean(ys ** 2)
    w = jnp.array([1.3, 0.7])
    ta = eqx.filter_jit(jax.value_and_grad(toy))(w, mesh)
    tb = eqx.filter_jit(jax.value_and_grad(toy))(w, None)
    ws = jnp.stack([w, 2.0 * w])
    va = eqx.filter_jit(jax.vmap(lambda w: toy(w, mesh)))(ws)
    vb = eqx.filter_jit(jax.vmap(lambda w: toy(w, None)))(ws)
    print("RESULT " + json.dumps({
        "loss": [float(a[0]), float(b[0])],
        "grad": [[float(x) for x in a[1]], [float(x) for x in b[1]]],
        "toy": [float(abs(ta[0] - tb[0]) / abs(tb[0])),
                float(jnp.max(jnp.abs(ta[1] - tb[1])) / jnp.max(jnp.abs(tb[1]))),
                float(jnp.max(jnp.abs(va - vb) / jnp.abs(vb)))]}))
    """
)


def test_sharded_simulation_loss_and_gradient_match_unsharded():
    res = _run_on_4_devices(_SIMULATE, "both")["both"]
    (la, lb), (ga, gb) = res["loss"], np.asarray(res["grad"])
    print(
        f"sharded vs unsharded: loss {abs(la - lb) / abs(lb):.2e}, gradient "
        f"{np.max(np.abs(ga - gb) / np.abs(gb)):.2e}, batch map {res['toy']} (relative)"
    )
    assert la == pytest.approx(lb, rel=1e-13)
    assert np.all(np.isfinite(gb)) and np.all(np.abs(gb) > 0)
    np.testing.assert_allclose(ga, gb, rtol=1e-12)
    assert max(res["toy"]) < 1e-13


# The design problem itself on 4 forced CPU devices: 1 class × 2 speeds × 3 realisations =
# 6 roads of 0.5 s, padded to 8. One process evaluates it sharded (the default with several
# devices), one unsharded, in parallel; each prints its loss, comfort, constraints and
# gradient and the report's comparison on its 6 roads; the sharded one also checks the
# gradient against a central difference and that optimiser steps (the NDS-MRD's, then the
# conventional baseline's) trace the loss and gradient no more.
_DESIGN = _HEADER + textwrap.dedent(
    """
    grid = design.RoadGrid(classes=("C",), speeds=(10.0, 25.0), realisations=3, duration=0.5)
    problem = design.default_problem(grid, sharded=None if mode == "sharded" else False)
    assert problem.sharded == (mode == "sharded")
    assert problem.roads.t.shape[0] == 6
    n = problem.init_params.shape[0]
    u = problem.init_params + 0.2 * jnp.sin(jnp.arange(n, dtype=float))
    loss, j, g, grad = design.loss_and_grad(problem, u)
    out = {"loss": float(loss), "comfort": float(j), "j0": float(problem.reference_comfort),
           "g": {k: float(v) for k, v in g.items()}, "grad": [float(x) for x in grad]}
    if mode == "sharded":
        d = np.random.default_rng(1).normal(size=n)
        d = jnp.asarray(d / np.linalg.norm(d))
        h = 1e-6 * float(jnp.linalg.norm(u))
        f = lambda x: float(design.loss_and_grad(problem, x)[0])
        out["fd"] = (f(u + h * d) - f(u - h * d)) / (2 * h)
        out["directional"] = float(jnp.dot(grad, d))
        # optimiser steps reuse the compiled loss and gradient: the sharded gradient comes
        # back replicated over the mesh, and a step that passed it on would trace again
        traces = []
        def listener(event, duration, fun_name=None, **kwargs):
            if event == "/jax/core/compile/jaxpr_trace_duration" and fun_name == "loss_and_grad":
                traces.append(duration)
        jax.monitoring.register_event_duration_secs_listener(listener)
        design.optimize(problem, steps=3, progress=False)
        # nor does the conventional baseline: its geometry is held, its structure the same
        design.optimize(design.conventional_problem(problem), steps=2, progress=False)
        jax.monitoring.unregister_event_duration_listener(listener)
        out["optimize_traces"] = len(traces)
    # the report's comparison, sharded like the loss (6 roads padded to 8) or not
    table, _ = design.report.compare(problem, u, problem.roads)
    out["compare"] = {name: row["comfort_per_road"] for name, row in table.items()}
    print("RESULT " + json.dumps(out))
    """
)


@pytest.mark.slow
def test_sharded_design_loss_and_gradient_match_unsharded():
    # slow (two processes each compiling the design gradient, ≈ 80 s on 2 cores): the
    # default run checks the same sharded batch map on a simulation loss above
    res = _run_on_4_devices(_DESIGN, "sharded", "unsharded", fast_compile=True)
    a, b = res["sharded"], res["unsharded"]
    rel = lambda x, y: abs(x - y) / abs(y)
    ga, gb = np.asarray(a["grad"]), np.asarray(b["grad"])
    print(f"sharded vs unsharded: loss {rel(a['loss'], b['loss']):.2e}, comfort "
          f"{rel(a['comfort'], b['comfort']):.2e}, J0 {rel(a['j0'], b['j0']):.2e}, gradient "
          f"{np.max(np.abs(ga - gb)) / np.max(np.abs(gb)):.2e} (relative); directional "
          f"derivative {a['directional']:.10g} vs central difference {a['fd']:.10g}")  # fmt: skip
    for key in ("j0", "loss", "comfort"):
        assert rel(a[key], b[key]) < 1e-12, (key, a[key], b[key])
    for key, value in b["g"].items():
        assert abs(a["g"][key] - value) < 1e-12 * max(1.0, abs(value)), key
    assert np.all(np.isfinite(gb)) and np.max(np.abs(gb)) > 0
    assert np.max(np.abs(ga - gb)) < 1e-12 * np.max(np.abs(gb)), (ga, gb)
    assert a["directional"] == pytest.approx(a["fd"], rel=2e-4, abs=1e-7)
    assert a["optimize_traces"] == 0  # 3 + 2 sharded optimiser steps, no new trace
    assert a["compare"].keys() == b["compare"].keys()
    for name, per_road in b["compare"].items():
        assert len(per_road) == 6
        np.testing.assert_allclose(a["compare"][name], per_road, rtol=1e-12, err_msg=name)
