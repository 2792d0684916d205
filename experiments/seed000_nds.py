"""Seed 000 (NDS-MRD, displacement-sensitive MR damper): the paper's numbers beside jaxmr's.

Seed: `000_671a6a7141e06b7b.txt`. Run:

    python experiments/seed000_nds.py [--quick] [--out DIR]

It prints one table (paper, jaxmr, difference, status) and writes `DIR/seed000.json` and,
with matplotlib, `DIR/seed000_mts.png`, `DIR/seed000_field.png` and
`DIR/seed000_vehicle.png`. `--quick` runs the same rows with shorter roads (CI).

**System.** `jaxmr.dampers.DisplacementSensitive()`, the calibrated reference NDS-MRD
(`experiments/nds_mrd_calibration.py` fits its cylindrical clearance, cone angle, wire and
seal friction to §3.3–4.1; this script imports that script's targets and test speed and
does not refit the defaults). It reads every valve on the §4.1 grid (±60 mm, 0–3 A) in one
compiled, vmapped circuit solve per valve structure.

**Status.** `reproduced`: a jaxmr prediction within 10 % of the paper's number, or, for
the paper's qualitative vehicle claims, the claim holds in jaxmr (the NDS-MRD at least 1 %
below the conventional MR damper and below the passive one, `CLAIM_MARGIN`);
`calibrated`: a jaxmr constant was fitted to this number (it never counts as a
reproduction); `not reproduced`: with the numbers that show why; `jaxmr only`: a number
the paper does not give.

**The 0 A position gain (§4.1: +36.8 %).** The default model gives +9 %: at 0.016 m/s its
0 A force is 69 N of seal friction (position-independent) plus 5.7 N of fluid force in the
cylindrical zone, rising to 12.6 N at the stroke end (viscous flow and the 0.14 kPa
zero-field yield stress of the MRF-132DG fit, through the narrowing gap): 6.8 N of the
28 N needed. Two one-parameter mechanisms close it, each calibrated to the gain (and the
seal friction re-calibrated to 76 N), so neither counts as a reproduction:
(a) remanence of the grade-20 steel (`jaxmr.dampers.RemanentField`, the circuit driven
by $H_c L_s$ after the 1–3 A tests): the coercivity needed is of the order of low-carbon
steels (≈ 2·10² A/m); (b) an off-state yield stress of the fluid several times the
fit's constant. The script prints both.

**The stroke-end field (§3.3: 1.48 T at 3 A).** Not reproduced (1.12 T). The script shows
why with numbers: Carlson's law of LORD fluids (the datasheet B–H law,
`jaxmr.magnetics.MRF_132DG_CARLSON_BH`) instead of the fit; a fluid fully polarised at
any field (φ J_Fe = 0.69 T, the ceiling of any 32 vol % iron fluid) and unsaturable steel;
the ampere-turns 1.48 T would need; and a bound from the paper's own numbers: with the
field 0.84 T at the centre, the same coil and gaps within the paper's "1~2 mm", the gap
MMF at the end cannot exceed the centre's, so H rises at most by the gap ratio (≤ 2).

**Changing the defaults** (not done here). `RemanentField` as the reference's field model
with the calibrated coercivity and seal friction would meet the 0 A gain and move the
1–3 A gains and the 3 A force by under 1 % (the JSON's `zero_current`), but no field
table or force surface holds remanence yet, so the vehicle and design paths would need
them first. `MRF_132DG_CARLSON_BH` as MRF-132DG's B–H law would move the 3 A fields by
about 0.01 T (the `B_end_carlson` row and the field figure) and call for a re-calibration.

**Assumed inputs** (the paper leaves them out): the field values are at 3 A (§3.3 gives
no current); the gain is the 0.016 m/s force at x = 60 mm over that at x = 0; the
quarter car is `jaxmr.QuarterCar()` (300/40 kg, 20/200 kN/m; §4.2 gives no parameters)
with no bump stops (the paper's equations have none) and, as a second case, with
200 kN/m bump stops at the ±60 mm stroke (assumed: the MR dampers travel past it); the
passive damper is 1500 N·s/m (`jaxmr.montecarlo.PASSIVE_DAMPING`); the conventional MR
damper is the same valve in a straight bore (cone angle 0, i.e. `MixedMode`); both MR
dampers use the exact slice force of their valve with a tabulated field
(`PistonValve.tabulated`), not the paper's c(x, i) = F/v lookup of its 0.016 m/s tests,
and a 10 mm/s force smoothing (`jaxmr.montecarlo.nds_skyhook`); the controller is
skyhook ("ceiling control", gain 20 A·s/m, at most 2.5 A); the paper's "improved"
position-dependent version is not given, so the NDS-MRD also runs with the skyhook
current scaled by 1 + k_x (x/30 mm)², k_x = +1 and −0.75
(`jaxmr.control.PositionScaled`); the sweep is 20 mm, 0–10 Hz in 60 s (§4.2.1); the
shock (§4.2.2, no data) is a 50 mm haversine bump 1 m long at 10 m/s; the random road
(§4.2.3, no data) is ISO 8608 class C at 20 m/s for 30 s, key 0; road samples every
2 ms.
"""

