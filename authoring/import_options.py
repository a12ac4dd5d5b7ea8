"""How a drawing becomes a model: the import's options."""
import math
from dataclasses import dataclass


DEPTH_MODES = ("drawn", "anchors", "order")


@dataclass(frozen=True)
class ImportOptions:
    """How a drawing becomes a model; every field has a default.

    Attributes
    ----------
    depth : {"drawn", "anchors", "order"}
        "drawn" (the default): depth from the 3D anchors, moved as little as
        needed in each key view for overlapping parts to stack as drawn;
        "anchors" (the paper's): depth from the 3D anchors, the stacking order
        ignored; "order": each view's stacking order becomes per-view depths
        (ranks), so every key view stacks as drawn, overlapping or not.
    edge_length : float or None
        Target mesh edge length in model units (the drawing's user units). Default: per
        part, the smaller of 1/30 of the drawing's height and 1/5 of the
        square root of the part's area.
    mirror : tuple of (str, str)
        ``(source, target)`` view names: the target view is made from the
        source view mirrored left-right, parts paired by ``_l``/``_r`` and
        ``left``/``right`` suffixes.
    auto_mirror : bool
        Without `mirror`: a drawing with a ``right`` view and no ``left`` one
        (or the other way round) gets the missing one mirrored from the drawn
        one, when the parts' left/right pairing is unambiguous
        (`side_pairing`).
    """

    depth: str = "drawn"
    edge_length: float = None
    mirror: tuple = ()
    auto_mirror: bool = True

    def __post_init__(self):
        if self.depth not in DEPTH_MODES:
            raise ValueError(f"import: depth must be one of {', '.join(DEPTH_MODES)}, got {self.depth!r}")
        if self.edge_length is not None and not (math.isfinite(self.edge_length) and self.edge_length > 0):
            raise ValueError(f"import: edge length must be a positive number, got {self.edge_length}")
