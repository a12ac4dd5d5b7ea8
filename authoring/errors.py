"""Located problems in a drawing: the file, the view, the element, its line, and a code for each kind."""
from collections.abc import Iterable
from dataclasses import dataclass, field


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
    code : str
        The kind of problem (``"import.model_vertices"``), or "" for one that needs no advice of the
        caller's own: the command line turns a code into advice in terms of its flags.
    data : dict
        The figures and names the message is built from, for that advice (not compared).
    """

    source: str
    where: str
    message: str
    line: int = None
    code: str = ""
    data: dict = field(default_factory=dict, compare=False)

    def __str__(self):
        loc = self.source + (f":{self.line}" if self.line else "")
        return f"{loc}: {self.where}: {self.message}" if self.where else f"{loc}: {self.message}"


class DrawingWarning(str):
    """A warning's text (a `str`, as every warning is) with the `code` and `data` of its kind.

    Parameters
    ----------
    text : str
    code : str
        As `DrawingProblem.code`.
    data : dict
    """

    def __new__(cls, text, code="", data=None):
        self = super().__new__(cls, text)
        self.code = code
        self.data = dict(data or {})
        return self


class DrawingError(ValueError):
    """A drawing that cannot become a model; `problems` lists every located problem, `warnings` (str)
    what the import found before it stopped (a failed import reports them too)."""

    def __init__(self, problems: Iterable[DrawingProblem], warnings: Iterable[str] = ()) -> None:
        self.problems = list(problems)
        self.warnings = list(warnings)
        super().__init__("\n".join(str(p) for p in self.problems))