from __future__ import annotations

import json
import math
import pathlib
import sys
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import scipy.optimize as so

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import nds_mrd_calibration as calibration  # noqa: E402
from reproduction import TOLERANCE, command_line, fmt, pyplot, row  # noqa: E402

import jaxmr as mr  # noqa: E402
from jaxmr import control, metrics, roads  # noqa: E402
from jaxmr.engines import RK4Scan  # noqa: E402
from jaxmr.magnetics import materials  # noqa: E402
from jaxmr.montecarlo import PASSIVE_DAMPING, nds_skyhook  # noqa: E402

SEED = "000_671a6a7141e06b7b"
SPEED, CENTRE, END = calibration.SPEED, calibration.CENTRE, calibration.END
GAIN_0A = calibration.GAIN_TARGETS[0.0]
F_CENTRE_0A = calibration.FORCE_TARGETS[(0.0, CENTRE)]
F_END_3A = calibration.FORCE_TARGETS[(3.0, END)]
B_CENTRE, B_END = calibration.FIELD_TARGETS[CENTRE], calibration.FIELD_TARGETS[END]
STATIC_RATIO = 70.0 / 60.0  # static / Coulomb seal friction, as in the calibration
DT = 2e-3
POSITION_GAINS = {"NDS-MRD + skyhook": 0.0, "NDS-MRD + position skyhook (k_x=+1)": 1.0,
                  "NDS-MRD + position skyhook (k_x=-0.75)": -0.75}  # fmt: skip
REFERENCE_TRAVEL = 0.03  # m, the cylindrical zone's half length
CLAIM_MARGIN = 0.01  # a "significant" reduction (§5) is at least 1 % below the conventional
BUMP_STOP_STIFFNESS = 2e5  # N/m, assumed (a stiff elastomer stop) at QuarterCar's ±60 mm


TRAVELS = np.linspace(-0.06, 0.06, 25)  # m: the MTS stroke, 5 mm apart (0 and 60 mm on it)
CURRENTS = np.array([0.0, 1.0, 2.0, 3.0])  # A: the MTS currents
I_CENTRE, I_END = 12, 24  # indices of x = 0 and x = 60 mm in TRAVELS


def _f64(value):
    """`value` as a float64 array that is never weakly typed: every array a compiled read-out
    sees has one type, so it compiles once per valve structure."""
    return np.asarray(value, dtype=np.float64)


def remanent(valve, coercivity=0.0):
    """`valve` with `RemanentField(coercivity)` [A/m]. With 0 it equals the default
    `CircuitField` exactly (the remanent MMF is 0; `tests/test_remanence.py`): the
    read-outs below evaluate every valve so, which compiles them once for both."""
    return eqx.tree_at(lambda d: d.field, valve, mr.dampers.RemanentField(coercivity=coercivity))


@eqx.filter_jit
def _mts_grid(valve, currents):
    """On `currents` (shape (4,), CURRENTS for the MTS read-out) × TRAVELS: the total force
    [N] (field + seal friction) at 0.016 m/s, the constant-speed part of the §4.1 triangle
    test (the valve has no internal state), and the mean and largest gap flux density [T]
    over the pole slices."""

    def at(x, i):
        b = valve.pole_flux_density(x, i)  # the field_force of a circuit field model
        return valve.slice_force(x, SPEED, b), jnp.mean(b), jnp.max(b)

    over_x = jax.vmap(at, (0, None))
    f, b_mean, b_max = jax.vmap(over_x, (None, 0))(jnp.asarray(TRAVELS), currents)
    return f + valve.friction(SPEED), b_mean, b_max


def mts_values(valve):
    """The §4.1/§3.3 read-out of `valve` (with a `RemanentField`): force grid [N],
    {current: end/centre force ratio}, mean and largest field grids [T]."""
    grid, b_mean, b_max = (np.asarray(a) for a in _mts_grid(valve, _f64(CURRENTS)))
    gains = {float(i): grid[k, I_END] / grid[k, I_CENTRE] for k, i in enumerate(CURRENTS)}
    return grid, gains, b_mean, b_max


