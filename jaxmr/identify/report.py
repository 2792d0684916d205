"""The outputs of an identification: the fitted parameters as JSON and a figure of the
measured against the fitted force–displacement loops (`jaxmr identify`)."""

from __future__ import annotations

import json
import pathlib

import numpy as np

from .loss import model_forces


def _plain(value):
    arr = np.asarray(value, dtype=np.float64)
    return float(arr) if arr.ndim == 0 else arr.tolist()


def result_dict(result, histories, *, model_name="") -> dict:
    """The fit as a JSON-ready dict: model, fitted parameters (SI, the fields' units),
    standard errors, correlations, MSE [N²], NRMSE overall and per history, starts."""
    unc = result.uncertainty
    out = {
        "model": model_name or type(result.model).__name__,
        "parameters": {n: _plain(v) for n, v in result.params.items()},
        "bounds": {label: [float(lo), float(hi)] for label, lo, hi in
                   zip(result.space.labels(), result.space.low, result.space.high,
                       strict=True)},  # fmt: skip
        "mse_N2": result.loss,
        "nrmse": result.nrmse,
        "nrmse_per_history": {h.name: e for h, e in
                              zip(histories, result.nrmse_per_history, strict=True)},  # fmt: skip
        "starts": {"count": len(result.start_losses), "converged": result.converged,
                   "mse_N2": [float(v) for v in result.start_losses],
                   "spread": {n: _plain(v) for n, v in result.spread.items()}},  # fmt: skip
    }
    if unc is not None:
        out["standard_errors"] = {n: _plain(v) for n, v in unc.standard_errors.items()}
        out["correlation"] = {"labels": list(unc.labels), "matrix": unc.correlation.tolist()}
        out["residual_std_N"] = unc.residual_std
    return out


def write_json(path, result, histories, *, model_name="") -> None:
    """Write `result_dict` to `path`."""
    text = json.dumps(result_dict(result, histories, model_name=model_name), indent=2)
    pathlib.Path(path).write_text(text + "\n")


def plot_loops(path, result, histories, engines) -> bool:
    """Measured (points) and fitted (lines) force [N] against displacement [mm], one panel
    per history, written to `path` (PNG). Returns False, writing nothing, without
    matplotlib."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return False
    fitted = model_forces(result.model, histories, engines)
    n = len(histories)
    fig = Figure(figsize=(4.0 * min(n, 4), 3.4 * ((n + 3) // 4)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots((n + 3) // 4, min(n, 4), squeeze=False).ravel()
    for ax, h, f, e in zip(axes, histories, fitted, result.nrmse_per_history, strict=False):
        ax.plot(1e3 * h.x, h.force, ".", ms=2, color="0.6", label="measured")
        ax.plot(1e3 * h.x, np.asarray(f), "-", lw=1.2, color="C0", label="fitted")
        ax.set_title(f"{h.name}: NRMSE {e:.3g}", fontsize=9)
        ax.set_xlabel("displacement [mm]")
        ax.set_ylabel("force [N]")
    axes[0].legend(fontsize=8)
    fig.savefig(path, dpi=120)
    return True
