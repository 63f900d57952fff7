"""Error types of huhr_core. Every user mistake surfaces as one of these, never a traceback."""

from __future__ import annotations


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

    def __reduce__(self) -> tuple:
        """Pickle by the three parts, so the error crosses a process pool (``huhr sweep``) intact."""
        return type(self), (self.source, self.key, self.rule)


class ParameterError(FileRuleError):
    """A parameter file or value breaks a rule."""

    what = "parameter"


class ScenarioError(FileRuleError):
    """A scenario file breaks a rule."""

    what = "scenario key"


def yaml_problem(exc: Exception) -> str:
    """A YAML parser error on one line: what is wrong and where (line and column, 1-based)."""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    mark = getattr(exc, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"is not valid YAML: {problem}{where}"


class ResumeError(FileRuleError):
    """A CPG resume file (huhr_core.resume) breaks a rule."""

    what = "resume key"
