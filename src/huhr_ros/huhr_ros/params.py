"""ROS parameters of the controller nodes.

The robot parameters: every key of the parameter file (``huhr_core.params.parameter_specs()``)
is declared under its dotted name (``cpg.omega``) with a ParameterDescriptor that carries its
unit, description and range, and the file's value as default. So ``--params-file huhr.params.yaml``
or ``-p cpg.omega:=0.6`` override it as on any ROS 2 node. The values are validated together by
``huhr_core.params.load_params(params_file, overrides=...)``, at start-up (a bad value raises
ParameterError: the node exits 2 with one line naming the source, key and rule) and on every
set (a bad set is refused with that line as the reason, and nothing changes).

Node parameters (``declare_node_parameter``) are read-only: they configure the node's wiring at
start-up.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Mapping
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from huhr_core.errors import ParameterError
from huhr_core.params import Params, default_params_file, load_params, parameter_specs

PARAMS_FILE = "params_file"

_ROS_TYPES = {
    "float": ParameterType.PARAMETER_DOUBLE,
    "int": ParameterType.PARAMETER_INTEGER,
    "float_array": ParameterType.PARAMETER_DOUBLE_ARRAY,
}
_TYPE_WORDS = {
    ParameterType.PARAMETER_DOUBLE: "a float (write 2.0, not 2)",
    ParameterType.PARAMETER_INTEGER: "an integer",
    ParameterType.PARAMETER_DOUBLE_ARRAY: "an array of floats, e.g. [0.0, 0.0, 0.03]",
    ParameterType.PARAMETER_STRING: "a string",
    ParameterType.PARAMETER_BOOL: "true or false",
}
_BIG = sys.float_info.max
_BIG_INT = 2**63 - 1


def rule_text(spec: Mapping[str, Any]) -> str:
    """The range rule of a spec in words: '> 0 Hz', '>= 0 and < 3.14159 rad', ... ('' if none)."""
    parts = [f"{op} {spec[k]:g}" for k, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")) if spec.get(k) is not None]
    unit = spec.get("unit", "")
    text = " and ".join(parts)
    if text and unit and unit != "-":
        text += f" {unit}"
    if spec.get("length") is not None:
        text = f"{spec['length']} values" + (f", each {text}" if text else "")
    return text


def descriptor(key: str, spec: Mapping[str, Any]) -> ParameterDescriptor:
    """The ParameterDescriptor of a robot parameter: type, '<doc> [unit]', range and rule."""
    ptype = _ROS_TYPES[spec["type"]]
    unit = spec.get("unit", "")
    d = ParameterDescriptor(
        name=key,
        type=ptype,
        description=f"{spec.get('doc', '')} [{unit}]" if unit else str(spec.get("doc", "")),
        additional_constraints=rule_text(spec),
    )
    lo = spec.get("ge") if spec.get("ge") is not None else spec.get("gt")
    hi = spec.get("le") if spec.get("le") is not None else spec.get("lt")
    if lo is None and hi is None:
        return d
    if ptype == ParameterType.PARAMETER_DOUBLE:
        d.floating_point_range = [FloatingPointRange(from_value=float(lo if lo is not None else -_BIG),
                                                     to_value=float(hi if hi is not None else _BIG), step=0.0)]
    elif ptype == ParameterType.PARAMETER_INTEGER:
        d.integer_range = [IntegerRange(from_value=int(math.ceil(lo)) if lo is not None else -_BIG_INT,
                                        to_value=int(math.floor(hi)) if hi is not None else _BIG_INT, step=1)]
    return d


def _ros_value(value: Any) -> Any:
    """A Params field value as the ROS parameter value (tuples become lists of floats)."""
    if isinstance(value, tuple):
        return [float(v) for v in value]
    return value


def _py_value(value: Any) -> Any:
    """A ROS parameter value as load_params takes it (arrays become lists)."""
    if isinstance(value, (str, bool, int, float)) or value is None:
        return value
    return list(value)


def _override(node: Node, name: str) -> Any:
    """The raw override given for ``name`` (command line or params file), or None."""
    p = getattr(node, "_parameter_overrides", {}).get(name)  # rclpy keeps the overrides here
    return None if p is None else p.value


def _field(params: Params, key: str) -> Any:
    section, field = key.split(".", 1)
    return getattr(getattr(params, section), field)


def _source(node: Node) -> str:
    return f"{node.get_fully_qualified_name()} (ROS parameters)"


def declare_node_parameter(
    node: Node,
    name: str,
    default: Any,
    description: str,
    *,
    unit: str = "",
    lo: float | None = None,
    hi: float | None = None,
    constraints: str = "",
    allow_empty: bool = False,
) -> Any:
    """Declare a read-only node parameter; ParameterError (naming the key and rule) on a bad value
    (an empty string too, unless ``allow_empty``)."""
    ptype = Parameter.Type.from_parameter_value(default).value
    d = ParameterDescriptor(
        name=name, type=ptype, read_only=True, description=f"{description} [{unit}]" if unit else description,
        additional_constraints=constraints,
    )
    if ptype == ParameterType.PARAMETER_DOUBLE and (lo is not None or hi is not None):
        d.floating_point_range = [FloatingPointRange(from_value=float(lo if lo is not None else -_BIG),
                                                     to_value=float(hi if hi is not None else _BIG), step=0.0)]
    rule = constraints or " and ".join(f"{op} {v:g}" for op, v in ((">=", lo), ("<=", hi)) if v is not None)
    try:
        value = node.declare_parameter(name, default, d).value
    except ParameterException:
        got = _override(node, name)
        raise ParameterError(_source(node), name, f"must be {_TYPE_WORDS.get(ptype, 'valid')}"
                             + (f" {rule}{(' ' + unit) if unit else ''}" if rule else "") + f", got {got!r}") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise ParameterError(_source(node), name, f"must be finite, got {value!r}")
    if isinstance(value, str) and not value and not allow_empty:
        raise ParameterError(_source(node), name, "must not be empty")
    return value


class RobotParameters:
    """The robot parameters of one node, declared, validated and kept current.

    ``params`` is the validated huhr_core Params; ``on_change(params)`` is called after a
    successful set, so the node can hand the new values to its huhr_core objects.
    """

    def __init__(self, node: Node, on_change: Callable[[Params], None] | None = None) -> None:
        self.node = node
        self.on_change = on_change
        self.specs = parameter_specs()
        self.file = str(declare_node_parameter(
            node, PARAMS_FILE, str(default_params_file()),
            "robot parameter file (ROS 2 params-file format); every key of it is also a parameter of this node",
        ))
        base = load_params(self.file)  # ParameterError naming the file, key and rule
        self.values: dict[str, Any] = {}
        for key, spec in self.specs.items():
            default = _ros_value(_field(base, key))
            d = descriptor(key, spec)
            try:
                value = node.declare_parameter(key, default, d).value
            except ParameterException:
                raise self._declare_error(key, d) from None
            self.values[key] = _py_value(value)
        sections = {key.split(".", 1)[0] for key in self.specs}
        for name in getattr(node, "_parameter_overrides", {}):
            if "." in name and name.split(".", 1)[0] in sections and name not in self.specs:
                raise ParameterError(_source(node), name, "is not a known parameter (check the spelling)")
        self.params = self._validate(self.values, base)
        self._staged: tuple[Params, dict[str, Any]] | None = None
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)

    def _declare_error(self, key: str, d: ParameterDescriptor) -> ParameterError:
        got = _override(self.node, key)
        try:  # the same rule words as the file loader, where the value is a number
            load_params(self.file, {key: _py_value(got)})
        except ParameterError as exc:
            return ParameterError(_source(self.node), key, exc.rule)
        return ParameterError(_source(self.node), key, f"must be {_TYPE_WORDS.get(d.type, 'valid')}, got {got!r}")

    def _validate(self, values: Mapping[str, Any], base: Params) -> Params:
        """Params from the file with ``values`` over it; the error names the overrides if any differ."""
        try:
            return load_params(self.file, overrides=values)
        except ParameterError as exc:
            overridden = sorted(k for k, v in values.items() if v != _py_value(_ros_value(_field(base, k))))
            if overridden:
                raise ParameterError(f"{self.file} with ROS parameter overrides ({', '.join(overridden)})", exc.key, exc.rule) from None
            raise

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        changed = {p.name: _py_value(p.value) for p in params if p.name in self.specs}
        if any(p.name == PARAMS_FILE for p in params):
            return SetParametersResult(successful=False, reason=f"{PARAMS_FILE} is read-only")
        if not changed:
            return SetParametersResult(successful=True)
        try:
            new = load_params(self.file, overrides={**self.values, **changed})
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(ParameterError(_source(self.node), exc.key, exc.rule)))
        self._staged = (new, changed)
        return SetParametersResult(successful=True)

    def _post_set(self, params: list[Parameter]) -> None:
        if self._staged is None:
            return
        new, changed = self._staged
        self._staged = None
        self.values.update(changed)
        self.params = new
        self.node.get_logger().info("parameters set: " + ", ".join(f"{k} = {v!r}" for k, v in changed.items()))
        if self.on_change is not None:
            self.on_change(new)
