"""Checks of the options that operations and methods take, written once.

Each returns the value in its working form when it is valid, and otherwise raises a
ValueError whose one line names the parameter, what it must be and the value given.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

__all__ = ["one_of", "positive_int"]


def positive_int(value: Any, *, name: str, unit: str = "") -> int:
    """``value`` as an ``int`` when it is a whole number of at least 1 (a bool is not);
    else ValueError ``"<name> must be a positive integer (<unit>), got <value>"``."""
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be a positive integer{f' ({unit})' if unit else ''}, got {value!r}")
    return int(value)


def one_of(value: Any, choices: Collection[str], *, name: str) -> Any:
    """``value`` when it is one of ``choices`` (a mapping's keys count); else ValueError
    ``"<name> must be one of <choices>; got <value>"``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}; got {value!r}")
    return value
