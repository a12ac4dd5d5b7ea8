"""A drawing (SVG) into a validated model: read, mesh, match, validate; nothing written."""
import os
import re
import time
from dataclasses import dataclass, field
from typing import Optional, Union

from toon25d.core import validate_model
from toon25d.core.read_model import parse_model

from .drawing_to_document import ImportOptions, convert_drawing, outline_distance
from .errors import DrawingError, DrawingProblem
from .read_svg import read_svg, read_svg_file


@dataclass
class ImportResult:
    """What `import_drawing` made.

    Attributes
    ----------
    document : dict
        The source-format document (what ``toon25d import`` writes).
    model : toon25d.core.Model
    warnings : list of str
    outline_distance : float
        Largest distance between a drawn outline and its mesh's boundary, as a fraction of the height.
    inferred : list of (view, part)
        Parts missing from a view, hidden there with an inferred shape and anchor.
    seconds : float
    """

    document: dict
    model: object
    warnings: list = field(default_factory=list)
    outline_distance: float = 0.0
    inferred: list = field(default_factory=list)
    seconds: float = 0.0

    def summary(self, source: Union[str, os.PathLike], output: Optional[Union[str, os.PathLike]] = None) -> str:
        """One line of what was made (parts, views, poses, triangles, outline distance, time), as the import command prints it."""
        m = self.model
        views = sum(len(p.views) for p in m.poses)
        triangles = sum(len(p.triangles) for p in m.parts)
        head = f"{source} -> {output}: " if output else f"{source}: "
        return (f"{head}{len(m.parts)} parts, {views} views, {len(m.poses)} pose{'s' if len(m.poses) != 1 else ''}, "
                f"{triangles} triangles, outline distance max {100 * self.outline_distance:.3f}% of the height, "
                f"{self.seconds:.2f} s")


def import_drawing(source: Union[str, os.PathLike, bytes], options: Optional[ImportOptions] = None) -> ImportResult:
    """Import an SVG drawing as a model.

    Parameters
    ----------
    source : str, os.PathLike or bytes
        The drawing's path, or its contents.
    options : ImportOptions, optional

    Returns
    -------
    result : ImportResult

    Raises
    ------
    DrawingError
        With every located problem (file, view, element, line).
    """
    t0 = time.perf_counter()
    options = ImportOptions() if options is None else options
    drawing = read_svg(source) if isinstance(source, bytes) else read_svg_file(source)
    if drawing.problems:
        raise DrawingError(drawing.problems, drawing.warnings)
    conversion = convert_drawing(drawing, options)
    document, geometry, drawing = conversion.document, conversion.geometry, conversion.drawing
    if conversion.problems:
        raise DrawingError(conversion.problems, drawing.warnings)
    found = validate_model(document)
    if found:
        raise DrawingError([_locate(drawing, p) for p in found], drawing.warnings)
    model = parse_model(document, source=drawing.source)
    distance = outline_distance(geometry, model.height)
    return ImportResult(document=document, model=model, warnings=list(drawing.warnings), outline_distance=distance,
                        inferred=list(drawing.inferred), seconds=time.perf_counter() - t0)


def _locate(drawing, problem):
    """A validator problem (a JSON path) as a problem of the drawing's element."""
    path = problem.path
    m = re.match(r"(?:poses\[([^\]]+)\]\.)?views\[([^\]]+)\](?:\.parts\.([^.\[]+))?", path)
    if m:
        pose_key, view_key, part_name = m.groups()
        poses = drawing.poses
        pose = _pick(poses, pose_key) if pose_key is not None else poses[0]
        view = _pick(pose.views, view_key) if pose is not None else None
        if view is not None:
            where = (f"pose {pose.name!r} > " if drawing.posed else "") + f"view {view.name!r}"
            line = view.line
            if part_name is not None:
                where += f" > part {part_name!r}"
                part = next((p for p in view.parts if p.name == part_name), None)
                line = part.line if part is not None else line
            return DrawingProblem(drawing.source, where, problem.message, line)
    m = re.match(r"parts\[([^\]]+)\]\.mesh\b", path)
    if m and drawing.poses and drawing.poses[0].views:
        # The mesh is the base view's shape (the first view, or data-toon25d-base): its kept
        # data-toon25d-mesh, or the mesher's.
        views = drawing.poses[0].views
        base = next((v for v in views if v.name == drawing.root.get("base")), views[0])
        part = _pick(base.parts, m.group(1))
        if part is not None:
            where = (f"pose {drawing.poses[0].name!r} > " if drawing.posed else "") + \
                f"view {base.name!r} > part {part.name!r}"
            return DrawingProblem(drawing.source, where, f"{path[m.end() - len('mesh'):]}: {problem.message} "
                                  f"(hint: a data-toon25d-mesh kept on this element is out of date: delete "
                                  f"the attribute and the part is meshed anew)", part.line)
    return DrawingProblem(drawing.source, "", str(problem))


def _pick(items, key):
    for item in items:
        if item.name == key:
            return item
    if key.isdigit() and int(key) < len(items):
        return items[int(key)]
    return None
