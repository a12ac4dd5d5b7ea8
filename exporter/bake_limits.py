"""bake_limits: what a bake would need, checked before it allocates anything.

`check_bake` is the first thing `bake` does. It refuses, with `BakeLimitError`
(its `code` in brackets, `BAKE_LIMIT_CODES`):

1. a ``scale`` whose file would not be finite in float32 (`SCENE_HEIGHT`)
   [scale-out-of-range];
2. a bake whose memory estimate (`estimate_bake_memory`) is over the limit of
   `toon25d.core.memory.memory_limit` (80% of the memory available now, or
   ``TOON25D_MEMORY_LIMIT``), naming what lowers it [too-much-memory], or a limit
   setting that cannot be read [memory-limit-setting];
3. a grid with more cells per pose than glTF's float32 keyframe times can count
   (`MAX_CELLS`) [too-many-cells].

The messages say what lowers a figure in the library's terms (`GridOptions.step`,
`GridOptions.roll`, `RefineOptions.enabled`); the error's `data` holds the figures
and those phrases (``hint``, ``refine_hint``), which the command line puts in terms of
its flags (`toon25d.cli.advice`).

Memory estimate (bytes)
-----------------------
With N cells per pose (`view_grid`), S poses, C = N S cells in all, P parts,
part i with n_i vertices, F_i triangles and M_i = min(max_correctives, 2 n_i, C)
possible correctives, V = sum n_i, K key views in all poses, T_i = K + M_i
targets, and B = min(chunk, N) cells solved together, the bake's largest arrays
are, by phase (the estimate is the largest phase):

* kept from the solve on: the float32 remainder of `morph_basis.PartBasisFit`,
  ``8 C V`` (2 float32 a vertex a cell; the largest term of a fine grid), its
  key weights ``8 C K P``, the per-cell anchors, depths, colours, rolls, turns and
  view weights ``8 C (8 P + 1) + 8 N K``, the grid's rotations ``120 N``, and the
  factored ARAP systems: ``8 n_i^2`` for a dense inverse (n_i <= 3000,
  `core.arap_blend.DENSE_LIMIT`), else a sparse LU measured at about
  ``12 log2(n_i)`` non-zeros a vertex, 12 bytes each (229 a vertex for a
  million-vertex disc), plus the key shapes' polar decompositions
  ``8 K (4 F_i + 2 n_i)``;
* the solve: one chunk's shapes of every part ``16 B V`` and, for the part
  being solved, core's local and global step (``SolveOptions.chunk`` says
  ``200 B F_i``) and the bake's turned-back copies ``48 B n_i``;
* the basis fit of part i: a copy of its remainder ``8 C n_i``, its weights
  ``16 C T_i`` and the Gram matrix ``12 min(C, 2 n_i)^2``, with every basis
  before it kept (``8 C T_j``);
* the fidelity: every basis and the float32 file arrays (``4 C (T_i + 12 P)``)
  with, per part, ``24 min(4096, N) n_i`` of vertex errors;
* the writer: the bases, the file arrays, and the file twice (its buffer and
  the bytes), about ``4 C (14 P + sum T_i) + 8 sum n_i (T_i + 1)``;
* the grid refinement (`grid_refine`, on by default): the turned-back shapes of
  every (yaw, pitch) node of every pose, ``16 G S V`` with G = n_yaw n_pitch,
  twice while a level's new nodes are merged; without a roll axis the bake keeps
  them through the solve (it reuses them instead of solving the nodes again).

The estimate is ``MARGIN`` (1.15) times the largest phase plus ``OVERHEAD``
(32 MiB): what the sum leaves out (allocator slack, small arrays, modules imported
on first use). Against the peak resident memory of real bakes (the process's
``VmHWM`` over its size just before `export_bytes`, Linux, 2-core machine):

==========================  ========  ==========  =========  ========
model, grid                 cells     estimate    peak       ratio
==========================  ========  ==========  =========  ========
parade, step 10             684       163 MiB     67 MiB     2.44
parade, step 5              2,664     402 MiB     288 MiB    1.40
mouse, step 2               16,380    313 MiB     254 MiB    1.23
mouse, step 10, roll on     24,624    446 MiB     360 MiB    1.24
40 parts x 2,001 vertices   84        1.70 GiB    1.62 GiB   1.05
1 part x 20,001 vertices    684       2.74 GiB    1.32 GiB   2.08
==========================  ========  ==========  =========  ========

(The parade rows are with the grid refinement on, which keeps every node's shapes; the
other rows were measured before it, without.) So it is above the peak and within about twice it: an upper bound meant to refuse
only what would not fit, not a prediction. It overshoots most where core's
``200 B F_i`` (its documented bound) dominates, a part of tens of thousands of
vertices. A million-vertex part at the default grid: about 137 GiB, the
solver's chunk most of it (the remainder alone is 5.1 GiB).
"""
import math
from dataclasses import replace
from typing import TYPE_CHECKING, Optional

