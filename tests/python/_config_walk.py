"""Shared helper of the config tests: a bound TrackerConfig as a flat {key: value} dict."""

from __future__ import annotations

from typing import Any


def leaves(config: Any, prefix: str = "") -> dict[str, Any]:
    """{"jipda.p_detect": 0.99, ...} for every field of a bound config, walked via _fields."""
    out: dict[str, Any] = {}
    for name in type(config)._fields:
        value = getattr(config, name)
        if hasattr(type(value), "_fields"):
            out.update(leaves(value, f"{prefix}{name}."))
        else:
            out[prefix + name] = value
    return out
