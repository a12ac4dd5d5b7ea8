"""export: a source model to a `.glb` file: read, bake, lay out, write atomically.

`export_model` is what `toon25d export` calls once per model (in a worker
process with ``-j``). It returns an `ExportReport`; a model that fails validation
raises `toon25d.core.ModelError` before anything is written.
"""
import os
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Union

import numpy as np

from toon25d.core import Model, read_model

from toon25d.runtime.atomic_files import WriteError, write_atomic
from .bake import Bake, BakeOptions, bake
from .write_glb import GlbOptions, build_gltf, glb_bytes


@dataclass(frozen=True)
class ExportOptions:
    """Everything about one export; each part has full defaults.

    Attributes
    ----------
    bake : BakeOptions
    glb : GlbOptions
    """

    bake: BakeOptions = field(default_factory=BakeOptions)
    glb: GlbOptions = field(default_factory=GlbOptions)


@dataclass
class ExportReport:
    """What one export did (errors as fractions of the model height)."""

    source: str
    output: str
    model: str
    cells: int
    poses: int
    parts: int
    key_targets: int
    correctives: int
    max_error: float
    mean_error: float
    tolerance: float
    met: bool
    size: int
    seconds: float
    roll_mode: str
    timings: dict
    weight_range: tuple = (0.0, 0.0)
    between_cells: dict = None
    refined: dict = None  # {"yaw": nodes, "pitch": nodes} when the grid got extra nodes for smooth mode

    @property
    def morph_targets(self) -> int:
        """All morph targets in the file: every part's key-view targets, plus the correctives."""
        return self.key_targets * self.parts + self.correctives

    def summary(self) -> str:
        """One line: cells, parts, morph targets, error, size, time."""
        cells = f"{self.cells} cells" + (f" x {self.poses} poses" if self.poses > 1 else "")
        if self.refined:
            cells += f" (refined for smooth mode: {self.refined['yaw']} yaw x {self.refined['pitch']} pitch nodes)"
        flag = "" if self.met else f" (over the {100 * self.tolerance:.3g}% tolerance)"
        return (f"{self.source} -> {self.output}: {cells}, {self.parts} parts, "
                f"{self.morph_targets} morph targets ({self.key_targets} key views x {self.parts} parts"
                f" + {self.correctives} correctives), "
                f"weights {self.weight_range[0]:.3g}..{self.weight_range[1]:.3g}, "
                f"error max {100 * self.max_error:.4f}% mean {100 * self.mean_error:.4f}% of height{flag}"
                f"{self._between_text()}, {self.size / 1e6:.2f} MB, {self.seconds:.2f} s")

    def _between_text(self):
        b = self.between_cells
        if not b:
            return ""
        return f" (between cells {100 * b['maxError']:.2f}%, 95% under {100 * b['p95Error']:.2f}%)"

    def as_json(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["morph_targets"] = self.morph_targets
        return d


def export_bytes(model: Model, options: Optional[ExportOptions] = None,
                 progress: Optional[Callable[[float], None]] = None) -> tuple[bytes, Bake]:
    """Bake a model and lay it out: returns ``(glb bytes, bake)``; nothing is written."""
    options = ExportOptions() if options is None else options
    b = bake(model, options.bake, progress=progress)
    t = time.perf_counter()
    data = glb_bytes(build_gltf(b, options.glb))
    b.timings["write"] = time.perf_counter() - t
    return data, b


def export_model(source: Union[str, os.PathLike, Model], output: Union[str, os.PathLike],
                 options: Optional[ExportOptions] = None,
                 progress: Optional[Callable[[float], None]] = None) -> ExportReport:
    """Export one model to one `.glb`.

    Parameters
    ----------
    source : str, os.PathLike or toon25d.core.Model
    output : str or os.PathLike
        The `.glb` path; its folder must exist. Written atomically.
    options : ExportOptions, optional
    progress : callable, optional
        Called with a number of cells each time that many are solved.

    Returns
    -------
    report : ExportReport

    Raises
    ------
    toon25d.core.ModelError
        The model is invalid (nothing is written).
    toon25d.exporter.WriteError
        The output cannot be written.
    """
    t0 = time.perf_counter()
    model = source if isinstance(source, Model) else read_model(source)
    folder = os.path.dirname(os.path.abspath(os.fspath(output)))
    if not os.path.isdir(folder):
        # Checked before the bake: a long bake should not end in "no such folder".
        raise WriteError(f"output folder {folder} does not exist", operation="export")
    data, b = export_bytes(model, options, progress)
    write_atomic(output, data)
    seconds = time.perf_counter() - t0
    src = model.source if isinstance(source, Model) else os.fspath(source)
    return ExportReport(
        source=src or model.name, output=os.fspath(output), model=model.name, cells=b.grid.count, poses=len(b.poses),
        parts=len(b.parts), key_targets=len(b.key_views), correctives=sum(p.correctives for p in b.parts),
        max_error=b.fidelity["maxError"], mean_error=b.fidelity["meanError"], tolerance=b.fidelity["tolerance"],
        met=b.fidelity["met"], size=len(data), seconds=seconds, roll_mode=b.grid.roll_mode,
        timings={k: round(v, 4) for k, v in b.timings.items()}, weight_range=weight_range(b),
        between_cells=b.fidelity.get("betweenCells"),
        refined={"yaw": b.grid.yaw.count, "pitch": b.grid.pitch.count}
        if b.grid.yaw.nodes is not None or b.grid.pitch.nodes is not None else None)


def weight_range(b: Bake) -> tuple[float, float]:
    """(lowest, highest) morph weight of every cell of every part and pose of a bake, and the base view's."""
    lo, hi = np.inf, -np.inf
    for part in b.parts:
        for w in list(part.weights) + [part.base_weights[None]]:
            if w.size:
                lo, hi = min(lo, float(w.min())), max(hi, float(w.max()))
    return (lo, hi) if lo <= hi else (0.0, 0.0)
