"""Seed 002 (twin-tube bypass MR damper for railway vehicles): the paper's numbers beside
jaxmr's.

Seed: `002_46911dd6aab2d8e5.txt`. Run:

    python experiments/seed002_rail.py [--quick] [--out DIR]

It builds the paper's damper as `jaxmr.dampers.CompressibleTwinTube` (chamber pressures,
valve flow and the valve's flux as states; its reference values and their sources are in
`jaxmr.dampers.compressible_twin_tube` and `jaxmr.magnetics.rail_valve`), runs the
paper's tests on the virtual rig (`jaxmr.rig.prescribed_motion`, implicit Kvaerno3 steps,
rtol = atol = 1e-4 on states of order one) and prints one table: paper, jaxmr,
difference, status. It writes `DIR/seed002.json` and, with matplotlib, `DIR/seed002_*.png`.
`--quick` runs three currents (0, 0.8, 1.6 A) instead of nine and leaves out the
current-regulated drive (under a minute); the full mode is for figures.

**Tests of the paper.** Sinusoidal loops at 1 Hz, 15 and 25 mm, 0–1.6 A (Figs. 9–12: peak
forces, the equivalent linear k_eff and c_eff of eqs. 13–14, the asymmetry ε); a 15 mm,
0.5 Hz triangle (0.03 m/s) with the current stepped 0 → 1 A and 1 → 0 A (Fig. 13: the
force levels and the 90 % response times). Each loop runs three cycles with the field
settled at its current from the start and is read on the last; each step comes 37 ms
after the triangle's lower reversal, in the extension stroke, and is read until the next
reversal (0.95 s later): initial level just before the step, final level at the end of
the stroke (the paper's "changes from ... to ..." readings).

**Status.** `reproduced`: a prediction within 10 % of the paper's number (or the paper's
trend, for a yes/no row); `calibrated`: a jaxmr constant was fitted to this number (never
a reproduction); `not reproduced`: with the numbers that show why; `jaxmr only`: a
number the paper does not give (breakdowns, checks).

**Assumed inputs** (the paper leaves them out; each source is in the model docstrings):
valve iron layout filling the 145 × 130 × 85 mm block, one equivalent non-magnetic gap
calibrated to the FE 0.8 T at 1.75 A, fluid B–H with μr0 = 5, pure iron (μr 9000,
H_c = 96 A/m, σ = 1.03e7 S/m), a voltage drive (a bench supply set to the coil's steady
voltage), fluid bulk modulus 1.43 GPa with a 5 mm steel wall, 75 mm chambers at
mid-stroke, 230 cm³ of gas at 1 atm, check-valve ports of 5 and 20 mm, a Newtonian
plastic viscosity (the Carreau thinning γ̇_c = 1000 1/s, n = 0.9 of
`jaxmr.fluids.SEED002_THINNING` runs as a variant), the quasi-static model's valve data
(feed hole r1 = 8 mm calibrated there to the 0 A force of "almost 1 kN").
"""

from __future__ import annotations

import json
import pathlib
import sys
import time

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from scipy.optimize import brentq

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from reproduction import TOLERANCE, command_line, print_rows, pyplot, row  # noqa: E402

from jaxmr import metrics, rig  # noqa: E402
from jaxmr.dampers.compressible_twin_tube import SEED002_COMPRESSIBLE, with_current  # noqa: E402
from jaxmr.engines import Diffrax, RK4Scan  # noqa: E402
from jaxmr.fluids import SEED002_THINNING, CarreauThinning  # noqa: E402
from jaxmr.magnetics import rail_valve  # noqa: E402

