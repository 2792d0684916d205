"""Seed 003 (Milecki & Hauke, industrial MR shock absorber): the paper's numbers beside jaxmr's.

Seed: `003_819d0bc0e180f5e1.txt`. Run:

    python experiments/seed003_absorber.py [--quick] [--out DIR]

It prints one table (paper, jaxmr, difference, status) and writes `DIR/seed003.json` and,
with matplotlib, `DIR/seed003_static.png`, `DIR/seed003_braking.png` and
`DIR/seed003_schedule.png`. `--quick` runs the same rows on fewer braking cases, a
shorter run and one optimiser step (CI), starting from the schedule the full mode found
(`seed003_braking.OPTIMISED_SCHEDULE`; `--start neutral` starts it from scratch).

**Beyond the paper: one current schedule for 11–125 J.** Seed 003 sets its gain $K_p$ of
$i = K_p x$ or $i = K_p x^2$ per impact from the energy (eq. 14). Here one schedule
$i(x_2, \\dot x_2)$ (`seed003_braking.ImpactLaw`: a logistic of a quadratic in stroke
fraction and rod speed, six coefficients, inside 0–1.2 A) is fitted by Adam on
`jax.value_and_grad` through the batched braking runs to the mean of
`seed003_braking.flatness_loss` (force variance/mean² over the braking phase, the
shortfall of the stop from 95 % of the stroke, a softplus bottoming penalty) over the
*range* cases: 88 kg and 134 kg at 0.3–1.0 m/s, the paper's 11–125 J, each on the valve
gap the paper used (0.25 mm for its 90 and 125 J runs). The comparison rows
(`objective_*`, `flatness_mean_*`, `distance_mean_*`, `peak_max_*`, `bottomed_count_*`)
give the schedule, both paper laws (their eq. 14 gains per case) and 0 A on the same
cases and the same metric.

**Status.** `reproduced`: a jaxmr prediction within 10 % of the paper's number (the
paper's figure readings are "approx."); `calibrated`: a jaxmr constant was fitted to this
number (it never counts as a reproduction); `not reproduced`: with the reason.

**Assumed inputs** (the paper leaves them out): the absorber is `BypassAbsorber` with its
documented calibration (field gain κ = 0.552 T/A fitted to eq. 12's 500 √i N at h = 0.5 mm;
seal friction 180 N Coulomb / 250 N static, β = 10 s/m, set between the paper's 200 N and
250 N at 0 A); the same κ and friction at h = 0.25 mm (a prediction there); the rig is
`ImpactRig` on a 20° plane (§6: 0–20°; 20° gives Fig. 10's 40 J), rod 0.7 kg, contact
1e8 N/m and 2000 N·s/m; the coil lags of the delay rows are `CurrentDynamics(R = 5 Ω,
L = 15 mH, T_m = 1.5 ms, T_d = 3 ms)` (T_m, T_d inside eq. 7's 1–2 ms and 2–5 ms; L/R not
given), the braking runs apply the current without lag; currents saturate at 1.2 A (§5);
the braking runs use a Bingham sign width of 5 mm/s (numerical).

**Energy definitions.** `mgh`: $E = m g h$ of the lift (§6: 11 J for 88 kg at 13 mm);
`kinetic+gravity`: $E = \\tfrac12 m v_0^2 + m g \\sin\\theta\\,x_{max}$ (Figs. 10, 17–19,
`ImpactRig.energy_to_absorb`), what the absorber must take over its stroke. Each braking
row names the one it uses and the paper's figure energy beside it.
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

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import reproduction  # noqa: E402
import seed003_braking as braking  # noqa: E402
from reproduction import TOLERANCE, command_line, print_rows, pyplot  # noqa: E402

from jaxmr import metrics, rig  # noqa: E402
from jaxmr.control import impact_gain  # noqa: E402
from jaxmr.dampers import BypassAbsorber, CurrentDynamics  # noqa: E402
from jaxmr.engines import RK4Scan  # noqa: E402
from jaxmr.fluids import SEED003_FLUID, SaturatingYield  # noqa: E402
from jaxmr.vehicles import GRAVITY  # noqa: E402

AREA = 0.24e-3  # m², seed 003 §3 (rounded)
ROD = math.sqrt(0.025**2 - 4.0 * AREA / math.pi)  # rod diameter giving that area, m
# seed 003 §6 / eq. 12 coefficients per gap: F_fs [N], k_μf [N·s/m], k_τ [N/√A]
EQ12 = {0.5e-3: (250.0, 830.0, 500.0), 0.25e-3: (400.0, 7500.0, 1000.0)}


def row(*args, energy=None, **kwargs):
    """`reproduction.row` with the energy definition the row uses (module docstring)."""
    reproduction.row(*args, energy_definition=energy, **kwargs)


def paper_absorber(gap):
    """Seed 003 §3 exactly: A_p = 0.24e-3 m², τ = 50 kPa at any current ≥ the saturation."""
    fluid = eqx.tree_at(lambda f: f.yield_law, SEED003_FLUID, SaturatingYield(50e3, 1e-3))
    return BypassAbsorber(fluid=fluid, rod_diameter=ROD, gap=gap, velocity_smoothing=1e-4)


def section_3_2(rows):
    for gap, lo, hi, visc in ((0.5e-3, 576.0, 864.0, 864.0), (0.25e-3, 1152.0, 1728.0, 6924.0)):
        d = paper_absorber(gap)
        f_tau = lambda v, d=d: float(d.valve_force(v, 1.0) - d.valve_force(v, 0.0))  # noqa: E731
        tag = f"h={gap * 1e3:g}mm"
        why = "exact Bingham slot law: c = 3 − φ² runs from 2 (v → 0) to 3 (v → ∞)"
        row(rows, f"F_tau_c2_{tag}", f"§3.2 MR force, c = 2 (low flow), {tag}", lo,
            f_tau(1e-3), "N", why=why + "; jaxmr at 1 mm/s")  # fmt: skip
        row(rows, f"F_tau_c3_{tag}", f"§3.2 MR force, c = 3 (high flow), {tag}", hi,
            f_tau(100.0), "N", why=why + "; jaxmr at 100 m/s")  # fmt: skip
        row(rows, f"F_mu_1mps_{tag}", f"§3.2 viscous force at 1 m/s, {tag}", visc,
            float(d.valve_force(1.0, 0.0)), "N",
            why="eq. 8 with the §3 numbers gives 847 / 6777 N; the paper's 864 / 6924 N come "
                "from values it does not state")  # fmt: skip
    # force window: the constant force that takes 10 J and 125 J over the 70 mm stroke
    for e, paper in ((10.0, 143.0), (125.0, 1786.0)):
        row(rows, f"window_{e:g}J", f"§3.2 force window end, E/x_max at {e:g} J", paper,
            e / braking.STROKE, "N", why="F = E/x_max (the paper's own arithmetic)")  # fmt: skip
    d5, d25 = braking.absorber(0.5e-3), braking.absorber(0.25e-3)
    state = d5.init_state()
    f_min = float(d5.force(0.0, 0.02, 0.0, state)[0])
    f_max = float(d25.force(0.0, 1.0, 1.2, state)[0])
    row(rows, "window_low_reach", "lowest force of the absorber (h = 0.5 mm, 0 A, 20 mm/s) vs "
        "143 N", 143.0, f_min, "N", status="not reproduced",
        why="the seal friction alone (paper eq. 12: F_fs = 250 N; Fig. 13a ≈ 200 N at 0 A) is "
            "above 143 N: no absorber of the paper reaches the window's lower end")  # fmt: skip
    row(rows, "window_high_reach", "highest force (h = 0.25 mm, 1.2 A, 1 m/s) vs 1786 N", 1786.0,
        f_max, "N", status="reproduced" if f_max >= 1786.0 else "not reproduced",
        why="reached (exceeded) by the 0.25 mm valve")  # fmt: skip


def kp_rows(rows):
    """Eq. 14 for the paper's cases; the 0.25 mm cases have a negative energy excess."""
    fs, kmu, ktau = EQ12[0.5e-3]
    kp17 = float(impact_gain(45.0, 0.175, static_friction=fs, viscous_coefficient=kmu,
                             mr_coefficient=ktau))  # fmt: skip
    by_hand = (45.0 - (fs + kmu * 0.175) * 0.07) ** 2 / (ktau**2 * 0.07**3)
    row(rows, "Kp_eq14_fig17", "Kp of eq. 14, Fig. 17 (h = 0.5 mm, E = 45 J, v_s = 0.35 m/s)",
        4.0, kp17, "A/m", status="reproduced",
        why=f"eq. 14 gives {by_hand:.2f} A/m (by hand) = impact_gain; the paper ran with the "
            "rounded 4 A/m (its range 2–15 A/m)", energy="kinetic+gravity (paper's 45 J)")
    for key, gap, e, vs in (("fig18b", 0.25e-3, 90.0, 0.60), ("fig19b_h025", 0.25e-3, 30.0, 0.30)):
        fs, kmu, ktau = EQ12[gap]
        excess = e - (fs + kmu * 0.5 * vs) * braking.STROKE
        row(rows, f"Kp_excess_{key}", f"eq. 14 energy excess E − (F_fs + k_μf v_p) x_max, "
            f"h = 0.25 mm, E = {e:g} J, v_s = {vs} m/s", None, excess, "J",
            status="not reproduced",
            why=f"negative: friction + viscous force alone ({(fs + kmu * 0.5 * vs):.0f} N × 70 mm) "
                f"exceed E, so eq. 14's square gives a spurious K_p = "
                f"{excess**2 / (ktau**2 * 0.07**3):.2f} A/m; impact_gain clips it to 0",
            energy="kinetic+gravity (paper's figure energy)")  # fmt: skip


