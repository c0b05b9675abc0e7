"""Checks on user-facing parameters, run before any compute.

Every failure raises :class:`ParameterError` whose message names the parameter,
the value received and what is allowed, so a notebook or the command line
stops with one readable line instead of a traceback deep inside a run.
"""

from __future__ import annotations

from collections.abc import Collection
from numbers import Integral, Real


class ParameterError(ValueError):
    """A parameter given by the user is of the wrong type or out of range."""


def check_choice(name: str, value, allowed: Collection):
    """Return ``value`` if it is one of ``allowed``."""
    if value not in allowed:
        choices = ", ".join(repr(a) for a in allowed)
        raise ParameterError(f"{name}={value!r} is not allowed; choose one of: {choices}")
    return value


def check_int(name: str, value, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as an int if it is an integer in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    _check_range(name, value, low, high)
    return int(value)


def check_float(name: str, value, low: float | None = None, high: float | None = None) -> float:
    """Return ``value`` as a float if it is a real number in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(f"{name} must be a number, got {type(value).__name__} {value!r}")
    _check_range(name, value, low, high)
    return float(value)


def check_str(name: str, value) -> str:
    """Return ``value`` if it is a string."""
    if not isinstance(value, str):
        raise ParameterError(f"{name} must be a string, got {type(value).__name__} {value!r}")
    return value


def _check_range(name, value, low, high):
    if (low is not None and value < low) or (high is not None and value > high):
        lo = "-inf" if low is None else low
        hi = "inf" if high is None else high
        raise ParameterError(f"{name}={value!r} is out of range; allowed: [{lo}, {hi}]")
