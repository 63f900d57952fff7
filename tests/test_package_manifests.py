"""Every package of the workspace is a standard ament package whose package.xml declares, as rosdep
keys, what its Python code imports, so that a plain `rosdep install && colcon build` works on an apt
Jazzy install (docs/jazzy-apt.md).

The imports are read from the code (AST of every .py under the package's module directory; its
test/ directory for the test imports), so a new import without its key fails here. The AST scanner
is shared with tests/test_layers.py.
"""

from __future__ import annotations

import ast
import importlib
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from catkin_pkg.package import Package, parse_package

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "jazzy-apt.md"

# package dir -> build type
PACKAGES = {
    "huhr_msgs": "ament_cmake",
    "huhr_cpg": "ament_python",
    "huhr_allocator": "ament_python",
    "huhr_sim_bridge": "ament_python",
    "src/huhr_core": "ament_python",
    "src/huhr_ros": "ament_python",
    "src/huhr_bag": "ament_python",
    "src/huhr_eval": "ament_python",
    "src/huhr_bench": "ament_python",
    "src/huhr_bringup": "ament_python",
    "src/huhr_description": "ament_python",
}
WORKSPACE = frozenset(Path(rel).name for rel in PACKAGES)

# ROS packages, imported by their package name (which is their rosdep key).
ROS_PACKAGES = frozenset({
    "ament_index_python", "builtin_interfaces", "diagnostic_msgs", "geometry_msgs", "nav_msgs", "rcl_interfaces", "rclpy",
    "rosgraph_msgs", "sensor_msgs", "std_msgs", "std_srvs",
})

# Third-party import name -> rosdep key (ros/rosdistro rosdep/python.yaml, or a Jazzy package whose
# name differs from its module's), None where rosdistro has none: such a module is named in a comment
# of the package.xml and in docs/jazzy-apt.md. tests/test_rosdep_keys.py resolves the declared keys
# against tests/data/rosdistro/.
THIRD_PARTY: dict[str, str | None] = {
    "numpy": "python3-numpy",
    "yaml": "python3-yaml",
    "scipy": "python3-scipy",
    "matplotlib": "python3-matplotlib",
    "mpl_toolkits": "python3-matplotlib",  # mpl_toolkits.mplot3d ships with matplotlib
    "PIL": "python3-pil",
    "tqdm": "python3-tqdm",
    "pytest": "python3-pytest",
    "catkin_pkg": "python3-catkin-pkg",
    "lxml": "python3-lxml",
    "urdf_parser_py": "urdfdom_py",  # Jazzy's urdfdom_py (repository urdf_parser_py): apt ros-jazzy-urdfdom-py
    "mujoco": "python3-mujoco-pip",  # pip: mujoco
    "rosbags": "python3-rosbags-pip",  # pip: rosbags
    "mcap_ros2": "mcap-ros2-support",  # pip: mcap-ros2-support (pulls in mcap)
    "mcap": None,  # PyPI mcap: no rosdep key of its own (Jazzy's mcap_vendor is the C++ library)
    "ray": None,  # PyPI ray (huhr campaign): no rosdep key in rosdistro
}

# rosdep keys that install with pip, which Ubuntu 24.04 refuses outside a venv (PEP 668): the doc
# says to skip them in rosdep and install them in the venv.
PIP_KEYS = frozenset({"python3-mujoco-pip", "python3-rosbags-pip", "mcap-ros2-support"})

# (package, key) declared although no code of the package imports it: why.
GRAPH_TYPES = "the recorder imports the graph's message types by name (huhr_bag.msgtools.message_class)"
CONTROLLER = "the controller nodes (huhr_core.graph.CONTROLLERS) are started by module name (python -m, importlib)"
UNUSED_OK: dict[tuple[str, str], str] = {
    ("huhr_msgs", "rosidl_default_runtime"): "the generated message code needs it at run time",
    ("huhr_eval", "libosmesa6-dev"): "MuJoCo loads OSMesa at run time for the offscreen snapshots (MUJOCO_GL=osmesa)",
    ("huhr_bag", "huhr_msgs"): GRAPH_TYPES,
    ("huhr_bag", "sensor_msgs"): GRAPH_TYPES,
    ("huhr_bag", "nav_msgs"): GRAPH_TYPES,
    ("huhr_bag", "geometry_msgs"): GRAPH_TYPES,
    ("huhr_bag", "std_msgs"): GRAPH_TYPES,
    ("huhr_eval", "huhr_cpg"): CONTROLLER,
    ("huhr_eval", "huhr_allocator"): CONTROLLER,
    ("huhr_bringup", "huhr_cpg"): CONTROLLER,
    ("huhr_bringup", "huhr_allocator"): CONTROLLER,
    ("huhr_bringup", "launch_xml"): "ros2 launch reads launch/huhr.launch.xml with it",
    ("huhr_bringup", "launch_ros"): "the <node> actions of launch/huhr.launch.xml",
}