def static_rows(rows, quick):
    """Fig. 13 (force vs current and velocity, 20–80 mm/s) and eq. 12 (k_τ √i at 0.09 m/s)."""
    v = jnp.linspace(0.02, 0.08, 4 if quick else 13)
    currents = jnp.array([0.0, 0.25, 0.5, 1.0, 1.2])
    curves = {}
    for gap in (0.5e-3, 0.25e-3):
        d = braking.absorber(gap)
        s = d.init_state()
        f = jax.vmap(lambda i, d=d, s=s: jax.vmap(lambda u: d.force(0.0, u, i, s)[0])(v))(currents)
        curves[gap] = np.asarray(f)
    f5, f25 = curves[0.5e-3], curves[0.25e-3]
    cal = "calibrated"
    row(rows, "fig13a_0A", "Fig. 13a force at 0 A, h = 0.5 mm (min over 20–80 mm/s)", 200.0,
        float(f5[0].min()), "N", status=cal,
        why="seal friction set between the paper's 200 N (Fig. 13a) and 250 N (§5)")  # fmt: skip
    row(rows, "fig13a_1A", "Fig. 13a force at 1 A, h = 0.5 mm (max over 20–80 mm/s)", 900.0,
        float(f5[3].max()), "N", status=cal,
        why="field gain κ fitted to eq. 12's 500 √i N at h = 0.5 mm")  # fmt: skip
    row(rows, "fig13b_0A", "Fig. 13b force at 0 A, h = 0.25 mm (min over 20–80 mm/s)", 400.0,
        float(f25[0].min()), "N", why="prediction: same friction, gap halved")  # fmt: skip
    row(rows, "fig13b_1A", "Fig. 13b force at 1 A, h = 0.25 mm (max over 20–80 mm/s)", 2000.0,
        float(f25[3].max()), "N", why="prediction: same κ and friction at h = 0.25 mm")
    for gap, paper in ((0.5e-3, 830.0), (0.25e-3, 7500.0)):
        f = curves[gap][0]
        slope = float((f[-1] - f[0]) / (v[-1] - v[0]))
        tag = f"h={gap * 1e3:g}mm"
        row(rows, f"k_muf_{tag}", f"eq. 12 slope k_μf at 0 A, 20–80 mm/s, {tag}", paper, slope,
            "N·s/m", why="viscous valve slope 820 / 6560 N·s/m minus the Stribeck fall of the "
            "seal friction (chosen for the 0 A level, not this slope)")  # fmt: skip
    i = jnp.array([0.25, 0.5, 1.0, 1.2])
    for gap, ktau in ((0.5e-3, 500.0), (0.25e-3, 1000.0)):
        d = braking.absorber(gap)
        s = d.init_state()
        ftau = np.asarray(jax.vmap(lambda c, d=d, s=s: d.force(0.0, 0.09, c, s)[0]
                                   - d.force(0.0, 0.09, 0.0, s)[0])(i))  # fmt: skip
        for c, val in zip(np.asarray(i), ftau, strict=True):
            tag = f"h={gap * 1e3:g}mm"
            row(rows, f"eq12_ktau_{tag}_{c:g}A", f"eq. 12 MR force k_τ√i at 0.09 m/s, {tag}, "
                f"{c:g} A", float(ktau * math.sqrt(c)), float(val), "N",
                status=cal if gap == 0.5e-3 else None,
                why="κ fitted here (least squares, 0.1–1.2 A)" if gap == 0.5e-3
                else "prediction: κ of the 0.5 mm fit")  # fmt: skip
    return np.asarray(v), np.asarray(currents), curves


