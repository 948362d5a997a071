"""A node's parameters, declared from its config dataclass with descriptors.

:func:`declare_config` declares every field of a (nested) config dataclass on the node
under its dotted name: typed, read-only (every wheelleg node reads its parameters at
start; ``ros2 param set`` is refused), with the field's description, unit and range
(``wheelleg_common.params.spec``) as the ParameterDescriptor that ``ros2 param describe``
shows, and an inclusive range where the spec gives both ends. The values are the node's
parameter overrides (its ``--params-file``s and ``-p``), converted to the field's type
(a YAML ``1`` for a float field is 1.0), then the dataclass is built and checked. A
missing value, a wrong type, a value out of range and an override the node does not
declare (a typo: unless it is one of the shared settings' keys, which every node gets)
are a ParameterError naming the parameter.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any, TypeVar

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.parameter import Parameter

from wheelleg_common.params import ParameterError, convert, dataclass_from_params, describe
from wheelleg_common.settings import SHARED_KEYS

T = TypeVar("T")

#: Parameters rclpy declares on every node itself.
RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})

#: What a read-only parameter's descriptor says about changing it.
READ_AT_START = "read at start: restart the node with -p NAME:=VALUE (or edit its file)"

_SCALAR_TYPES = {float: Parameter.Type.DOUBLE, int: Parameter.Type.INTEGER,
                 bool: Parameter.Type.BOOL, str: Parameter.Type.STRING}
_ARRAY_TYPES = {float: Parameter.Type.DOUBLE_ARRAY, int: Parameter.Type.INTEGER_ARRAY,
                bool: Parameter.Type.BOOL_ARRAY, str: Parameter.Type.STRING_ARRAY}


def parameter_type(hint: Any) -> Parameter.Type:
    """The ROS parameter type of a config field's type hint."""
    if hint in _SCALAR_TYPES:
        return _SCALAR_TYPES[hint]
    if typing.get_origin(hint) is tuple:
        item = typing.get_args(hint)[0]
        if item in _ARRAY_TYPES:
            return _ARRAY_TYPES[item]
    raise TypeError(f"no ROS parameter type for {hint}")


def descriptor(name: str, field: dataclasses.Field, kind: Parameter.Type) -> ParameterDescriptor:
    """The read-only descriptor of the parameter ``name`` held by ``field``."""
    meta = field.metadata
    low, high = meta.get("low"), meta.get("high")
    desc = ParameterDescriptor(name=name, type=kind.value, description=describe(field),
                               additional_constraints=READ_AT_START, read_only=True)
    if low is not None and high is not None:
        if kind == Parameter.Type.DOUBLE:
            desc.floating_point_range = [FloatingPointRange(
                from_value=float(low), to_value=float(high), step=0.0)]
        elif kind == Parameter.Type.INTEGER:
            desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
    return desc


def leaf_fields(cls: type, prefix: str = "") -> list[tuple[str, dataclasses.Field, Any]]:
    """(dotted name, field, type hint) of every non-dataclass field of ``cls``, nested
    dataclasses flattened."""
    hints = typing.get_type_hints(cls)
    out = []
    for field in dataclasses.fields(cls):
        hint = hints[field.name]
        if dataclasses.is_dataclass(hint):
            out += leaf_fields(hint, prefix + field.name + ".")
        else:
            out.append((prefix + field.name, field, hint))
    return out


def declare_config(node: Any, cls: type[T], source: str | None = None) -> T:
    """Declare the fields of ``cls`` on ``node`` (see the module docstring) and return the
    ``cls`` their values make. ParameterError naming the parameter on a missing, mistyped,
    out-of-range or unknown value."""
    source = source or f"{node.get_name()} parameters"
    # rclpy keeps the node's overrides (its params files and -p) only here
    overrides = {name: p.value for name, p in node._parameter_overrides.items()}
    values: dict[str, Any] = {}
    declarations: list[tuple[str, Any, ParameterDescriptor]] = []
    for name, field, hint in leaf_fields(cls):
        kind = parameter_type(hint)
        if name in overrides:
            value = convert(overrides[name], hint, name, source)
        elif field.default is not dataclasses.MISSING:
            value = field.default
        else:
            raise ParameterError(f"{source}: missing parameter '{name}'")
        values[name] = value
        initial = list(value) if isinstance(value, tuple) else value
        # ROS cannot type an empty list: declared typed, without a value
        declarations.append((name, kind if initial == [] else initial,
                             descriptor(name, field, kind)))
    try:  # one call: one parameter event for them all
        node.declare_parameters("", declarations, ignore_override=True)
    except InvalidParameterValueException as exc:
        raise ParameterError(f"{source}: {exc}") from None
    declared = {name for name, _, _ in leaf_fields(cls)}
    unknown = sorted(set(overrides) - declared - SHARED_KEYS - RCLPY_PARAMETERS)
    if unknown:
        raise ParameterError(f"{source}: unknown parameter(s) {', '.join(unknown)}")
    return dataclass_from_params(cls, values, source=source)