@dataclass(frozen=True)
class Import:
    """One import statement's target: ``module`` absolute and dotted, ``names`` those of a from-import."""

    file: Path
    line: int
    module: str
    names: tuple[str, ...]
    toplevel: bool  # runs when the module is imported (not inside a function)

    @property
    def top(self) -> str:
        return self.module.split(".")[0]

    def where(self) -> str:
        return f"{self.file.relative_to(ROOT)}:{self.line}"


def module_name(path: Path, module_dir: Path) -> str:
    """The dotted name of a .py file under a package's module directory."""
    parts = list(path.relative_to(module_dir.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, module: str | None = None) -> list[Import]:
    """Every import in a file, relative ones resolved against ``module`` (the file's dotted name)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    base = (module or "").split(".") if path.name == "__init__.py" else (module or "").split(".")[:-1]
    found: list[Import] = []

    def visit(node: ast.AST, toplevel: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import):
                found.extend(Import(path, child.lineno, a.name, (), toplevel) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                target = child.module or ""
                if child.level:
                    target = ".".join([*base[: len(base) - child.level + 1], *([target] if target else [])])
                found.append(Import(path, child.lineno, target, tuple(a.name for a in child.names), toplevel))
            visit(child, toplevel and not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    visit(tree, True)
    return found


def module_files(rel: str) -> list[Path]:
    """The .py files of a package's module directory (no tests, no setup.py)."""
    module_dir = ROOT / rel / Path(rel).name
    return sorted(p for p in module_dir.rglob("*.py") if "__pycache__" not in p.parts) if module_dir.is_dir() else []


def package_test_files(rel: str) -> list[Path]:
    test_dir = ROOT / rel / "test"
    return sorted(p for p in test_dir.rglob("*.py") if "__pycache__" not in p.parts) if test_dir.is_dir() else []


def package_imports(rel: str) -> Iterator[Import]:
    module_dir = ROOT / rel / Path(rel).name
    for path in module_files(rel):
        yield from imports_of(path, module_name(path, module_dir))


def package_test_imports(rel: str) -> Iterator[Import]:
    for path in package_test_files(rel):
        yield from imports_of(path)


def package_sizes() -> str:
    """One line per package: its modules and their lines (module directory only, tests apart)."""
    rows = []
    for rel in sorted(PACKAGES, key=lambda r: Path(r).name):
        files, tests = module_files(rel), package_test_files(rel)
        lines = sum(len(p.read_text().splitlines()) for p in files)
        test_lines = sum(len(p.read_text().splitlines()) for p in tests)
        rows.append(f"  {Path(rel).name:16} {len(files):3} modules {lines:6} lines   tests: {len(tests):2} files {test_lines:6} lines")
    return "package sizes:\n" + "\n".join(rows)


def key_of(name: str) -> str | None:
    """The rosdep key of a non-stdlib top-level import name (KeyError for one not mapped here)."""
    if name in WORKSPACE or name in ROS_PACKAGES:
        return name
    return THIRD_PARTY[name]


def needed_keys(found: list[Import], own: str) -> tuple[dict[str, str], dict[str, str]]:
    """(key -> first place that needs it, keyless module -> first place) of a set of imports."""
    keys: dict[str, str] = {}
    keyless: dict[str, str] = {}
    for imp in found:
        if not imp.module or imp.top == own or imp.top in sys.stdlib_module_names or imp.top == "__future__":
            continue
        if (imp.file.parent / f"{imp.top}.py").is_file():  # a module beside it (a test's helpers)
            continue
        if imp.top not in WORKSPACE | ROS_PACKAGES | THIRD_PARTY.keys():
            pytest.fail(f"{imp.where()}: import {imp.top}: map it to its rosdep key in tests/test_package_manifests.py")
        key = key_of(imp.top)
        (keys if key else keyless).setdefault(key or imp.top, imp.where())
    return keys, keyless


def interface_keys(rel: str) -> dict[str, str]:
    """The packages an interface package's .msg/.srv/.action fields use (pkg/Type)."""
    keys: dict[str, str] = {}
    for path in sorted((ROOT / rel).glob("*/*.msg")) + sorted((ROOT / rel).glob("*/*.srv")) + sorted((ROOT / rel).glob("*/*.action")):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            match = re.match(r"\s*([a-z][a-z0-9_]*)/[A-Z]\w*", line)
            if match:
                keys.setdefault(match[1], f"{path.relative_to(ROOT)}:{n}")
    return keys


def manifest(rel: str) -> Package:
    pkg = parse_package(str(ROOT / rel / "package.xml"))
    pkg.evaluate_conditions({})
    return pkg


def test_every_package_dir_is_listed() -> None:
    found = {str(p.parent.relative_to(ROOT)) for p in ROOT.glob("*/package.xml")}
    found |= {str(p.parent.relative_to(ROOT)) for p in ROOT.glob("src/*/package.xml")}
    assert found == set(PACKAGES)


@pytest.mark.parametrize("rel", sorted(PACKAGES))
def test_manifest(rel: str) -> None:
    pkg = manifest(rel)
    pkg.validate()
    assert pkg.name == Path(rel).name
    assert pkg.package_format == 3
    assert pkg.get_build_type() == PACKAGES[rel]
    if PACKAGES[rel] == "ament_python":
        assert (ROOT / rel / "resource" / pkg.name).is_file()
        assert f"$base/lib/{pkg.name}" in (ROOT / rel / "setup.cfg").read_text()
        assert "python3-pytest" in {d.name for d in pkg.test_depends}
        module = importlib.import_module(pkg.name)
        assert module.__doc__ and module.__doc__.strip()


@pytest.mark.parametrize("rel", sorted(PACKAGES))
def test_manifest_matches_imports(rel: str) -> None:
    """The run-time keys are those the module code imports; the test keys those the tests add."""
    pkg = manifest(rel)
    name = pkg.name
    run = {d.name for d in pkg.exec_depends}
    test = {d.name for d in pkg.test_depends}
    if PACKAGES[rel] == "ament_cmake":
        keys, keyless = interface_keys(rel), {}
        test_keys: dict[str, str] = {}
    else:
        keys, keyless = needed_keys(list(package_imports(rel)), name)
        test_keys, test_keyless = needed_keys(list(package_test_imports(rel)), name)
        keyless |= test_keyless
    missing = [f"{where}: {key}" for key, where in sorted(keys.items(), key=lambda kv: kv[1]) if key not in run]
    missing += [f"{where}: {key} (test)" for key, where in sorted(test_keys.items(), key=lambda kv: kv[1]) if key not in run | test]
    assert not missing, (
        f"{rel}/package.xml lacks the exec_depend (or test_depend) of:\n  " + "\n  ".join(missing)
        + "\n(a workspace package of a higher layer cannot be a test_depend: colcon would find a cycle; see tests/test_layers.py)"
    )
    allowed = {key for (pkg_name, key) in UNUSED_OK if pkg_name == name}
    stale = sorted(allowed & keys.keys())
    assert not stale, f"UNUSED_OK lists {stale} of {name}, which its code imports: remove the entries"
    unused = sorted(run - keys.keys() - allowed) + [f"{k} (test_depend)" for k in sorted(test - test_keys.keys())]
    assert not unused, f"{rel}/package.xml declares keys that no code of it imports: {unused} (remove them, or add a reason to UNUSED_OK)"
    comments = " ".join(re.findall(r"<!--(.*?)-->", (ROOT / rel / "package.xml").read_text(), re.S))
    doc = DOC.read_text()
    for module, where in keyless.items():
        assert re.search(rf"\b{module}\b", comments), f"{where}: {module} has no rosdep key: say so in a comment of {rel}/package.xml"
        assert re.search(rf"\b{module}\b", doc), f"{where}: {module} has no rosdep key: say how it is installed in docs/jazzy-apt.md"


def test_unused_allowlist_is_declared() -> None:
    """Each UNUSED_OK entry is still declared, with a reason."""
    by_name = {Path(rel).name: rel for rel in PACKAGES}
    for (name, key), reason in UNUSED_OK.items():
        assert key in {d.name for d in manifest(by_name[name]).exec_depends}, f"UNUSED_OK ({name}, {key}): no longer declared"
        assert reason


def test_bag_declares_the_graph_message_packages() -> None:
    """huhr_bag resolves each topic type of huhr_core.graph by name, so it declares every such package."""
    graph = (ROOT / "src/huhr_core/huhr_core/graph.py").read_text()
    needed = set(re.findall(r'"([a-z][a-z0-9_]*)/msg/[A-Z]\w*"', graph))
    assert needed, "no message types found in huhr_core/graph.py"
    declared = {d.name for d in manifest("src/huhr_bag").exec_depends}
    assert needed <= declared, f"src/huhr_bag/package.xml lacks {sorted(needed - declared)}"


def test_doc_names_the_pip_keys() -> None:
    """docs/jazzy-apt.md skips each pip-installed key in rosdep and installs it in the venv."""
    declared = set()
    for rel in PACKAGES:
        pkg = manifest(rel)
        declared |= {d.name for d in pkg.exec_depends} | {d.name for d in pkg.test_depends}
    doc = DOC.read_text()
    assert declared & PIP_KEYS, "no pip key declared: update PIP_KEYS"
    unnamed = sorted(key for key in declared & PIP_KEYS if key not in doc)
    assert not unnamed, f"docs/jazzy-apt.md does not name {unnamed}"
    assert "rosdep install --from-paths . --ignore-src -y" in doc
    assert "--system-site-packages" in doc
    assert "colcon build" in doc
