"""What the seed reproduction scripts (`seed000_nds.py`, `seed002_rail.py`,
`seed003_absorber.py`) share: the table row that puts the paper's number beside jaxmr's and
grades it, the number format of the printed table, and the command line (`--quick`,
`--out DIR`)."""

from __future__ import annotations

import argparse
import pathlib

import jax

# A prediction within 10 % of the paper's number counts as reproduced: the papers' numbers
# are mostly read off figures ("approx.").
TOLERANCE = 0.10


def row(rows, key, quantity, paper, model, unit, status=None, why="", **extra):
    """Append one table row to `rows`: `paper` and `model` (jaxmr) in `unit`, their
    difference and relative difference. `status=None` grades a prediction against
    `TOLERANCE` ("reproduced" / "not reproduced"); pass "calibrated" for a number a jaxmr
    constant was fitted to. `why` says why a number is missed or what it rests on; `extra`
    keys are stored with the row."""
    diff = None if paper is None or model is None else model - paper
    rel = None if diff is None or paper == 0 else diff / abs(paper)
    if status is None:
        status = "reproduced" if rel is not None and abs(rel) <= TOLERANCE else "not reproduced"
    rows.append(dict(key=key, quantity=quantity, paper=paper, jaxmr=model, difference=diff,
                     relative_difference=rel, unit=unit, status=status, why=why, **extra))


def fmt(value):
    """A table cell: four significant digits, or a dash for a missing number."""
    return "—" if value is None else f"{value:.4g}"


def print_rows(rows, width=78):
    """The table: quantity, paper, jaxmr, difference, status."""
    print(f"{'quantity':<{width}} {'paper':>9} {'jaxmr':>9} {'diff':>9}  status")
    for r in rows:
        print(f"{r['quantity'][:width]:<{width}} {fmt(r['paper']):>9} {fmt(r['jaxmr']):>9} "
              f"{fmt(r['difference']):>9}  {r['status']}")  # fmt: skip


def command_line(argv, doc, default_out, quick_help, add_arguments=None):
    """Parse `--quick` and `--out DIR` (and what `add_arguments(parser)` adds), switch JAX
    to float64 and create the output folder; returns `(args, out)`."""
    jax.config.update("jax_enable_x64", True)
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=quick_help)
    ap.add_argument("--out", default=default_out, help="output folder")
    if add_arguments is not None:
        add_arguments(ap)
    args = ap.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    return args, out


def pyplot():
    """matplotlib's `pyplot` on the Agg backend, or None (saying so) without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: figures skipped (pip install matplotlib)")
        return None
    return plt
