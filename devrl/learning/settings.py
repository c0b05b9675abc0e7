"""Agent settings as typed, documented data, and :func:`resolve`, their one validator.

One frozen dataclass per chapter (``devrl/<package>/settings.py``, a docstring
under each field), and the one validator, :func:`resolve`, that turns a
configuration's overrides into the settings its runs are stored under, with the
errors of :mod:`devrl.runs.validation` (each names the setting, the value and
what is allowed) before any compute.

A field's type says what it accepts: a ``Literal`` its choices, ``bool`` True or
False, ``int`` and ``float`` a number in the field's range (:func:`setting`),
``list[int]`` a non-empty list of positive integers, ``list[float]`` a non-empty
list of positive numbers. A *late* field was added after committed runs were
stored: a configuration names it only when it departs from its default, so those
runs keep their keys.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Mapping
from numbers import Real

from devrl.runs.validation import ParameterError, check_choice, check_float, check_int


def setting(default, *, low=None, high=None, late: bool = False):
    """A field of a settings dataclass.

    It holds its ``default``, the range ``[low, high]`` a number must lie in, and
    whether it is ``late``."""
    metadata = {"low": low, "high": high, "late": late}
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: list(default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def defaults(cls, late: bool | None = None) -> dict:
    """The fields of ``cls`` with their defaults.

    All of them, or only the late (``late=True``) or the others (``late=False``)."""
    instance = cls()
    return {f.name: getattr(instance, f.name) for f in dataclasses.fields(cls)
            if late is None or f.metadata.get("late", False) == late}


def choices(cls, name: str) -> tuple:
    """The choices of the ``Literal`` field ``name`` of ``cls``."""
    return typing.get_args(typing.get_type_hints(cls)[name])


def _check(name: str, value, kind, metadata: Mapping):
    """``value`` if it is of ``kind`` (a field's type), else a :class:`ParameterError`."""
    low, high = metadata.get("low"), metadata.get("high")
    if typing.get_origin(kind) is typing.Literal:
        return check_choice(name, value, typing.get_args(kind))
    if kind is bool:
        if not isinstance(value, bool):
            raise ParameterError(f"{name} must be True or False, got {value!r}")
        return value
    if kind is int:
        check_int(name, value, low, high)
        return value
    if kind is float:
        check_float(name, value, low, high)
        return value
    if typing.get_origin(kind) is list:
        item = typing.get_args(kind)[0]
        values = list(value) if isinstance(value, (list, tuple)) else value
        good = (isinstance(values, list) and values and all(
            isinstance(v, Real) and not isinstance(v, bool) and float(v) > 0
            and (item is not int or float(v).is_integer()) for v in values))
        if not good:
            what = "positive layer widths" if item is int else "positive numbers"
            raise ParameterError(f"{name} must be a non-empty list of {what}, got {value!r}")
        return values
    raise TypeError(f"{name}: no check for settings of type {kind!r}")


def resolve(cls, overrides: dict, label: str) -> dict:
    """The settings of ``cls`` with ``overrides`` applied, each checked, in field order.

    A late field at its default is left out. ``label`` names the agent in the
    error for a setting ``cls`` does not have."""
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = set(overrides) - set(names)
    if unknown:
        raise ParameterError(f"unknown {label} settings {sorted(unknown)}; allowed: {sorted(names)}")
    hints, default = typing.get_type_hints(cls), defaults(cls)
    out = {}
    for f in dataclasses.fields(cls):
        value = _check(f.name, overrides.get(f.name, default[f.name]), hints[f.name], f.metadata)
        if not (f.metadata.get("late", False) and value == default[f.name]):
            out[f.name] = value
    return out


def late_setting(config: dict, cls, key: str):
    """``config``'s value of the late setting ``key`` of ``cls``, its default if unnamed."""
    return config[key] if key in config else defaults(cls)[key]