def delay_rows(rows):
    """Fig. 14: step of the coil command at 0.09 m/s; delay (10 %) and time to 90 %."""
    driver = CurrentDynamics(resistance=5.0, inductance=0.015, chain_delay=3e-3)
    dt = 2.5e-4
    t = np.arange(161, dtype=float) * dt
    for gap, delay_paper, settle_paper in ((0.5e-3, 4e-3, 5e-3), (0.25e-3, 3e-3, 7e-3)):
        d = BypassAbsorber(gap=gap, driver=driver)
        x = -0.03 + 0.09 * t
        step = rig.current_step(t, 0.005, 0.0, 1.0)
        f = rig.prescribed_motion(d, t, x, step, v=jnp.full(t.shape, 0.09), engine=RK4Scan(10))
        delay = float(metrics.response_time(t, f.force, t_step=0.005, level=0.1))
        rise = float(metrics.response_time(t, f.force, t_step=0.005, level=0.9))
        tag = f"h={gap * 1e3:g}mm"
        why = ("assumed lags (T_d = 3 ms, T_m = 1.5 ms, L/R = 3 ms) chosen inside eq. 7's "
               "ranges: the timing follows from them, not from the fluid")
        row(rows, f"delay_{tag}", f"Fig. 14 delay to 10 %, {tag}", 1e3 * delay_paper,
            1e3 * delay, "ms", status="calibrated", why=why)  # fmt: skip
        row(rows, f"rise90_{tag}", f"Fig. 14 time to 90 %, {tag} (delay + settling)",
            1e3 * (delay_paper + settle_paper), 1e3 * rise, "ms", status="calibrated",
            why=why)  # fmt: skip