SEED = "002_46911dd6aab2d8e5"
DT = 2e-3  # sample interval of every run [s]
DURATION = 3.0  # every run lasts 3 s (one compiled runner for all of them)
AMPLITUDES = (0.015, 0.025)  # m (Figs. 9, 10)
TRIANGLE = dict(amplitude=0.015, velocity=0.03)  # Fig. 13: 15 mm, 0.5 Hz
PAPER = dict(
    peak_0A=1000.0,  # "almost 1 kN" (Fig. 9)
    peak_16A=9000.0,  # "reaches 9 kN" (Fig. 9)
    dynamic_range=9.0,  # "dynamic coefficient ... nine"
    k_ratio=100.0,  # Fig. 12: "about 100 times larger at 1.6 A than at zero field"
    c_ratio=9.0,  # Fig. 12: "about nine times larger"
    asym_0A={0.015: 0.04, 0.025: 0.03},  # Fig. 11
    asym_on=0.01,  # Fig. 11: "about 1 %" with current
    up=(300.0, 5440.0, 0.342),  # Fig. 13a: N, N, s
    down=(5790.0, 1200.0, 0.29),  # Fig. 13b
    field=(1.75, 0.8),  # Fig. 4: 0.8 T at 1.75 A (FE)
)


def engine():
    """Implicit adaptive steps for the stiff chamber equations (module docstring): Kvaerno3
    with a PI controller (diffrax's advice for stiff problems, pcoeff = icoeff = 0.3),
    steps of at most 10 ms; the states are written at the samples by dense output."""
    controller = diffrax.PIDController(rtol=1e-4, atol=1e-4, pcoeff=0.3, icoeff=0.3, dtmax=0.01)
    return Diffrax(solver=diffrax.Kvaerno3(), stepsize_controller=controller, max_steps=200_000)


# ------------------------------------------------------------------------------ runs


def grid():
    return np.arange(round(DURATION / DT) + 1) * DT


def sine(amplitude):
    m = rig.sine_motion(1.0, 1.0, DURATION, DT)
    return amplitude * np.asarray(m.x), amplitude * np.asarray(m.v)


def triangle():
    """The Fig. 13 triangle on the 3 s grid, the step time and the end of its extension
    stroke [s] (`rig.triangle_motion`'s default rounded reversals, τ = 0.02 X/V)."""
    a, vel = TRIANGLE["amplitude"], TRIANGLE["velocity"]
    quarter = (a + vel * 0.02 * a / vel / 4) / vel  # `triangle_motion`'s quarter period
    m = rig.triangle_motion(a, vel, DURATION / (4 * quarter), DT)
    x, v = np.asarray(m.x), np.asarray(m.v)
    bottom, top = 3 * quarter, 5 * quarter  # reversal times
    return x, v, bottom + 0.037, top - 0.01


THINNING = CarreauThinning(critical_shear_rate=1000.0, flow_index=1.0)
"""The Carreau law at n = 1 (exactly Newtonian, as the reference): carried by every run so
that the thinning variant (n = 0.9, `SEED002_THINNING`) is a number, not a new model."""


def make_runner():
    """One jitted rig run of (motion, current, parameters); every run has the same shapes,
    so it compiles once. (A `vmap` over the runs would step all of them with the
    smallest adaptive step: slower here than one after the other.)"""
    t = grid()
    base = eqx.tree_at(lambda d: d.valve.thinning, SEED002_COMPRESSIBLE, THINNING,
                       is_leaf=lambda n: n is None)  # fmt: skip

    def one(x, v, current, p):
        d = eqx.tree_at(
            lambda d: (d.bulk_modulus, d.field.eddy_conductance, d.field.resistance,
                       d.valve.thinning.flow_index, d.initial_field_state),
            base, (p["beta"], p["eddy"], p["resistance"], p["flow_index"], p["state0"]),
            is_leaf=lambda n: n is None,
        )  # fmt: skip
        hist = rig.prescribed_motion(d, t, x, current, v=v, engine=engine(), throw=False)
        b = jax.vmap(d.gap_flux_density)(current, hist.state)
        i = jax.vmap(d.coil_current)(current, hist.state)
        return hist.force, b, i

    return jax.jit(one)