@eqx.filter_jit
def _field(valve, x, current):
    """Mean gap flux density [T] over the pole slices at travel `x` [m], `current` [A]."""
    return jnp.mean(valve.pole_flux_density(x, current))


def mean_field(valve, x, current):
    """Mean gap flux density [T] at travel `x` [m] and `current` [A]."""
    return float(_field(valve, _f64(x), _f64(current)))


def _zero_current_pair(valve):
    """(centre, end) 0 A forces [N] at 0.016 m/s, field only (no seal friction)."""
    grid = mts_values(valve)[0]
    fr = float(valve.friction(SPEED))
    return float(grid[0, I_CENTRE]) - fr, float(grid[0, I_END]) - fr


def _with_friction(valve, level):
    """`valve` with a seal friction whose force at 0.016 m/s is `level` [N] (static/Coulomb
    ratio and Stribeck decay of the reference)."""
    fr = valve.friction
    stribeck = (STATIC_RATIO - 1.0) * math.exp(-float(fr.stribeck_decay) * SPEED)
    coulomb = level / (1.0 + stribeck)
    return eqx.tree_at(lambda d: (d.friction.coulomb, d.friction.static), valve,
                       (_f64(coulomb), _f64(STATIC_RATIO * coulomb)))  # fmt: skip


def _calibrate_zero_current(make, low, high):
    """Solve the 0 A targets with a one-parameter mechanism `make(p)` (a valve): the
    end-minus-centre field force must be (gain − 1)·76 N (the friction cancels), then the
    friction makes the centre 76 N. Returns (p, valve, centre, end field forces)."""
    need = (GAIN_0A - 1.0) * F_CENTRE_0A

    def gap(p):
        c, e = _zero_current_pair(make(p))
        return e - c - need

    p = so.brentq(gap, low, high, xtol=1e-6 * high, rtol=1e-10)
    c, e = _zero_current_pair(make(p))
    return p, _with_friction(make(p), F_CENTRE_0A - c), c, e


def mts_rows(rows, nds):
    """§4.1 (MTS, 0.016 m/s, ±60 mm) and §3.3 with the calibrated defaults."""
    grid, gains, b_mean, b_max = mts_values(remanent(nds))
    f0, f3 = float(grid[0, I_CENTRE]), float(grid[3, I_END])
    fields = {CENTRE: float(b_mean[3, I_CENTRE]), END: float(b_mean[3, I_END]),
              "max_end": float(b_max[3, I_END])}  # fmt: skip
    why = "fitted by experiments/nds_mrd_calibration.py (the reference geometry's defaults)"
    row(rows, "F_0A_centre", "§4.1 force, 0 A, cylindrical zone (x = 0), 0.016 m/s",
        F_CENTRE_0A, f0, "N", "calibrated",
        why + f"; {float(nds.friction(SPEED)):.1f} N of it is seal friction")  # fmt: skip
    row(rows, "F_3A_end", "§4.1 force, 3 A, stroke end (x = 60 mm), 0.016 m/s", F_END_3A,
        f3, "N", "calibrated", why)  # fmt: skip
    for i, target in calibration.GAIN_TARGETS.items():
        if i == 0.0:
            continue
        row(rows, f"gain_{i:g}A", f"§4.1 position gain F(end)/F(centre) − 1 at {i:g} A [%]",
            100 * (target - 1.0), 100 * (gains[i] - 1.0), "%", "calibrated", why)  # fmt: skip
    c, e = _zero_current_pair(remanent(nds))
    row(rows, "gain_0A", "§4.1 position gain at 0 A [%], default model", 100 * (GAIN_0A - 1.0),
        100 * (gains[0.0] - 1.0), "%", "not reproduced",
        f"seal friction {float(nds.friction(SPEED)):.1f} N (position-independent) dominates; the "
        f"fluid's own 0 A force (viscous + the fit's 0.14 kPa zero-field yield) rises from "
        f"{c:.1f} N to {e:.1f} N through the narrowing gap, +{e - c:.1f} N of the "
        f"{(GAIN_0A - 1) * F_CENTRE_0A:.1f} N needed")  # fmt: skip
    row(rows, "range_3A_0A", "§4.1/§5 (F(3 A, end) − F(0 A, centre))/F(0 A, centre) "
        "(paper: '1791 times', '(1). 7.91 times')", (F_END_3A - F_CENTRE_0A) / F_CENTRE_0A,
        (f3 - f0) / f0, "-", "calibrated",
        "both forces are calibration targets; the paper's 17.91 = (1437 − 76)/76")  # fmt: skip
    row(rows, "B_centre", "§3.3 flux density in the gap, cylindrical zone (3 A assumed)",
        B_CENTRE, fields[CENTRE], "T", "calibrated", why + " (weight 0.3)")  # fmt: skip
    return fields, (grid, b_mean, b_max)


