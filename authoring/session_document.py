"""session_document: an edit session's state read from a source document, and the document written back.

Design notes
------------
* An entry the session did not touch keeps its original JSON (a
  ``"transform"`` stays a transform), so a saved file differs from the
  original exactly where the artist edited it; an edited entry keeps its
  keys' order. Editing a part's base-view shape changes what empty and
  transform entries mean, so the session then writes those out as vertices. A
  part's own JSON (its mesh's vertex colors, its line art) is kept as read.
* The document's keys, a view's keys and its parts stay in the order they
  were read; what the session adds (a key view, a ``base_view``) comes after.
"""
import copy
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from toon25d.core import Model, matrix_to_euler

from .edit_colors import entry_color, json_color
from .edit_state import EditPose, EditView, Entry, PartInfo

if TYPE_CHECKING:  # (for the annotations only: the session module imports this one)
    from .edit_session import EditSession


def read_document(document: dict, model: Model) -> tuple[list[PartInfo], list[EditPose]]:
    """The parts and poses of a document as the session holds them (`PartInfo`, `EditPose`).

    Parameters
    ----------
    document : dict
        The source document; its parts', views' and entries' JSON are kept (not copied) as the
        records' ``source``.
    model : toon25d.core.Model
        The same document parsed (`toon25d.core.parse_model`): the arrays come from it.

    Returns
    -------
    parts : list of PartInfo
    poses : list of EditPose
        One pose named "default" at time 0 in a document without poses.
    """
    parts = [PartInfo(p.name, p.color.copy(), float(p.depth_bias), p.triangles.copy(), src,
                      None if p.vertex_colors is None else p.vertex_colors.copy(),
                      None if p.line is None else copy.deepcopy(p.line))
             for p, src in zip(model.parts, document["parts"])]
    raw_poses = document["poses"] if model.posed else [{"name": "default", "time": 0.0, "views": document["views"]}]
    poses = []
    for pose, raw in zip(model.poses, raw_poses):
        views = []
        for view, vraw in zip(pose.views, raw["views"]):
            entries = []
            for i, part in enumerate(model.parts):
                e = vraw["parts"][part.name]
                entries.append(Entry(
                    vertices=view.shapes[i].copy(),
                    anchor=np.array(view.anchors[i], dtype=float) if "anchor" in e else None,
                    color=view.colors[i].copy() if "color" in e else None,
                    depth=float(view.depths[i]) if "depth" in e else None,
                    hidden=bool(view.hidden[i]),
                    depth_offset=float(view.depth_offsets[i]) if "depth_offset" in e else None,
                    line_width=float(view.line_widths[i]) if "line_width" in e else None,
                    mirrored=e.get("mirrored", False) is True, keys=tuple(e), source=e))
            if any(entry.hidden for entry in entries):
                # The model's colors have alpha 0 where hidden; the entry keeps the drawn color.
                for i, entry in enumerate(entries):
                    if entry.hidden and entry.color is not None:
                        e = vraw["parts"][model.parts[i].name]
                        entries[i] = replace(entry, color=entry_color(e["color"]))
            views.append(EditView(view.name, view.rotation.copy(), entries, vraw))
        poses.append(EditPose(pose.name, pose.time, views, raw if model.posed else None))
    return parts, poses


def write_document(session: "EditSession") -> dict:
    """The source document of a session's current state (untouched entries as they were read)."""
    base = session.poses[0].views[session.base_index]
    parts = []
    for i, p in enumerate(session.parts):
        if p.source is not None:
            src = copy.deepcopy(p.source)
            if float(src.get("depth_bias", 0.0)) != p.depth_bias:
                src["depth_bias"] = p.depth_bias
        else:
            src = {"name": p.name, "color": json_color(p.color), "depth_bias": p.depth_bias}
            if p.line is not None:
                src["line"] = copy.deepcopy(p.line)
        if p.source is None or base.entries[i].source is None:
            # The mesh's other keys (its vertex colors) stay as read: an edit moves vertices, not colors.
            mesh = dict(src.get("mesh", {}))
            mesh["vertices"] = base.entries[i].vertices.tolist()
            mesh["triangles"] = p.triangles.tolist()
            if "colors" not in mesh and p.vertex_colors is not None:
                mesh["colors"] = [json_color(c) for c in p.vertex_colors]
            src["mesh"] = mesh
        parts.append(src)
    views = [[_view_json(session, p, j, v) for j, v in enumerate(pose.views)]
             for p, pose in enumerate(session.poses)]
    out = {}
    # The original's keys in their order, then what the session needs that it lacked.
    for key, value in session.original.items():
        if key == "parts":
            out[key] = parts
        elif key == "views":
            out[key] = views[0]
        elif key == "poses":
            out[key] = [dict(copy.deepcopy({k: v for k, v in pose.source.items() if k != "views"}), views=vs)
                        for pose, vs in zip(session.poses, views)]
        elif key == "base_view":
            out[key] = session.base_view
        else:
            out[key] = copy.deepcopy(value)
    if "base_view" not in out and session.base_view != session.poses[0].views[0].name:
        out["base_view"] = session.base_view
    return out


def _view_json(session, p, j, v):
    """One key view's JSON: its source's keys, then its parts (each as read, or written from its entry)."""
    is_base = p == 0 and j == session.base_index
    if v.source is not None:
        out = {k: copy.deepcopy(val) for k, val in v.source.items() if k != "parts"}
        out["name"] = v.name
    else:
        yaw, pitch, roll = matrix_to_euler(v.rotation)
        out = {"name": v.name, "rotation": {"yaw": yaw, "pitch": pitch, "roll": roll}}
    entries = {}
    for i, e in enumerate(v.entries):
        if e.source is not None:
            entries[session.parts[i].name] = copy.deepcopy(e.source)
            continue
        d = {}
        if not is_base:
            d["vertices"] = e.vertices.tolist()
        if e.anchor is not None:
            d["anchor"] = [float(e.anchor[0]), float(e.anchor[1])]
        if e.color is not None:
            d["color"] = json_color(e.color)
        if e.depth is not None:
            d["depth"] = float(e.depth)
        if e.hidden:
            d["hidden"] = True
        if e.depth_offset is not None:
            d["depth_offset"] = float(e.depth_offset)
        if e.line_width is not None:
            d["line_width"] = float(e.line_width)
        if e.mirrored:
            d["mirrored"] = True
        # In the order the entry was read, then what it lacked: an edit shows as the lines it changed.
        order = ["vertices" if k == "transform" else k for k in e.keys]
        entries[session.parts[i].name] = {**{k: d[k] for k in order if k in d}, **d}
    if v.source is not None:
        # The parts in the order the view listed them (the importer puts outlines last).
        entries = {**{k: entries[k] for k in v.source["parts"] if k in entries}, **entries}
    out["parts"] = entries
    return out
