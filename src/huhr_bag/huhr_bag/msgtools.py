"""Generic helpers on rclpy messages: the class of a type name, a message as flat fields or as YAML text.

Shared by ``huhr replay`` (field-by-field comparison), ``huhr echo`` and ``huhr topics``. They work
on any message type through rclpy's introspection (``get_fields_and_field_types``), so they need
the type's Python package (the workspace's ``huhr_msgs`` or a ROS package), nothing else.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Iterator
from typing import Any

import numpy as np

from huhr_bag.errors import MessageTypeError


def message_class(typename: str) -> type:
    """``pkg/msg/Name`` (or ``pkg/Name``) -> the rclpy message class; raises MessageTypeError."""
    parts = typename.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise MessageTypeError(f"{typename!r} is not a message type name (pkg/msg/Name)")
    pkg, kind, name = parts
    try:
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ImportError, AttributeError):
        raise MessageTypeError(f"message type {typename} is not installed here (no Python module {pkg}.{kind}.{name})") from None


def is_message(value: Any) -> bool:
    return hasattr(type(value), "get_fields_and_field_types")


def header_stamp_ns(msg: Any) -> int | None:
    """Integer ns of ``msg.header.stamp`` when the message has a std_msgs/Header, else None."""
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is None or not hasattr(stamp, "nanosec"):
        return None
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _leaves(msg: Any, prefix: str = "") -> Iterator[tuple[str, str, Any]]:
    """(dotted field path, rosidl type name, value) of every field that is not a message, in field
    order: nested messages are walked into (``header.stamp.sec``), arrays of messages with their
    index (``status[0].name``)."""
    for name, typename in type(msg).get_fields_and_field_types().items():
        value = getattr(msg, name)
        path = f"{prefix}{name}"
        if is_message(value):
            yield from _leaves(value, f"{path}.")
        elif isinstance(value, (list, tuple)) and value and is_message(value[0]):
            for i, item in enumerate(value):
                yield from _leaves(item, f"{path}[{i}].")
        else:
            yield path, typename, value


def _flat_value(value: Any) -> Any:
    """A field value as :func:`flatten` gives it."""
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and value and isinstance(value[0], str):
        return tuple(value)
    if isinstance(value, (bytes, bytearray)):
        return np.frombuffer(bytes(value), dtype=np.uint8).astype(np.float64)
    try:
        return np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        return str(value)


def flatten(msg: Any, prefix: str = "") -> dict[str, Any]:
    """A message as ``{dotted field path: value}``: numbers, booleans and numeric arrays as float64
    arrays (booleans as 0/1), strings as str or tuples of str. Arrays of messages are expanded with
    their index (``status[0].name``)."""
    return {path: _flat_value(value) for path, _typename, value in _leaves(msg, prefix)}


FLOAT_TYPES = ("double", "float", "float64", "float32")
"""rosidl type names of floating-point fields (get_fields_and_field_types)."""


def field_kinds(msg: Any, prefix: str = "") -> dict[str, str]:
    """The paths of :func:`flatten` -> ``"continuous"`` for floating-point fields (and arrays of
    them), ``"discrete"`` for everything else: booleans, integers, bytes and strings."""
    out: dict[str, str] = {}
    for path, typename, _value in _leaves(msg, prefix):
        base = typename.split("<")[-1].split("[")[0].rstrip(">").split("/")[-1]
        out[path] = "continuous" if base in FLOAT_TYPES else "discrete"
    return out


def _scalar_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, (bytes, bytearray)):
        return str(list(value))
    if isinstance(value, str):
        return repr(value) if (not value or value.strip() != value or ":" in value) else value
    return str(value)


def to_yaml(msg: Any, indent: int = 0) -> str:
    """The message as ``ros2 topic echo`` prints it: one ``field: value`` line per field, nested
    messages indented, arrays inline."""
    pad = "  " * indent
    lines: list[str] = []
    for name in type(msg).get_fields_and_field_types():
        value = getattr(msg, name)
        if is_message(value):
            lines.append(f"{pad}{name}:")
            lines.append(to_yaml(value, indent + 1))
        elif isinstance(value, (list, tuple)) and value and is_message(value[0]):
            lines.append(f"{pad}{name}:")
            for item in value:
                body = to_yaml(item).splitlines() or ["{}"]
                lines.append(f"{pad}- {body[0]}")
                lines.extend(f"{pad}  {line}" for line in body[1:])
        elif isinstance(value, str) or np.ndim(value) == 0:
            lines.append(f"{pad}{name}: {_scalar_text(value.item() if isinstance(value, np.generic) else value)}")
        else:
            items = [_scalar_text(v.item() if isinstance(v, np.generic) else v) for v in value]
            lines.append(f"{pad}{name}: [{', '.join(items)}]")
    return "\n".join(line for line in lines if line)