def zero_current_rows(rows, nds):
    """The 0 A gain: the two calibrated mechanisms (module docstring)."""
    hc, rem, c, e = _calibrate_zero_current(lambda hc: remanent(nds, hc), 1.0, 2000.0)
    lengths = float(mr.magnetics.steel_path_length(nds.circuit(CENTRE)))
    grid, gains, b_mean, _ = mts_values(rem)
    b_rem = [float(b_mean[0, k]) for k in (I_CENTRE, I_END)]
    row(rows, "gain_0A_remanence", "§4.1 position gain at 0 A [%], remanent steel (H_c "
        "calibrated to it)", 100 * (GAIN_0A - 1.0), 100 * (e - c) / F_CENTRE_0A, "%",
        "calibrated",
        f"H_c = {hc:.0f} A/m over the {1e3 * lengths:.0f} mm steel path: {hc * lengths:.1f} A "
        f"of remanent MMF, gap field {b_rem[0]:.3f} T (centre) and {b_rem[1]:.3f} T (end) at "
        f"0 A; fluid force {c:.1f} → {e:.1f} N; seal friction re-calibrated to "
        f"{F_CENTRE_0A - c:.1f} N (default 69.3 N)")  # fmt: skip
    row(rows, "coercivity", "steel coercivity needed for the 0 A gain [A/m]", None, hc,
        "A/m", "calibrated", "of the order of annealed to as-machined low-carbon steels "
        "(soft magnetic: H_c < 1 kA/m); seed 000 names grade-20 steel but no H_c")  # fmt: skip
    base = np.asarray(nds.fluid.yield_law.coefficients_kpa)
    c0 = float(base[0])

    def off_state(tau0_kpa):
        coeffs = _f64(np.concatenate([[tau0_kpa], base[1:]]))
        return eqx.tree_at(lambda d: d.fluid.yield_law.coefficients_kpa, remanent(nds), coeffs)

    tau0, _, c2, e2 = _calibrate_zero_current(off_state, c0, 50.0 * c0 + 5.0)
    row(rows, "tau0_offstate", "zero-field yield stress of the fluid that alone gives the 0 A "
        "gain [kPa]", None, tau0, "kPa", "calibrated",
        f"{tau0 / c0:.1f}× the MRF-132DG fit's constant ({c0:.3f} kPa); fluid force "
        f"{c2:.1f} → {e2:.1f} N; LORD gives no off-state yield stress")  # fmt: skip
    # what the remanent variant does to the calibrated 1–3 A numbers (not the default)
    shifts = {i: 100 * (gains[i] / g - 1.0) for i, g in mts_values(remanent(nds))[1].items()}
    return dict(coercivity_A_per_m=hc, steel_path_m=lengths, remanent_mmf_A=hc * lengths,
                friction_at_speed_N=F_CENTRE_0A - c, field_at_0A_T=b_rem,
                force_3A_end_N=float(grid[3, I_END]), force_grid_N=grid,
                gain_shift_percent={f"{i:g} A": s for i, s in shifts.items()},
                off_state_yield_kPa=tau0, valve=rem)  # fmt: skip


