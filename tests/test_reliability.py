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

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxmr import cli, design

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
    return _FakeProblem(engine=types.SimpleNamespace(substeps=4), sharded=False)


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
import sys, time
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
        cwd=pathlib.Path(__file__).parents[1], env={**os.environ, "JAX_PLATFORMS": "cpu"},
    )  # fmt: skip
    try:
        for line in proc.stdout:
            if line.strip() == "step 3":
                break
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert "Traceback" not in err and last.startswith("jaxmr: interrupted after")
    assert "resume with: jaxmr design --steps 1000 --out" in err and "--resume" in err
    assert (out / "checkpoint.npz").is_file()
