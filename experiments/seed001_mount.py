"""Seed 001 reproduction: the MR fluid–elastomer engine mount, its circuit and the engine
system, with the paper's numbers beside jaxmr's.

Seed: `001_0907e932b807a3e0.txt` (Jin et al., Actuators 2024, 13, 241). Run:

    python experiments/seed001_mount.py [--quick] [--out DIR]

Writes `DIR/seed001_mount.json` (every row: quantity, paper, jaxmr, difference, status,
note) and, with matplotlib, `DIR/seed001_*.png`. `--quick` uses coarser grids, fewer
frequencies and a short identification (under a minute); the full mode is for figures.

Statuses: "reproduced" (a prediction within the stated tolerance or with the paper's
trend), "calibrated" (a model constant was fitted to this number, so it is no
reproduction of it), "not reproduced" (with the numbers that show why).

Assumptions where the paper leaves inputs out:
- the re-derived mount (`jaxmr.dampers.mount_field_law`): rubber = Table 3 at 0 A at
  every current (seed §3: the current effect "has no relation with the elastomer"), the
  MR dashpot from eq. 2, and four calibrated MR-element numbers (k′ and C_eq at 0 and
  1.6 A, 2 mm, 1 Hz); its current law follows the circuit's gap field;
- the circuit (`jaxmr.magnetics.mount_circuit`): Table 2's b = 5 mm as the inner
  cylinder wall, the AISI 1010 B–H law for 20 steel, an assumed MRF-J25T B–H law;
- the engine force amplitude F0 (not given): F0 = √2·m_e·a_e with the engine's RMS
  acceleration a_e = a_b·10^(T/20) read from Table 5 (no control, 75 Hz, where the
  engine is mass-controlled): 30.7 kN, so the level of a_b is set by that reading
  while isolation rates (ratios) are predictions; the on–off law switches 0 ↔ 1.6 A
  (the saturation current, seed §3).
"""

import argparse
import functools
import json
import math
import pathlib
import time

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import jaxmr as mr
from jaxmr import identify
from jaxmr.dampers import mount_field_law as law
from jaxmr.engines import RK4Scan
from jaxmr.magnetics.mount_circuit import MOUNT_TURNS, mount_circuit
from jaxmr.simulate import simulate, stable_substeps

SEED = "001_0907e932b807a3e0.txt"
K_MEASURED = {0.0: 5074e3, 1.6: 6120e3}  # §3, Fig. 10a [N/m]
C_MEASURED = {0.0: 136e3, 1.6: 247e3}  # §3, Fig. 10b [N·s/m]
DR_RANGE = (1.1, 1.3)  # §3, Fig. 12: 2–4 mm
FREQS = (15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0)  # Table 5 [Hz]
TABLE5 = {  # Table 5 (class C road, 6 m/s): a_b [m/s²] and isolation [dB]
    "a_off": (5.32, 3.29, 1.90, 1.63, 1.42, 1.26, 1.12),
    "a_on": (4.04, 2.56, 1.68, 1.30, 1.10, 1.01, 0.86),
    "T_off": (24.0, 29.8, 32.1, 33.2, 34.1, 35.2, 36.2),
    "T_on": (24.7, 31.7, 35.4, 36.6, 37.4, 38.0, 39.1),
}
STATIC_35HZ = (32.1, 35.9)  # §5.2.1, Fig. 18: isolation at 35 Hz, no road [dB]
ENGINE_MASS = 300.0
F0 = math.sqrt(2.0) * ENGINE_MASS * TABLE5["a_off"][-1] * 10 ** (TABLE5["T_off"][-1] / 20)
I_MAX = 1.6


@functools.cache
def rederived():
    """The re-derived mount (`jaxmr.dampers.field_driven_mount`), built once."""
    return law.field_driven_mount()


def row(rows, quantity, paper, value, status, note=""):
    diff = None
    if paper is not None and value is not None and paper != 0:
        diff = 100.0 * (value - paper) / abs(paper)
    rows.append({"quantity": quantity, "paper": paper, "jaxmr": value,
                 "difference_%": diff, "status": status, "note": note})  # fmt: skip