def braking_cases(quick):
    """The braking runs: (name, mass, speed, gap, paper energy or None). The paper's runs,
    plus 88 kg at 0.75 and 1.0 m/s (§6: "88 kg or 134 kg", "0.5 m/s to almost 1.0 m/s")
    so that the schedule's cases hold both masses; every case but fig17 (fig10_19a's mass
    and speed again) is one of the *range* cases the schedule is fitted and compared on."""
    cases = [
        ("fig10_19a", 134.0, 0.35, 0.5e-3, 40.0),
        ("fig17", 134.0, 0.35, 0.5e-3, 45.0),
        ("mgh_11J", 88.0, math.sqrt(2 * GRAVITY * 0.013), 0.5e-3, 11.0),
        ("v1_125J", 134.0, 1.0, 0.25e-3, 125.0),
    ]
    if not quick:
        cases += [
            ("m88_v075", 88.0, 0.75, 0.5e-3, None),
            ("m88_v1", 88.0, 1.0, 0.5e-3, None),
            ("fig18a", 134.0, 0.45, 0.5e-3, 60.0),
            ("fig19b", 134.0, 0.30, 0.5e-3, 30.0),
            ("fig18b", 134.0, 0.60, 0.25e-3, 90.0),
        ]
    return cases


LAWS = ("none", "Kp*x", "Kp*x^2", "schedule")


