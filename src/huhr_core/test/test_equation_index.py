"""Every equation of the paper, (1) to (21), is cited by number in huhr_core and in its index."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import huhr_core

PACKAGE = Path(huhr_core.__file__).resolve().parent


def _docstrings() -> dict[str, str]:
    out = {}
    for path in PACKAGE.glob("*.py"):
        tree = ast.parse(path.read_text())
        docs = [ast.get_docstring(tree) or ""]
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                docs.append(ast.get_docstring(node) or "")
        out[path.stem] = "\n".join(docs)
    return out


def test_every_equation_is_cited_in_a_docstring() -> None:
    text = "\n".join(_docstrings().values())
    missing = [n for n in range(1, 22) if f"({n})" not in text]
    assert missing == []


def test_the_package_index_names_every_equation_and_a_real_function() -> None:
    index = huhr_core.__doc__ or ""
    for n in range(1, 22):
        assert re.search(rf"\({n}\)", index), n
    for module, name in re.findall(r"\b([a-z_]+)\.([A-Za-z_][A-Za-z0-9_]*)\b", index):
        if (PACKAGE / f"{module}.py").is_file():
            source = (PACKAGE / f"{module}.py").read_text()
            assert re.search(rf"^(def|class) {name}\b", source, re.M), f"{module}.{name}"


def test_core_imports_neither_rclpy_nor_mujoco() -> None:
    for path in PACKAGE.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                assert name.split(".")[0] not in {"rclpy", "mujoco"}, f"{path.name} imports {name}"
