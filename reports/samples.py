"""The sample models a paper run reads, and which of them each section shows.

`load_samples` reads every ``*.toon.json`` of a folder and solves it with the default options; the
``pick_*`` functions choose the sample of a section (the ghost for the roll-only key views, the mouse for
the anchors, the sample with the most key view directions for the weight fields), and `marked_parts`
the parts the anchor figures mark.
"""
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from toon25d.core import Model, ModelError, ModelSolver, SolveOptions, model_precompute, read_model


@dataclass
class Sample:
    """A sample model and its default solver."""

    name: str
    path: Path
    model: Model
    solver: ModelSolver

    def solver_with(self, **options: object) -> ModelSolver:
        """The default solver, or a new one with other `SolveOptions` (the comparison methods)."""
        if not options:
            return self.solver
        return model_precompute(self.model, SolveOptions(**options))


def load_samples(samples_dir: str | Path) -> tuple[list[Sample], list[tuple[str, str]]]:
    """Every ``*.toon.json`` in a folder, solved with the default options.

    Returns
    -------
    samples : list of Sample
        Sorted by file name.
    skipped : list of (str, str)
        File name and the reason it could not be read.
    """
    folder = Path(samples_dir)
    samples, skipped = [], []
    for path in sorted(folder.glob("*.toon.json")):
        try:
            model = read_model(path)
        except ModelError as e:
            skipped.append((path.name, str(e.problems[0]) if e.problems else "invalid"))
            continue
        except (OSError, ValueError) as e:
            skipped.append((path.name, str(e)))
            continue
        samples.append(Sample(path.name[: -len(".toon.json")], path, model, model_precompute(model)))
    return samples, skipped


def height(model: Model) -> float:
    """The model's base-view height (the unit of every length in the report), never 0."""
    return max(model.height, 1e-12)


def distinct_directions(model: Model) -> int:
    """How many different camera directions the first pose's key views have."""
    dirs = np.stack([v.rotation[2] for v in model.key_views])
    keep = []
    for d in dirs:
        if all(np.linalg.norm(d - k) > 1e-6 for k in keep):
            keep.append(d)
    return len(keep)


def undistorted_parts(solver: ModelSolver, model_height: float) -> list[int]:
    """Indices of the parts whose anchor distortions are all under 0.1 % of the height (they sit at a 3D point)."""
    d = np.linalg.norm(solver.poses[0].distortions, axis=-1).max(axis=0)
    return [int(i) for i in np.nonzero(d < 1e-3 * model_height)[0]]


def pick_ghost(samples: Sequence[Sample]) -> Optional[Sample]:
    """The sample whose key views differ only by roll: ``ghost`` if present."""
    for s in samples:
        if s.name == "ghost":
            return s
    for s in samples:
        if len(s.model.key_views) >= 2 and distinct_directions(s.model) == 1:
            return s
    return None


def is_ear(name: str) -> bool:
    """``ear``, ``ear_l``, ``left_ear``, ``ears``: not ``gear`` or ``heart``."""
    return re.search(r"(^|[_\-\s])ears?($|[_\-\s])", name.lower()) is not None


def marked_parts(model: Model, solver: ModelSolver) -> tuple[list[int], str]:
    """Indices of the parts the anchor figures mark: the ears, else the two most distorted parts.

    Returns
    -------
    parts : list of int
    why : str
        How they were chosen, for the report.
    """
    ears = [i for i, p in enumerate(model.parts) if is_ear(p.name)]
    if ears:
        return ears, "parts named *ear*"
    d = np.linalg.norm(solver.poses[0].distortions, axis=-1).max(axis=0)
    order = [int(i) for i in np.argsort(-d, kind="stable")[:2] if d[i] > 0]
    return order, "the most distorted parts (no part is named *ear*)"


def pick_anchor_sample(samples: Sequence[Sample]) -> Optional[Sample]:
    """The mouse-like sample (round ears, distorted anchors)."""
    def distortion(s):
        return float(np.linalg.norm(s.solver.poses[0].distortions, axis=-1).max()) / height(s.model)

    usable = [s for s in samples if distinct_directions(s.model) >= 2]
    if not usable:
        return None
    for s in usable:
        if s.name.startswith("mouse"):
            return s
    eared = [s for s in usable if any(is_ear(p.name) for p in s.model.parts)]
    pool = eared or usable
    # Single-pose models first (the figures show the first pose); ties: the first by name.
    return max(pool, key=lambda s: (not s.model.posed, distortion(s)))


def pick_field_sample(samples: Sequence[Sample], preferred: Optional[Sample] = None) -> Optional[Sample]:
    """The sample with the most distinct key view directions (ties: the anchor sample, single-pose, first by name)."""
    usable = [s for s in samples if distinct_directions(s.model) >= 2]
    if not usable:
        return None
    return max(usable, key=lambda s: (distinct_directions(s.model), s is preferred, not s.model.posed))
