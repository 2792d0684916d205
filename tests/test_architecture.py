"""The package's layering: every module imports only modules of its own or a lower layer
of the chain fluid → magnetics → flow → damper → vehicle → control → engine → rig,
simulate → metric → study → design → cli, and no module imports itself back; and importing
the package computes nothing with JAX."""

import ast
import os
import pathlib
import subprocess
import sys

import jaxmr

ROOT = pathlib.Path(jaxmr.__file__).parent

# rank of each module or package of jaxmr (lower ranks may be imported by higher); a
# module takes the rank of its longest listed prefix. The B–H laws of steels and of MR
# suspensions (`magnetics.materials`) sit with the fluids, which are made of them.
LAYERS = {
    "_numerics": 0, "_validation": 0, "_fields": 0, "_checkpoint": 0,
    "fluids": 1, "magnetics.materials": 1,
    "magnetics": 2, "magnetics.mount_circuit": 2,
    "flow": 3, "hydraulics": 3,
    "dampers": 4, "dampers.analytic_valve": 4, "dampers.mount_field_law": 4, "hysteresis": 4,
    "roads": 5, "roads.white_noise": 5, "vehicles": 5,
    "control": 6,
    "engines": 7, "weighting": 7,
    "rig": 8,
    "simulate": 9,
    "metrics": 10, "parallel": 10,
    "road_grid": 11, "montecarlo": 11, "study_result": 11,
    "design": 12, "design.fields": 12, "identify": 12,
    "config": 13, "cli": 13,
}  # fmt: skip


def _rank(name):
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        key = ".".join(parts[:k])
        if key in LAYERS:
            return LAYERS[key]
    raise AssertionError(f"{name} has no layer")


def _type_checking_only(tree):
    """The nodes inside `if TYPE_CHECKING:` blocks (annotations only, never imported)."""
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            skip.update(id(n) for b in node.body for n in ast.walk(b))
    return skip


def _module_name(path):
    rel = path.relative_to(ROOT).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)


def _imports(path):
    """The jaxmr modules `path` imports, as dotted names below `jaxmr`."""
    name = _module_name(path)
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    out = set()
    tree = ast.parse(path.read_text())
    skip = _type_checking_only(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level == 0:
                if node.module and node.module.startswith("jaxmr."):
                    out.add(node.module[len("jaxmr.") :])
                continue
            base = package[: len(package) - (node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
            if node.module is None:
                out.update(f"{target}.{a.name}".strip(".") for a in node.names)
            else:
                out.add(target)
        elif isinstance(node, ast.Import):
            out.update(a.name[len("jaxmr.") :] for a in node.names if a.name.startswith("jaxmr."))
    return {m for m in out if m}


def _graph():
    return {
        _module_name(p): _imports(p)
        for p in ROOT.rglob("*.py")
        if p.name != "__init__.py" or p.parent != ROOT
    }


def test_every_module_has_a_layer():
    for name in _graph():
        _rank(name)


def test_no_module_imports_a_higher_layer():
    for name, imports in _graph().items():
        for target in imports:
            assert _rank(target) <= _rank(name), f"{name} imports {target} (a higher layer)"


def test_no_import_cycles():
    graph = _graph()
    known = set(graph)

    def resolve(target):
        # `from .x import name` may name a module `x.name` or an attribute of `x`
        while target and target not in known:
            target = target.rpartition(".")[0]
        return target

    edges = {n: {resolve(t) for t in ts} - {"", n} for n, ts in graph.items()}
    state = {}

    def visit(node, stack):
        state[node] = "open"
        for nxt in edges.get(node, ()):
            if state.get(nxt) == "open":
                cycle = stack[stack.index(nxt) :] + [nxt]
                raise AssertionError("import cycle: " + " → ".join(cycle))
            if nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for node in edges:
        if node not in state:
            visit(node, [node])


def test_no_file_is_oversized():
    for p in ROOT.rglob("*.py"):
        assert len(p.read_text().splitlines()) <= 470, p


def test_importing_jaxmr_leaves_the_cpu_device_count_to_the_command_line():
    # `jaxmr design` and `jaxmr study` ask for one CPU device per core before JAX starts its
    # backend (`jaxmr.cli._use_every_core`); a module constant computed with JAX at import
    # would start it first and leave the main job's sharded road batch on one device
    code = "import jaxmr, jaxmr.cli, jax; jaxmr.cli._use_every_core(); print(jax.device_count())"
    env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    env["JAXMR_CPU_DEVICES"] = "3"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)  # fmt: skip
    assert out.stdout.split()[-1] == "3"