def run_batch(runs):
    """Run every member of `runs` (dicts with x, v, current and parameter overrides)."""
    d, field = SEED002_COMPRESSIBLE, SEED002_COMPRESSIBLE.field
    settled = {c: field.steady_state(c) for c in sorted({r["settled"] for r in runs})}
    states = [settled[r["settled"]] for r in runs]
    default = dict(beta=d.bulk_modulus, eddy=field.eddy_conductance,
                   resistance=field.resistance, flow_index=THINNING.flow_index)  # fmt: skip
    runner = make_runner()
    out = []
    for r, s0 in zip(runs, states, strict=True):
        p = {k: jnp.asarray(r.get(k, v), dtype=float) for k, v in default.items()}
        p["state0"] = s0
        out.append(runner(*(jnp.asarray(r[k]) for k in ("x", "v", "current")), p))
    return tuple(np.stack([np.asarray(o[k]) for o in out]) for k in range(3))


def loop_run(current, amplitude, **extra):
    x, v = sine(amplitude)
    return dict(kind="loop", level=current, amplitude=amplitude, x=x, v=v,
                current=np.full(x.shape, current), settled=current, **extra)  # fmt: skip


def step_run(before, after, **extra):
    x, v, t_step, _ = triangle()
    c = np.asarray(rig.current_step(grid(), t_step, before, after))
    return dict(kind="step", before=before, after=after, x=x, v=v, current=c, settled=before,
                **extra)  # fmt: skip


# ------------------------------------------------------------------------------ metrics


def loop_metrics(t, x, f):
    last = t >= DURATION - 1.0 - 1e-9
    tl, xl, fl = t[last], x[last], f[last]
    return dict(
        rebound=float(fl.max()), compression=float(-fl.min()),
        k_eff=float(metrics.effective_stiffness(xl, fl)),
        c_eff=float(metrics.effective_damping(tl, xl, fl, 1.0)),
        asymmetry=float(metrics.force_asymmetry(fl)),
        energy=float(metrics.loop_energy(xl, fl)),
    )  # fmt: skip


def step_metrics(t, f, b, i):
    _, _, t_step, t_end = triangle()
    k0 = int(np.searchsorted(t, t_step)) - 1
    k1 = int(np.searchsorted(t, t_end))
    initial, final = float(f[k0]), float(f[k1])
    window = slice(k0, k1 + 1)
    time90 = float(metrics.response_time(t[window], f[window], t_step=t_step, level=0.9,
                                         initial=initial, final=final))  # fmt: skip
    return dict(initial=initial, final=final, time90=time90, b_end=float(b[k1]),
                coil_end=float(i[k1]), t_step=t_step, t_end=t_end)  # fmt: skip


# ------------------------------------------------------------------------------ rows


def field_rows(rows):
    field = SEED002_COMPRESSIBLE.field
    i_fe, b_fe = PAPER["field"]
    b = float(field.circuit.solve(field.turns * i_fe).flux_density[0])
    gap_mm = 1e3 * rail_valve.EQUIVALENT_AIR_GAP
    row(rows, "B_1.75A", "gap flux density at 1.75 A (FE, Fig. 4)", b_fe, b, "T",
        status="calibrated", why=f"equivalent non-magnetic gap {gap_mm:.4f} mm fitted to it "
        "(the only fitted magnetic number)")  # fmt: skip
    for c in (1.0, 1.6):
        bc = float(field.circuit.solve(field.turns * c).flux_density[0])
        row(rows, f"B_{c:g}A", f"gap flux density at {c:g} A (anhysteretic circuit)", None, bc,
            "T", status="jaxmr only",
            why=f"linear law of the quasi-static model: {0.4601 * c:.3f} T")  # fmt: skip
    area = rail_valve.gap_area()
    l0, l1 = float(field.inductance(0.0)), float(field.inductance(1.0))
    reluctance1 = float(field.turns**2 / l1)
    row(rows, "L_0A", "coil inductance N²/R at 0 A (small-flux reluctance)", None, l0, "H",
        status="jaxmr only", why="not given; from the circuit's reluctance")  # fmt: skip
    row(rows, "L_1A", "incremental coil inductance at 1 A", None, l1, "H", status="jaxmr only")
    row(rows, "tau_coil_1A", "coil time constant L/R at 1 A (R = 10 Ω, Table 1)", None,
        l1 / float(field.resistance), "s", status="jaxmr only")  # fmt: skip
    row(
        rows,
        "tau_eddy_1A",
        "eddy-current time constant G_e/R_m at 1 A",
        None,
        float(field.eddy_conductance) / reluctance1,
        "s",
        status="jaxmr only",
        why=f"G_e = {float(field.eddy_conductance) / 1e3:.1f} kS of the solid pure-iron block",
    )
    br = float(field.remanent_flux()) / area
    row(rows, "B_remanent", "remanent gap flux density at 0 A (F(Φ_r) = ℓ_Fe H_c)", None, br,
        "T", status="jaxmr only", why="H_c = 96 A/m (DT4 limit), ℓ_Fe = "
        f"{float(field.iron_length):.3f} m")  # fmt: skip
    return dict(B_1A=float(field.circuit.solve(field.turns).flux_density[0]), B_remanent=br)


