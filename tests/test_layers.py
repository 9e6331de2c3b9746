"""The package's layers: no module imports one above it, and no import cycle.

Every `import` / `from ... import` of a dt_drake module is walked with `ast`, at module level and
inside functions alike (a function-level import is a dependency too).  Importing `a.b.c` also
imports the packages `a` and `a.b`, so those count as well (except the importer's own packages).

Layers, lowest first (README "Layout"):

    0 math      plain Python / numpy / typed configs: constants, kinematics, CPG, terrain,
                features, metrics, LCM codecs, scenario and task configs, the run-folder layout
    1 systems   one Drake LeafSystem per module (dt_drake.systems)
    2 builders  parts of a Diagram added to a DiagramBuilder: plant, controller, sensing,
                policy loading (and the DCM of recorded states, which builds a plant)
    3 diagrams  the simulation and hardware Diagrams and what runs them
    4 apps      gymnasium envs, training, experiments, sweeps, bench, the CLI

A module missing from LAYERS fails the test: give every new module its layer here.  A
`package.*` entry covers every module of that package (and the package itself).
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "dt_drake"
NAMES = ("math", "systems", "builders", "diagrams", "apps")

LAYERS = {
    # 0 math
    "dt_drake": 0,
    "dt_drake.a1": 0,
    "dt_drake.a1_urdf": 0,
    "dt_drake.rates": 0,
    "dt_drake.config": 0,
    "dt_drake.robot_state": 0,
    "dt_drake.kinematics": 0,
    "dt_drake.cpg": 0,
    "dt_drake.gaits": 0,
    "dt_drake.lipm": 0,
    "dt_drake.terrain": 0,
    "dt_drake.gap_features": 0,
    "dt_drake.scenario": 0,
    "dt_drake.hardware_config": 0,
    "dt_drake.run_folder": 0,
    "dt_drake.atomic_file": 0,
    "dt_drake.soak_config": 0,
    "dt_drake.link_faults": 0,
    "dt_drake.task.*": 0,
    "dt_drake.lcm": 0,
    "dt_drake.lcm.unitree": 0,
    "dt_drake.lcm.monitor": 0,
    "dt_drake.lcm.checks": 0,
    "dt_drake.lcm.regen": 0,
    "dt_drake.lcm.dt_lcm.*": 0,
    "dt_drake.analysis": 0,
    "dt_drake.analysis.metrics": 0,
    "dt_drake.analysis.footholds": 0,
    "dt_drake.analysis.report": 0,
    "dt_drake.analysis.plots": 0,
    # 1 systems
    "dt_drake.systems.*": 1,
    # 2 builders
    "dt_drake.builders.*": 2,
    "dt_drake.policy": 2,
    "dt_drake.analysis.dcm": 2,
    # 3 diagrams
    "dt_drake.diagram": 3,
    "dt_drake.hardware": 3,
    "dt_drake.sim_robot": 3,
    "dt_drake.simulate": 3,
    # 4 apps
    "dt_drake.envs.*": 4,
    "dt_drake.training.*": 4,
    "dt_drake.experiments.*": 4,
    "dt_drake.sweep": 4,
    "dt_drake.sweep_cli": 4,
    "dt_drake.bench": 4,
    "dt_drake.cli": 4,
    "dt_drake.cli_args": 4,
    "dt_drake.hardware_cli": 4,
    "dt_drake.soak": 4,
    "dt_drake.soak_report": 4,
    "dt_drake.plot_cli": 4,
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer_of(module: str) -> int | None:
    if module in LAYERS:
        return LAYERS[module]
    parts = module.split(".")
    for k in range(len(parts), 0, -1):
        key = ".".join(parts[:k]) + ".*"
        if key in LAYERS:
            return LAYERS[key]
    return None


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
    assert not missing, f"give these modules a layer in tests/test_layers.py LAYERS: {missing}"


def test_table_names_only_existing_modules():
    stale = sorted(k for k in LAYERS if not k.endswith(".*") and k not in MODULES)
    assert not stale, f"LAYERS names modules that do not exist: {stale}"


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
    assert "dt_drake.policy" in GRAPH["dt_drake.builders.controller"]  # inside a function
    assert "dt_drake.lcm.unitree" in GRAPH["dt_drake.lcm"]  # `from .unitree import ...`