from toon25d.core import Model
from toon25d.core.arap_blend import DENSE_LIMIT
from toon25d.core.memory import format_bytes, memory_limit

from toon25d.runtime.atomic_files import WriteError
from .view_grid import view_grid

if TYPE_CHECKING:  # (for the annotations only: the bake module imports this one)
    from .bake import BakeOptions

# glTF keyframe times are float32; a file's cell k is at time k (CELL_DURATION 1), and
# float32 counts whole numbers exactly only up to 2^24, so a pose has at most 2^24 - 1
# cells (k + 1 keys, strictly increasing).
MAX_CELLS = (1 << 24) - 1
# A float32 file's scene height (model height times scale): the farthest coordinate a
# source model may hold is `core.model_limits.MAX_HEIGHTS` = 1e4 heights, and players square
# coordinates (lengths, bounding spheres), so (1e4 H)^2 must stay under float32's 3.4e38:
# H <= 1.8e15; the tolerance, 1e-3 H, squared must stay a normal float32 (1.2e-38):
# H >= 1.1e-16.
SCENE_HEIGHT = (1e-15, 1e15)
# What the sum of the largest arrays leaves out (allocator slack, small arrays, lazily imported
# modules): measured 4-14% plus about 10 MiB on the samples (see the module notes).
MARGIN = 1.15
OVERHEAD = 32 << 20
FIDELITY_CHUNK = 4096  # exporter.fidelity.CHUNK

BAKE_LIMIT_CODES = {
    "scale-out-of-range": "a scale whose .glb would not hold the model's coordinates in float32",
    "memory-limit-setting": "a memory limit setting (TOON25D_MEMORY_LIMIT) that cannot be read",
    "too-much-memory": "a bake whose estimated memory is over the limit",
    "too-many-cells": "a grid with more cells per pose than glTF's float32 keyframe times count",
}
"""Every `BakeLimitError.code`, with what it means: callers react to the code, never to the wording."""


class LimitMessage(str):
    """A `BakeLimitError`'s message (a `str`) with its `code` and `data`, so that the reason
    a caller passes on (`WriteError.reason`, across processes too) still carries them."""

    def __new__(cls, text: str, code: str = "", data: dict | None = None):
        self = super().__new__(cls, text)
        self.code = code
        self.data = dict(data or {})
        return self


class BakeLimitError(WriteError, ValueError):
    """A bake refused before it starts: it would not fit in memory, or its file could not
    hold it. A `WriteError` (the output cannot be written), so that everything that reports
    a failed export reports this the same way (the export command prefixes the model's
    source, as for any failed write), and a `ValueError` (what was asked is out of range).

    The message is one line: what was asked with its figure, the limit, what lowers it.

    Attributes
    ----------
    source : str
        The model's source file (or its name).
    code : str
        What was refused, one of `BAKE_LIMIT_CODES`.
    data : dict
        The figures of the message, also attributes of the error: ``needed`` and ``limit``
        (bytes), ``limit_source``, ``cells``, ``vertices``, ``terms`` (name to bytes),
        ``largest_part`` (vertices) for too-much-memory; ``cells`` and ``max_cells`` for
        too-many-cells; ``scale``, ``scene_height``, ``low`` and ``high`` for
        scale-out-of-range; with ``step`` (degrees) and ``roll_axis`` (bool) where a grid
        lowers it, and the library's phrases of what lowers it, ``hint`` and (when the
        grid refinement's node shapes are named) ``refine_hint``.
    """

    def __init__(self, message: str, source: Optional[str] = None, code: str = "", **data: object):
        if not isinstance(message, LimitMessage):
            message = LimitMessage(message, code, data)
        super().__init__(message)
        self.source = source
        self.code = message.code
        self.data = message.data
        for name, value in self.data.items():
            setattr(self, name, value)


