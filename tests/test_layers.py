"""The package's layers: no module imports one above it, and no import cycle.

Every `import` / `from ... import` of a dt_drake module is walked with `ast`, at module level and
inside functions alike (a function-level import is a dependency too).  Importing `a.b.c` also
imports the packages `a` and `a.b`, so those count as well (except the importer's own packages).

Layers, lowest first; the folder a module lives in is its layer (README "Layout"):

    0 math      dt_drake.core (constants, kinematics, CPG, terrain, features, the typed configs,
                the run-folder layout), dt_drake.task (observations, actions, rewards, the env
                config), dt_drake.lcm (codecs), dt_drake.analysis (metrics, reports, plots)
    1 systems   dt_drake.systems: one Drake LeafSystem per module
    2 builders  dt_drake.builders: parts of a Diagram added to a DiagramBuilder (plant,
                controller, sensing, policy loading, the DCM of recorded states)
    3 diagrams  dt_drake.diagrams: the simulation and hardware Diagrams and what runs them
    4 apps      dt_drake.envs, dt_drake.training, dt_drake.experiments, dt_drake.apps and the
                CLI (dt_drake.cli)

A new folder fails the test until it is given its layer in FOLDERS.  The package root holds
only `__init__` (layer 0: it imports nothing) and `cli` (at most ROOT_MODULES modules).
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "dt_drake"
NAMES = ("math", "systems", "builders", "diagrams", "apps")

FOLDERS = {
    "core": 0, "task": 0, "lcm": 0, "analysis": 0,
    "systems": 1,
    "builders": 2,
    "diagrams": 3,
    "envs": 4, "training": 4, "experiments": 4, "apps": 4,
}
ROOT = {"dt_drake": 0, "dt_drake.cli": 4}
ROOT_MODULES = 8  # issue 35: at most 8 modules at the package root, none of the math layer


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer_of(module: str) -> int | None:
    """The layer of `module`: its folder's, or ROOT's for the package root's own modules."""
    if module in ROOT:
        return ROOT[module]
    parts = module.split(".")
    return FOLDERS.get(parts[1]) if len(parts) > 2 or parts[1] in FOLDERS else None


def _is_package(module: str) -> bool:
    return MODULES[module].name == "__init__.py"


def imports_of(module: str) -> set[str]:
    """The dt_drake modules `module` imports, anywhere in its source (see the module docstring)."""
    tree = ast.parse(MODULES[module].read_text(), str(MODULES[module]))
    here = module if _is_package(module) else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")[:len(here.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module
            found.add(source)
            # `from package import module` imports that module.
            found.update(f"{source}.{a.name}" for a in node.names
                         if f"{source}.{a.name}" in MODULES)
    deps = set()
    for name in found:
        if not (name == "dt_drake" or name.startswith("dt_drake.")):
            continue
        while name not in MODULES:  # `import a.b.c` names a module; trim attribute paths
            name = name.rpartition(".")[0]
        parts = name.split(".")
        for k in range(1, len(parts) + 1):  # the packages on the way are imported too
            dep = ".".join(parts[:k])
            if dep != module and not module.startswith(dep + "."):
                deps.add(dep)
    return deps


GRAPH = {m: imports_of(m) for m in MODULES}


def test_every_module_has_a_layer():
    missing = sorted(m for m in MODULES if layer_of(m) is None)
    assert not missing, ("these modules are in no layer: move them into a layer folder or give "
                         f"their folder a layer in tests/test_layers.py FOLDERS: {missing}")


def test_the_package_root_is_small_and_holds_no_math():
    root = sorted(p.stem for p in PACKAGE.glob("*.py"))
    assert len(root) <= ROOT_MODULES, root
    assert set(root) == {"__init__", "cli"}, f"new root modules belong in a layer folder: {root}"
    assert sorted(p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()) \
        == sorted(FOLDERS), "every subpackage is a layer folder (FOLDERS)"


def test_layers_read_from_folders():
    assert layer_of("dt_drake.core.cpg") == 0 and layer_of("dt_drake.lcm.dt_lcm.x") == 0
    assert layer_of("dt_drake.systems.gap_sensor") == 1
    assert layer_of("dt_drake.diagrams.locomotion") == 3 and layer_of("dt_drake.cli") == 4
    assert layer_of("dt_drake.nowhere") is None


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_upward_import(module):
    own = layer_of(module)
    if own is None:
        pytest.skip("no layer (test_every_module_has_a_layer fails)")
    upward = sorted(f"{dep} ({NAMES[layer_of(dep)]})" for dep in GRAPH[module]
                    if layer_of(dep) is not None and layer_of(dep) > own)
    assert not upward, f"{module} ({NAMES[own]}) imports from a layer above it: {upward}"


def test_no_import_cycle():
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for dep in sorted(GRAPH[m]):
            if state.get(dep) == "open":
                cycles.append(stack[stack.index(dep):] + [dep])
            elif dep not in state:
                visit(dep)
        stack.pop()
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_walk_sees_function_level_and_relative_imports():
    # A sanity check of the walker itself on modules known to do both.
    assert "dt_drake.builders.policy" in GRAPH["dt_drake.builders.controller"]  # inside a function
    assert "dt_drake.lcm.unitree" in GRAPH["dt_drake.lcm"]  # `from .unitree import ...`
