"""edit_history: the edit session's undo and redo stacks.

A step is a name and the changes that put back what it changed, each ``(kind, key, value)``
(an entry, a part, a pose's view list, the base view's name). The history does not know the
state: `EditHistory.undo` and `EditHistory.redo` read and write it through the session's
``get(kind, key)`` and ``put(kind, key, value)``.
"""
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

UNDO_STEPS = 500


@dataclass
class _Step:
    name: str
    restore: list  # of (kind, key, value) to put back on undo
    redo: list = field(default_factory=list)


class EditHistory:
    """The last `UNDO_STEPS` steps to undo, and the undone ones to redo (until the next step)."""

    def __init__(self, steps: int = UNDO_STEPS):
        self._undo = deque(maxlen=steps)
        self._redo = []

    def record(self, name: str, restore: list) -> None:
        """A step just made; ``restore`` is ``[(kind, key, old value)]``. Nothing is left to redo."""
        self._undo.append(_Step(name, restore))
        self._redo.clear()

    def undo(self, get: Callable, put: Callable) -> str:
        """Put back the last step's old values (last change first); returns its name. Needs `can_undo`."""
        step = self._undo.pop()
        step.redo = [(kind, key, get(kind, key)) for kind, key, _ in step.restore]
        for kind, key, value in reversed(step.restore):
            put(kind, key, value)
        self._redo.append(step)
        return step.name

    def redo(self, put: Callable) -> str:
        """Make the last undone step again; returns its name. Needs `can_redo`."""
        step = self._redo.pop()
        for kind, key, value in step.redo:
            put(kind, key, value)
        self._undo.append(_Step(step.name, step.restore))
        return step.name

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)