def loop_rows(rows, loops, extra):
    """Figs. 9–12 from the loop metrics: `loops[(current, amplitude)]`."""
    cur = sorted({c for c, _ in loops})
    f15 = lambda c: max(loops[(c, 0.015)]["rebound"], loops[(c, 0.015)]["compression"])  # noqa: E731
    f25 = lambda c: max(loops[(c, 0.025)]["rebound"], loops[(c, 0.025)]["compression"])  # noqa: E731
    row(rows, "peak_0A_15mm", "peak force, 0 A, 15 mm, 1 Hz (Fig. 9)", PAPER["peak_0A"], f15(0.0),
        "N", status="calibrated", why="the valve's feed hole r1 = 8 mm was fitted to it in the "
        "quasi-static model; here with thinning, compressibility and friction")  # fmt: skip
    row(rows, "peak_1.6A_15mm", "peak force, 1.6 A, 15 mm, 1 Hz (Fig. 9)", PAPER["peak_16A"],
        f15(1.6), "N", why="prediction")  # fmt: skip
    row(rows, "dynamic_range", "dynamic coefficient F(1.6 A)/F(0 A), 15 mm", PAPER["dynamic_range"],
        f15(1.6) / f15(0.0), "-", why="prediction")  # fmt: skip
    r0 = f25(0.0) / f15(0.0)
    row(rows, "order_0A", "0 A: peak force at 25 mm over 15 mm (paper: larger)", None, r0, "-",
        status="reproduced" if r0 > 1 else "not reproduced",
        why="the viscous force grows with speed (Fig. 10)")  # fmt: skip
    r16 = f25(1.6) / f15(1.6)
    thin = extra["thinning"]
    row(rows, "order_1.6A", "1.6 A: peak force at 25 mm over 15 mm (paper: smaller, < 1)", None,
        r16, "-", status="reproduced" if r16 < 1 else "not reproduced",
        why=f"with the shear thinning n = 0.9 the ratio is {thin['ratio_1.6A']:.4f}: it lowers "
        "the growth, but any flow curve whose stress rises with the shear rate keeps the force "
        "rising with speed; a fall needs a stress that falls with shear rate (mechanically "
        "unstable in a pressure-driven gap) or a warmer fluid in the 25 mm test")  # fmt: skip
    row(rows, "thinning_ratio_1.6A", "1.6 A: 25 mm over 15 mm with shear thinning (n = 0.9)",
        None, thin["ratio_1.6A"], "-", status="jaxmr only")  # fmt: skip
    row(rows, "thinning_peak_0A", "peak force, 0 A, 15 mm, with shear thinning (n = 0.9)",
        PAPER["peak_0A"], thin["peak_0A_15mm"], "N", status="jaxmr only",
        why="the thinning lowers the 0 A force; keeping 1 kN would need a 4.9 mm feed hole, "
        "which raises the 0.03 m/s forces (300 N at 0 A, Fig. 13) by a third: the seed's 0 A "
        "numbers ask for a viscous force growing at least linearly with speed, so the "
        "reference stays Newtonian")  # fmt: skip
    for a in AMPLITUDES:
        k0, k1 = loops[(0.0, a)]["k_eff"], loops[(1.6, a)]["k_eff"]
        c0, c1 = loops[(0.0, a)]["c_eff"], loops[(1.6, a)]["c_eff"]
        tag = f"{a * 1e3:g}mm"
        row(
            rows,
            f"k_0A_{tag}",
            f"k_eff at 0 A, {tag} (Fig. 12: 'almost zero')",
            None,
            k0,
            "N/m",
            status="jaxmr only",
            why="gas spring P A_rod²/V_g plus the chambers' lag",
        )
        row(
            rows,
            f"k_1.6A_{tag}",
            f"k_eff at 1.6 A, {tag}",
            None,
            k1,
            "N/m",
            status="jaxmr only",
            why="the chamber holds its pressure at the reversal until the valve yields",
        )
        row(rows, f"k_ratio_{tag}", f"k_eff(1.6 A)/k_eff(0 A), {tag} (Fig. 12)", PAPER["k_ratio"],
            k1 / k0, "-", why=f"k_eff at 0 A is {k0:.0f} N/m: the gas spring "
            f"({extra['gas_stiffness']:.0f} N/m) and the viscous lag; a ratio of 100 needs "
            f"{k1 / 100:.0f} N/m at 0 A (or a softer 1.6 A loop: the chamber stiffness is "
            f"{extra['chamber_stiffness'] / 1e6:.1f} MN/m)")  # fmt: skip
        row(rows, f"c_ratio_{tag}", f"c_eff(1.6 A)/c_eff(0 A), {tag} (Fig. 12)", PAPER["c_ratio"],
            c1 / c0, "-", why=f"c_eff {c0:.0f} → {c1:.0f} N·s/m")  # fmt: skip
        row(rows, f"asym_0A_{tag}", f"asymmetry ε at 0 A, {tag} (Fig. 11)", PAPER["asym_0A"][a],
            loops[(0.0, a)]["asymmetry"], "-",
            why="the check valves' drops and the 0.5 % area mismatch; ε grows with amplitude "
            "(quadratic orifice losses) where the paper's falls")  # fmt: skip
        row(
            rows,
            f"asym_1.6A_{tag}",
            f"asymmetry ε at 1.6 A, {tag} (Fig. 11: about 1 %)",
            PAPER["asym_on"],
            loops[(1.6, a)]["asymmetry"],
            "-",
            why="the MR force is the same in both strokes; the check-valve drops are viscous-like",
        )
    mono = all(loops[(cur[j + 1], a)]["energy"] > loops[(cur[j], a)]["energy"]
               for j in range(len(cur) - 1) for a in AMPLITUDES)  # fmt: skip
    row(rows, "energy_rises", "loop energy rises with current at both amplitudes (Fig. 12)", 1.0,
        float(mono), "-", status="reproduced" if mono else "not reproduced")  # fmt: skip