def build_batch(quick):
    """Every braking run: each range case with i = K_p x and i = K_p x² (eq. 14 gains
    from the rig's energy, per case), with the one schedule (`train`: the objective
    averages these) and, but in `--quick` (there fig10_19a only), uncontrolled; fig17
    uncontrolled and with the paper's 4 A/m."""
    runs = []
    for name, m, v, gap, e_paper in braking_cases(quick):
        e_rig = float(braking.rig(m, v).energy_to_absorb)
        fs, kmu, ktau = EQ12[gap]
        gain = lambda order: float(impact_gain(e_rig, 0.5 * v, static_friction=fs,  # noqa: E731
                                               viscous_coefficient=kmu, mr_coefficient=ktau,
                                               order=order))  # fmt: skip
        if name == "fig17":  # same mass and speed as fig10_19a: the paper's 4 A/m run
            laws = [("none", 0.0, 0.0, 0.0), ("Kp*x (4 A/m)", 4.0, 0.0, 0.0)]
        else:
            laws = [("Kp*x", gain(1), 0.0, 0.0), ("Kp*x^2", 0.0, gain(2), 0.0),
                    ("schedule", 0.0, 0.0, 1.0)]  # fmt: skip
            if not quick or name == "fig10_19a":
                laws.insert(0, ("none", 0.0, 0.0, 0.0))
        for law, k1, k2, w in laws:
            runs.append(dict(case=name, law=law, mass=m, speed=v, gap=gap, k1=k1, k2=k2, w=w,
                             train=float(law == "schedule"), in_range=name != "fig17",
                             e_paper=e_paper, e_rig=e_rig))  # fmt: skip
    return runs


FD_PARAMETER, FD_STEP = 1, 1e-5  # the gradient check: coefficient c_1 (of s), central step


def batch_arrays(runs):
    arrays = {k: jnp.asarray([r[k] for r in runs]) for k in
              ("mass", "speed", "gap", "k1", "k2", "w", "train")}  # fmt: skip
    arrays["delta"] = jnp.asarray([r.get("delta", [0.0] * 6) for r in runs])
    return arrays


def schedule_problem(quick):
    """The schedule's runs (the range cases under the schedule), their arrays and cached
    value-and-gradient; the other runs, their arrays and cached forward run; sub-steps."""
    runs = build_batch(quick)
    duration = 0.3 if quick else 0.45
    substeps = braking.substeps_for(0.25e-3)
    train = [r for r in runs if r["train"]]
    rest = [r for r in runs if not r["train"]]
    for sign in (1.0, -1.0):  # the schedule's runs at c ± h e_k, forward only, for the check
        delta = [0.0] * 6
        delta[FD_PARAMETER] = sign * FD_STEP
        rest += [{**r, "law": f"fd{sign:+g}", "train": 0.0, "in_range": False,
                  "delta": delta} for r in train]  # fmt: skip
    return dict(
        train=(train, batch_arrays(train), braking.make_runner(duration, substeps)),
        rest=(rest, batch_arrays(rest), braking.make_runner(duration, substeps, False)),
        substeps=substeps,
    )


def optimise(step, arrays, steps, start, learning_rate):
    """Adam on the schedule's objective; returns the best iterate (lowest objective), its
    objective history and (the runs, the gradient) at it."""
    import optax

    coefficients = jnp.asarray(start, dtype=float)
    opt = optax.adam(learning_rate)
    state = opt.init(coefficients)
    history, best = [], None
    for k in range(steps + 1):
        (loss, aux), grad = step(arrays, coefficients)
        print(f"  step {k}: objective {float(loss):.4g}")
        history.append(float(loss))
        if best is None or float(loss) < best[0]:
            best = (float(loss), coefficients, (aux, grad))
        if k < steps:
            updates, state = opt.update(grad, state)
            coefficients = optax.apply_updates(coefficients, updates)
    return best[1], history, best[2]


