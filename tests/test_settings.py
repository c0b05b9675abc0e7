"""Every chapter's settings are one frozen dataclass with a docstring under each
field, checked by one validator with the errors of :mod:`devrl.runs.validation`."""

import ast
import dataclasses
import inspect
from dataclasses import dataclass
from typing import Literal

import pytest

from devrl.chapters import CHAPTERS
from devrl.learning.settings import defaults, resolve, setting
from devrl.runs.validation import ParameterError


@dataclass(frozen=True)
class Toy:
    mode: Literal["a", "b"] = "a"
    """A choice."""
    on: bool = True
    """A switch."""
    n: int = setting(3, low=1)
    """A count."""
    rate: float = setting(0.5, low=0.0, high=1.0)
    """A share."""
    widths: list[int] = setting([4, 4], late=True)
    """Added later: left out of a config at its default."""


def test_overrides_are_checked_and_a_late_setting_at_its_default_is_left_out():
    assert resolve(Toy, {}, "toy") == {"mode": "a", "on": True, "n": 3, "rate": 0.5}
    assert resolve(Toy, {"widths": (4, 4)}, "toy") == resolve(Toy, {}, "toy")
    assert resolve(Toy, {"widths": (8,), "n": 7}, "toy")["widths"] == [8]
    assert type(resolve(Toy, {"rate": 1}, "toy")["rate"]) is int  # so a config's key stays


@pytest.mark.parametrize("overrides, message", [
    ({"speed": 1}, r"unknown toy settings \['speed'\]; allowed: \['mode', 'n', 'on', 'rate', "
                   r"'widths'\]"),
    ({"mode": "c"}, r"mode='c' is not allowed; choose one of: 'a', 'b'"),
    ({"on": 1}, r"on must be True or False, got 1"),
    ({"n": 0}, r"n=0 is out of range"),
    ({"n": 2.5}, r"n must be an integer"),
    ({"rate": 1.5}, r"rate=1.5 is out of range"),
    ({"widths": []}, r"widths must be a non-empty list of positive layer widths"),
    ({"widths": [4, 0]}, r"widths must be a non-empty list of positive layer widths")])
def test_a_bad_setting_is_named_before_any_compute(overrides, message):
    with pytest.raises(ParameterError, match=message):
        resolve(Toy, overrides, "toy")


def _settings_classes():
    for spec in CHAPTERS.values():
        module = __import__(f"devrl.{spec.package}.settings", fromlist=["settings"])
        (cls,) = [c for c in vars(module).values() if dataclasses.is_dataclass(c)
                  and c.__module__ == module.__name__]
        yield pytest.param(cls, id=spec.package)


@pytest.mark.parametrize("cls", list(_settings_classes()))
def test_each_chapters_settings_are_frozen_and_every_field_has_a_docstring(cls):
    assert cls.__dataclass_params__.frozen
    body = ast.parse(inspect.getsource(cls)).body[0].body
    documented = {node.target.id for node, after in zip(body, body[1:])
                  if isinstance(node, ast.AnnAssign) and isinstance(after, ast.Expr)
                  and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str)}
    assert documented == {f.name for f in dataclasses.fields(cls)}
    assert resolve(cls, {}, "x") == defaults(cls, late=False)