def step_rows(rows, steps, extra):
    tau = extra["tau"]
    for key, paper, fig in (("up", PAPER["up"], "13a"), ("down", PAPER["down"], "13b")):
        s, settled, instant = steps[key], steps[key + "_no_eddy"], steps[key + "_no_lag"]
        p0, p1, p_time = paper
        arrow = "0 → 1 A" if key == "up" else "1 → 0 A"
        row(rows, f"{key}_initial", f"force before the step {arrow}, 0.03 m/s (Fig. {fig})", p0,
            s["initial"], "N", why="prediction")  # fmt: skip
        if key == "up":
            why = (f"read 0.95 s after the step, not settled (the settled 1 A force is "
                   f"{steps['down']['initial']:.0f} N)")  # fmt: skip
        else:
            b_end, b_r, need = s["b_end"], settled["b_end"], extra["b_needed"]
            why = (f"read at the end of the stroke the field is still decaying ({b_end:.3f} T, "
                   f"the eddy currents' tail); the remanence alone (B_r = {b_r:.3f} T with "
                   f"H_c = 96 A/m) leaves {settled['final']:.0f} N; 1200 N at remanence needs "
                   f"{need:.3f} T, i.e. H_c ≈ {extra['hc_needed']:.0f} A/m")  # fmt: skip
        row(rows, f"{key}_final", f"force after the step {arrow} (Fig. {fig})", p1, s["final"],
            "N", why=why)  # fmt: skip
        if key == "down":
            row(rows, "residual_remanence", "force at the remanent field after 1 → 0 A (run "
                "without eddy currents, settled)", p1, settled["final"], "N",
                status="jaxmr only",
                why=f"1200 N needs H_c ≈ {extra['hc_needed']:.0f} A/m")  # fmt: skip
        row(rows, f"{key}_time90", f"90 % response time {arrow} (Fig. {fig})", p_time,
            s["time90"], "s",
            why=f"the field lags the command by L/R + G_e/R_m ≈ {tau['coil']:.2f} + "
            f"{tau['eddy']:.2f} s at 1 A; without eddy currents the time is "
            f"{settled['time90']:.3f} s, with an instant field (compressibility alone) "
            f"{instant['time90']:.3f} s")  # fmt: skip
        row(rows, f"{key}_time90_no_eddy", f"90 % time {arrow} without eddy currents (G_e = 0)",
            None, settled["time90"], "s", status="jaxmr only")  # fmt: skip
        row(rows, f"{key}_time90_no_lag", f"90 % time {arrow} with an instant field "
            "(compressibility alone)", None, instant["time90"], "s", status="jaxmr only",
            why="seed 002 ascribes the response time to compressibility")  # fmt: skip
        if key + "_current_drive" in steps:
            row(rows, f"{key}_time90_current_drive", f"90 % time {arrow} with a current-regulated "
                "0–30 V supply", None, steps[key + "_current_drive"]["time90"], "s",
                status="jaxmr only")  # fmt: skip


