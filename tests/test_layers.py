"""The workspace's layers: a package imports only packages of its own layer or below.

    0  huhr_msgs, huhr_core         messages; the paper's equations, no ROS
    1  huhr_ros                     rclpy helpers
    2  huhr_cpg, huhr_allocator,    controller nodes and the MuJoCo bridge
       huhr_sim_bridge
       huhr_description             the URDF (imports huhr_core only; its tests compare it with the bridge's MJCF)
    3  huhr_bag, huhr_eval          run bags; replays, KPIs, reports (huhr_eval uses huhr_bag, not the reverse)
    4  huhr_bringup                 the huhr command
    5  huhr_bench                   benchmarks

Every import counts, module-level and function-local, read from the AST (tests/test_package_manifests.py
has the scanner). The modules inside a package import each other without a cycle, counting the imports inside
functions too (a function-local import only hides a cycle from the interpreter).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import pytest
from test_package_manifests import PACKAGES, ROOT, Import, module_files, module_name, package_imports, package_sizes, package_test_imports

LAYERS = {
    "huhr_msgs": 0,
    "huhr_core": 0,
    "huhr_ros": 1,
    "huhr_cpg": 2,
    "huhr_allocator": 2,
    "huhr_sim_bridge": 2,
    "huhr_description": 2,
    "huhr_bag": 3,
    "huhr_eval": 3,
    "huhr_bringup": 4,
    "huhr_bench": 5,
}

# (importer, imported) of one layer that may not import each other that way.
FORBIDDEN = {("huhr_bag", "huhr_eval")}


def layer_violations(found: Iterable[Import], importer: str) -> list[str]:
    """``file:line: A (layer a) imports B (layer b)`` for each import of a workspace package the layers forbid."""
    bad = []
    for imp in found:
        target = imp.top
        if target == importer or target not in LAYERS:
            continue
        if LAYERS[target] > LAYERS[importer] or (importer, target) in FORBIDDEN:
            bad.append(f"{imp.where()}: {importer} (layer {LAYERS[importer]}) imports {imp.module} of {target} (layer {LAYERS[target]})")
    return bad


def test_layers_cover_the_workspace() -> None:
    assert set(LAYERS) == {Path(rel).name for rel in PACKAGES}


def test_imports_respect_the_layers() -> None:
    bad = [line for rel in sorted(PACKAGES) for line in layer_violations(package_imports(rel), Path(rel).name)]
    assert not bad, "imports across the layers (see the docstring of tests/test_layers.py):\n" + "\n".join(bad) + "\n" + package_sizes()


def test_test_imports_respect_the_layers() -> None:
    """A package's tests import no higher layer either: its test_depend on that package would give
    colcon a dependency cycle (the higher package depends on this one), so such a test belongs to
    the higher package or to tests/."""
    bad = [line for rel in sorted(PACKAGES) for line in layer_violations(package_test_imports(rel), Path(rel).name)]
    assert not bad, "test imports across the layers:\n" + "\n".join(bad) + "\n" + package_sizes()


def module_graph(rel: str, local_too: bool = False) -> dict[str, dict[str, str]]:
    """module -> {imported module of the same package: file:line}: module-level imports, and with
    ``local_too`` those inside functions as well."""
    name = Path(rel).name
    module_dir = ROOT / rel / name
    modules = {module_name(p, module_dir) for p in module_files(rel)}
    graph: dict[str, dict[str, str]] = {m: {} for m in modules}
    for imp in package_imports(rel):
        if imp.top != name or not (imp.toplevel or local_too):
            continue
        source = module_name(imp.file, module_dir)
        for target in [f"{imp.module}.{n}" for n in imp.names] or [imp.module]:
            while target not in modules and "." in target:
                target = target.rsplit(".", 1)[0]
            if target in modules and target != source:
                graph[source].setdefault(target, imp.where())
    return graph


def reachable(graph: dict[str, dict[str, str]], start: str) -> set[str]:
    seen: set[str] = set()
    todo = list(graph[start])
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo.extend(graph[m])
    return seen


def cycles(graph: dict[str, dict[str, str]]) -> list[frozenset[str]]:
    """The strongly connected sets of more than one module."""
    reach = {m: reachable(graph, m) for m in graph}
    found = {frozenset({m} | {n for n in reach[m] if m in reach[n]}) for m in graph if m in reach[m]}
    return sorted(found, key=sorted)


@pytest.mark.parametrize("local_too", [False, True], ids=["module-level", "function-local-too"])
def test_no_import_cycle_inside_a_package(local_too: bool) -> None:
    """No cycle, not even one that an import inside a function hides from the interpreter."""
    bad = []
    for rel in sorted(PACKAGES):
        graph = module_graph(rel, local_too)
        for cycle in cycles(graph):
            edges = [f"    {where}: {a} imports {b}" for a in sorted(cycle) for b, where in sorted(graph[a].items()) if b in cycle]
            bad.append(f"{Path(rel).name}: {' <-> '.join(sorted(cycle))}\n" + "\n".join(edges))
    assert not bad, "import cycles:\n" + "\n".join(bad) + "\n" + package_sizes()
