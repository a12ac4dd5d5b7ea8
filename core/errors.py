"""Located problems in a source model."""
from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a source model, at a JSON path such as ``views[right].parts.ear_l``."""

    path: str
    message: str

    def __str__(self):
        return f"{self.path}: {self.message}" if self.path else self.message


class ModelError(ValueError):
    """A source model that cannot be used; `problems` lists every located problem found."""

    def __init__(self, problems, source=None):
        self.problems = list(problems)
        self.source = source
        prefix = f"{source}: " if source else ""
        super().__init__("\n".join(prefix + str(p) for p in self.problems))
