"""The house rules, checked from the code's own syntax trees (no module is imported).

- Layers: `planner` never imports `sim`; inside each tree a module imports only from its own
  layer or the layers below it (`PLANNER_LAYERS`, `SIM_LAYERS`, lowest first), and nothing in
  `planner` imports `planner.plan`, the dispatcher at the top.
- No import cycle between modules, counting the imports inside functions too (a cycle held
  together by a function-level import is still a cycle).
- No name with a leading underscore crosses a module: neither `from m import _x` nor `m._x`
  on an imported module, in the source trees, the tests, the benchmarks or the tools. The one
  foreign exception is `elkai._elkai` (SOLVER-NOTES: the public `solve_tsp` sets only RUNS; the
  extension takes every LKH parameter, which the seeded, tuned solve needs).
- Each foreign library that the project wraps has one importer in `planner` and `sim`
  (`ONE_IMPORTER`); numpy and shapely, the planner's own vocabulary, are used everywhere.
  Tests and benchmarks may import any library (the mcap reader and pymavlink are oracles).
- Size: no module over 600 lines, no function over 100 lines (`TOO_BIG_ALLOWED` names the
  exceptions, each with its reason).

Run it as a script to list every violation at once: `python tests/meta/test_layers.py`.
"""

from __future__ import annotations

import ast
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCE_TREES = ("planner", "sim")
OTHER_TREES = ("tests", "benchmarks", "tools")

# Lowest first. A module's layer is the longest prefix of its name listed here.
PLANNER_LAYERS: tuple[tuple[str, ...], ...] = (
    ("planner", "planner.mission", "planner.constants"),
    ("planner.geometry",),
    ("planner.curves",),
    ("planner.routing",),
    ("planner.result",),
    ("planner.tour",),
    ("planner.methods",),
    ("planner.plan",),
)
SIM_LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "sim",
        "sim.errors",
        "sim.atomic",
        "sim.paths",
        "sim.progress",
        "sim.testhooks",
        "sim.interrupts",
    ),
    ("sim.inputs",),
    ("sim.geo",),
    ("sim.log",),
    ("sim.flight",),
    ("sim.scenario", "sim.evaluate"),
    ("sim.report", "sim.export", "sim.export_waypoints", "sim.gis_export"),
    ("sim.pipeline", "sim.mission_export", "sim.attached_scenario", "sim.plan_trust"),
    ("sim.mission_mode",),
    ("sim.regression",),
    ("sim.studies",),
    ("sim.cli", "sim.cli_plans", "sim.cli_figures"),
)

# Foreign library -> the one module (or package, ending in ".") of planner/sim that imports it.
ONE_IMPORTER: dict[str, str] = {
    "jsbsim": "sim.flight.jsbsim_plant",
    "matplotlib": "sim.report.figures",
    "mcap": "sim.log.mcap.",
    "mcap_protobuf": "sim.log.mcap.",
    "foxglove_schemas_protobuf": "sim.log.mcap.",
    "google.protobuf": "sim.log.mcap.",
    "zstandard": "sim.log.mcap.",
    "pymavlink": "sim.log.mavlink_io",
    "pyproj": "sim.geo.geodesy",
    "rasterio": "sim.geo.geotiff",
    "pyogrio": "sim.geo.vector_files",
    "elkai": "planner.routing.solvers.lkh",
    "ortools": "planner.routing.solvers.ortools",
    "hypothesis": "sim.studies.fuzz",
    "yaml": "sim.scenario.strict_yaml",
    "tqdm": "sim.progress",
}
FOREIGN_PRIVATE_ALLOWED = {("planner.routing.solvers.lkh", "elkai._elkai")}

MODULE_MAX_LINES = 600
FUNCTION_MAX_LINES = 100
# "module" or "module:function" -> why it must stay that size.
TOO_BIG_ALLOWED: dict[str, str] = {}


@dataclass
class Module:
    name: str
    path: Path
    tree: ast.Module
    imports: list[tuple[str, int]] = field(default_factory=list)  # (module imported, line)
    private: list[tuple[str, int]] = field(default_factory=list)  # (module._name, line)
    foreign: list[tuple[str, int]] = field(default_factory=list)  # (top-level library, line)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def load_modules(trees: tuple[str, ...]) -> dict[str, Module]:
    mods: dict[str, Module] = {}
    for tree in trees:
        for path in sorted((ROOT / tree).rglob("*.py")):
            if ".venv" in path.parts or "runs" in path.parts:
                continue
            name = module_name(path)
            mods[name] = Module(name, path, ast.parse(path.read_text(), str(path)))
    return mods