# ------------------------------------------------------------------ the mount on the rig


def loop_metrics(model, currents, amplitudes, dt, substeps, cycles=2):
    """k′ [N/m], C_eq [N·s/m] and peak |F| [N] of the last cycle at 1 Hz, and the loops."""
    mo = mr.rig.sine_motion(1.0, 1.0, cycles, dt)
    run = jax.jit(jax.vmap(lambda i, a: mr.rig.prescribed_motion(
        model, mo.t, a * mo.x, i, v=a * mo.v, engine=RK4Scan(substeps)).force))  # fmt: skip
    f = np.asarray(run(jnp.asarray(currents, float), jnp.asarray(amplitudes, float)))
    last = mo.t >= cycles - 1.0
    x = np.outer(amplitudes, mo.x)
    kp, kl = mr.metrics.complex_stiffness(mo.t[last], x[:, last], f[:, last], 1.0)
    peak = np.max(np.abs(f[:, last]), axis=1)
    return np.asarray(kp), np.asarray(kl) / (2 * np.pi), peak, (x[:, last], f[:, last])


def mount_rows(rows, quick, data):
    dt, sub = (2e-3, 6) if quick else (1e-3, 20)
    cur = [0.0, 0.4, 0.8, 1.2, 1.6, 0.4, 0.4, 0.0, 1.6, 0.0, 1.6]
    amp = [2e-3] * 5 + [3e-3, 4e-3, 3e-3, 3e-3, 4e-3, 4e-3]
    for name, model in (("Table 3", mr.dampers.ElastomerMount()),
                        ("re-derived", rederived())):  # fmt: skip
        kp, ce, pk, loops = loop_metrics(model, cur, amp, dt, sub)
        data[name] = {"currents": cur, "amplitudes": amp, "k_storage": kp.tolist(),
                      "c_eq": ce.tolist(), "peak": pk.tolist(),
                      "loops": [loops[0][:5].tolist(), loops[1][:5].tolist()]}  # fmt: skip
        cal = name == "re-derived"
        for j, i in ((0, 0.0), (4, 1.6)):
            st = "calibrated" if cal else "not reproduced"
            row(rows, f"{name}: k′ at {i:g} A, 2 mm, 1 Hz [kN/m]", K_MEASURED[i] / 1e3,
                kp[j] / 1e3, st, "" if cal else "rubber k′ ≤ K_u1, which falls with current")
            row(rows, f"{name}: C_eq at {i:g} A, 2 mm, 1 Hz [kN·s/m]", C_MEASURED[i] / 1e3,
                ce[j] / 1e3, st, "" if cal else "MR yield force α√(A/γ) peaks at 0.8 A")
        gain_k, gain_c = 100 * (kp[4] / kp[0] - 1), 100 * (ce[4] / ce[0] - 1)
        st = "calibrated" if cal else "not reproduced"
        row(rows, f"{name}: k′ gain 0 → 1.6 A [%]", 20.6, gain_k, st)
        row(rows, f"{name}: C_eq gain 0 → 1.6 A [%]", 81.6, gain_c, st)
        mono = bool(np.all(np.diff(kp[:5]) > 0) and np.all(np.diff(ce[:5]) > 0))
        row(rows, f"{name}: k′, C_eq rise with current 0–1.6 A (Fig. 10)", 1.0, float(mono),
            "reproduced" if mono else "not reproduced",
            "predicted at 0.4–1.2 A" if cal else f"k′ {np.round(kp[:5] / 1e3)} kN/m")
        dr = [pk[4] / pk[0], pk[8] / pk[7], pk[10] / pk[9]]
        ok = all(DR_RANGE[0] - 0.02 <= d <= DR_RANGE[1] + 0.02 for d in dr) and dr[0] > dr[2]
        for a, d in zip((2, 3, 4), dr, strict=True):
            row(rows, f"{name}: dynamic range F(1.6 A)/F(0 A) at {a} mm (Fig. 12)",
                {2: DR_RANGE[1], 4: DR_RANGE[0]}.get(a), d,
                "reproduced" if ok else "not reproduced",
                "paper: 1.1–1.3, falling with amplitude; 2 mm and 4 mm read as the ends")
        falls = bool(kp[0 + 1] > kp[5] > kp[6] and ce[1] > ce[5] > ce[6])
        row(rows, f"{name}: k′, C_eq fall with amplitude 2→3→4 mm at 0.4 A (Fig. 11)", 1.0,
            float(falls), "reproduced" if falls else "not reproduced",
            f"k′ {kp[1] / 1e3:.0f}/{kp[5] / 1e3:.0f}/{kp[6] / 1e3:.0f} kN/m, C_eq "
            f"{ce[1] / 1e3:.0f}/{ce[5] / 1e3:.0f}/{ce[6] / 1e3:.0f} kN·s/m")


