"""experiments/seed000_nds.py (seed 000, NDS-MRD): the quick run, its rows and the physics
its explanations rest on."""

from __future__ import annotations

import json
import math

import pytest
from helpers import experiment

script = experiment("seed000_nds")

STATUSES = {"reproduced", "calibrated", "not reproduced", "jaxmr only"}
ROWS = [
    "F_0A_centre", "F_3A_end", "gain_1A", "gain_2A", "gain_3A", "gain_0A", "range_3A_0A",
    "B_centre", "gain_0A_remanence", "coercivity", "tau0_offstate", "B_end",
    "B_end_max_slice", "B_end_carlson", "B_end_ideal", "I_for_B_end", "gap_ratio_for_B_end",
    "B_drop",
] + [f"claim_{road}_{m}{tag}" for tag in ("", "_bumpstops")
     for road in ("sweep", "shock", "random") for m in ("rms", "peak")]  # fmt: skip
CALIBRATED = ["F_0A_centre", "F_3A_end", "gain_1A", "gain_2A", "gain_3A", "range_3A_0A",
              "B_centre", "gain_0A_remanence", "coercivity", "tau0_offstate"]  # fmt: skip


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("seed000")
    script.main(["--quick", "--out", str(out)])
    return json.loads((out / "seed000.json").read_text()), out


def test_quick_run_writes_every_row_with_finite_numbers(report):
    data, out = report
    assert data["quick"] is True and data["seed"].startswith("000_")
    rows = {r["key"]: r for r in data["rows"]}
    assert [k for k in ROWS if k not in rows] == []
    for r in data["rows"]:
        assert r["status"] in STATUSES, r
        assert r["jaxmr"] is not None and math.isfinite(r["jaxmr"]), r
        if r["paper"] is not None:
            assert math.isfinite(r["difference"]), r
        if r["status"] == "not reproduced":
            assert r["why"], r  # every miss says why, with numbers
    for key in CALIBRATED:  # a fitted constant never counts as a reproduction
        assert rows[key]["status"] == "calibrated", key
    for name in data["figures"]:
        assert (out / name).stat().st_size > 0


def test_stroke_end_field_bounds_are_ordered(report):
    data, _ = report
    f = data["stroke_end_field"]
    # every relaxation raises the field, and even the ideal one stays below the paper
    assert f["b_end_carlson"] < 1.48 and f["b_end"] < f["b_end_max_slice"] < 1.48
    assert f["b_end"] < f["b_end_ideal"] < 1.48
    assert f["current_for_b_end"] > 3.0
    assert f["gap_ratio_needed"] > 2.0 and f["b_end_bound_gap_ratio_2"] < 1.48


def test_zero_current_mechanisms_are_physical(report):
    data, _ = report
    z = data["zero_current"]
    assert 0.0 < z["coercivity_A_per_m"] < 1000.0  # a soft magnetic steel
    assert z["field_at_0A_T"][1] > z["field_at_0A_T"][0] > 0.0
    assert 0.0 < z["friction_at_speed_N"] < 76.0
    # at 1–3 A the remanent MMF is a few per cent of N·I: the calibrated gains barely move
    for current in ("1 A", "2 A", "3 A"):
        assert abs(z["gain_shift_percent"][current]) < 2.0


def test_vehicle_metrics_are_consistent(report):
    data, _ = report
    for car, configs in data["vehicle"].items():
        assert set(configs) == {"passive", "conventional MR + skyhook", *script.POSITION_GAINS}
        for per_road in configs.values():
            for m in per_road.values():
                assert all(math.isfinite(v) for v in m.values()), (car, m)
                assert m["acceleration_peak"] >= m["acceleration_rms"] > 0.0
                assert m["travel_peak"] >= m["travel_rms"] > 0.0
    # the bump stops act only beyond ±60 mm: the passive car never reaches them here
    paper, stops = data["vehicle"]["paper model"], data["vehicle"]["with bump stops"]
    assert paper["passive"]["sweep"] == pytest.approx(stops["passive"]["sweep"], rel=1e-6)
