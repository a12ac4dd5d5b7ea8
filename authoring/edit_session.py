"""The editor's model: a source document held as arrays, and the edits an artist makes.

The session holds per pose, per key view, per part an `Entry` (`edit_state`); it is read
from the document and written back by `session_document`, its undo and redo are
`edit_history`'s, a vertex drag is `vertex_drag`'s and its colors `edit_colors`'.

Design notes
------------
* A fill's outline (the part whose ``line.of`` names it) is derived from the
  fill's boundary, as the importer makes it (`line_mesh`,
  `view_line_vertices`): an edit that moves the fill's vertices in a view
  puts the outline round them there in the same undo step.
* A drawing marked ``mirrored`` (the part turned over: every triangle
  clockwise) counts as flipped where a triangle is *not* clockwise.
* "Calc" (`solver`) rebuilds the core `Model` from the arrays without
  re-validating JSON and re-solves with every part's factored ARAP system
  kept unless its base shape changed. Saving validates the whole document.
* Adding a key view at a camera takes the exact solver's output there as
  the new key drawings (shapes, anchors, colors), so nothing jumps.
"""
import copy
import math
import re
from dataclasses import replace
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from toon25d.core import (FLIPPED_DRAWING, KeyView, Model, ModelError, ModelSolver, Part, Pose, Problem, SolveOptions,
                          area_centroid, estimate_anchors_3d, euler_to_matrix, matrix_to_euler, model_precompute,
                          parse_model, tol, triangle_signed_areas, validate_model)
from toon25d.core.model_names import name_problem

from .boundary_loops import boundary_loops
from .edit_colors import checked_color
from .edit_error import EditError
from .edit_history import EditHistory
from .edit_state import EditView, Entry
from .line_art import line_mesh, view_line_vertices
from .session_document import read_document, write_document

# An outline follows its fill only when re-deriving it from the fill as it is gives back its base-view
# mesh (it was made so, by the importer) to within this share of its size: the same functions on the
# same floats give the same bits, so anything past rounding is an outline made some other way.
OUTLINE_MATCH = 1e-9