def field_rows(rows, nds, fields):
    """§3.3 stroke-end field: the default model and the bounds (module docstring)."""
    b_end, b_max = fields[END], fields["max_end"]
    mean = lambda d: mean_field(d, END, 3.0)  # noqa: E731
    law = materials.MRF_132DG_CARLSON_BH
    carlson = eqx.tree_at(lambda d: d.fluid.magnetic, nds, law)
    js_ceiling = materials.MRF_132DG_VOLUME_FRACTION * mr.fluids.IRON_SATURATION_POLARIZATION
    # fully polarised at any field (H_s = 1 A/m) and unsaturable steel (μ_r0 = 1e6 up to
    # 1000 T): the same classes as the Carlson valve, so one compiled read-out serves both
    ideal_fluid = materials.ExponentialSaturation(js_ceiling, 1.0)
    ideal_steel = materials.FrohlichKennelly(1e3, 1e3 / (materials.MU0 * 1e6))
    ideal = eqx.tree_at(lambda d: (d.fluid.magnetic, d.steel), carlson,
                        (ideal_fluid, ideal_steel))  # fmt: skip
    b_carlson, b_ideal = mean(carlson), mean(ideal)
    nds = remanent(nds)

    def end_field(i):  # through the MTS read-out (already compiled), all four currents at i
        return float(_mts_grid(nds, _f64(np.full(CURRENTS.shape, i)))[1][0, I_END])

    i_needed = so.brentq(lambda i: end_field(i) - B_END, 3.0, 30.0, xtol=1e-4)
    coil = nds.coil
    window = float(nds.coil_length * (nds.piston_radius - nds.core_radius))
    density = lambda i: float(coil.turns) * i / (window * float(coil.fill_factor)) / 1e6  # noqa: E731
    # the paper's own numbers: same coil, gap MMF at the end ≤ the centre's
    h0 = float(law.field_strength(B_CENTRE))
    ratio_needed = float(law.field_strength(B_END)) / h0
    b_bound = float(law.flux_density(2.0 * h0))
    physics = (f"the MRF-132DG polarisation saturates (Carlson: J_s = "
               f"{float(law.saturation_polarization):.3f} T), so above 0.8 T the gap field is "
               f"mostly μ0H; the pole roots reach 1.74 T")  # fmt: skip
    row(rows, "B_end", "§3.3 flux density in the gap at the stroke end (3 A), gap mean", B_END,
        b_end, "T", "not reproduced", physics)  # fmt: skip
    probe = ("the point probe of an FE model can sit where the field concentrates (pole "
             "edge); the slices resolve the taper, not the corner")  # fmt: skip
    row(rows, "B_end_max_slice", "§3.3 stroke-end field, narrowest slice of the outer pole",
        B_END, b_max, "T", "not reproduced", probe)  # fmt: skip
    row(rows, "B_end_carlson", "stroke-end field with Carlson's law of LORD fluids (the "
        "datasheet B–H law) instead of the fit", B_END, b_carlson, "T", "not reproduced",
        "the fit is not the cause: the law itself saturates lower")  # fmt: skip
    row(rows, "B_end_ideal", "stroke-end field with a fluid polarised to φJ_Fe = "
        f"{js_ceiling:.2f} T at any field and unsaturable steel (upper bound, this coil)",
        B_END, b_ideal, "T", "not reproduced",
        "no fluid of 32 vol % iron polarises beyond 0.69 T; 389 turns × 3 A cannot reach "
        "1.48 T over these gaps")  # fmt: skip
    row(rows, "I_for_B_end", "coil current for a 1.48 T mean gap field at the stroke end [A]",
        3.0, i_needed, "A", "not reproduced",
        f"{i_needed / 3:.2f}× the ampere-turns of 3 A: copper current density "
        f"{density(i_needed):.0f} A/mm² (3 A: {density(3.0):.0f} A/mm²)")  # fmt: skip
    row(rows, "gap_ratio_for_B_end", "gap reduction centre→end that 1.48 T needs given "
        "0.84 T at the centre (Carlson law; the steel only adds to it)", 2.0, ratio_needed, "-",
        "not reproduced",
        f"H(1.48 T)/H(0.84 T) = {ratio_needed:.2f}; gaps within the paper's '1~2 mm' allow ≤ "
        f"2, which caps the end field at {b_bound:.2f} T")  # fmt: skip
    b_c = fields[CENTRE]
    row(rows, "B_drop", "§3.3 field drop from the stroke end to the centre [%]", 34.78,
        100 * (1 - b_c / b_end), "%", "not reproduced",
        "the paper's 34.78 % is 0.64/1.84 (1.84 for 1.48); its own 0.84 and 1.48 T give "
        f"{100 * (1 - B_CENTRE / B_END):.1f} %")  # fmt: skip
    return dict(b_end=b_end, b_end_max_slice=b_max, b_end_carlson=b_carlson,
                b_end_ideal=b_ideal, current_for_b_end=i_needed, gap_ratio_needed=ratio_needed,
                b_end_bound_gap_ratio_2=b_bound, carlson_valve=carlson)  # fmt: skip


# ------------------------------------------------------------------------- vehicle study


def _pad(road, n):
    """`road` extended to `n` samples (height held, velocity 0) on the same grid."""
    extra = n - road.t.shape[-1]
    t = jnp.arange(n, dtype=road.t.dtype) * road.dt
    h = jnp.concatenate([road.height, jnp.full((extra,), road.height[-1])])
    v = jnp.concatenate([road.velocity, jnp.zeros((extra,), road.velocity.dtype)])
    return roads.Road(t=t, height=h, velocity=v, dt=road.dt)


