"""Argument checks shared by every validator of the package: each returns the checked value as a
plain Python number and raises ValueError naming the argument, the allowed values and what it
got. Numpy scalars count as numbers; booleans do not. :func:`load_yaml` reads the package's YAML
inputs (suites, search spaces) strictly."""

from __future__ import annotations

import math
import numbers

import yaml
from numpy import bool_ as np_bool

MAX_YAML_NODES = 200_000
"""Nodes a YAML input may hold with its aliases written out (the shipped suites hold < 500): a
few nested aliases in a small file can otherwise stand for gigabytes."""
_MERGE = "tag:yaml.org,2002:merge"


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


def load_yaml(text: str, where: str) -> object:
    """``text`` parsed as safe YAML, refusing a key given twice in one mapping and aliases that
    expand it beyond :data:`MAX_YAML_NODES` nodes; ValueError naming ``where`` and the line."""
    loader = yaml.SafeLoader(text)
    try:
        root = loader.get_single_node()
        if root is None:
            return None
        size = _expanded_size(root, {}, where)
        if size > MAX_YAML_NODES:
            raise ValueError(
                f"{where}: its aliases (*name) expand it to {size:,} YAML nodes, more than the "
                f"{MAX_YAML_NODES:,} allowed; write the repeated parts out or nest fewer aliases"
            )
        for mapping in _mappings(root):
            _refuse_duplicate_keys(loader, mapping, where)
        return loader.construct_document(root)
    except yaml.YAMLError as exc:
        raise ValueError(f"{where}: not valid YAML ({exc})") from None
    except RecursionError:
        raise ValueError(f"{where}: nested too deeply to read; flatten its lists") from None
    finally:
        loader.dispose()


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [part for pair in node.value for part in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _expanded_size(node: yaml.Node, sizes: dict, where: str) -> int:
    """How many nodes ``node`` stands for with every alias written out (``sizes`` memoises
    them by node, so a shared node is counted in one visit)."""
    key = id(node)
    if key in sizes:
        if sizes[key] is None:
            raise ValueError(
                f"{where}: line {node.start_mark.line + 1}: an alias refers to a list or mapping "
                "that contains it; remove the alias"
            )
        return sizes[key]
    sizes[key] = None
    sizes[key] = 1 + sum(_expanded_size(child, sizes, where) for child in _children(node))
    return sizes[key]


def _mappings(root: yaml.Node) -> list[yaml.MappingNode]:
    """Every mapping node under ``root`` once, aliases followed once."""
    seen, stack, out = set(), [root], []
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            out.append(node)
        stack.extend(_children(node))
    return out


def _refuse_duplicate_keys(loader: yaml.SafeLoader, mapping: yaml.MappingNode, where: str) -> None:
    """ValueError if a key is written twice in ``mapping`` (a merge ``<<`` may override)."""
    lines: dict = {}
    for key_node, _ in mapping.value:
        if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == _MERGE:
            continue
        key, line = loader.construct_object(key_node), key_node.start_mark.line + 1
        if key in lines:
            raise ValueError(
                f"{where}: line {line}: the key {key!r} is given twice in one mapping (also on "
                f"line {lines[key]}); YAML would keep only the last: remove or rename one"
            )
        lines[key] = line