def hc_for_residual(target=1200.0):
    """Gap field [T] whose quasi-static force at 0.03 m/s is `target` [N], and the coercive
    field [A/m] whose remanence gives it (F(Φ_r) = ℓ_Fe H_c)."""
    d = SEED002_COMPRESSIBLE
    valve, field = d.valve, d.field
    v = TRIANGLE["velocity"]

    @jax.jit
    def force(b):  # rebound at v: eq. 7 with the field b in both gaps
        q = valve.annulus_area * v
        mr = valve.valve_pressure_drop_at_field(q, b) * valve.annulus_area
        foot = valve._check_valve_drop(valve.piston_area * v, valve.foot_valve_area)
        return mr + foot * valve.piston_area + valve.friction(v)

    b = brentq(lambda b: float(force(b)) - target, 1e-4, 0.8, xtol=1e-8)
    area = rail_valve.gap_area()
    hc = float(field.circuit.mmf_drop(b * area)) / float(field.iron_length)
    return b, hc


def incompressible_row(rows, t, loops_limit):
    """The β → 1000 β loop against the quasi-static `TwinTubeBypass` (same valve)."""
    qs = SEED002_COMPRESSIBLE.valve
    x, v = sine(0.015)
    b = float(SEED002_COMPRESSIBLE.field.gap_flux_density(
        SEED002_COMPRESSIBLE.field.steady_state(1.6)))  # fmt: skip
    i_equiv = b / 0.4601  # the linear law's current for the same field
    hist = rig.prescribed_motion(qs, t, x, i_equiv, v=v, engine=RK4Scan(1))
    last = t >= DURATION - 1.0 - 1e-9
    f_qs = float(np.max(np.abs(np.asarray(hist.force)[last])))
    f_dyn = float(np.max(np.abs(loops_limit[last])))
    row(rows, "incompressible_limit", "peak force, 1.6 A, 15 mm, β × 1000 vs quasi-static eqs. "
        "1–12 (same valve, same field)", f_qs, f_dyn, "N", status="jaxmr only",
        why="check: the compressible model tends to the quasi-static one")  # fmt: skip


