"""Calibrate the NDS-MRD reference geometry to seed 000's measurements.

Seed: `000_671a6a7141e06b7b.txt` (§3.3 magnetic simulation, §4.1 MTS test). Seed 000 gives
no complete geometry, so `jaxmr.dampers.DisplacementSensitive` carries a documented
reference design whose free numbers are fitted here by Levenberg–Marquardt (a damped
Gauss–Newton loop on the exact Jacobian from `jax.jacfwd`) to the measured forces at
0.016 m/s (constant-velocity triangle, ±60 mm stroke):

- 76 N at 0 A in the cylindrical zone (x = 0); 1437 N at 3 A at the stroke end (x = 60 mm);
- the centre-to-end force increase: +36.8 % (0 A), +104.3 % (1 A), +94.3 % (2 A),
  +87.1 % (3 A);
- flux density in the gap at 3 A: ≈ 0.84 T at the centre, ≈ 1.48 T at the stroke end
  (weighted lower: the seed's value is a point probe of an FE model).

Free parameters, each mapped from an unbounded variable into a physical range by the
sigmoid map of `jaxmr.design.BoundedParameters`: cylindrical-zone clearance (0.8–2.5 mm),
end-to-centre clearance ratio at the stroke end (0.2–0.95, which sets the cone angle), wire
diameter (0.25–1.0 mm, hence the turns) and the Coulomb seal friction (20–100 N). The
residuals are relative errors. Run:

    python experiments/nds_mrd_calibration.py [--quick] [--out DIR]

It prints the fitted parameters and the model's values against the targets and writes
`DIR/nds_mrd_calibration.json`.
"""

import argparse
import json
import math
import pathlib

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import jaxmr as mr
from jaxmr.design import BoundedParameters

SPEED = 0.016
CENTRE, END = 0.0, 0.06
FORCE_TARGETS = {(0.0, CENTRE): 76.0, (3.0, END): 1437.0}
GAIN_TARGETS = {0.0: 1.368, 1.0: 2.043, 2.0: 1.943, 3.0: 1.871}
FIELD_TARGETS = {CENTRE: 0.84, END: 1.48}
FIELD_WEIGHT = 0.3

PARAMETERS = BoundedParameters.of(
    cylinder_gap=(0.8e-3, 2.5e-3, "m"),
    end_ratio=(0.2, 0.95, "-"),
    wire_diameter=(0.25e-3, 1.0e-3, "m"),
    friction=(20.0, 100.0, "N"),
)
"""The free parameters: cylindrical-zone clearance, end/centre clearance ratio at the
stroke end, wire diameter, Coulomb seal friction."""


def build(u, base):
    """Damper from the unconstrained parameters `u` (see `PARAMETERS`)."""
    p = PARAMETERS.to_physical(u)
    g = base.gap_profile
    cone_length = g.stroke_half_length - g.cylinder_half_length
    tan_theta = p.cylinder_gap * (1.0 - p.end_ratio) / cone_length
    profile = eqx.tree_at(
        lambda g: (g.cylinder_gap, g.cone_angle),
        base.gap_profile,
        (p.cylinder_gap, jnp.arctan(tan_theta)),
    )
    friction = eqx.tree_at(
        lambda f: (f.coulomb, f.static), base.friction, (p.friction, p.friction * 70.0 / 60.0)
    )
    return eqx.tree_at(
        lambda d: (d.gap_profile, d.wire_diameter, d.friction),
        base,
        (profile, p.wire_diameter, friction),
    )


def model_values(d):
    f = lambda x, i: d.field_force(x, SPEED, i) + d.friction(SPEED)
    forces = {k: f(k[1], k[0]) for k in FORCE_TARGETS}
    gains = {i: f(END, i) / f(CENTRE, i) for i in GAIN_TARGETS}
    fields = {x: jnp.mean(d.pole_flux_density(x, 3.0)) for x in FIELD_TARGETS}
    return forces, gains, fields


def residuals(p, base):
    forces, gains, fields = model_values(build(p, base))
    r = [forces[k] / v - 1.0 for k, v in FORCE_TARGETS.items()]
    r += [gains[i] / v - 1.0 for i, v in GAIN_TARGETS.items()]
    r += [FIELD_WEIGHT * (fields[x] / v - 1.0) for x, v in FIELD_TARGETS.items()]
    return jnp.stack(r)


def levenberg_marquardt(res, jac, p, steps, damping=1e-2):
    """A plain Levenberg–Marquardt loop on jitted residual and Jacobian functions."""
    p = np.asarray(p, dtype=float)
    r = np.asarray(res(p))
    for _ in range(steps):
        j = np.asarray(jac(p))
        a = j.T @ j
        step = np.linalg.solve(a + damping * np.diag(np.diag(a) + 1e-12), -j.T @ r)
        r_new = np.asarray(res(p + step))
        if np.all(np.isfinite(r_new)) and r_new @ r_new < r @ r:
            p, r, damping = p + step, r_new, max(damping / 3.0, 1e-9)
            if np.linalg.norm(step) < 1e-9:
                break
        else:
            damping *= 5.0
    return jnp.asarray(p)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer solver steps")
    ap.add_argument("--out", default="results", help="output folder")
    args = ap.parse_args(argv)
    jax.config.update("jax_enable_x64", True)
    base = mr.dampers.DisplacementSensitive()
    g = base.gap_profile
    p0 = PARAMETERS.to_unconstrained({
        "cylinder_gap": g.cylinder_gap,
        "end_ratio": g.end_gap / g.cylinder_gap,
        "wire_diameter": base.wire_diameter,
        "friction": base.friction.coulomb,
    })  # fmt: skip
    value = levenberg_marquardt(
        jax.jit(lambda q: residuals(q, base)),
        jax.jit(jax.jacfwd(lambda q: residuals(q, base))),
        p0,
        steps=10 if args.quick else 60,
    )
    d = build(value, base)
    fitted = PARAMETERS.to_physical(value)
    forces, gains, fields = model_values(d)
    report = {
        "seed": "000_671a6a7141e06b7b.txt",
        "parameters": {
            "cylinder_gap_m": float(fitted.cylinder_gap),
            "cone_angle_deg": math.degrees(float(d.gap_profile.cone_angle)),
            "wire_diameter_m": float(fitted.wire_diameter),
            "turns": float(d.turns),
            "friction_coulomb_N": float(fitted.friction),
            "end_gap_m": float(d.gap_profile.gap(END + 0.5 * (d.coil_length + d.pole_length))),
        },
        "targets_vs_model": {
            **{f"force {i:g} A at x={x:g} m [N]": [t, float(forces[(i, x)])]
               for (i, x), t in FORCE_TARGETS.items()},  # fmt: skip
            **{f"end/centre force ratio {i:g} A": [t, float(gains[i])]
               for i, t in GAIN_TARGETS.items()},  # fmt: skip
            **{f"B at 3 A, x={x:g} m [T]": [t, float(fields[x])]
               for x, t in FIELD_TARGETS.items()},  # fmt: skip
        },
        "residual_norm": float(jnp.linalg.norm(residuals(value, base))),
    }
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "nds_mrd_calibration.json").write_text(json.dumps(report, indent=2))
    for k, v in report["parameters"].items():
        print(f"{k:>24s} = {v:.6g}")
    print(f"{'target':>36s} {'seed':>9s} {'model':>9s}")
    for k, (t, m) in report["targets_vs_model"].items():
        print(f"{k:>36s} {t:9.4g} {m:9.4g}")
    print("residual norm", report["residual_norm"])
    return report


if __name__ == "__main__":
    main()
