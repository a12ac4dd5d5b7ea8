"""A shape's outlines: its subpaths flattened to dense y-up points with node marks.

Curves are flattened finely (a step of 1/300 of the shape's size, at least
8 points a segment); the path's nodes are kept as marks, because outlines
are matched node to node across views. The points are counted against the
limits before any curve is flattened.
"""
import math
from typing import TYPE_CHECKING, Optional

import numpy as np
import svgelements as se

from .svg_limits import MAX_COORDINATE, MAX_DRAWING_POINTS, MAX_PART_LOOPS, MAX_PART_POINTS

if TYPE_CHECKING:  # for the hints only: read_svg imports this module
    from .read_svg import _Reader


def outline_loops(shape: se.Shape, matrix: se.Matrix, where: str, line: Optional[int], r: "_Reader",
                  allow_open: bool = False) -> Optional[list[tuple]]:
    """Closed subpaths as dense y-up points (user units) with node marks.

    With `allow_open` (a line part), open subpaths too, each entry then
    ``(points, nodes, closed)``.
    """
    path = se.Path(shape)
    path.transform = se.Matrix(matrix)
    path = abs(path)  # abs() applies the transform
    segments = list(path)
    if not segments:
        r.problem(where, "the shape has no outline", line)
        return None
    box = path.bbox()
    size = max(box[2] - box[0], box[3] - box[1]) if box else 0.0
    if box and not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in box):
        r.problem(where, f"coordinates out of range (over {MAX_COORDINATE:g} page units, or not finite)", line)
        return None
    if not size > 0:
        r.problem(where, "the shape has no area (zero size)", line)
        return None
    moves = sum(1 for seg in segments if isinstance(seg, se.Move))
    if moves > MAX_PART_LOOPS:
        r.problem(where, f"{moves:,} subpaths (outlines and holes) in one part, over the limit of "
                         f"{MAX_PART_LOOPS:,} (hint: split the part, or join its pieces, e.g. Inkscape's "
                         "Path > Union)", line)
        return None
    step = size / 300.0
    # How many points each curve flattens to, all counted before any is made (a path of many
    # curves, or of curves much longer than the shape is wide, asks for millions).
    counts = []
    for seg in segments:
        if isinstance(seg, (se.Move, se.Close, se.Line)):
            counts.append(1)
            continue
        est = _rough_length(seg)
        if not math.isfinite(est):
            r.problem(where, "a curve or arc of the outline has no finite points (an arc radius or a control point "
                             "too large?): redraw it", line)
            return None
        counts.append(max(8, min(2000, int(math.ceil(est / step)))))
    total = sum(counts)
    if total > MAX_PART_POINTS:
        r.problem(where, f"the outline's curves flatten to {total:,} points, over the limit of {MAX_PART_POINTS:,} "
                         "for one part (hint: Inkscape's Path > Simplify)", line)
        return None
    r.points += total
    if r.points > MAX_DRAWING_POINTS:
        r.problem(where, f"the outlines of the parts up to here flatten to over {MAX_DRAWING_POINTS:,} points, the "
                         "limit for a drawing (hint: Path > Simplify, or fewer views or parts)", line)
        return None
    loops, points, nodes, start = [], [], [], None
    closed_flags = []

    def finish(closed):
        if not points:
            return
        p = np.array(points)
        n = np.array(nodes)
        # A closing point on top of the first is the same node.
        if len(p) > 1 and np.linalg.norm(p[-1] - p[0]) <= 1e-9 * size:
            p, n = p[:-1], n[:-1]
            closed = True
        keep = np.ones(len(p), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-12 * size
        loops.append((p[keep], n[keep]))
        closed_flags.append(closed)

    for seg, count in zip(segments, counts):
        if isinstance(seg, se.Move):
            finish(False)
            points, nodes = [], []
            start = seg.end
            points.append((start.x, -start.y))
            nodes.append(True)
        elif isinstance(seg, se.Close):
            finish(True)
            points, nodes = [], []
        elif isinstance(seg, se.Line):
            points.append((seg.end.x, -seg.end.y))
            nodes.append(True)
        else:
            t = np.linspace(0.0, 1.0, count + 1)[1:]
            pts = np.asarray(seg.npoint(t), dtype=float)
            if not np.all(np.isfinite(pts)):
                r.problem(where, "a curve or arc of the outline has no finite points (an arc radius or a control "
                                 "point too large?): redraw it", line)
                return None
            for k, (x, y) in enumerate(pts):
                points.append((x, -y))
                nodes.append(k == len(pts) - 1)
    finish(False)
    good = []
    for (p, n), closed in zip(loops, closed_flags):
        if allow_open:
            if len(p) >= (3 if closed else 2):
                n = n.copy()
                n[0] = True
                if not closed:
                    n[-1] = True
                good.append((p, n, closed))
            continue
        if not closed:
            r.problem(where, "an open path: every outline of a part must be closed (hint: close it with 'z', "
                             "Inkscape: Path > Join, or draw the last node on the first)", line)
            return None
        if len(p) < 3:
            continue
        good.append((p, n))
    if not good:
        r.problem(where, "the line has no length" if allow_open else "the shape has no closed outline with an area",
                  line)
        return None
    return good


def _rough_length(seg):
    t = np.linspace(0.0, 1.0, 9)
    pts = np.asarray(seg.npoint(t), dtype=float)
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
