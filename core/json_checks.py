"""A typed, located checker of decoded JSON that records every problem instead of stopping at the first.

`JsonChecker` reads values (objects with known fields, numbers, strings, lists) at JSON paths
such as ``views[right].parts.ear_l``; each problem is a `Problem` with a code. A check that
cannot go on raises `Invalid`, which stops only the checks that need that value (`_try`), so one
run reports everything that is wrong.
"""
from __future__ import annotations  # `list` below is also a method name

import math
import sys
from typing import Callable, NoReturn, Optional, Sequence

from .closest_name import closest_name
from .errors import Problem

# The largest integer a float64 holds (an integer past it cannot be a coordinate or a time).
MAX_INT = int(sys.float_info.max)
# Per list, individual problems after this many are summed up in one line, so one bad list
# (a thousand NaN points) does not bury the rest of the report.
MAX_PER_LIST = 5


class Invalid(Exception):
    """Stops checking one value; the problem is already recorded."""


class JsonChecker:
    """Records every problem it finds; one bad value stops only the checks that need that value."""

    def __init__(self):
        self.problems = []

    # -- primitives -------------------------------------------------------
    def fail(self, path: str, message: str, code: str) -> NoReturn:
        """Record a problem of kind `code` (one of `errors.PROBLEM_CODES`) and stop checking this value."""
        self.note(path, message, code)
        raise Invalid

    def note(self, path: str, message: str, code: str) -> None:
        """Record a problem of kind `code` and go on."""
        self.problems.append(Problem(path, message, code))

    def _try(self, fn, *args):
        try:
            return fn(*args)
        except Invalid:
            return None

    def quiet(self, fn: Callable, *args: object) -> object:
        """`fn`'s result, or None, recording nothing: for a value that is checked again elsewhere."""
        start = len(self.problems)
        got = self._try(fn, *args)
        del self.problems[start:]
        return got

    def clean_since(self, start: int) -> bool:
        """Whether nothing was recorded since there were `start` problems."""
        return len(self.problems) == start

    def cap(self, start: int, path: str) -> None:
        """Keep the first few problems recorded since `start`, and sum up the rest at `path`."""
        extra = len(self.problems) - start - MAX_PER_LIST
        if extra > 0:
            del self.problems[start + MAX_PER_LIST:]
            self.note(path, f"and {extra} more problems in this list", "more-problems")

    def obj(self, value: object, path: str, allowed: Sequence[str], required: Sequence[str] = (),
            what: str = "field") -> dict:
        """Check that `value` is an object; unknown and missing fields are recorded, not raised."""
        if not isinstance(value, dict):
            self.fail(path, f"expected an object, got {kind_of(value)}", "wrong-type")
        for key in sorted(set(value) - set(allowed), key=str):
            self.note(join_path(path, key), unknown_key(what, key, allowed), "unknown-key")
        for key in required:
            if key not in value:
                self.note(path, f"missing field '{key}'", "missing-key")
        return value

    def number(self, value: object, path: str, limit: Optional[float] = None, what: str = "in magnitude") -> float:
        """A finite number as a float; with `limit`, at most that in magnitude."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"expected a number, got {kind_of(value)}", "wrong-type")
        if isinstance(value, int) and abs(value) > MAX_INT:
            self.fail(path, f"number too large: an integer of {len(str(abs(value)))} digits "
                            f"(a float64 holds at most {sys.float_info.max:.3g})", "out-of-range")
        if not math.isfinite(value):
            self.fail(path, f"expected a finite number, got {value}", "out-of-range")
        if limit is not None and abs(value) > limit:
            self.fail(path, f"expected at most {limit:g} {what}, got {float(value):g}", "out-of-range")
        return float(value)

    def string(self, value: object, path: str) -> str:
        """A non-empty string."""
        if not isinstance(value, str) or not value:
            self.fail(path, f"expected a non-empty string, got {kind_of(value)}", "wrong-type")
        return value

    def list(self, value: object, path: str) -> list:
        """A non-empty list."""
        if not isinstance(value, list) or not value:
            self.fail(path, f"expected a non-empty list, got {kind_of(value)}", "wrong-type")
        return value


def join_path(path: str, key: object) -> str:
    """The JSON path of member `key` of the value at `path` (``views[right]`` and ``name``: ``views[right].name``)."""
    return f"{path}.{key}" if path else str(key)


def did_you_mean(word: object, choices: Sequence) -> str:
    """``"; did you mean 'x'?"`` for the closest of `choices` to `word`, or "" when none is close."""
    close = closest_name(word, choices, ignore_case=True)
    return f"; did you mean {close!r}?" if close is not None else ""


def unknown_key(what: str, word: object, allowed: Sequence) -> str:
    """The message of an unknown `what` (a field, a part name) `word`, with the closest of `allowed` as a hint."""
    return f"unknown {what}{did_you_mean(word, allowed)} (expected one of: {', '.join(sorted(map(str, allowed)))})"


def some_indices(indices: Sequence[int], most: int = 10) -> str:
    """A few indices, comma separated, then how many more."""
    shown = ", ".join(str(int(i)) for i in indices[:most])
    return shown + (f" (and {len(indices) - most} more)" if len(indices) > most else "")


def kind_of(value: object) -> str:
    """What a JSON value is, for messages: ``null``, ``the number 3``, ``a list of 2``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) < 40 else "a string"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__
