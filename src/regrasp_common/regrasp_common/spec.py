"""Config fields and sections: the field spec (description, unit, range) and the reading of one
section's mapping into its dataclass. A leaf module: the sections import it, it imports no section
(regrasp_common.config gathers the sections).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import reprlib
import types
import typing
from dataclasses import field, fields
from typing import Any, Mapping

from regrasp_common.errors import ConfigError


def spec(
    description: str,
    *,
    unit: str = "",
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    default: Any = dataclasses.MISSING,
    length: int | None = None,
    choices: tuple[str, ...] | None = None,
):
    """A config field: description and unit for the parameter descriptor, an allowed range, or
    the allowed values of a string (`choices`: refused otherwise, and the ROS parameter's
    `additional_constraints`)."""
    meta = dict(
        description=description,
        unit=unit,
        lo=lo,
        hi=hi,
        lo_open=lo_open,
        hi_open=hi_open,
        length=length,
        choices=tuple(choices) if choices is not None else None,
    )
    if isinstance(default, list):
        return field(default_factory=functools.partial(list, default), metadata=meta)
    return field(default=default, metadata=meta)


# A value in a message: at most SHOW_CHARS characters, nested containers cut short (an alias bomb's
# value is a tree of shared lists whose full repr runs to gigabytes: issue #28).
SHOW_CHARS = 80
_SHOW = reprlib.Repr()
_SHOW.maxlevel, _SHOW.maxlist, _SHOW.maxtuple, _SHOW.maxdict = 2, 4, 4, 4
_SHOW.maxstring, _SHOW.maxlong, _SHOW.maxother = 60, 40, 60


def show(value) -> str:
    """A bounded, one-line repr of a value for an error message."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        try:
            digits = len(str(abs(value)))
        except ValueError:  # past sys.int_max_str_digits
            digits = int(value.bit_length() * 0.30103) + 1
        return f"an integer of {digits} digits"
    try:
        text = _SHOW.repr(value)
    except Exception:  # a repr that fails: say what it is
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= SHOW_CHARS else text[: SHOW_CHARS - 3] + "..."


def _type_name(tp) -> str:
    return getattr(tp, "__name__", str(tp))


def key_name(section: str, name: str) -> str:
    """A field's full name: `section.name`, or `name` for a node's own parameters (section "")."""
    return f"{section}.{name}" if section else name


def optional_type(tp):
    """(X, True) for the annotation `X | None`, else (tp, False)."""
    args = typing.get_args(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = (a for a in args if a is not type(None))
        return inner, True
    return tp, False


# An int field's values fit a ROS integer parameter (int64); a list field holds at most MAX_LIST.
MAX_INT = 2**63 - 1
MAX_LIST = 10_000


def _coerce(section: str, name: str, tp, value):
    where = key_name(section, name)
    tp, optional = optional_type(tp)
    if optional and value is None:
        return None
    origin = typing.get_origin(tp)
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false, got {show(value)}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where} must be a number, got {show(value)}")
        try:
            value = float(value)
        except OverflowError:  # an integer such as 10**400: no float holds it
            raise ConfigError(
                f"{where} must be a finite number (|x| < 1.8e308), got {show(value)}"
            ) from None
        if not math.isfinite(value):
            raise ConfigError(f"{where} must be finite, got {show(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, got {show(value)}")
        if not -MAX_INT <= value <= MAX_INT:
            raise ConfigError(f"{where} must be an integer within +-2**63, got {show(value)}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {show(value)}")
        return value
    if origin is list:
        (item_tp,) = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where} must be a list, got {show(value)}")
        if len(value) > MAX_LIST:
            raise ConfigError(f"{where} must be a list of at most {MAX_LIST}, got {len(value)}")
        return [_coerce(section, f"{name}[{i}]", item_tp, v) for i, v in enumerate(value)]
    raise ConfigError(f"{where}: unsupported type {_type_name(tp)}")


def _check_choice(where: str, value, meta) -> None:
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        raise ConfigError(f"{where} = {show(value)} is not one of {', '.join(choices)}")


def _check_range(where: str, value, meta) -> None:
    _check_choice(where, value, meta)
    values = value if isinstance(value, list) else [value]
    if meta.get("length") is not None and isinstance(value, list) and len(value) != meta["length"]:
        raise ConfigError(f"{where} must have {meta['length']} values, got {show(value)}")
    for v in values:
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            continue
        lo, hi = meta.get("lo"), meta.get("hi")
        unit = f" {meta['unit']}" if meta.get("unit") else ""
        if lo is not None and (v < lo or (meta.get("lo_open") and v == lo)):
            op = ">" if meta.get("lo_open") else ">="
            raise ConfigError(f"{where} = {show(v)}{unit} is out of range: it must be {op} {lo}")
        if hi is not None and (v > hi or (meta.get("hi_open") and v == hi)):
            op = "<" if meta.get("hi_open") else "<="
            raise ConfigError(f"{where} = {show(v)}{unit} is out of range: it must be {op} {hi}")


def field_value(section: str, name: str, tp, value, meta):
    """One field's value coerced to its type and checked against its spec."""
    value = _coerce(section, name, tp, value)
    if value is not None:
        _check_range(key_name(section, name), value, meta)
    return value


def section_from_mapping(cls, section: str, data: Mapping[str, Any]):
    """Build one section dataclass from a mapping, refusing missing, unknown and bad keys."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"section '{section}' must be a mapping of keys, got {show(data)}")
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in fields(cls)}
    unknown = [k for k in data if k not in known]
    if unknown:
        k = unknown[0]
        close = difflib.get_close_matches(str(k)[:200], list(known), n=1)
        hint = f" (did you mean '{section}.{close[0]}'?)" if close else ""
        key = k if isinstance(k, str) and len(k) <= 60 and k.isprintable() else show(k)
        raise ConfigError(f"unknown key '{section}.{key}'{hint}; known keys: {', '.join(known)}")
    kwargs = {}
    for name, f in known.items():
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(
                    f"missing key '{section}.{name}' ({f.metadata.get('description', '')})"
                )
            continue
        kwargs[name] = field_value(section, name, hints[name], data[name], f.metadata)
    return cls(**kwargs)


def check_choices(section: str, obj) -> None:
    """The `choices` of a section however it was built (a file, parameters, a dataclass copy)."""
    for f in fields(obj):
        _check_choice(f"{section}.{f.name}", getattr(obj, f.name), f.metadata)


def section_to_mapping(obj) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in fields(obj)}


__all__ = [
    "spec",
    "show",
    "check_choices",
    "field_value",
    "optional_type",
    "section_from_mapping",
    "section_to_mapping",
]