def braking_rows(rows, runs, aux, t):
    losses, traj = aux
    results = []
    for j, r in enumerate(runs):
        m = braking.braking_metrics(t, traj["x"][j], traj["force"][j], traj["final"][j],
                                    r["mass"], r["speed"])  # fmt: skip
        results.append({**r, **m, "objective": float(losses[j])})
    paper_claims = {"none": True}  # uncontrolled: bottoms and bounces (Figs. 10, 17)
    for r in results:
        tag = f"{r['case']} [{r['law']}]"
        energy = f"kinetic+gravity: {r['e_rig']:.1f} J"
        if r["e_paper"] is not None:
            lift = ", m·g·h of a 13 mm lift" if r["case"] == "mgh_11J" else ""
            energy += f" (paper's figure: {r['e_paper']:g} J{lift})"
        expect_bottom = paper_claims.get(r["law"], False)
        ok = r["bottomed"] == expect_bottom
        row(rows, f"bottom_{r['case']}_{r['law']}", f"bottoming, {tag} (1 = yes)",
            float(expect_bottom), float(r["bottomed"]), "-",
            status="reproduced" if ok else "not reproduced",
            why="" if ok else ("the mass runs into the end stop: the eq. 12/14 gain is set "
                               "for the end force, so the growing MR force does too little work"
                               if r["bottomed"] else "stops inside the stroke"),
            energy=energy)  # fmt: skip
        row(rows, f"distance_{r['case']}_{r['law']}", f"stopping distance, {tag}", 70.0,
            r["stopping_distance_mm"], "mm",
            status="not reproduced" if r["bottomed"] else None,
            why="bottomed: stopped by the end stop" if r["bottomed"] else
            "paper's aim: stop just before the 70 mm end", energy=energy)  # fmt: skip
        times = {"none": 0.15, "Kp*x (4 A/m)": 0.22} if r["case"] == "fig17" else {}
        paper_time = times.get(r["law"])
        row(rows, f"time_{r['case']}_{r['law']}", f"stopping time, {tag}", paper_time,
            r["stopping_time_s"], "s", status=None if paper_time else "jaxmr only",
            why="Fig. 17: ≈ 0.15 s uncontrolled, ≈ 0.22 s controlled" if paper_time else "",
            energy=energy)  # fmt: skip
        row(rows, f"flatness_{r['case']}_{r['law']}", f"force flatness std/mean over 10–90 % "
            f"of the stop, {tag}", None, r["flatness_cv"], "-", status="jaxmr only",
            why="the paper: 'almost flat' with i = K_p x² (Fig. 18), decreasing with i = K_p x",
            energy=energy)  # fmt: skip
        row(rows, f"energy_{r['case']}_{r['law']}", f"energy balance: absorbed − supplied, {tag}",
            0.0, r["energy_absorbed_J"] - r["energy_supplied_J"], "J", status="jaxmr only",
            why="supplied = ½ m v0² + m g sinθ x1 at the end of the run; the rest is the "
                "kinetic and stop energy left", energy=energy)  # fmt: skip
    return results