def _sizes(model, options):
    grid = view_grid(model, options.grid)
    N, S = grid.count, len(model.poses)
    C = N * S
    K = sum(len(p.views) for p in model.poses)
    parts = [(len(p.vertices), len(p.triangles)) for p in model.parts]
    caps = [min(options.basis.max_correctives, 2 * n, C) for n, _ in parts]
    return grid, N, S, C, K, parts, caps


def _lu_bytes(n):
    """The sparse LU of an n-vertex part's ARAP system, kept (bytes): ~12 log2(n) non-zeros a vertex."""
    return 12 * 12 * math.log2(max(n, 2)) * n


def estimate_bake_memory(model: Model, options: "BakeOptions") -> tuple[int, dict, int]:
    """The bake's peak memory, estimated from the model's sizes and the options (see the module notes).

    Parameters
    ----------
    model : toon25d.core.Model
    options : BakeOptions

    Returns
    -------
    total : int
        Bytes: the largest phase.
    terms : dict
        Name to bytes of the largest terms of that estimate (``remainder``, ``solver chunk``,
        ``systems``, ...), for messages.
    cells : int
        Cells of all poses.
    """
    grid, N, S, C, K, parts, caps = _sizes(model, options)
    P = len(parts)
    V = sum(n for n, _ in parts)
    B = min(options.chunk, N)
    T = [K + m for m in caps]

    remainder = 8 * C * V
    systems = sum(8 * n * n if n <= DENSE_LIMIT else _lu_bytes(n) for n, _ in parts) \
        + sum(200 * f + 8 * K * (4 * f + 2 * n) for n, f in parts)
    cell_arrays = 8 * C * K * P + 8 * C * (8 * P + 1) + 8 * N * K + 120 * N
    kept = remainder + systems + cell_arrays
    # Factoring: a dense inverse needs the matrix, the identity and the inverse at once; a
    # sparse LU about twice what it keeps.
    factoring = max([16 * n * n if n <= DENSE_LIMIT else _lu_bytes(n) for n, _ in parts] or [0])
    chunk = 16 * B * V + 8 * B * (K + 8 * P) + max([200 * B * f + 48 * B * n for n, f in parts] or [0])
    bases = sum(8 * C * t for t in T)
    fit = max([8 * C * n + 16 * C * t + 12 * min(C, 2 * n) ** 2 for (n, _), t in zip(parts, T)] or [0])
    file_arrays = 4 * C * (sum(T) + 12 * P)
    fidelity = max([24 * min(FIDELITY_CHUNK, N) * n for n, _ in parts] or [0])
    file_bytes = 4 * C * (14 * P + sum(T)) + sum(8 * n * (t + 1) for (n, _), t in zip(parts, T))
    nodes = 16 * grid.yaw.count * grid.pitch.count * S * V if options.refine.enabled else 0
    reused = nodes if grid.roll.count == 1 else 0
    phases = {
        "precompute": systems + factoring,
        "refine": systems + 2 * nodes + chunk,
        "solve": kept + chunk + reused,
        "basis": kept + bases + fit,
        "fidelity": kept + bases + file_arrays + fidelity,
        "write": systems + cell_arrays + bases + file_arrays + 2 * file_bytes,
    }
    phase = max(phases, key=phases.get)
    total = MARGIN * phases[phase] + OVERHEAD
    terms = {"precompute": {"systems": systems, "factoring": factoring},
             "refine": {"node shapes": 2 * nodes, "solver chunk": chunk, "systems": systems},
             "solve": {"remainder": remainder, "solver chunk": chunk, "systems": systems, "cell arrays": cell_arrays,
                       "node shapes": reused},
             "basis": {"remainder": remainder + fit, "bases": bases, "systems": systems, "cell arrays": cell_arrays},
             "fidelity": {"remainder": remainder, "bases": bases + file_arrays, "vertex errors": fidelity,
                          "systems": systems, "cell arrays": cell_arrays},
             "write": {"file": 2 * file_bytes, "bases": bases + file_arrays, "systems": systems,
                       "cell arrays": cell_arrays}}[phase]
    return int(total), {k: int(v) for k, v in terms.items()}, C