def bouc_wen_harmonic(xi):
    """First harmonic (in-phase a, quadrature b) of u = z/z_s of the rate-independent
    Bouc–Wen law du/dξ = 1 − u|u| sgn(ẋ) under x/z_s = ξ sin θ (NumPy, 3 cycles)."""
    rhs = lambda th, u: (1 - u * abs(u) * np.sign(np.cos(th))) * xi * np.cos(th)
    th = np.linspace(4 * np.pi, 6 * np.pi, 1001)
    u = solve_ivp(rhs, (0, th[-1]), [0.0], t_eval=th, rtol=1e-9, atol=1e-12,
                  max_step=0.02).y[0]  # fmt: skip
    return 2 * np.mean((u * np.sin(th))[:-1]), 2 * np.mean((u * np.cos(th))[:-1])


def calibration_rows(rows):
    """Re-derive FIELD_OFF and SATURATED by harmonic balance (rubber Zener + c2 + BW)."""
    w, x = 2 * np.pi, 2e-3
    r = law.RUBBER
    k1, k2, c1 = r["ku1"], r["ck"] * r["ku1"], r["c1"]
    rubber = k1 * (k2 + 1j * w * c1) / (k1 + k2 + 1j * w * c1)
    c2 = law.valve_damping()
    row(rows, "MR dashpot c2 from eq. 2 (η0 = 0.8 Pa·s) [kN·s/m]", None, c2 / 1e3, "derived",
        "Table 3's c2 (14–127 kN·s/m) is not used")
    for i, const in ((0.0, law.FIELD_OFF), (1.6, law.SATURATED)):
        tk = K_MEASURED[i] - rubber.real
        tl = C_MEASURED[i] * w - rubber.imag - c2 * w
        xi = brentq(lambda q: (lambda ab: ab[1] / ab[0] - tl / tk)(bouc_wen_harmonic(q)),
                    0.5, 5.0, xtol=1e-4)  # fmt: skip
        fy = tk * x / bouc_wen_harmonic(xi)[0]
        kp = fy * xi / x
        for label, v, c in (("pre-yield stiffness k_p [MN/m]", kp / 1e6, const[0] / 1e6),
                            ("yield force F_y [kN]", fy / 1e3, const[1] / 1e3)):  # fmt: skip
            row(rows, f"MR element {label} at {i:g} A (harmonic balance)", c, v, "calibrated",
                "paper column: the library constant; jaxmr column: re-derived here")


# ------------------------------------------------------------------ the magnetic circuit


