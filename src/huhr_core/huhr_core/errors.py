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


class ParameterError(FileRuleError):
    """A parameter file or value breaks a rule."""

    what = "parameter"


class ScenarioError(FileRuleError):
    """A scenario file breaks a rule."""

    what = "scenario key"