def max_refine_nodes(model: Model, options: "BakeOptions") -> Optional[int]:
    """How many (yaw, pitch) nodes the grid refinement may grow to within the memory limit, or None (no limit).

    Each node of each pose costs ``16 V`` bytes of turned-back shapes, twice while a level
    merges, and a refined grid without a roll axis is baked with them kept (the
    ``refine`` and ``solve`` phases of `estimate_bake_memory`); this divides what the
    limit leaves over the coarse bake by the larger of the two, with the estimate's margin.
    """
    try:
        limit, _ = memory_limit()
    except ValueError:
        return None
    if limit is None:
        return None
    base, _, _ = estimate_bake_memory(model, replace(options, refine=replace(options.refine, enabled=False)))
    per_node = 2 * 16 * len(model.poses) * sum(len(p.vertices) for p in model.parts) * MARGIN
    return max(0, int((limit - base) // per_node)) if per_node > 0 else None


# What lowers the grid refinement's term, in the library's terms (the data's ``refine_hint``).
REFINE_HINT = "RefineOptions(enabled=False) drops them"
_LABELS = {"remainder": "float32 remainder (8 bytes a cell and vertex)", "solver chunk": "the solver's chunk",
           "node shapes": f"the grid refinement's node shapes ({REFINE_HINT})",
           "systems": "ARAP systems", "bases": "morph weights"}


def _where(model):
    return model.source or model.name or "model"


def check_bake(model: Model, options: "BakeOptions") -> None:
    """Refuse, before anything is allocated, a bake that could not be done or written.

    Raises
    ------
    BakeLimitError
        One line: what was asked (with the figure), the limit, and what lowers it; the
        model's source is its `source`.
    """
    where = _where(model)
    height = model.height
    if options.scale is not None:
        scene = height * float(options.scale)
        lo, hi = SCENE_HEIGHT
        if not lo <= scene <= hi:
            hint = "the default scale makes it 1"
            raise BakeLimitError(
                f"scale {float(options.scale):g} makes the model {scene:.3g} scene units tall; a float32 "
                f".glb holds {lo:g} to {hi:g} (its coordinates, up to 1e4 heights, squared must stay finite and "
                f"its tolerance squared a normal float32); {hint}", where, "scale-out-of-range",
                scale=float(options.scale), scene_height=scene, low=lo, high=hi, hint=hint)

    total, terms, cells = estimate_bake_memory(model, options)
    try:
        limit, source = memory_limit()
    except ValueError as e:
        raise BakeLimitError(str(e), where, "memory-limit-setting") from None
    grid = view_grid(model, options.grid)
    step, roll_axis = float(options.grid.step), grid.roll_mode == "baked"
    if limit is not None and total > limit:
        largest = sorted(terms.items(), key=lambda kv: -kv[1])[:3]
        named = [(name, b) for name, b in largest if b > 0]
        detail = ", ".join(f"{_LABELS.get(name, name)} {format_bytes(b)}" for name, b in named)
        n_max = max(len(p.vertices) for p in model.parts)
        vertices = sum(len(p.vertices) for p in model.parts)
        by_grid = max(terms, key=terms.get) in ("remainder", "bases", "file", "cell arrays", "node shapes")
        if by_grid:
            lower = (f"a coarser grid step than {step:g}"
                     + (", no roll axis (roll 'off')" if roll_axis else "") + " or fewer vertices lowers it")
        else:
            lower = f"fewer vertices per part lowers it (the largest has {n_max:,})"
        data = dict(needed=total, limit=limit, limit_source=source, cells=cells, vertices=vertices,
                    terms=dict(named), largest_part=n_max, step=step, roll_axis=roll_axis, by_grid=by_grid, hint=lower)
        if any(name == "node shapes" for name, _ in named):
            data["refine_hint"] = REFINE_HINT
        raise BakeLimitError(
            f"the bake needs about {format_bytes(total)} ({cells:,} cells x "
            f"{vertices:,} vertices; {detail}), over the limit of "
            f"{format_bytes(limit)} ({source}); {lower}", where, "too-much-memory", **data)

    if grid.count > MAX_CELLS:
        lower = f"a coarser grid step than {step:g}" + (" or no roll axis (roll 'off')" if roll_axis else "") + " lowers it"
        raise BakeLimitError(
            f"the grid has {grid.count:,} cells per pose, over the {MAX_CELLS:,} that a glTF file's "
            f"float32 keyframe times can count; {lower}", where, "too-many-cells",
            cells=grid.count, max_cells=MAX_CELLS, step=step, roll_axis=roll_axis, hint=lower)
