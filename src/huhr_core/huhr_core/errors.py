"""Error types of huhr_core. Every user mistake surfaces as one of these, never a traceback."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml


class HuhrError(Exception):
    """Base class of every error HUHR raises on purpose."""


class FileRuleError(HuhrError):
    """A file breaks a rule. The message names the file, the key and the rule."""

    what = "key"

    def __init__(self, source: str, key: str, rule: str) -> None:
        self.source = source
        self.key = key
        self.rule = rule
        super().__init__(f"{source}: {self.what} '{key}' {rule}")

    def __reduce__(self) -> tuple[type[FileRuleError], tuple[str, str, str]]:
        """Pickle by the three parts, so the error crosses a process pool (``huhr sweep``) intact."""
        return type(self), (self.source, self.key, self.rule)


class ParameterError(FileRuleError):
    """A parameter file or value breaks a rule."""

    what = "parameter"


class ScenarioError(FileRuleError):
    """A scenario file breaks a rule."""

    what = "scenario key"


def read_yaml(path: str | os.PathLike[str], error: type[FileRuleError]) -> Any:
    """The parsed YAML document of a file; ``error(source, "<file>", rule)`` when it cannot be read
    or does not parse, naming why (no such file, the OS's reason, or the YAML problem and where)."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(source, "<file>", "cannot be read: no such file") from None
    except OSError as exc:
        raise error(source, "<file>", f"cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise error(source, "<file>", f"cannot be read: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise error(source, "<file>", yaml_problem(exc)) from None


def yaml_problem(exc: Exception) -> str:
    """A YAML parser error on one line: what is wrong and where (line and column, 1-based)."""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"is not valid YAML: {problem}{where}"


class ResumeError(FileRuleError):
    """A CPG resume file (huhr_core.resume) breaks a rule."""

    what = "resume key"
