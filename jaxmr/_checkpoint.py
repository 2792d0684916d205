"""Checkpoint files of long runs: a fingerprint of the settings, an atomic write, a checked
read.

A checkpoint is one `.npz` of NumPy arrays and a `settings` entry, the `fingerprint` of
what the run's result depends on. `write` replaces the file atomically (a run killed while
writing keeps the previous checkpoint); `read` refuses, with a `CheckpointError` naming the
file and the fix, a checkpoint written with other settings or one that is unreadable
(empty, truncated, not a checkpoint). `jaxmr.design.optimize` (optimiser steps) and
`jaxmr.montecarlo.study` (road chunks) resume from them.
"""

import hashlib
import json
import pathlib
import re
import zipfile

import equinox as eqx
import jax
import numpy as np

RESUME_FIX = "delete it, or run without --resume (resume=False) to start again"
"""What to do about a checkpoint that cannot be resumed (the end of every refusal)."""


class CheckpointError(ValueError):
    """A checkpoint that cannot be resumed (unreadable, or written with other settings)."""


def fingerprint(tree, meta):
    """A hex digest of every array of the PyTree `tree` (bytes, shape, dtype), its structure
    (static fields, without memory addresses) and the JSON-able `meta`."""
    leaves, treedef = jax.tree_util.tree_flatten(tree)
    h = hashlib.sha256(re.sub(r" at 0x[0-9a-fA-F]+", "", str(treedef)).encode())
    for leaf in leaves:
        if eqx.is_array_like(leaf):
            a = np.asarray(leaf)
            h.update(f"{a.dtype}{a.shape}".encode() + a.tobytes())
        else:
            h.update(type(leaf).__qualname__.encode())
    h.update(json.dumps(meta, sort_keys=True).encode())
    return h.hexdigest()


def write(path, settings_id, **arrays):
    """Write `arrays` and `settings_id` to `path` (`.npz`), replacing it atomically."""
    path = pathlib.Path(path)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, settings=settings_id, **arrays)
    tmp.replace(path)


def read(path, settings_id, names, settings_described):
    """The arrays `names` of the checkpoint `path`, as `{name: NumPy array}`.

    **Raises:** `CheckpointError` when its fingerprint is not `settings_id` (the message
    lists `settings_described`, e.g. "problem, road grid, steps or learning rate") or when
    it is unreadable."""
    try:
        with np.load(path, allow_pickle=False) as data:
            stored = str(data["settings"]) if "settings" in data else None
            if stored != settings_id:
                raise CheckpointError(
                    f"checkpoint {path} was written by a run with other settings "
                    f"({settings_described}); {RESUME_FIX}, or resume with the settings "
                    f"that wrote it"
                )
            return {name: np.asarray(data[name]) for name in names}
    except CheckpointError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as e:
        raise CheckpointError(
            f"checkpoint {path} is unreadable (empty, truncated or not a jaxmr checkpoint: "
            f"{type(e).__name__}); {RESUME_FIX}"
        ) from None
