"""Located problems in a source model."""
import unicodedata
from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a source model, at a JSON path such as ``views[right].parts.ear_l``."""

    path: str
    message: str

    def __str__(self):
        return _one_line(f"{self.path}: {self.message}" if self.path else self.message)


def _one_line(text):
    """`text` with every line break, other control character and lone surrogate written as an
    escape (``\\n``, ``\\x00``, ``\\ud800``): a problem prints as one line that any terminal and
    UTF-8 can show, whatever the file's keys held."""
    if text.isprintable():
        return text
    return "".join(ch.encode("unicode_escape").decode("ascii")
                   if unicodedata.category(ch) in ("Cc", "Zl", "Zp", "Cs") else ch for ch in text)


class ModelError(ValueError):
    """A source model that cannot be used; `problems` lists every located problem found."""

    def __init__(self, problems, source=None):
        self.problems = list(problems)
        self.source = source
        prefix = f"{source}: " if source else ""
        super().__init__("\n".join(prefix + str(p) for p in self.problems))