def study_roads(quick):
    """The three §4.2 inputs (module docstring), shortened with `quick`, and their
    lengths [samples]."""
    sweep = roads.sine_sweep(0.02, 0.0, 10.0, 6.0 if quick else 60.0, DT)
    shock = roads.bump(height=0.05, length=1.0, speed=10.0, duration=2.0 if quick else 3.0,
                       dt=DT, t_start=0.5)  # fmt: skip
    rough = roads.iso8608("C", speed=20.0, duration=3.0 if quick else 30.0, dt=DT,
                          key=jax.random.PRNGKey(0))  # fmt: skip
    named = {"sweep": sweep, "shock": shock, "random": rough}
    n = max(r.t.shape[-1] for r in named.values())
    lengths = {k: int(r.t.shape[-1]) for k, r in named.items()}
    batch = jax.tree.map(lambda *a: jnp.stack(a), *[_pad(r, n) for r in named.values()])
    return batch, lengths


def _stack(trees):
    return jax.tree.map(lambda *a: jnp.stack(a), *trees)


CARS = {"paper model": {}, "with bump stops": {"bump_stop_stiffness": BUMP_STOP_STIFFNESS}}
"""The quarter cars of the study: §4.2's equations (no bump stops) and the same car with
bump stops at the ±60 mm stroke (`QuarterCar.bump_stop_clearance`)."""


def _metrics(a, x, f, i, static):
    """The §4.2 metrics of one response (SI; ratios to the static load)."""
    return dict(
        acceleration_rms=float(metrics.rms(a)),
        acceleration_peak=float(np.max(np.abs(a))),
        acceleration_wk_rms=float(metrics.weighted_rms(jnp.asarray(a), DT)),
        travel_rms=float(metrics.travel_rms(x)),
        travel_peak=float(metrics.travel_peak(x)),
        tyre_load_rms_ratio=float(metrics.dynamic_tyre_load(f, static, includes_static=False)),
        tyre_load_peak_ratio=float(np.max(np.abs(f)) / static),
        current_mean=float(np.mean(i)),
    )


def vehicle_study(quick):
    """Passive, conventional MR and NDS-MRD (three controllers) over the three roads, on
    both cars of `CARS`: `(results[car][configuration][road], histories, setup)`."""
    cars = {name: mr.QuarterCar(**kw) for name, kw in CARS.items()}
    batch, lengths = study_roads(quick)
    nds, sky = nds_skyhook()
    conventional = eqx.tree_at(lambda d: d.gap_profile.cone_angle, nds, _f64(0.0))
    law = lambda k: control.PositionScaled(sky.law, position_gain=k,  # noqa: E731
                                           reference_travel=REFERENCE_TRAVEL)  # fmt: skip
    configs = {"conventional MR + skyhook": (conventional, 0.0)}
    configs.update({name: (nds, k) for name, k in POSITION_GAINS.items()})
    valves = {name: d.tabulated().prepare() for name, (d, _) in configs.items()}
    controllers = {name: eqx.tree_at(lambda c: c.law, sky, law(k))
                   for name, (_, k) in configs.items()}  # fmt: skip
    # the NDS-MRD with the largest current at the ends has the steepest pre-yield slope of
    # the batch (the conventional bore's gap is the widest everywhere) and the car with
    # bump stops the highest rate, so their step serves all
    stiffest = "NDS-MRD + position skyhook (k_x=+1)"
    substeps = mr.stable_substeps(cars["with bump stops"], valves[stiffest], DT,
                                  controllers[stiffest])  # fmt: skip

    @eqx.filter_jit
    def run_mr(car, valves, controllers, batch):
        def one(d, c, r):
            out = mr.simulate(car, d, r, c, engine=RK4Scan(substeps))
            return out.sprung_acceleration, out.suspension_travel, out.tyre_force, out.current

        over_roads = jax.vmap(one, (None, None, 0))
        return jax.vmap(over_roads, (0, 0, None))(valves, controllers, batch)

    @eqx.filter_jit
    def run_passive(car, batch):
        def one(r):
            # a linear damper: the Wk filter's poles set the step (one per 2 ms sample)
            out = mr.simulate(car, mr.dampers.Linear(damping=PASSIVE_DAMPING), r,
                              engine=RK4Scan(1))  # fmt: skip
            a = out.sprung_acceleration
            return a, out.suspension_travel, out.tyre_force, 0.0 * a

        return jax.vmap(one)(batch)

    names = list(valves)
    stacked = (_stack([valves[n] for n in names]), _stack([controllers[n] for n in names]))
    t_full = np.asarray(batch.t[0])
    results, histories = {}, {}
    for car_name, car in cars.items():
        series = [s[None] for s in run_passive(car, batch)]
        series = [np.concatenate([p, np.asarray(m)]) for p, m in
                  zip(series, run_mr(car, *stacked, batch), strict=True)]  # fmt: skip
        static = float(car.static_load)
        results[car_name] = {}
        for c, name in enumerate(["passive"] + names):
            results[car_name][name] = {}
            for k, (road, n) in enumerate(lengths.items()):
                a, x, f, i = (np.asarray(s[c, k, :n]) for s in series)
                results[car_name][name][road] = _metrics(a, x, f, i, static)
                histories[(car_name, name, road)] = (t_full[:n], a, x, f)
    return results, histories, dict(substeps=int(substeps), lengths=lengths, dt=DT)


