"""json_at: typed, located reads of an untrusted JSON document.

Every value read from the glTF JSON goes through `At`, which knows where the
value sits (``accessors[12].count``) and raises a `LoadError` naming that place
when the value is missing or of the wrong kind. Nothing else in the loader
indexes the raw JSON.
"""
import math
from typing import Optional, Sequence

from .errors import LoadError

_MISSING = object()


def _kind(value):
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _elements(n):
    return f"{n} element" if n == 1 else f"{n} elements"


class At:
    """A JSON value and its location.

    Parameters
    ----------
    value : object
        A value from `json.loads`.
    where : str
        Its path from the document root ("" for the root).
    """

    __slots__ = ("value", "where")

    def __init__(self, value: object, where: str = "") -> None:
        self.value = value
        self.where = where

    def error(self, message: str, code: str = "inconsistent") -> LoadError:
        """A `LoadError` at this location, of kind `code` (one of `errors.LOAD_CODES`)."""
        return LoadError(self.where or "glTF", message, code=code)

    # ---- navigation -------------------------------------------------------
    def _child_where(self, name):
        return f"{self.where}.{name}" if self.where else str(name)

    def has(self, name: str) -> bool:
        return isinstance(self.value, dict) and name in self.value

    def key(self, name: str, default: object = _MISSING) -> "At":
        """The member `name` of this object (`default` wrapped if absent and given)."""
        obj = self.as_dict()
        where = self._child_where(name)
        if name not in obj:
            if default is _MISSING:
                raise LoadError(self.where or "glTF", f"missing required field {name!r}", code="missing-field")
            return At(default, where)
        return At(obj[name], where)

    def item(self, index: int, what: Optional[str] = None) -> "At":
        """Element `index` of this list; `what` names the thing for the error ("accessor")."""
        items = self.as_list()
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(items):
            name = what or "element"
            raise LoadError(self.where or "glTF", f"no {name} {index!r} (there are {len(items)})", code="out-of-range")
        return At(items[index], f"{self.where}[{index}]")

    def items(self, min_len: int = 0, max_len: Optional[int] = None) -> list["At"]:
        """Every element of this list, located."""
        items = self.as_list(min_len, max_len)
        return [At(v, f"{self.where}[{i}]") for i, v in enumerate(items)]

    # ---- typed values -----------------------------------------------------
    def as_dict(self) -> dict:
        if not isinstance(self.value, dict):
            raise self.error(f"expected an object, got {_kind(self.value)}", "wrong-type")
        return self.value

    def as_list(self, min_len: int = 0, max_len: Optional[int] = None) -> list:
        if not isinstance(self.value, list):
            raise self.error(f"expected a list, got {_kind(self.value)}", "wrong-type")
        n = len(self.value)
        if min_len == max_len and n != min_len:
            raise self.error(f"expected {_elements(min_len)}, got {n}", "wrong-count")
        if n < min_len:
            raise self.error(f"expected at least {_elements(min_len)}, got {n}", "wrong-count")
        if max_len is not None and n > max_len:
            raise self.error(f"expected at most {_elements(max_len)}, got {n}", "wrong-count")
        return self.value

    def as_int(self, lo: Optional[int] = None, hi: Optional[int] = None) -> int:
        v = self.value
        if isinstance(v, float) and v.is_integer() and abs(v) < 2**53:
            v = int(v)  # JSON writers may print 3 as 3.0
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"expected an integer, got {_kind(self.value)}", "wrong-type")
        if abs(v) >= 2**53:  # past what a JSON reader in a browser or an engine holds exactly
            raise self.error("too large an integer (2^53 or more)", "out-of-range")
        if lo is not None and v < lo:
            raise self.error(f"must be at least {lo}, got {v}", "out-of-range")
        if hi is not None and v > hi:
            raise self.error(f"must be at most {hi}, got {v}", "out-of-range")
        return v

    def as_index(self, table: str, doc: "At") -> int:
        """An index into the top-level list `table` of `doc` (an `At` of the root)."""
        i = self.as_int(lo=0)
        items = doc.key(table, []).as_list()
        if i >= len(items):
            raise self.error(f"{table} index {i} out of range (the file has {len(items)} {table})", "out-of-range")
        return i

    def as_number(self, lo: Optional[float] = None, hi: Optional[float] = None, over: Optional[float] = None,
                  under: Optional[float] = None) -> float:
        """A finite number in [lo, hi] (inclusive), and above `over` / below `under` (exclusive)."""
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(f"expected a number, got {_kind(v)}", "wrong-type")
        try:
            v = float(v)
        except OverflowError:  # an integer literal of hundreds of digits
            v = math.inf if v > 0 else -math.inf
        if not math.isfinite(v):
            raise self.error(f"expected a finite number, got {v}", "out-of-range")
        if lo is not None and v < lo:
            raise self.error(f"must be at least {lo:g}, got {v:g}", "out-of-range")
        if hi is not None and v > hi:
            raise self.error(f"must be at most {hi:g}, got {v:g}", "out-of-range")
        if over is not None and not v > over:
            raise self.error(f"must be over {over:g}, got {v:g}", "out-of-range")
        if under is not None and not v < under:
            raise self.error(f"must be under {under:g}, got {v:g}", "out-of-range")
        return v

    def as_numbers(self, n: int) -> list[float]:
        """A list of exactly `n` finite numbers."""
        return [a.as_number() for a in self.items(n, n)]

    def as_str(self, choices: Optional[Sequence[str]] = None) -> str:
        if not isinstance(self.value, str):
            raise self.error(f"expected a string, got {_kind(self.value)}", "wrong-type")
        if choices is not None and self.value not in choices:
            raise self.error(f"expected one of {', '.join(map(repr, choices))}, got {self.value!r}", "wrong-type")
        return self.value

    def as_bool(self) -> bool:
        if not isinstance(self.value, bool):
            raise self.error(f"expected true or false, got {_kind(self.value)}", "wrong-type")
        return self.value
