"""The package's import graph, read from the source with ast (nothing is imported): no
cycles, and each layer imports only what it may.

Every import counts: at module level, inside functions and under ``TYPE_CHECKING``. An edge
goes to the module named (``from .physics import RigConfig`` to ``drill_sim_ros.physics``,
``from .. import catalogue`` to ``drill_sim_ros.catalogue``); the parent packages that Python
loads on the way are left out of the cycle check, since every submodule has them.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "drill_sim_ros"

#: Layers that import nothing else of the package but the modules listed: the pure physics
#: core, the bag I/O and the WITS feed (their own errors are inside them). Physics and the
#: WITS feed take their parameter vocabulary from paramspec and their topics and channels
#: from the catalogue (a leaf that imports only paramspec); the WITS feed takes the surface
#: WOB's rule from surface_wob (a leaf that imports nothing); the bag writer names the
#: package's version (the root ``__init__``, which holds only that) in each MCAP header.
SELF_CONTAINED = {
    "drill_sim_ros.physics": {"drill_sim_ros.paramspec", "drill_sim_ros.catalogue"},
    "drill_sim_ros.bag": {"drill_sim_ros"},
    "drill_sim_ros.catalogue": {"drill_sim_ros.paramspec"},
    "drill_sim_ros.surface_wob": set(),
    "drill_sim_ros.wits": {"drill_sim_ros.paramspec", "drill_sim_ros.catalogue",
                           "drill_sim_ros.surface_wob"},
}
#: Layers that must not import the ones listed (by prefix).
FORBIDDEN = {
    # The rig runtime sits above physics and the bag, below everything that drives a rig.
    "drill_sim_ros.runtime": ("drill_sim_ros.control", "drill_sim_ros.sweep",
                              "drill_sim_ros.envs", "drill_sim_ros.nodes", "drill_sim_ros.cli",
                              "drill_sim_ros.demo", "drill_sim_ros.simulate"),
    "drill_sim_ros.control": ("drill_sim_ros.nodes", "drill_sim_ros.cli", "drill_sim_ros.demo"),
    "drill_sim_ros.sweep": ("drill_sim_ros.nodes", "drill_sim_ros.cli", "drill_sim_ros.demo"),
    # The learning environments sit above physics and control, beside the sweeps.
    "drill_sim_ros.envs": ("drill_sim_ros.nodes", "drill_sim_ros.cli", "drill_sim_ros.demo",
                           "drill_sim_ros.sweep"),
}
#: The layers below the environments never import them (nor gymnasium, checked below).
BELOW_ENVS = ("drill_sim_ros.physics", "drill_sim_ros.bag", "drill_sim_ros.runtime",
              "drill_sim_ros.control",
              "drill_sim_ros.sweep", "drill_sim_ros.nodes", "drill_sim_ros.cli")
#: Modules the offline tools (``drill-sim``, the sweeps) load, and the nodes package's own
#: ``__init__``: importing any of them must load no ROS module (checked below).
ROS_FREE = {"drill_sim_ros.rig_parameters", "drill_sim_ros.cli", "drill_sim_ros.sweep",
            "drill_sim_ros.nodes", "drill_sim_ros.runtime"}
#: The only layers that import ROS 2 (rclpy and the message, service and index packages).
ROS_LAYERS = ("drill_sim_ros.nodes", "drill_sim_ros.demo")
ROS = {"rclpy", "rosidl_runtime_py", "ament_index_python", "launch", "launch_ros",
       "builtin_interfaces", "diagnostic_msgs", "rcl_interfaces", "rosgraph_msgs",
       "sensor_msgs", "std_msgs", "std_srvs"}


def _modules() -> dict[str, Path]:
    """Module name -> file, for every module of the package (a package is its __init__)."""
    out = {}
    for path in sorted((ROOT / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> list[tuple[str, int]]:
    """(imported module, line) for every import statement of module ``name``."""
    is_package = path.name == "__init__.py"
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            out += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                if not is_package:
                    base.pop()
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                out.append((sub if sub in MODULES else source, node.lineno))
    return out


IMPORTS = {name: _imports(name, path) for name, path in MODULES.items()}


def _inside(name: str, layer: str) -> bool:
    return name == layer or name.startswith(layer + ".")


def _graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports."""
    return {name: {target for target, _ in edges if target in MODULES and target != name}
            for name, edges in IMPORTS.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _where(source: str, targets: Iterable[str]) -> str:
    lines = dict.fromkeys(f"{source}:{line} imports {target}" for target, line in IMPORTS[source]
                          if target in targets)
    return "; ".join(lines)


def test_the_walk_sees_the_package():
    assert {"drill_sim_ros.physics.config", "drill_sim_ros.nodes.rig", "drill_sim_ros.runtime.rig",
            "drill_sim_ros.demo.cli", "drill_sim_ros.bag.reader"} <= set(MODULES)
    graph = _graph()
    assert "drill_sim_ros.physics.config" in graph["drill_sim_ros.rig_parameters"]
    assert "drill_sim_ros.physics" in graph["drill_sim_ros.nodes.rig"]
    assert "drill_sim_ros.catalogue" in graph["drill_sim_ros.nodes.rig"]  # from .. import catalogue
    assert "drill_sim_ros.runtime" in graph["drill_sim_ros.nodes.rig"]


def test_the_cycle_check_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    graph = _graph()
    cycles = _cycles(graph)
    text = [" <-> ".join(c) + " (" + "; ".join(_where(m, c) for m in c) + ")" for c in cycles]
    assert not cycles, "import cycles: " + " | ".join(text)


@pytest.mark.parametrize("layer", sorted(SELF_CONTAINED))
def test_self_contained_layers(layer):
    allowed = SELF_CONTAINED[layer]
    bad = []
    for source, targets in _graph().items():
        if _inside(source, layer):
            outside = {t for t in targets if not _inside(t, layer) and t not in allowed}
            if outside:
                bad.append(_where(source, outside))
    assert not bad, f"{layer} imports outside itself: " + " | ".join(bad)


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_forbidden_layers(layer):
    bad = []
    for source, targets in _graph().items():
        if _inside(source, layer):
            wrong = {t for t in targets if any(_inside(t, f) for f in FORBIDDEN[layer])}
            if wrong:
                bad.append(_where(source, wrong))
    assert not bad, f"{layer} imports what it may not: " + " | ".join(bad)


def test_only_the_nodes_and_the_demo_import_ros():
    bad = []
    for source, edges in IMPORTS.items():
        ros = {t for t, _ in edges if t.split(".")[0] in ROS}
        if ros and not any(_inside(source, layer) for layer in ROS_LAYERS):
            bad.append(_where(source, ros))
    assert not bad, "ROS imported outside nodes/ and demo/: " + " | ".join(bad)
    assert any(t.split(".")[0] == "rclpy" for t, _ in IMPORTS["drill_sim_ros.nodes.rig"])


def test_only_the_environments_import_gymnasium():
    """gymnasium is the optional ``rl`` extra: the core, the nodes (the policy node
    included) and the command line run without it."""
    bad = []
    for source, edges in IMPORTS.items():
        gym = {t for t, _ in edges if t.split(".")[0] in ("gymnasium", "stable_baselines3")}
        if gym and not _inside(source, "drill_sim_ros.envs"):
            bad.append(_where(source, gym))
        if any(_inside(source, layer) for layer in BELOW_ENVS):
            envs = {t for t, _ in edges if _inside(t, "drill_sim_ros.envs")}
            if envs:
                bad.append(_where(source, envs))
    assert not bad, "gymnasium or the environments imported below them: " + " | ".join(bad)
    assert any(t == "gymnasium" for t, _ in IMPORTS["drill_sim_ros.envs"])


def _loaded(name: str) -> set[str]:
    """Every module of the package that importing ``name`` can load (parent packages too)."""
    seen: set[str] = set()
    todo = [name]
    graph = _graph()
    while todo:
        module = todo.pop()
        if module in seen:
            continue
        seen.add(module)
        parts = module.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]
        todo += graph[module]
    return seen


@pytest.mark.parametrize("name", sorted(ROS_FREE))
def test_offline_modules_load_no_ros(name):
    ros = {f"{m} imports {t}" for m in _loaded(name) for t, _ in IMPORTS[m]
           if t.split(".")[0] in ROS}
    assert not ros, f"importing {name} loads ROS: " + "; ".join(sorted(ros))
