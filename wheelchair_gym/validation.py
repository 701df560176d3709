"""Argument checks shared by every validator of the package: each returns the checked value as a
plain Python number and raises ValueError naming the argument, the allowed values and what it
got. Numpy scalars count as numbers; booleans do not."""

from __future__ import annotations

import math
import numbers

from numpy import bool_ as np_bool


def _real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def flag(name: str, value: object) -> bool:
    """``value`` as a bool: True or False (numpy's bools too), not a number or a string."""
    if not isinstance(value, (bool, np_bool)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def choice(name: str, value: object, allowed: tuple) -> None:
    """ValueError unless ``value`` is one of ``allowed``."""
    if value not in allowed:
        raise ValueError(f"{name}={value!r} is not allowed; choose one of {list(allowed)}")


def finite(name: str, value: object, *, nonzero: bool = False) -> float:
    """``value`` as a float: a finite number (and not 0 when ``nonzero``)."""
    if not (_real(value) and math.isfinite(value)):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if nonzero and value == 0:
        raise ValueError(f"{name} must be finite and nonzero, got {value!r}")
    return float(value)


def positive(name: str, value: object) -> float:
    """``value`` as a float: a finite number > 0."""
    if not (_real(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return float(value)


def number(
    name: str, value: object, low: float, high: float = math.inf, *, open_low: bool = False
) -> float:
    """``value`` as a float in [low, high] (or (low, high] when ``open_low``)."""
    ok = _real(value) and math.isfinite(value)
    if ok:
        ok = (value > low if open_low else value >= low) and value <= high
    if not ok:
        bracket = "(" if open_low else "["
        raise ValueError(f"{name} must be a number in {bracket}{low}, {high}], got {value!r}")
    return float(value)


def pair(name: str, value: object, low: float, high: float) -> tuple[float, float]:
    """A number ``x`` as ``(x, x)``, or a (low, high) pair, each within [low, high]."""
    if _real(value):
        value = (value, value)
    if not (isinstance(value, (tuple, list)) and len(value) == 2):
        raise ValueError(f"{name} must be a number or a (low, high) pair, got {value!r}")
    lo, hi = (number(name, v, low, high) for v in value)
    if lo > hi:
        raise ValueError(f"{name} must be a (low, high) pair with low <= high, got {value!r}")
    return (lo, hi)


def integer(name: str, value: object, low: int | None = None) -> int:
    """``value`` as an int (an integral number, not a bool), at least ``low`` if given."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if ok and low is not None and value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    if not ok:
        raise ValueError(f"{name} must be an integer, got {value!r}")
    return int(value)


def positive_int(name: str, value: object) -> int:
    """``value`` as an int >= 1."""
    if not (isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= 1):
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)