# ------------------------------------------------------------------------------ driver


def build_runs(quick):
    currents = (0.0, 0.8, 1.6) if quick else tuple(np.round(np.arange(9) * 0.2, 1))
    runs = [loop_run(c, a) for c in currents for a in AMPLITUDES]
    runs += [step_run(0.0, 1.0) | dict(name="up"), step_run(1.0, 0.0) | dict(name="down")]
    runs += [step_run(0.0, 1.0, eddy=0.0) | dict(name="up_no_eddy"),
             step_run(1.0, 0.0, eddy=0.0) | dict(name="down_no_eddy")]  # fmt: skip
    fast = dict(eddy=0.0, resistance=1e4)  # τ = N²/(R R_m) ≈ 0.2 ms: an instant field
    runs += [step_run(0.0, 1.0, **fast) | dict(name="up_no_lag"),
             step_run(1.0, 0.0, **fast) | dict(name="down_no_lag")]  # fmt: skip
    n = float(SEED002_THINNING.flow_index)
    runs += [loop_run(c, a, flow_index=n) | dict(name=f"thinning_{c}_{a}")
             for c in (0.0, 1.6) for a in AMPLITUDES]  # fmt: skip
    if not quick:
        runs += [loop_run(1.6, 0.015, beta=1000 * float(SEED002_COMPRESSIBLE.bulk_modulus))
                 | dict(name="limit")]  # fmt: skip
    return currents, runs


def current_drive_steps():
    """Full mode: the steps with a current-regulated 0–30 V supply (its own compile)."""
    field = rail_valve.rail_valve_dynamics(drive="current")
    d = eqx.tree_at(lambda d: d.field, SEED002_COMPRESSIBLE, field)
    t = grid()
    out = {}
    for key, (before, after) in (("up", (0.0, 1.0)), ("down", (1.0, 0.0))):
        r = step_run(before, after)
        dd = with_current(d, before)
        hist = rig.prescribed_motion(dd, t, r["x"], r["current"], v=r["v"], engine=engine())
        b = np.asarray(jax.vmap(dd.gap_flux_density)(r["current"], hist.state))
        i = np.asarray(jax.vmap(dd.coil_current)(r["current"], hist.state))
        out[key + "_current_drive"] = step_metrics(t, np.asarray(hist.force), b, i)
    return out


