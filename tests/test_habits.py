"""The checkers' wiring: pre-commit's hooks run the pinned tools from .venv, offline."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
TOOLS = ("ruff", "codespell", "mypy")


def _pins(path: Path) -> dict[str, str]:
    """name -> version of each `name==version` line, names normalised as pip does."""
    pins = {}
    for line in path.read_text().splitlines():
        m = re.match(r"([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?==(\S+)", line.strip())
        if m:
            pins[re.sub(r"[-_.]+", "-", m.group(1)).lower()] = m.group(2)
    return pins


def test_every_hook_is_local_and_runs_a_tool_from_the_venv() -> None:
    config = yaml.safe_load((ROOT / ".pre-commit-config.yaml").read_text())
    hooks = {}
    for repo in config["repos"]:
        assert repo["repo"] == "local", f"{repo['repo']}: hooks must be local (no download)"
        for hook in repo["hooks"]:
            assert hook["language"] == "system", hook["id"]
            assert hook["entry"].startswith(".venv/bin/"), hook["id"]
            hooks[hook["id"]] = hook["entry"]
    assert set(hooks) == set(TOOLS)
    ruff = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["ruff"]["lint"]
    assert "I" in ruff["select"], "ruff (make lint and the hook alike) checks the import order"


def test_the_tools_are_pinned_and_locked_at_the_same_version() -> None:
    top = _pins(ROOT / "requirements" / "requirements.txt")
    lock = _pins(ROOT / "requirements" / "constraints.txt")
    for name in (*TOOLS, "pre-commit", "types-pyyaml"):
        assert name in top, f"{name} is not pinned in requirements.txt"
        assert lock.get(name) == top[name], f"{name}: requirements.txt {top[name]}, lock {lock.get(name)}"


def test_mypy_and_codespell_are_configured() -> None:
    tool = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]
    assert tool["mypy"]["strict"] is True
    assert tool["mypy"]["files"] == ["src/huhr_core/huhr_core"]
    skip = tool["codespell"]["skip"].split(",")
    assert {".venv", "build", "install", "log", "bags", "shared", "*.mcap"} <= set(skip)