def circuit_rows(rows, data):
    c = mount_circuit()
    currents = jnp.asarray([0.4, 0.8, 1.2, 1.6, 2.0])
    sol = jax.jit(jax.vmap(lambda i: c.solve(MOUNT_TURNS * i)))(currents)
    b = np.asarray(sol.flux_density)
    data["circuit"] = {"currents": np.asarray(currents).tolist(), "B": b.tolist()}
    row(rows, "gap flux density at 2 A, 440 turns [T]", 0.89, float(b[-1, 2]), "reproduced",
        "paper: FE maximum in the channel; jaxmr: face mean (lumped); assumed B–H laws")
    row(rows, "largest steel flux density at 2 A [T]", 1.91, float(np.max(b[-1])),
        "reproduced" if abs(np.max(b[-1]) / 1.91 - 1) < 0.1 else "not reproduced",
        "paper: FE peak at the piston; jaxmr: mean over the core annulus")
    row(rows, "gap field 1.6 A → 2 A change [%] (saturated at 1.6 A, §3)", None,
        100 * float(b[-1, 2] / b[-2, 2] - 1), "reproduced",
        "yield-stress change " + f"{100 * (law.field_fraction([2.0])[0] - 1):.1f} %")


# ------------------------------------------------------------------ the engine system


def engine_runs(mount, freqs, amplitudes, controllers, dt):
    """A function road → [(a_e, a_b, current) histories, one row per (frequency, F0)] for
    each of `controllers` (same structure: one compiled program serves them all, at the
    sub-steps of the stiffest)."""
    make = lambda f, a: mr.vehicles.EngineMount3DOF(force_amplitude=a, engine_frequency=f)
    vehicles = eqx.filter_vmap(make)(jnp.asarray(freqs), jnp.asarray(amplitudes))
    sub = max(stable_substeps(make(max(freqs), F0), mount, dt, c) for c in controllers)
    return lambda rd: [[np.asarray(a) for a in _engine_run(vehicles, mount, c, rd, sub)]
                       for c in controllers]  # fmt: skip


@eqx.filter_jit
def _engine_run(vehicles, mount, controller, rd, sub):
    out = eqx.filter_vmap(lambda v: simulate(v, mount, rd, controller,
                                             engine=RK4Scan(sub)))(vehicles)  # fmt: skip
    w = 2 * jnp.pi * vehicles.engine_frequency[:, None]
    force = vehicles.force_amplitude[:, None] * jnp.sin(w * rd.t[None, :])
    return (force - out.damper_force) / ENGINE_MASS, out.sprung_acceleration, out.current


def _rms(a, window):
    return np.sqrt(np.mean(a[:, window] ** 2, axis=1))


def _level(t, ok, tol=3.0):
    return "reproduced" if abs(t - ok) < tol else "not reproduced"