def figures(out, t, runs, force, loops, currents):
    plt = pyplot()
    if plt is None:
        return []
    last = t >= DURATION - 1.0 - 1e-9
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, a in zip(axes, AMPLITUDES, strict=True):
        for j, r in enumerate(runs):
            if r["kind"] == "loop" and r["amplitude"] == a and "name" not in r:
                ax.plot(1e3 * r["x"][last], 1e-3 * force[j][last], label=f"{r['level']:g} A")
        ax.set(title=f"{a * 1e3:g} mm, 1 Hz (Figs. 9–10)", xlabel="x [mm]", ylabel="F [kN]")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "seed002_loops.png", dpi=120)
    plt.close(fig)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    for a in AMPLITUDES:
        k = [loops[(c, a)]["k_eff"] for c in currents]
        c_ = [loops[(c, a)]["c_eff"] for c in currents]
        e = [100 * loops[(c, a)]["asymmetry"] for c in currents]
        axes[0].semilogy(currents, k, "o-", label=f"{a * 1e3:g} mm")
        axes[1].plot(currents, 1e-3 * np.asarray(c_), "o-", label=f"{a * 1e3:g} mm")
        axes[2].plot(currents, e, "o-", label=f"{a * 1e3:g} mm")
    axes[0].set(xlabel="I [A]", ylabel="k_eff [N/m]", title="Fig. 12")
    axes[1].set(xlabel="I [A]", ylabel="c_eff [kN·s/m]", title="Fig. 12")
    axes[2].set(xlabel="I [A]", ylabel="ε [%]", title="Fig. 11")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "seed002_equivalent.png", dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    for j, r in enumerate(runs):
        if r["kind"] == "step":
            ax.plot(t, force[j], label=r["name"])
    ax.set(xlabel="t [s]", ylabel="F [N]", title="current steps on the 0.03 m/s triangle (Fig. 13)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "seed002_steps.png", dpi=120)
    plt.close(fig)
    return ["seed002_loops.png", "seed002_equivalent.png", "seed002_steps.png"]


def main(argv=None):
    """Run the reproduction (`--quick`, `--out DIR`); returns the report dict."""
    args, out = command_line(argv, __doc__, "results/seed002", "three currents, no current drive")
    start = time.time()
    rows = []
    field_info = field_rows(rows)
    currents, runs = build_runs(args.quick)
    force, b, coil = run_batch(runs)
    print(f"{len(runs)} rig runs of {DURATION:g} s: {time.time() - start:.1f} s")
    t = grid()
    loops, steps, named = {}, {}, {}
    for j, r in enumerate(runs):
        if r["kind"] == "loop" and "name" not in r:
            loops[(r["level"], r["amplitude"])] = loop_metrics(t, r["x"], force[j])
        elif r["kind"] == "step":
            steps[r["name"]] = step_metrics(t, force[j], b[j], coil[j])
        else:
            named[r["name"]] = j
    if not args.quick:
        steps.update(current_drive_steps())
    d = SEED002_COMPRESSIBLE
    field = d.field
    reluctance1 = float(field.turns**2 / field.inductance(1.0))
    peak = lambda m: max(m["rebound"], m["compression"])  # noqa: E731
    thin = {(c, a): peak(loop_metrics(t, runs[j]["x"], force[j]))
            for c in (0.0, 1.6) for a in AMPLITUDES
            for j in [named[f"thinning_{c}_{a}"]]}  # fmt: skip
    gas = float((d.reservoir_pressure + d.atmospheric_pressure) * d.polytropic_index
                * d.valve.rod_area**2 / d.gas_volume)  # fmt: skip
    b_needed, hc_needed = hc_for_residual()
    extra = dict(
        thinning={"ratio_1.6A": thin[(1.6, 0.025)] / thin[(1.6, 0.015)],
                  "ratio_0A": thin[(0.0, 0.025)] / thin[(0.0, 0.015)],
                  "peak_0A_15mm": thin[(0.0, 0.015)]},
        gas_stiffness=gas,
        chamber_stiffness=float(d.chamber_stiffness()),
        tau=dict(coil=float(field.inductance(1.0)) / float(field.resistance),
                 eddy=float(field.eddy_conductance) / reluctance1),
        b_needed=b_needed, hc_needed=hc_needed,
    )  # fmt: skip
    loop_rows(rows, loops, extra)
    step_rows(rows, steps, extra)
    if "limit" in named:
        incompressible_row(rows, t, force[named["limit"]])
    files = figures(out, t, runs, force, loops, currents)
    report = dict(
        seed=SEED, quick=args.quick, tolerance=TOLERANCE, rows=rows,
        loops=[dict(current=c, amplitude=a, **m) for (c, a), m in sorted(loops.items())],
        steps=steps, field=field_info, extra=extra, figures=files,
        wall_time_s=time.time() - start,
    )  # fmt: skip
    (out / "seed002.json").write_text(json.dumps(report, indent=2))
    print_rows(rows)
    print(f"wrote {out / 'seed002.json'} in {time.time() - start:.1f} s")
    return report


if __name__ == "__main__":
    main()