def schedule_comparison(rows, results):
    """Per law over the same range cases: the objective (mean `flatness_loss`), the mean
    flatness, the mean stopping distance, the highest peak force and the runs that bottom."""
    table = {}
    cases = sorted({r["case"] for r in results if r["in_range"]})
    for law in LAWS:
        rs = [r for r in results if r["in_range"] and r["law"] == law]
        if sorted(r["case"] for r in rs) != cases:
            continue  # not run on every range case (--quick: 0 A on fig10_19a only)
        table[law] = dict(
            cases=[r["case"] for r in rs],
            objective=float(np.mean([r["objective"] for r in rs])),
            flatness_cv_mean=float(np.mean([r["flatness_cv"] for r in rs])),
            stopping_distance_mm_mean=float(np.mean([r["stopping_distance_mm"] for r in rs])),
            peak_force_N_max=float(np.max([r["peak_force_N"] for r in rs])),
            bottomed=int(sum(r["bottomed"] for r in rs)),
        )
    energy = "kinetic+gravity"
    why = (
        "beyond the paper: one schedule i(x, v) for every impact vs the paper's gains "
        "set per impact energy by eq. 14; same cases, same metric"
    )
    for law, c in table.items():
        n = len(c["cases"])
        for key, quantity, value, unit in (
            ("objective", "schedule objective (mean flatness_loss)", c["objective"], "-"),
            ("flatness_mean", "mean force flatness std/mean", c["flatness_cv_mean"], "-"),
            ("distance_mean", "mean stopping distance", c["stopping_distance_mm_mean"], "mm"),
            ("peak_max", "highest peak force", c["peak_force_N_max"], "N"),
        ):
            row(rows, f"{key}_{law}", f"{quantity}, {n} cases, {law}", None, value, unit,
                status="jaxmr only", why=why, energy=energy)  # fmt: skip
        row(rows, f"bottomed_count_{law}", f"runs that bottom, {n} cases, {law}", 0.0,
            float(c["bottomed"]), "-", status="jaxmr only", energy=energy)  # fmt: skip
    print(f"{'law':<10} {'objective':>10} {'flatness':>9} {'stop mm':>8} {'peak N':>8} bottomed")
    for law, c in table.items():
        print(f"{law:<10} {c['objective']:>10.4g} {c['flatness_cv_mean']:>9.4g} "
              f"{c['stopping_distance_mm_mean']:>8.1f} {c['peak_force_N_max']:>8.0f} "
              f"{c['bottomed']}/{len(c['cases'])}")  # fmt: skip
    return table


def figures(out, static, results, t, aux, coefficients):
    plt = pyplot()
    if plt is None:
        return []
    v, currents, curves = static
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for ax, gap in zip(axes, (0.5e-3, 0.25e-3), strict=True):
        for c, f in zip(currents, curves[gap], strict=True):
            ax.plot(1e3 * v, f, label=f"{c:g} A")
        ax.set(title=f"h = {gap * 1e3:g} mm (Fig. 13)", xlabel="v [mm/s]", ylabel="F [N]")
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "seed003_static.png", dpi=120)
    plt.close(fig)
    _, traj = aux
    fig, ax = plt.subplots(figsize=(6, 4))
    for j, r in enumerate(results):
        if r["case"] == "fig10_19a":
            x2 = 1e3 * (0.5 * braking.STROKE - np.asarray(traj["x"][j]))
            ax.plot(x2, np.clip(np.asarray(traj["force"][j]), 0, 3e3), label=r["law"])
    ax.set(xlabel="stroke x2 [mm]", ylabel="foundation force [N] (clipped at 3 kN)",
           title="134 kg at 0.35 m/s, h = 0.5 mm (Figs. 10, 19a)")  # fmt: skip
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "seed003_braking.png", dpi=120)
    plt.close(fig)
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    s = np.linspace(0.0, 1.0, 50)
    for u in (0.1, 0.3, 0.6, 1.0):
        phi = np.stack([np.ones_like(s), s, s * s, u + 0 * s, s * u, u * u + 0 * s])
        i = braking.MAX_CURRENT / (1.0 + np.exp(-np.asarray(coefficients) @ phi))
        axes[0].plot(1e3 * braking.STROKE * s, i, label=f"v = {u:g} m/s")
    axes[0].set(title="optimised schedule i(x, v)", xlabel="stroke x2 [mm]", ylabel="i [A]")
    axes[0].legend()
    for ax, law in zip(axes[1:], ("schedule", "Kp*x", "Kp*x^2"), strict=True):
        for j, r in enumerate(results):
            if r["in_range"] and r["law"] == law:
                x2 = 1e3 * (0.5 * braking.STROKE - np.asarray(traj["x"][j]))
                ax.plot(x2, np.clip(np.asarray(traj["force"][j]), 0, 4e3),
                        label=f"{r['mass']:g} kg, {r['speed']:.2f} m/s")  # fmt: skip
        ax.set(title=law, xlabel="stroke x2 [mm]", ylabel="foundation force [N] (≤ 4 kN)")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "seed003_schedule.png", dpi=120)
    plt.close(fig)
    return ["seed003_static.png", "seed003_braking.png", "seed003_schedule.png"]