def vehicle_rows(rows, results):
    """§4.2/§5: the paper's qualitative claims (its figures carry no numbers), on the
    paper's car and on the car with bump stops."""
    paper_nds = "NDS-MRD + skyhook"
    for car, tag in (("paper model", ""), ("with bump stops", "_bumpstops")):
        res = results[car]
        for road in ("sweep", "shock", "random"):
            nds = res[paper_nds][road]
            conv = res["conventional MR + skyhook"][road]
            passive = res["passive"][road]
            best = min(POSITION_GAINS, key=lambda n: res[n][road]["acceleration_rms"])
            for metric in ("acceleration_rms", "acceleration_peak"):
                change = 100 * (nds[metric] / conv[metric] - 1.0)
                holds = (nds[metric] <= (1.0 - CLAIM_MARGIN) * conv[metric]
                         and nds[metric] < passive[metric])  # fmt: skip
                label = metric.replace("acceleration_", "")
                row(rows, f"claim_{road}_{label}{tag}", f"§4.2/§5 NDS-MRD lowers the sprung "
                    f"acceleration {label.upper()} vs conventional MR and passive ({road}, "
                    f"{car}) [% vs conventional]", None, change, "%",
                    "reproduced" if holds else "not reproduced",
                    f"NDS {nds[metric]:.3g}, conventional {conv[metric]:.3g}, passive "
                    f"{passive[metric]:.3g} m/s²; travel peak NDS {1e3 * nds['travel_peak']:.1f}"
                    f", conventional {1e3 * conv['travel_peak']:.1f} mm (stroke ±60 mm); best "
                    f"NDS controller by RMS: {best} ({res[best][road]['acceleration_rms']:.3g}"
                    " m/s²)")  # fmt: skip


# ------------------------------------------------------------------------------ output


def mts_curves(grid, remanent_grid):
    """Force–position at 0.016 m/s for 0–3 A (the default) and 0 A (remanent steel)."""
    out = {"x": TRAVELS}
    out.update({f"{i:g} A": grid[k] for k, i in enumerate(CURRENTS)})
    out["0 A, remanent steel"] = remanent_grid[0]
    return out


def field_curves(mts, carlson):
    """Mean and largest slice field at 3 A over the half stroke (default, from the MTS
    read-out) and the mean with Carlson's law."""
    _, b_mean, b_max = mts
    half = slice(I_CENTRE, I_END + 1)
    xs = TRAVELS[half]
    carl = np.asarray([mean_field(carlson, x, 3.0) for x in xs])
    return {"x": xs, "mean": b_mean[3, half], "max slice": b_max[3, half], "Carlson": carl}


