"""key_view: one entry of the extension's ``keyViews`` list (file-format.md 4), as both sides hold it.

The bake fills these for the writer, and the loader reads them back for the players: one record
with the file's fields, so the two cannot disagree on what a key view carries.
"""
from dataclasses import dataclass


@dataclass(frozen=True)
class KeyViewRecord:
    """A key view as the file stores it.

    Attributes
    ----------
    name : str
        The key view's name (``pose/view`` in a posed model).
    pose : int
        Index of the pose it belongs to.
    yaw, pitch, roll : float
        Its view angles, degrees.
    target : int
        Index of its morph target (the same in every part's mesh).
    """

    name: str
    pose: int
    yaw: float
    pitch: float
    roll: float
    target: int