def _resolve(mod: Module, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = mod.name.split(".")
    is_pkg = mod.path.name == "__init__.py"
    base = base if is_pkg else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def analyse(mods: dict[str, Module], known: set[str]) -> None:
    """Fill each module's imports (of our modules), private crossings and foreign imports."""
    for mod in mods.values():
        aliases: dict[str, str] = {}  # local name -> our module it is bound to
        for node in ast.walk(mod.tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] in known:
                        mod.imports.append((a.name, node.lineno))
                        aliases[a.asname or a.name.split(".")[0]] = (
                            a.name if a.asname else a.name.split(".")[0]
                        )
                    else:
                        mod.foreign.append((a.name, node.lineno))
            elif isinstance(node, ast.ImportFrom):
                src = _resolve(mod, node)
                if src.split(".")[0] not in known:
                    mod.foreign.append((src, node.lineno))
                    for a in node.names:
                        if a.name.startswith("_") and not a.name.startswith("__"):
                            mod.private.append((f"{src}.{a.name}", node.lineno))
                    continue
                for a in node.names:
                    full = f"{src}.{a.name}"
                    if full in mods or full in known:
                        mod.imports.append((full, node.lineno))
                        aliases[a.asname or a.name] = full
                    else:
                        mod.imports.append((src, node.lineno))
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        mod.private.append((full, node.lineno))
        for node in ast.walk(mod.tree):
            if isinstance(node, ast.Attribute) and _is_private(node.attr):
                chain = [node.attr]
                value = node.value
                while isinstance(value, ast.Attribute):
                    chain.append(value.attr)
                    value = value.value
                if isinstance(value, ast.Name) and value.id in aliases:
                    target = ".".join([aliases[value.id], *reversed(chain)])
                    mod.private.append((target, node.lineno))


def _is_private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def owning_module(name: str, mods: dict[str, Module]) -> str | None:
    """The module of ours that `name` (a module or module.attribute) refers to."""
    while name and name not in mods:
        name = name.rpartition(".")[0]
    return name or None


def layer_of(name: str) -> tuple[str, int] | None:
    tree = name.split(".")[0]
    layers = {"planner": PLANNER_LAYERS, "sim": SIM_LAYERS}.get(tree)
    if layers is None:
        return None
    best, rank = "", -1
    for i, prefixes in enumerate(layers):
        for p in prefixes:
            if (name == p or name.startswith(p + ".")) and len(p) > len(best):
                best, rank = p, i
    return tree, rank


def where(mod: Module, line: int) -> str:
    return f"{mod.path.relative_to(ROOT)}:{line}"


def layer_violations(mods: dict[str, Module]) -> list[str]:
    out = []
    for mod in mods.values():
        me = layer_of(mod.name)
        if me is None:
            continue
        for imp, line in mod.imports:
            target = owning_module(imp, mods)
            if target is None or target == mod.name:
                continue
            if me[0] == "planner" and target.startswith("sim"):
                out.append(f"{where(mod, line)}: planner imports sim ({target})")
                continue
            them = layer_of(target)
            if them is None or them[0] != me[0]:
                continue
            if them[1] > me[1]:
                out.append(f"{where(mod, line)}: {mod.name} imports {target} from a higher layer")
    return out


def cycles(mods: dict[str, Module]) -> list[list[str]]:
    graph: dict[str, set[str]] = {name: set() for name in mods}
    for mod in mods.values():
        for imp, _ in mod.imports:
            target = owning_module(imp, mods)
            if target and target != mod.name:
                graph[mod.name].add(target)
    # Tarjan's strongly connected components
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def private_violations(mods: dict[str, Module]) -> list[str]:
    out = []
    for mod in mods.values():
        for target, line in mod.private:
            owner = owning_module(target, mods)
            if owner == mod.name:
                continue
            if (mod.name, target) in FOREIGN_PRIVATE_ALLOWED:
                continue
            out.append(f"{where(mod, line)}: {mod.name} uses the private name {target}")
    return out


def foreign_violations(mods: dict[str, Module]) -> list[str]:
    out = []
    for mod in mods.values():
        if mod.name.split(".")[0] not in SOURCE_TREES:
            continue
        for lib, line in mod.foreign:
            for wrapped, owner in ONE_IMPORTER.items():
                if lib == wrapped or lib.startswith(wrapped + "."):
                    ok = mod.name == owner.rstrip(".") or (
                        owner.endswith(".") and mod.name.startswith(owner)
                    )
                    if not ok:
                        out.append(
                            f"{where(mod, line)}: {mod.name} imports {wrapped}, "
                            f"which only {owner.rstrip('.')} may import"
                        )
    return out


def size_violations(mods: dict[str, Module]) -> list[str]:
    out = []
    for mod in mods.values():
        if mod.name.split(".")[0] not in SOURCE_TREES:
            continue
        n = len(mod.path.read_text().splitlines())
        if n > MODULE_MAX_LINES and mod.name not in TOO_BIG_ALLOWED:
            out.append(f"{mod.path.relative_to(ROOT)}: {n} lines (limit {MODULE_MAX_LINES})")
        for node in ast.walk(mod.tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                length = node.end_lineno - node.lineno + 1
                key = f"{mod.name}:{node.name}"
                if length > FUNCTION_MAX_LINES and key not in TOO_BIG_ALLOWED:
                    out.append(
                        f"{where(mod, node.lineno)}: {node.name} is {length} lines "
                        f"(limit {FUNCTION_MAX_LINES})"
                    )
    return out


def _all_modules() -> dict[str, Module]:
    mods = load_modules(SOURCE_TREES + OTHER_TREES)
    analyse(mods, {*SOURCE_TREES, *OTHER_TREES})
    return mods


MODS = _all_modules()


def test_imports_go_only_downward():
    assert layer_violations(MODS) == []


def test_no_import_cycles():
    assert cycles(MODS) == []


def test_no_private_name_crosses_a_module():
    assert private_violations(MODS) == []


def test_each_wrapped_library_has_one_importer():
    assert foreign_violations(MODS) == []


def test_modules_and_functions_stay_small():
    assert size_violations(MODS) == []


def test_every_layer_prefix_names_a_real_module():
    """A renamed package must not leave a rule that silently checks nothing."""
    names = set(MODS)
    for layers in (PLANNER_LAYERS, SIM_LAYERS):
        for prefixes in layers:
            for p in prefixes:
                assert any(n == p or n.startswith(p + ".") for n in names), p
    for owner in ONE_IMPORTER.values():
        assert any(n == owner or n.startswith(owner) for n in names), owner


def test_the_checks_catch_what_they_are_for(tmp_path):
    """Each rule fails on a small tree that breaks it (so none of them can pass vacuously)."""
    src = {
        "planner/low.py": "from planner import high\n",
        "planner/high.py": "import planner.low\nfrom sim import x\n",
        "planner/mission.py": "from planner.plan import thing\n",
        "planner/plan.py": "from planner.low import _secret\nimport planner.low as lo\nlo._h\n",
        "sim/x.py": "import jsbsim\n",
    }
    trees = {}
    for rel, text in src.items():
        p = ROOT / rel  # module names are taken relative to ROOT
        trees[module_name(p)] = Module(module_name(p), p, ast.parse(text))
    analyse(trees, {"planner", "sim"})
    assert cycles(trees) == [["planner.high", "planner.low"]]
    layers = "\n".join(layer_violations(trees))
    assert "planner imports sim" in layers
    assert "planner.mission imports planner.plan from a higher layer" in layers
    privs = "\n".join(private_violations(trees))
    assert "planner.low._secret" in privs and "planner.low._h" in privs
    assert "imports jsbsim" in "\n".join(foreign_violations(trees))


if __name__ == "__main__":
    problems = [
        *layer_violations(MODS),
        *[f"import cycle: {' -> '.join(c)}" for c in cycles(MODS)],
        *private_violations(MODS),
        *foreign_violations(MODS),
        *size_violations(MODS),
    ]
    print("\n".join(problems) or "no violations")
    print(f"{len(problems)} violation(s)", file=sys.stderr)
    sys.exit(1 if problems else 0)