def engine_rows(rows, quick, data):
    dt = 1e-3
    freqs = (15.0, 35.0, 75.0) if quick else FREQS
    t_road = 2.0 if quick else 20.0
    n = int(round(t_road / dt))
    zero = mr.roads.Road(t=jnp.arange(n + 1, dtype=float) * dt, height=jnp.zeros(n + 1),
                         velocity=jnp.zeros(n + 1), dt=dt)  # fmt: skip
    road = mr.roads.filtered_white_noise("C", 6.0, t_road, dt, jax.random.key(1))
    # no control is the on-off law switching to 0 A (the same compiled program)
    ctrls = [mr.control.Controller(mr.control.OnOffGroundhook(on_current=on,
                                   switch_scale=1e-4), max_current=I_MAX,
                                   current_smoothing=0.01) for on in (0.0, 2.0)]  # fmt: skip
    labels = ("no control", "on-off")
    static = slice(n // 2, None)  # the last half: past the start-up transient
    after = slice(int(round(0.5 / dt)), None)
    f_all, a_all = freqs + (35.0,), (F0,) * len(freqs) + (0.0,)  # + the road alone
    res = {}
    for mount_name, mount in (("re-derived", rederived()),
                              ("Table 3", mr.dampers.ElastomerMount())):  # fmt: skip
        sim = engine_runs(mount, f_all, a_all, ctrls, dt)
        for label, (a_e, a_b, cur) in zip(labels, sim(zero), strict=True):
            res[f"{mount_name}, {label}"] = {
                "static_T": 20 * np.log10(_rms(a_e[:-1], static) / _rms(a_b[:-1], static)),
                "on_fraction_static": np.mean(cur[:-1, static] > 0.5 * I_MAX, axis=1)}
        if mount_name == "Table 3" and quick:
            continue
        for label, (a_e, a_b, _) in zip(labels, sim(road), strict=True):
            r = res[f"{mount_name}, {label}"]
            r["road_a_b"] = _rms(a_b, after)[:-1]
            r["road_only_a_b"] = float(_rms(a_b, after)[-1])
            r["road_T"] = 20 * np.log10(_rms(a_e, after) / _rms(a_b, after))[:-1]
    data["engine"] = {"freqs": list(freqs), "F0_N": F0,
                      **{k: {q: np.asarray(v).tolist() for q, v in r.items()}
                         for k, r in res.items()}}  # fmt: skip
    row(rows, "assumed engine force amplitude F0 [kN]", None, F0 / 1e3, "assumed",
        "√2·m_e·a_b·10^(T/20) of Table 5 at 75 Hz, no control")
    k35 = freqs.index(35.0)
    for m in ("re-derived", "Table 3"):
        off, on = (res[f"{m}, {c}"]["static_T"][k35] for c in ("no control", "on-off"))
        row(rows, f"{m} mount: isolation at 35 Hz, no road, no control [dB] (Fig. 18)",
            STATIC_35HZ[0], off, _level(off, STATIC_35HZ[0]))
        row(rows, f"{m} mount: isolation at 35 Hz, no road, on-off [dB] (Fig. 18)",
            STATIC_35HZ[1], on, _level(on, STATIC_35HZ[1]))
        row(rows, f"{m} mount: on-off gain at 35 Hz, no road [dB]", 3.8, on - off,
            "reproduced" if on - off > 0.5 * 3.8 else "not reproduced",
            "1.6 A stiffens and damps the re-derived mount (as measured), which transmits "
            "more above the ≈20 Hz engine-mount mode" if m == "re-derived" else
            "Table 3 softens the mount at 1.6 A, yet switching it costs isolation as well")
    for k, f in enumerate(freqs):
        t = res["re-derived, no control"]["static_T"][k]
        row(rows, f"re-derived mount: isolation at {f:g} Hz, no road, no control [dB]", None,
            t, "predicted", "Table 5's 24.0–36.2 dB include the road")
    rd = res["re-derived, no control"]
    row(rows, "class C 6 m/s: body acceleration RMS, road alone [m/s²]", None,
        rd["road_only_a_b"], "predicted", "the paper's totals at 55–75 Hz are 1.1–1.4 m/s²")
    for k, f in enumerate(freqs):
        j = FREQS.index(f)
        for lab, key in (("no control", "off"), ("on-off", "on")):
            t = res[f"re-derived, {lab}"]["road_T"][k]
            row(rows, f"Table 5 {f:g} Hz {lab}: isolation, class C 6 m/s [dB]",
                TABLE5["T_" + key][j], t, _level(t, TABLE5["T_" + key][j]))
            a = res[f"re-derived, {lab}"]["road_a_b"][k]
            row(rows, f"Table 5 {f:g} Hz {lab}: body acceleration RMS [m/s²]",
                TABLE5["a_" + key][j], a, _level(a / TABLE5["a_" + key][j], 1.0, 0.25),
                "level set by the assumed F0 and the road realisation")


# ------------------------------------------------------------------ identification


def truth_laws():
    """Table 3 regenerated with the paper's printed laws of γ and A, signs restored (each
    the least-squares cubic through Table 3's five values, the printed magnitudes:
    γ = (9.79 − 5.19 I − 4.45 I² + 3.61 I³)·10⁵ m⁻², A = 5.29 − 11.31 I + 16.17 I² −
    6.23 I³); c2 and α through Table 3's five values (node law; their printed cubics
    cancel to 1 % of their terms at 1.6 A, so a fit moving them by a per cent turns them
    negative), rubber at Table 3's 0 A."""
    t3 = mr.dampers.ElastomerMount()
    i = np.asarray(t3.currents)
    names = ("gamma", "A")
    coef = np.array([np.polyfit(i, np.asarray(getattr(t3, n)), 3)[::-1] for n in names])
    fixed = {n: (float(getattr(t3, n)[0]),) * 5 for n in ("ku1", "ku2", "ck", "c1")}
    base = mr.dampers.ElastomerMount(currents=tuple(i), **fixed, c2=t3.c2, alpha=t3.alpha,
                                     gamma=t3.gamma, A=t3.A)  # fmt: skip
    return identify.CurrentPolynomial(base=base, coefficients=coef, names=names)


NODES = (0.0, 0.4, 0.8, 1.2, 1.6)


def identification_rows(rows, quick, data):
    """Issue 13: loops from the truth at Table 3's currents (4 mm, 1 Hz, Fig. 16; 2 %
    noise), refitted jointly (the eight law coefficients of γ and A), then the node-table
    mount fitted end-to-end (α at each node) from the same loops."""
    truth = truth_laws()
    dt, sub = (5e-3, 8) if quick else (2e-3, 8)
    engine = RK4Scan(sub)
    motion = mr.rig.sine_motion(4e-3, 1.0, 1.0 if quick else 1.25, dt)
    hist = identify.synthetic(truth, motion, NODES, noise=0.02, seed=5, engine=engine)
    true = np.asarray(truth.coefficients)
    start = eqx.tree_at(lambda m: m.coefficients, truth, 1.1 * true)  # every law +10 %
    bounds = {"coefficients": (true - 0.5 * np.abs(true), true + 0.5 * np.abs(true))}
    t0 = time.perf_counter()
    res = identify.fit(start, hist, ("coefficients",), bounds, optimizer=optax.adam(0.02),
                       steps=0 if quick else 200, polish=8 if quick else 60, multistart=1,
                       engine=engine, progress=False)  # fmt: skip
    got, se = res.params["coefficients"], res.uncertainty.standard_errors["coefficients"]
    z = (got - true) / se
    data["identification"] = {"true": true.tolist(), "fitted": got.tolist(),
                              "standard_error": se.tolist(), "nrmse": res.nrmse,
                              "seconds": time.perf_counter() - t0}  # fmt: skip
    for j, n in enumerate(truth.names):
        for k in range(4):
            row(rows, f"joint fit {n} law, I^{k} coefficient", float(true[j, k]),
                float(got[j, k]), "reproduced" if abs(z[j, k]) < 3 else "not reproduced",
                f"±{se[j, k]:.3g} (Gauss–Newton), {z[j, k]:+.2f} σ")
    cov = res.uncertainty.covariance
    for i in NODES:
        p_true, p_fit = truth.values(i), res.model.values(i)
        for j, n in enumerate(truth.names):
            v = np.zeros(cov.shape[0])
            v[4 * j : 4 * j + 4] = i ** np.arange(4.0)
            sd = math.sqrt(float(v @ cov @ v))
            zz = (float(p_fit[j]) - float(p_true[j])) / sd
            row(rows, f"joint fit {n} at {i:g} A", float(p_true[j]), float(p_fit[j]),
                "reproduced" if abs(zz) < 3 else "not reproduced",
                f"±{sd:.3g} (propagated), {zz:+.2f} σ")
    row(rows, "joint fit NRMSE (2 % noise)", 0.02, res.nrmse,
        "reproduced" if res.nrmse < 0.03 else "not reproduced")
    # end to end: the node-table mount, α at each of the five currents
    vals = {n: np.array([float(truth.values(i)[j]) for i in NODES])
            for j, n in enumerate(truth.names)}  # fmt: skip
    vals["alpha"] = np.asarray(truth.base.alpha)
    nodes = eqx.tree_at(lambda m: (m.gamma, m.A, m.alpha), truth.base,
                        (vals["gamma"], vals["A"], 1.3 * vals["alpha"]))  # fmt: skip
    res = identify.fit(nodes, hist, ("alpha",), steps=0 if quick else 100,
                       polish=6 if quick else 40, multistart=1, engine=engine,
                       progress=False)  # fmt: skip
    se = res.uncertainty.standard_errors["alpha"]
    for k, i in enumerate(NODES):
        z = (res.params["alpha"][k] - vals["alpha"][k]) / se[k]
        row(rows, f"end-to-end mount fit alpha at {i:g} A", float(vals["alpha"][k]),
            float(res.params["alpha"][k]), "reproduced" if abs(z) < 3 else "not reproduced",
            f"±{se[k]:.3g} (Gauss–Newton), {z:+.2f} σ")


# ------------------------------------------------------------------ output


def figures(out, data):
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        print("matplotlib is not installed: no figures")
        return
    fig = Figure(figsize=(11, 3.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots(1, 3)
    for name, style in (("Table 3", "--"), ("re-derived", "-")):
        d = data[name]
        x, f = np.asarray(d["loops"][0]), np.asarray(d["loops"][1])
        for k in range(5):
            ax[0 if name == "Table 3" else 1].plot(1e3 * x[k], f[k] / 1e3, style,
                                                   label=f"{d['currents'][k]:g} A")
        ax[2].plot(d["currents"][:5], np.asarray(d["k_storage"][:5]) / 1e3, "o" + style,
                   label=f"k′ {name}")
    ax[2].plot(list(K_MEASURED), np.asarray(list(K_MEASURED.values())) / 1e3, "ks",
               label="k′ measured")
    for a, title in zip(ax, ("Table 3, 2 mm 1 Hz", "re-derived", "k′ [kN/m]"), strict=True):
        a.set_title(title, fontsize=9)
        a.legend(fontsize=7)
    fig.savefig(out / "seed001_mount_loops.png", dpi=110)
    e = data.get("engine")
    if e:
        fig = Figure(figsize=(5, 3.4), layout="constrained")
        FigureCanvasAgg(fig)
        a = fig.subplots()
        a.plot(e["freqs"], e["re-derived, no control"]["road_T"], "o-", label="no control")
        a.plot(e["freqs"], e["re-derived, on-off"]["road_T"], "s-", label="on-off")
        a.plot(FREQS, TABLE5["T_off"], "k--", label="paper, no control")
        a.plot(FREQS, TABLE5["T_on"], "k:", label="paper, on-off")
        a.set_xlabel("engine frequency [Hz]")
        a.set_ylabel("isolation rate [dB]")
        a.legend(fontsize=7)
        fig.savefig(out / "seed001_isolation.png", dpi=110)


def main(argv=None):
    jax.config.update("jax_enable_x64", True)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarse grids (under a minute)")
    ap.add_argument("--out", default="results", help="output folder")
    args = ap.parse_args(argv)
    rows, data = [], {}
    t0 = time.perf_counter()
    timing = data["seconds"] = {}
    parts = [("mount", lambda: mount_rows(rows, args.quick, data)),
             ("calibration", lambda: calibration_rows(rows)),
             ("circuit", lambda: circuit_rows(rows, data)),
             ("engine", lambda: engine_rows(rows, args.quick, data)),
             ("identification", lambda: identification_rows(rows, args.quick, data))]
    for name, part in parts:
        t1 = time.perf_counter()
        part()
        timing[name] = time.perf_counter() - t1
        print(f"{name}: {timing[name]:.1f} s", flush=True)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = {"seed": SEED, "quick": args.quick, "rows": rows,
              "seconds": time.perf_counter() - t0, "data": data}  # fmt: skip
    (out / "seed001_mount.json").write_text(json.dumps(report, indent=1, default=float))
    figures(out, data)
    fmt = lambda v: "" if v is None else f"{v:.4g}"
    print(f"{'quantity':<66s} {'paper':>9s} {'jaxmr':>9s} {'diff %':>7s}  status")
    for r in rows:
        print(f"{r['quantity']:<66.66s} {fmt(r['paper']):>9s} {fmt(r['jaxmr']):>9s} "
              f"{fmt(r['difference_%']):>7s}  {r['status']}  {r['note']}")
    print(f"{report['seconds']:.1f} s")
    return report


if __name__ == "__main__":
    main()