class EditSession:
    """A model being edited.

    Parameters
    ----------
    document : dict
        A valid source document (``json.load`` of a ``*.toon.json``).
    source : str, optional
        Where it came from, for messages.

    Raises
    ------
    toon25d.core.ModelError
        The document is not valid.
    """

    def __init__(self, document: dict, source: str = ""):
        self.original = copy.deepcopy(document)
        model = parse_model(document, source=source)
        self.source = source
        self.name = model.name
        self.alpha = model.alpha
        self.loop, self.duration, self.posed = model.loop, model.duration, model.posed
        self.parts, self.poses = read_document(document, model)
        self.base_view = model.base_view
        self._history = EditHistory()
        self._model = None
        self._solver = None
        self._systems = {}  # part index -> (base vertices object, ArapSystem)
        self._blends = {}  # (pose, part) -> (what it was made from, ArapBlend)
        self.changes = 0  # edits since load or the last save
        self.revision = 0  # every change ever (autosaves compare it; it never goes back)

    @classmethod
    def recover(cls, document: dict, source: str = "") -> tuple["EditSession", list[str]]:
        """Open a document whose only problems are flipped drawings (an autosave of unfinished work).

        The flipped entries are read as they are, so the artist can fix them; saving stays refused
        until they are.

        Returns
        -------
        session : EditSession
        flipped : list of str
            The JSON paths of the drawings that were flipped.

        Raises
        ------
        toon25d.core.ModelError
            Any other problem.
        """
        problems = validate_model(document)
        pattern = re.compile(r"^(?:poses\[([^\]]+)\]\.)?views\[([^\]]+)\]\.parts\.([^.]+)\.vertices$")
        flips, other = [], []
        for prob in problems:
            m = pattern.match(prob.path)
            if m and prob.code in FLIPPED_DRAWING:
                flips.append((m.groups(), prob.path))
            else:
                other.append(prob)
        if other or not flips:
            return cls(document, source), []
        patched = copy.deepcopy(document)
        raw = {}
        for (pose_key, view_key, part), _path in flips:
            entry = _find_entry(patched, pose_key, view_key, part)
            if entry is None or "vertices" not in entry:
                return cls(document, source), []
            keys = tuple(entry)
            # A drawing marked mirrored is read without its mark too (else its base shape would be refused).
            mirrored = entry.pop("mirrored", False) is True
            raw[(pose_key, view_key, part)] = (np.array(entry.pop("vertices"), dtype=float), mirrored, keys)
        session = cls(patched, source)
        session.original = copy.deepcopy(document)
        for (pose_key, view_key, part), (vertices, mirrored, keys) in raw.items():
            p = _pick_index([q.name for q in session.poses], pose_key) if pose_key is not None else 0
            j = _pick_index([v.name for v in session.poses[p].views], view_key)
            i = session.part_index(part)
            e = session.poses[p].views[j].entries[i]
            session.poses[p].views[j].entries[i] = replace(e, vertices=vertices, mirrored=mirrored, keys=keys,
                                                           source=None)
        session._changed()
        return session, [path for _, path in flips]

    # -- queries ---------------------------------------------------------------------

    @property
    def base_index(self) -> int:
        """Index of the base view in the first pose."""
        return [v.name for v in self.poses[0].views].index(self.base_view)

    def entry(self, pose: int, view: int, part: int) -> Entry:
        return self.poses[pose].views[view].entries[part]

    def part_index(self, name: str) -> int:
        return [p.name for p in self.parts].index(name)

    def view_index(self, pose: int, name: str) -> int:
        names = [v.name for v in self.poses[pose].views]
        if name not in names:
            raise EditError(f"no key view named {name!r} in pose {self.poses[pose].name!r} (views: {', '.join(names)})")
        return names.index(name)

    def key_view_at(self, pose: int, rotation: ArrayLike) -> Optional[int]:
        """Index of the key view of `pose` at this rotation (within the solver's key-view tolerance), or None."""
        for j, v in enumerate(self.poses[pose].views):
            if np.linalg.norm(np.asarray(rotation) - v.rotation) < tol.key_view * 100:
                return j
        return None

    def anchor_of(self, pose: int, view: int, part: int) -> np.ndarray:
        """The 2D anchor the solver uses for a part in a key view: given, or the area centroid."""
        e = self.entry(pose, view, part)
        return e.anchor if e.anchor is not None else area_centroid(e.vertices, self.parts[part].triangles)

    def color_of(self, pose: int, view: int, part: int) -> np.ndarray:
        """The straight-alpha sRGB color of a part in a key view (the drawn color, even where hidden)."""
        e = self.entry(pose, view, part)
        return e.color if e.color is not None else self.parts[part].color

    def model(self) -> Model:
        """The current state as a core `Model` (cached until the next edit)."""
        if self._model is None:
            self._model = self._build_model()
        return self._model

    def flipped(self) -> list[tuple[int, int, int, int]]:
        """Every (pose, view, part, triangle) whose drawing is flipped (clockwise or flat) now.

        Returns
        -------
        found : list of (int, int, int, int)
            The first flipped triangle of each flipped entry.
        """
        out = []
        for p, pose in enumerate(self.poses):
            for j, v in enumerate(pose.views):
                for i in range(len(v.entries)):
                    bad = self.flipped_triangles(p, j, i)
                    if len(bad):
                        out.append((p, j, i, int(bad[0])))
        return out

    def flipped_triangles(self, pose: int, view: int, part: int, vertices: Optional[ArrayLike] = None) -> np.ndarray:
        """The triangles of a part's drawing in a key view that face the wrong way.

        Counter-clockwise is right, but in a drawing marked mirrored (the part turned
        over), where every triangle is clockwise; a flat triangle is always wrong.

        Parameters
        ----------
        pose, view, part : int
        vertices : (n, 2) array, optional
            A drawing to check instead of the entry's (a drag's result, say).

        Returns
        -------
        flipped : (k,) int array
        """
        e = self.entry(pose, view, part)
        areas = triangle_signed_areas(e.vertices if vertices is None else vertices, self.parts[part].triangles)
        return np.flatnonzero(areas >= 0) if e.mirrored else np.flatnonzero(areas <= 0)

    def solver(self) -> ModelSolver:
        """The exact solver of the current state ("Calc"), reusing the factored systems of unchanged parts.

        Raises
        ------
        EditError
            A key drawing is flipped (the solver needs every triangle counter-clockwise); the
            message names the first one.
        """
        if self._solver is None:
            bad = self.flipped()
            if bad:
                p, j, i, f = bad[0]
                where = (f"poses[{self.poses[p].name}]." if self.posed else "") + \
                    f"views[{self.poses[p].views[j].name}].parts.{self.parts[i].name}"
                more = f" (and {len(bad) - 1} more drawings)" if len(bad) > 1 else ""
                what = ("is not turned over like the rest of this mirrored drawing"
                        if self.entry(p, j, i).mirrored else "is flipped")
                raise EditError(f"{where}: triangle {f} {what}, so Calc cannot solve{more}: undo, or drag it back")
            model = self.model()
            base = self.poses[0].views[self.base_index]
            systems = []
            for i in range(len(self.parts)):
                got = self._systems.get(i)
                systems.append(got[1] if got is not None and got[0] is base.entries[i].vertices else None)
            # A part's decomposed key shapes stay valid while its system and its key drawings (the same
            # entry objects, in the same views) do: an edit replaces one entry.
            keys = [[(systems[i] is not None, tuple(id(v.entries[i]) for v in pose.views),
                      tuple(id(v.rotation) for v in pose.views)) for i in range(len(self.parts))]
                    for pose in self.poses]
            blends = [[self._blends[(p, i)][1] if self._blends.get((p, i), (None,))[0] == keys[p][i]
                       and keys[p][i][0] else None for i in range(len(self.parts))] for p in range(len(self.poses))]
            # Sparse LU for the editor: one view a Calc needs no explicit inverse, and a small dense
            # Cholesky through a multi-threaded BLAS was measured at 0.3 s on a busy 2-core machine.
            self._solver = model_precompute(model, SolveOptions(arap_method="sparse"), systems=systems, blends=blends)
            self._systems = {i: (base.entries[i].vertices, s) for i, s in enumerate(self._solver.systems)}
            self._blends = {(p, i): ((True,) + keys[p][i][1:], pose.blends[i])
                            for p, pose in enumerate(self._solver.poses) for i in range(len(self.parts))}
        return self._solver

    def _build_model(self):
        parts = []
        base = self.poses[0].views[self.base_index]
        for i, p in enumerate(self.parts):
            parts.append(Part(p.name, p.color, p.depth_bias, base.entries[i].vertices, p.triangles,
                              vertex_colors=p.vertex_colors, line=p.line))
        poses = []
        for pose in self.poses:
            views = []
            for v in pose.views:
                yaw, pitch, roll = matrix_to_euler(v.rotation)
                anchors, colors, depths, hidden = [], [], [], []
                for i, e in enumerate(v.entries):
                    anchors.append(e.anchor if e.anchor is not None else area_centroid(e.vertices, self.parts[i].triangles))
                    c = (e.color if e.color is not None else self.parts[i].color).copy()
                    if e.hidden:
                        c[3] = 0.0
                    colors.append(c)
                    depths.append(np.nan if e.depth is None else e.depth)
                    hidden.append(e.hidden)
                # As the source reader gives them: NaN where no line width, 0 where no depth offset.
                widths = np.array([np.nan if e.line_width is None else e.line_width for e in v.entries])
                offsets = np.array([0.0 if e.depth_offset is None else e.depth_offset for e in v.entries])
                views.append(KeyView(v.name, v.rotation, yaw, pitch, roll, [e.vertices for e in v.entries],
                                     np.array(anchors), np.array(colors), np.array(depths), np.array(hidden),
                                     line_widths=widths, depth_offsets=offsets))
            poses.append(Pose(pose.name, pose.time, views))
        return Model(name=self.name, alpha=self.alpha, parts=parts, poses=poses, base_view=self.base_view,
                     loop=self.loop, duration=self.duration, posed=self.posed, source=self.source)

    # -- the undo stack ----------------------------------------------------------------

    def _get(self, kind, key):
        if kind == "entry":
            p, j, i = key
            return self.poses[p].views[j].entries[i]
        if kind == "part":
            return self.parts[key]
        if kind == "views":
            return [copy.copy(v) for v in self.poses[key].views]
        if kind == "base_view":
            return self.base_view
        raise KeyError(kind)

    def _set(self, kind, key, value):
        if kind == "entry":
            p, j, i = key
            self.poses[p].views[j].entries[i] = value
        elif kind == "part":
            self.parts[key] = value
        elif kind == "views":
            self.poses[key].views = [copy.copy(v) for v in value]
        elif kind == "base_view":
            self.base_view = value

    def _edit(self, name, changes):
        """Apply ``[(kind, key, new value)]`` as one undoable step."""
        restore = [(kind, key, self._get(kind, key)) for kind, key, _ in changes]
        for kind, key, value in changes:
            self._set(kind, key, value)
        self._history.record(name, restore)
        self._changed()

    def _changed(self):
        self._model = None
        self._solver = None
        self.changes += 1
        self.revision += 1

    def undo(self) -> Optional[str]:
        """Undo the last edit; returns its name, or None when there is nothing to undo."""
        if not self._history.can_undo:
            return None
        name = self._history.undo(self._get, self._set)
        self._changed()
        return name

    def redo(self) -> Optional[str]:
        """Redo the last undone edit; returns its name, or None."""
        if not self._history.can_redo:
            return None
        name = self._history.redo(self._set)
        self._changed()
        return name

    @property
    def can_undo(self) -> bool:
        return self._history.can_undo

    @property
    def can_redo(self) -> bool:
        return self._history.can_redo

    # -- edits --------------------------------------------------------------------------

    def set_vertices(self, pose: int, view: int, part: int, vertices: ArrayLike, name: str = "edit shape") -> None:
        """Replace a part's vertices in one key view (a finished drag, say)."""
        vertices = np.array(vertices, dtype=float)
        e = self.entry(pose, view, part)
        if vertices.shape != e.vertices.shape or not np.all(np.isfinite(vertices)):
            raise EditError(f"{name}: expected {e.vertices.shape[0]} finite points")
        new = replace(e, vertices=vertices, source=None)
        changes = [("entry", (pose, view, part), new)]
        if pose == 0 and view == self.base_index:
            changes += self._base_dependents(part)
        self._edit(name, changes + self._follow_outlines(pose, view, part, new))

    def _base_dependents(self, part):
        """Entries whose JSON means "relative to the base shape": written out as vertices once it changes."""
        out = []
        for p, pose in enumerate(self.poses):
            for j, v in enumerate(pose.views):
                e = v.entries[part]
                if (p, j) != (0, self.base_index) and e.source is not None and "vertices" not in e.source:
                    out.append(("entry", (p, j, part), replace(e, source=None)))
        return out

    def transform_part(self, pose: int, view: int, part: int, translate: ArrayLike = (0.0, 0.0), rotate: float = 0.0,
                       scale: float = 1.0) -> None:
        """Move, turn (degrees, counter-clockwise) and scale a whole part about its anchor in one key view.

        Raises
        ------
        EditError
            A scale that is not positive.
        """
        if not (math.isfinite(scale) and scale > 0):
            raise EditError(f"transform part: the scale must be a positive number, got {scale}")
        e = self.entry(pose, view, part)
        center = self.anchor_of(pose, view, part)
        a = math.radians(rotate)
        R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        moved = center + np.asarray(translate, dtype=float) + scale * (e.vertices - center) @ R.T
        new = replace(e, vertices=moved, anchor=None if e.anchor is None else e.anchor + np.asarray(translate, dtype=float),
                      source=None)
        changes = [("entry", (pose, view, part), new)]
        if pose == 0 and view == self.base_index:
            changes += self._base_dependents(part)
        self._edit("transform part", changes + self._follow_outlines(pose, view, part, new))

    def outlines_of(self, part: int) -> list[int]:
        """The indices of the outline parts of fill part `part` (whose ``line.of`` names it)."""
        name = self.parts[part].name
        return [o for o, info in enumerate(self.parts) if info.line is not None and info.line.get("of") == name]

    def _follow_outlines(self, pose, view, part, fill, entries=None):
        """The changes that put fill part `part`'s outlines round its new drawing `fill` in one key view.

        Each outline is derived from the fill's boundary loops as the importer derives it
        (`line_mesh` in the base view, `view_line_vertices` in the others, with this view's
        line width, turned over where the fill is); its anchor follows the fill's where it was
        the fill's. An outline that
        re-deriving from the fill as it is now does not give back (made some other way, or
        edited on its own in the base view) is left as it is.

        Parameters
        ----------
        pose, view, part : int
        fill : Entry
            The fill's new entry there.
        entries : list of Entry, optional
            The view's entries before the edit (a view being added); default the session's.

        Returns
        -------
        changes : list of (kind, key, value)
        """
        outlines = self.outlines_of(part)
        if not outlines:
            return []
        entries = self.poses[pose].views[view].entries if entries is None else entries
        is_base = pose == 0 and view == self.base_index
        base = self.poses[0].views[self.base_index]
        triangles = self.parts[part].triangles
        loops = boundary_loops(triangles)
        old_base = base.entries[part].vertices
        new_base = fill.vertices if is_base else old_base
        old = entries[part]
        old_anchor = old.anchor if old.anchor is not None else area_centroid(old.vertices, triangles)
        new_anchor = fill.anchor if fill.anchor is not None else area_centroid(fill.vertices, triangles)
        changes = []
        for o in outlines:
            line, mesh = self.parts[o].line, base.entries[o].vertices
            stroke = (float(line["width"]), line["join"], "butt", float(line["miter_limit"]))
            made, made_triangles, scale = line_mesh([old_base[k] for k in loops], True, *stroke)
            size = float(np.ptp(mesh, axis=0).max()) if len(mesh) else 0.0
            if made.shape != mesh.shape or not np.array_equal(made_triangles, self.parts[o].triangles) or \
                    np.abs(made - mesh).max() > OUTLINE_MATCH * size:
                continue
            e = entries[o]
            if is_base:
                vertices, _, _ = line_mesh([new_base[k] for k in loops], True, *stroke)
            else:
                width = stroke[0] if e.line_width is None else e.line_width
                # A fill turned over turns its outline over with it (every triangle clockwise), as the importer does.
                vertices = view_line_vertices([fill.vertices[k] for k in loops], True, width, made_triangles,
                                              stroke[1], stroke[2], stroke[3], scale,
                                              -1.0 if fill.mirrored else 1.0)
            anchor = e.anchor
            if anchor is not None and np.abs(anchor - old_anchor).max() <= OUTLINE_MATCH * size:
                anchor = new_anchor.copy()
            changes.append(("entry", (pose, view, o), replace(e, vertices=vertices, anchor=anchor,
                                                              mirrored=fill.mirrored, source=None)))
            if is_base:
                changes += self._base_dependents(o)
        return changes

    def set_anchor(self, pose: int, view: int, part: int, anchor: Optional[ArrayLike]) -> None:
        """Give a part's anchor in one key view (None: back to the area centroid)."""
        e = self.entry(pose, view, part)
        value = None if anchor is None else np.array(anchor, dtype=float)
        self._edit("move anchor", [("entry", (pose, view, part), replace(e, anchor=value, source=None))])

    def set_color(self, pose: int, view: int, part: int, color: Optional[ArrayLike]) -> None:
        """A part's sRGB straight-alpha color in one key view (None: the part's own color)."""
        e = self.entry(pose, view, part)
        value = None if color is None else checked_color(color)
        self._edit("color", [("entry", (pose, view, part), replace(e, color=value, source=None))])

    def set_hidden(self, pose: int, view: int, part: int, hidden: bool) -> None:
        e = self.entry(pose, view, part)
        self._edit("hide" if hidden else "show", [("entry", (pose, view, part), replace(e, hidden=bool(hidden),
                                                                                         source=None))])

    def set_depth_bias(self, part: int, value: float) -> None:
        value = float(value)
        if not math.isfinite(value):
            raise EditError(f"depth bias: expected a finite number, got {value}")
        # The part's JSON stays (its mesh colors, its line art): `document` writes the new bias into it.
        self._edit("depth bias", [("part", part, replace(self.parts[part], depth_bias=value))])

    def add_key_view(self, pose: int, yaw: float, pitch: float, roll: float, name: Optional[str] = None) -> int:
        """Add a key view at a camera, drawn as the exact solver shows it there (nothing jumps).

        Returns
        -------
        index : int
            The new view's index in its pose.

        Raises
        ------
        EditError
            The camera is already a key view, or the name is taken, or a part that turns over
            between the key views (drawn mirrored in one) is edge-on here: some of its triangles
            turned, some not, a drawing no key view can hold.
        """
        R = euler_to_matrix(yaw, pitch, roll)
        views = self.poses[pose].views
        for v in views:
            if np.linalg.norm(R - v.rotation) < tol.same_rotation:
                raise EditError(f"add key view: the camera is at key view {v.name!r} already")
        names = {v.name for v in views}
        if name is None:
            k = len(views)
            while f"key{k}" in names:
                k += 1
            name = f"key{k}"
        _check_view_name("add key view", name, names, self.posed)
        solver = self.solver()
        sol = solver.evaluate(R[None], time=self.poses[pose].time)
        # This pose's key-view weights here: the depth offsets and line widths blend with them.
        start = sum(len(q.views) for q in self.poses[:pose])
        weights = sol.weights[0, start:start + len(views)]
        entries, edge_on = [], []
        # With depth offsets the solver blends the key views' depths (core.solve.stacked_depths): the new view
        # keeps the depth shown here when its offset is that depth less its 3D anchor's, anchors estimated
        # with the new view among the key views.
        pose_solver = solver.poses[pose]
        anchors_after = estimate_anchors_3d(np.concatenate([pose_solver.key_rotations, R[None]]),
                                            np.concatenate([pose_solver.key_anchors, sol.anchors[:1]]))
        anchor_depth_here = R[2] @ anchors_after.T
        for i, part in enumerate(self.parts):
            # What the solver shows here becomes the drawing: placed shape, its anchor, its color.
            color = np.clip(sol.colors[0, i], 0.0, 1.0)
            depth = None
            if any(v.entries[i].depth is not None for v in views):
                depth = float(sol.depths[0, i] - part.depth_bias)
            offset = None
            if depth is None and any(v.entries[i].depth_offset is not None for v in views):
                offset = float(sol.depths[0, i] - part.depth_bias - anchor_depth_here[i])
            width = None
            if part.line is not None and any(v.entries[i].line_width is not None for v in views):
                own = float(part.line["width"])
                width = float(weights @ [own if v.entries[i].line_width is None else v.entries[i].line_width
                                         for v in views])
            shape = np.array(sol.shapes[i][0])
            # A part the solver shows turned over here (every triangle clockwise) is drawn mirrored.
            clockwise = triangle_signed_areas(shape, part.triangles) < 0
            mirrored = bool(np.all(clockwise))
            if clockwise.any() and not mirrored and any(v.entries[i].mirrored for v in views):
                edge_on.append(f"{part.name!r} ({int(clockwise.sum())} of {len(clockwise)} triangles turned)")
            entries.append(Entry(vertices=shape, anchor=np.array(sol.anchors[0, i]), color=color, depth=depth,
                                 depth_offset=offset, line_width=width, mirrored=mirrored))
        if edge_on:
            raise EditError(f"add key view: {', '.join(edge_on)} turn{'s' if len(edge_on) == 1 else ''} over here, "
                            f"edge-on between the views that draw {'it' if len(edge_on) == 1 else 'them'} as drawn "
                            "and mirrored: add the key view a few degrees away")
        # Outlines round their fills' new drawings, as in the views the importer made.
        for i in range(len(self.parts)):
            for _, (_, _, o), outline in self._follow_outlines(pose, len(views), i, entries[i], entries):
                entries[o] = outline
        new = EditView(name, R, entries)
        self._edit("add key view", [("views", pose, views + [new])])
        return len(views)

    def delete_key_view(self, pose: int, view: int) -> None:
        views = self.poses[pose].views
        if pose == 0 and view == self.base_index:
            raise EditError(f"delete key view: {views[view].name!r} is the base view (its drawing is the parts' mesh)")
        if len(views) == 1:
            raise EditError("delete key view: a pose needs one key view at least")
        self._edit("delete key view", [("views", pose, views[:view] + views[view + 1:])])

    def rename_key_view(self, pose: int, view: int, name: str) -> None:
        views = self.poses[pose].views
        _check_view_name("rename key view", name, {v.name for k, v in enumerate(views) if k != view}, self.posed)
        renamed = [copy.copy(v) for v in views]
        renamed[view].name = name
        changes = [("views", pose, renamed)]
        if pose == 0 and view == self.base_index:
            changes.append(("base_view", None, name))
        self._edit("rename key view", changes)

    # -- the document ------------------------------------------------------------------

    def document(self) -> dict:
        """The source document of the current state (untouched entries as they were read: `write_document`)."""
        return write_document(self)

    def validate(self) -> list[Problem]:
        """Every located problem of the current document (empty when it can be saved).

        Returns
        -------
        problems : list of toon25d.core.Problem
        """
        return validate_model(self.document())

    def check(self) -> None:
        """Raise `ModelError` with every problem of the current document, if any."""
        problems = self.validate()
        if problems:
            raise ModelError(problems, source=self.source or None)


def _pick_index(names, key):
    return names.index(key) if key in names else int(key)


def _find_entry(document, pose_key, view_key, part):
    views = document["views"] if pose_key is None else next(
        (p["views"] for k, p in enumerate(document["poses"]) if p.get("name") == pose_key or str(k) == pose_key), [])
    for k, v in enumerate(views):
        if v.get("name") == view_key or str(k) == view_key:
            return v["parts"].get(part)
    return None


def _check_view_name(what, name, taken, posed):
    """A key view's name: not empty, one the source reader accepts (no spaces, no '=', no leading '#',
    not 'pose' outside a pose: what a drawing's layer label can carry back), not taken."""
    if not isinstance(name, str) or not name.strip():
        raise EditError(f"{what}: the name is empty")
    if any(ch.isspace() for ch in name):
        raise EditError(f"{what}: {name!r} has a space (a drawing's layer label puts angles after the name); "
                        "use _ instead")
    problem = name_problem(name, "view", top_level=not posed)
    if problem is not None:
        raise EditError(f"{what}: {problem}")
    if name in taken:
        raise EditError(f"{what}: {name!r} is taken")