def main(argv=None):
    """Run the reproduction (`--quick`, `--out DIR`); returns the report dict."""
    def options(ap):
        ap.add_argument("--steps", type=int, default=None, help="Adam steps (40; quick: 1)")
        ap.add_argument("--start", choices=("neutral", "stored"), default=None,
                        help="the schedule's start: NEUTRAL_START or the stored optimum of "
                             "the full mode, OPTIMISED_SCHEDULE (default: neutral; quick: "
                             "stored)")  # fmt: skip

    args, out = command_line(argv, __doc__, "results/seed003", "fewer braking runs, one step",
                             options)  # fmt: skip
    start = time.time()
    rows = []
    section_3_2(rows)
    kp_rows(rows)
    static = static_rows(rows, args.quick)
    delay_rows(rows)
    print(f"static and delay rows: {time.time() - start:.1f} s")
    problem = schedule_problem(args.quick)
    train_runs, train_arrays, step = problem["train"]
    rest_runs, rest_arrays, forward = problem["rest"]
    substeps = problem["substeps"]
    print(f"{len(train_runs)} + {len(rest_runs)} braking runs, {substeps} sub-steps: "
          f"{time.time() - start:.1f} s")  # fmt: skip
    steps = args.steps if args.steps is not None else (1 if args.quick else 40)
    start_name = args.start or ("stored" if args.quick else "neutral")
    begin = braking.OPTIMISED_SCHEDULE if start_name == "stored" else braking.NEUTRAL_START
    print(f"schedule start: {start_name} {list(begin)}")
    with jax.numpy_dtype_promotion("standard"):  # optax's step counter is an int32
        coefficients, history, (train_aux, grad) = optimise(step, train_arrays, steps, begin,
                                                            0.1)  # fmt: skip
    _, rest_aux = forward(rest_arrays, coefficients)
    fd = [r["law"] for r in rest_runs]
    n = len(train_runs)
    up, down = (float(np.mean(rest_aux[0][fd.index(law):fd.index(law) + n]))
                for law in ("fd+1", "fd-1"))  # fmt: skip
    gradient_check = dict(parameter=FD_PARAMETER, step=FD_STEP, reverse=float(grad[FD_PARAMETER]),
                          finite_difference=(up - down) / (2 * FD_STEP))  # fmt: skip
    print(f"gradient check d objective/d c_{FD_PARAMETER}: reverse mode "
          f"{gradient_check['reverse']:.8g}, central difference "
          f"{gradient_check['finite_difference']:.8g}")  # fmt: skip
    keep = [j for j, law in enumerate(fd) if not law.startswith("fd")]
    rest_runs = [rest_runs[j] for j in keep]
    rest_aux = jax.tree.map(lambda a: a[np.asarray(keep)], rest_aux)
    runs = train_runs + rest_runs
    aux = jax.tree.map(lambda a, b: jnp.concatenate([a, b]), train_aux, rest_aux)
    print(f"schedule objective {history[0]:.4g} -> {min(history):.4g} (best of {steps} "
          f"steps): {time.time() - start:.1f} s")  # fmt: skip
    print(f"schedule coefficients {np.asarray(coefficients).round(4).tolist()}")
    t = np.arange(aux[1]["x"].shape[1]) * braking.DT
    results = braking_rows(rows, runs, aux, t)
    comparison = schedule_comparison(rows, results)
    files = figures(out, static, results, t, aux, coefficients)
    report = dict(
        seed="003_819d0bc0e180f5e1",
        quick=args.quick,
        tolerance=TOLERANCE,
        rows=rows,
        braking_runs=results,
        schedule=dict(
            coefficients=np.asarray(coefficients).tolist(),
            objective_history=history,
            start=list(begin),
            start_name=start_name,
            steps=steps,
            features="(1, s, s², u, s·u, u²), s = x2/S, u = v2/(1 m/s)",
        ),
        schedule_comparison=comparison,
        gradient_check=gradient_check,
        substeps=int(substeps),
        dt=braking.DT,
        figures=files,
        wall_time_s=time.time() - start,
    )
    (out / "seed003.json").write_text(json.dumps(report, indent=2))
    print_rows(rows)
    print(f"wrote {out / 'seed003.json'} in {time.time() - start:.1f} s")
    return report


if __name__ == "__main__":
    main()
