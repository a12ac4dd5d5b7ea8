"""Located problems in a source model, each with a code that says what kind of problem it is."""
import unicodedata
from dataclasses import dataclass
from typing import Iterable, Optional

PROBLEM_CODES = {
    # The file and its JSON.
    "unreadable-file": "the file cannot be read: missing, not a regular file, or over the size limit",
    "invalid-json": "not UTF-8 JSON, nested too deeply, or holding NaN or Infinity",
    "not-a-model": "the 'format' field names another format",
    "unsupported-version": "a format version this toon25d does not read",
    # Values and fields, anywhere in the document.
    "wrong-type": "a value of the wrong JSON type or form",
    "out-of-range": "a number or an index outside its allowed range",
    "wrong-count": "a list with the wrong number of elements",
    "unknown-key": "a field, or a part name in a view, that the format does not know",
    "missing-key": "a required field is absent",
    "unused-key": "a field that means nothing where it is ('loop' without 'poses', ...)",
    "conflicting-keys": "fields that exclude each other given together, or none of them",
    "bad-value": "a string that is not one of the allowed choices",
    "bad-color": "a string that is not a '#rrggbb' or '#rrggbbaa' color",
    "bad-name": "a name that a drawing cannot carry or that does not print on one line",
    "unknown-name": "a name that refers to nothing (a rotation preset, the base view)",
    "duplicate-name": "two parts, views or poses of the same name",
    "far-from-origin": "a point further from the origin than a .glb's float32 holds within the tolerance",
    "more-problems": "a count of the further problems of one list, left out of the report",
    # Meshes.
    "repeated-vertex": "a triangle that names one vertex twice",
    "unused-vertex": "a vertex in no triangle",
    "duplicate-triangle": "a triangle on the same three vertices as an earlier one",
    "degenerate-triangle": "a triangle of (almost) no area in the base mesh",
    "clockwise-triangle": "a base-mesh triangle wound clockwise",
    "clockwise-mesh": "a base mesh wound (almost) all clockwise: drawn with y down or flipped",
    "mirrored-model": "every part's base mesh is clockwise: the model was drawn with y down or flipped",
    # Views and poses.
    "not-a-rotation": "a view's matrix that is not a rotation",
    "same-rotation": "two key views of the same rotation",
    "missing-part": "a view without an entry for a part",
    "base-view-shape": "the base view gives a shape or a mirror mark of its own",
    "inconsistent-depth": "a part that gives 'depth' in some views but not all",
    "zero-scale": "a transform that scales a part to nothing",
    "flipped-triangle": "a view's drawing with some triangles turned over",
    "mirrored-drawing": "a view's drawing turned over as a whole without a mirror mark",
    "unmirrored-triangle": "a drawing marked mirrored with a triangle that is not turned over",
    "mirrored-view": "every part turned over in one view: drawn with y down or flipped",
    "time-order": "pose times that do not increase",
    "times-too-close": "pose times, or a loop's duration and the poses' span, too close to tell apart in a .glb",
    "duration-too-short": "a looping animation's duration not over the poses' span",
    # What a problem built without a code gets.
    "invalid": "a problem of no particular kind",
}
"""Every `Problem.code`, with what it means: callers react to the code, never to the wording."""

FLIPPED_DRAWING = frozenset({"flipped-triangle", "mirrored-drawing", "unmirrored-triangle"})
"""The codes of a view's drawing turned over, in part or whole (what an editor can open and let the artist fix)."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a source model, at a JSON path such as ``views[right].parts.ear_l``.

    Attributes
    ----------
    path : str
    message : str
    code : str
        What kind of problem it is, one of `PROBLEM_CODES` (kebab-case, stable: code that
        reacts to a problem tests this, not the message).
    """

    path: str
    message: str
    code: str = "invalid"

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

    def __init__(self, problems: Iterable[Problem], source: Optional[str] = None):
        self.problems = list(problems)
        self.source = source
        prefix = f"{source}: " if source else ""
        super().__init__("\n".join(prefix + str(p) for p in self.problems))
