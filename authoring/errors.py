"""Located problems in a drawing: the file, the view, the element, its line."""
from dataclasses import dataclass


@dataclass(frozen=True)
class DrawingProblem:
    """One thing wrong with a drawing.

    Attributes
    ----------
    source : str
        The file (or "<drawing>" for bytes).
    where : str
        ``view 'right' > part 'ear_l' (path12)``, or "" for the whole file.
    message : str
        What is wrong, then a hint after " (hint: ...)" where there is one.
    line : int or None
        The element's line in the file, where known.
    """

    source: str
    where: str
    message: str
    line: int = None

    def __str__(self):
        loc = self.source + (f":{self.line}" if self.line else "")
        return f"{loc}: {self.where}: {self.message}" if self.where else f"{loc}: {self.message}"


class DrawingError(ValueError):
    """A drawing that cannot become a model; `problems` lists every located problem, `warnings` (str)
    what the import found before it stopped (a failed import reports them too)."""

    def __init__(self, problems, warnings=()):
        self.problems = list(problems)
        self.warnings = list(warnings)
        super().__init__("\n".join(str(p) for p in self.problems))
