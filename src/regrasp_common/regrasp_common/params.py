"""Declare a node's parameters from config sections: one source for names, ranges and text.

A node reads its parameters once, at start, into frozen dataclasses, so a parameter is read-only
(`ParameterDescriptor.read_only`): `ros2 param set /supervisor bar.length 0.5` is refused with
rclpy's "read-only" reason instead of reporting success and changing nothing. A node that can
apply a change at run time says so for that field (`declare_parameters(..., live={name: apply})`):
the parameter is writable, a new value is checked against the field's spec like a value at start
(refused with the reason, the old value kept), and `apply(value)` is called once it is set.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from typing import Any, Callable, Mapping

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.parameter import Parameter

from regrasp_common.config import ONE_CAMERA_FACT, SECTIONS, RegraspConfig, repeated_fact
from regrasp_common.errors import ConfigError
from regrasp_common.spec import field_value, optional_type, section_from_mapping

_PTYPE = {
    bool: ParameterType.PARAMETER_BOOL,
    float: ParameterType.PARAMETER_DOUBLE,
    int: ParameterType.PARAMETER_INTEGER,
    str: ParameterType.PARAMETER_STRING,
}
_ARRAY = {
    float: ParameterType.PARAMETER_DOUBLE_ARRAY,
    int: ParameterType.PARAMETER_INTEGER_ARRAY,
    str: ParameterType.PARAMETER_STRING_ARRAY,
    bool: ParameterType.PARAMETER_BOOL_ARRAY,
}


def _descriptor(name: str, tp, meta, read_only: bool = True) -> ParameterDescriptor:
    unit = f" [{meta['unit']}]" if meta.get("unit") else ""
    d = ParameterDescriptor(
        name=name, description=meta.get("description", "") + unit, read_only=read_only
    )
    if typing.get_origin(tp) is list:
        d.type = _ARRAY[typing.get_args(tp)[0]]
    else:
        d.type = _PTYPE[tp]
    lo, hi = meta.get("lo"), meta.get("hi")
    if tp is float and lo is not None and hi is not None:
        d.floating_point_range = [
            FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)
        ]
    elif tp is int and lo is not None and hi is not None:
        d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=0)]
    if meta.get("choices"):
        d.additional_constraints = "one of: " + ", ".join(c or "''" for c in meta["choices"])
    return d


def _overrides(node) -> list[str]:
    """The names the node was given (its params files and -p)."""
    return [str(n) for n in (getattr(node, "_parameter_overrides", {}) or {})]


def _refuse_unknown(node, name: str, known) -> None:
    """ConfigError for the override `name`, with the closest of `known` as a hint."""
    close = difflib.get_close_matches(name, sorted(known), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    raise ConfigError(f"unknown parameter '{name}' for node '{node.get_name()}'{hint}")


def _check_unknown_keys(node, section: str, cls) -> None:
    """A `section.key` in the node's overrides that the section does not have is refused, with
    the closest known key: a typo must not pass as a default."""
    known = {f.name for f in dataclasses.fields(cls)}
    for name in _overrides(node):
        head, sep, key = name.partition(".")
        if head == section and sep and key not in known:
            if name in ONE_CAMERA_FACT:  # an earlier key of the camera's rate or latency
                given = node._parameter_overrides[name].value
                raise ConfigError(repeated_fact(name, given))
            _refuse_unknown(node, name, {f"{section}.{k}" for k in known})


# Parameter namespaces a node may be given without declaring them: rclpy's QoS overrides.
FOREIGN_PREFIXES = ("qos_overrides.",)


def check_undeclared_overrides(node) -> None:
    """Refuse an override (params file, -p) that the built node did not declare and that is no
    key of a config section: a misspelled section or node parameter must not pass unnoticed. Keys
    of the config's sections are left to the nodes that read them (every node gets the whole
    file, and `declare_section` refuses an unknown key of its own sections)."""
    declared = set(node._parameters)
    for name in _overrides(node):
        head, sep, _ = name.partition(".")
        if name in declared or (sep and head in SECTIONS) or name.startswith(FOREIGN_PREFIXES):
            continue
        _refuse_unknown(node, name, declared | {f"{s}." for s in SECTIONS})


def _declare(node, full: str, value, desc):
    """declare_parameter, with rclpy's refusals (a wrong type, out of range) as a ConfigError
    naming the key: exit 2 at start, not a traceback. Returns the declared value (None for a
    typed parameter left unset)."""
    try:
        return node.declare_parameter(full, value, desc).value
    except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
        raise ConfigError(f"parameter '{full}': {exc}") from exc


def _declare_field(node, full: str, f, tp, read_only: bool = True):
    """Declare one spec field as the parameter `full`; its value, or None where an optional field
    is left unset. A required field left unset is refused, naming it."""
    tp, optional = optional_type(tp)
    desc = _descriptor(full, tp, f.metadata, read_only)
    default = (
        f.default
        if f.default is not dataclasses.MISSING
        else f.default_factory()
        if f.default_factory is not dataclasses.MISSING
        else None
    )
    v = _declare(node, full, Parameter.Type(desc.type) if default is None else default, desc)
    if v is None and not optional:
        raise ConfigError(
            f"missing parameter '{full}' ({f.metadata.get('description', '')}); "
            "pass a config file with --ros-args --params-file"
        )
    return list(v) if v is not None and typing.get_origin(tp) is list else v


def declare_parameters(
    node, cls, prefix: str = "", live: Mapping[str, Callable[[Any], None]] | None = None
):
    """Declare the spec fields of the dataclass `cls` as the node's parameters `prefix.field` (or
    `field` without a prefix: a node's own parameters) and return the dataclass built from their
    values. The one way a node reads parameters: descriptions, units, ranges and allowed values
    (`additional_constraints`) come from the fields' `spec`, and a value of the wrong type, out
    of range, not one of the choices or missing raises ConfigError naming it, before the node
    runs. Every parameter is read-only but the fields named in `live`, which the node applies
    when set: `live[field](value)` after a run-time change that its spec accepts."""
    live = dict(live or {})
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    if set(live) - known:
        raise ValueError(f"live parameters {sorted(set(live) - known)} are no fields of {cls}")
    values: dict[str, Any] = {}
    fields_by_full = {}
    for f in dataclasses.fields(cls):
        full = f"{prefix}.{f.name}" if prefix else f.name
        v = _declare_field(node, full, f, hints[f.name], read_only=f.name not in live)
        if v is not None:
            values[f.name] = v
        if f.name in live:
            fields_by_full[full] = f
    if live:
        _apply_when_set(node, prefix, hints, fields_by_full, live)
    return section_from_mapping(cls, prefix, values)


def _apply_when_set(node, prefix: str, hints, fields_by_full, live) -> None:
    """Check a run-time change of a live parameter against its spec, then apply it."""

    def check(params) -> SetParametersResult:
        for p in params:
            f = fields_by_full.get(p.name)
            if f is None:
                continue
            tp, _ = optional_type(hints[f.name])
            try:
                field_value(prefix, f.name, tp, p.value, f.metadata)
            except ConfigError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def apply(params) -> None:
        for p in params:
            f = fields_by_full.get(p.name)
            if f is not None:
                tp, _ = optional_type(hints[f.name])
                live[f.name](field_value(prefix, f.name, tp, p.value, f.metadata))

    node.add_on_set_parameters_callback(check)
    node.add_post_set_parameters_callback(apply)


def declare_section(node, section: str):
    """Declare the config section `section.*` on the node (values from --params-file) and return
    its dataclass; an unknown key of the section is refused too, with the closest known one."""
    cls = SECTIONS[section]
    _check_unknown_keys(node, section, cls)
    return declare_parameters(node, cls, section)


def declare_key(node, key: str):
    """Declare one key of a config section (`section.field`, with that field's spec) on a node
    that needs only it, and return its checked value; None when the params file does not set it."""
    section, _, name = key.partition(".")
    cls = SECTIONS[section]
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    tp, _ = optional_type(typing.get_type_hints(cls)[name])
    desc = _descriptor(key, tp, f.metadata)
    v = _declare(node, key, Parameter.Type(desc.type), desc)
    return None if v is None else field_value(section, name, tp, v, f.metadata)


def declare_config(node, sections) -> RegraspConfig:
    """Declare several sections and validate the rules across them."""
    built = {name: declare_section(node, name) for name in sections}
    for must in ("bar", "friction", "task"):
        if must not in built:
            built[must] = declare_section(node, must)
    return RegraspConfig(**built).validate()
