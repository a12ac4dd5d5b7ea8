"""closest_name: the known name a mistyped one was most likely meant to be.

A message about an unknown name (a part, a view, an angle key, a field) is more useful with the
likely intended name in it. Every such hint goes through `closest_name`, so they agree on what
counts as close (difflib's ratio of at least 0.6); each caller keeps its own wording around it.
"""
import difflib
from collections.abc import Iterable
from typing import Optional


def closest_name(word: str, choices: Iterable[object], ignore_case: bool = False) -> Optional[str]:
    """The one of `choices` closest to `word`, or None when none is close.

    Parameters
    ----------
    word : str
        The name as given (a non-string is compared as its ``str``).
    choices : iterable
        The known names. Entries that are not strings are skipped: decoded JSON may hold numbers
        or lists where names belong, and those are never a suggestion.
    ignore_case : bool
        Compare lower-cased, so ``Front`` finds ``front``; the choice is returned as written.
        Where two choices differ only in case, the last one is returned.

    Returns
    -------
    name : str or None
        The closest choice by `difflib.get_close_matches` (ratio 0.6 or more), as written in `choices`.
    """
    names = [c for c in choices if isinstance(c, str)]
    if ignore_case:
        by_lower = {c.lower(): c for c in names}
        close = difflib.get_close_matches(str(word).lower(), list(by_lower), n=1, cutoff=0.6)
        return by_lower[close[0]] if close else None
    close = difflib.get_close_matches(str(word), names, n=1, cutoff=0.6)
    return close[0] if close else None