def figures(out, mts, field, histories, results):
    plt = pyplot()
    if plt is None:
        return []
    files = []
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, f in mts.items():
        if k == "x":
            continue
        style = "--" if "remanent" in k else "-"
        ax.plot(1e3 * mts["x"], f, style, label=k)
    ax.axhline(F_CENTRE_0A, color="grey", lw=0.5)
    ax.axhline(F_END_3A, color="grey", lw=0.5)
    ax.set(xlabel="piston position x [mm]", ylabel="force at 0.016 m/s [N]", yscale="log",
           title="seed 000 §4.1: force vs position")  # fmt: skip
    ax.legend(fontsize=7)
    files.append(_save(fig, out / "seed000_mts.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    for k in ("mean", "max slice", "Carlson"):
        ax.plot(1e3 * field["x"], field[k], label=f"jaxmr, {k}")
    ax.plot([0.0, 60.0], [B_CENTRE, B_END], "ko", label="paper (§3.3)")
    ax.set(xlabel="piston position x [mm]", ylabel="gap flux density at 3 A [T]",
           title="seed 000 §3.3: field vs position")  # fmt: skip
    ax.legend(fontsize=7)
    files.append(_save(fig, out / "seed000_field.png"))
    car = "paper model"
    results = results[car]
    names = list(results)
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for k, road in enumerate(("sweep", "shock", "random")):
        for name in names[:3]:
            t, a, _, _ = histories[(car, name, road)]
            axes[0, k].plot(t, a, lw=0.5, label=name)
        axes[0, k].set(title=road, xlabel="t [s]", ylabel="sprung acceleration [m/s²]")
        width = 0.8 / len(names)
        for j, name in enumerate(names):
            vals = [results[name][road][m] for m in ("acceleration_rms", "acceleration_peak")]
            vals += [10 * results[name][road]["tyre_load_rms_ratio"],
                     1e2 * results[name][road]["travel_peak"]]  # fmt: skip
            axes[1, k].bar(np.arange(4) + j * width, vals, width, label=name)
        axes[1, k].set_xticks(np.arange(4) + 0.4)
        axes[1, k].set_xticklabels(["a RMS", "a peak", "10·tyre RMS/W", "travel peak [cm]"],
                                   fontsize=7)  # fmt: skip
    axes[0, 0].legend(fontsize=6)
    axes[1, 0].legend(fontsize=6)
    files.append(_save(fig, out / "seed000_vehicle.png"))
    return files


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path.name


def main(argv=None):
    """Run the reproduction (`--quick`, `--out DIR`); returns the report dict."""
    args, out = command_line(argv, __doc__, "results/seed000", "shorter roads (CI)")
    start, cpu = time.time(), time.process_time()
    clock = lambda: f"{time.time() - start:.1f} s ({time.process_time() - cpu:.1f} s CPU)"  # noqa: E731
    rows = []
    nds = mr.dampers.DisplacementSensitive()
    fields, mts = mts_rows(rows, nds)
    zero = zero_current_rows(rows, nds)
    field = field_rows(rows, nds, fields)
    print(f"MTS and field rows: {clock()}")
    results, histories, setup = vehicle_study(args.quick)
    vehicle_rows(rows, results)
    print(f"vehicle study ({setup['substeps']} RK4 sub-steps per {DT * 1e3:g} ms sample): "
          f"{clock()}")  # fmt: skip
    zero.pop("valve")
    files = figures(out, mts_curves(mts[0], zero.pop("force_grid_N")),
                    field_curves(mts, field.pop("carlson_valve")), histories, results)  # fmt: skip
    report = dict(seed=SEED, quick=args.quick, tolerance=TOLERANCE, rows=rows,
                  zero_current=zero, stroke_end_field=field, vehicle=results,
                  vehicle_setup=setup, figures=files, wall_time_s=time.time() - start)  # fmt: skip
    (out / "seed000.json").write_text(json.dumps(report, indent=2))
    print(table(rows))
    print(vehicle_table(results))
    print(f"wrote {out / 'seed000.json'} in {clock()}")
    return report


def table(rows):
    """The paper-vs-jaxmr rows as text (key, quantity, paper, jaxmr, difference, status)."""
    head = f"{'key':<27} {'quantity':<64} {'paper':>8} {'jaxmr':>8} {'diff':>8}  status"
    lines = [head, "-" * len(head)]
    for r in rows:
        numbers = " ".join(f"{fmt(r[k]):>8}" for k in ("paper", "jaxmr", "difference"))
        lines.append(f"{r['key']:<27} {r['quantity'][:64]:<64} {numbers}  {r['status']}")
    return "\n".join(lines)


def vehicle_table(results):
    """The §4.2 metrics as text."""
    cols = [("acceleration_rms", "a RMS", 1.0), ("acceleration_peak", "a peak", 1.0),
            ("acceleration_wk_rms", "a_w RMS", 1.0), ("travel_rms", "x RMS mm", 1e3),
            ("travel_peak", "x peak mm", 1e3), ("tyre_load_rms_ratio", "Ft RMS/W", 1.0),
            ("tyre_load_peak_ratio", "Ft pk/W", 1.0)]  # fmt: skip
    head = f"{'configuration':<40}{'road':>7}" + "".join(f"{c[1]:>10}" for c in cols)
    lines = []
    for car, per_config in results.items():
        lines += [f"§4.2 vehicle study, {car} (accelerations in m/s²)", head, "-" * len(head)]
        for name, per_road in per_config.items():
            for road, m in per_road.items():
                lines.append(f"{name[:40]:<40}{road:>7}" +
                             "".join(f"{m[k] * s:>10.4g}" for k, _, s in cols))  # fmt: skip
    return "\n".join(lines)


if __name__ == "__main__":
    main()
