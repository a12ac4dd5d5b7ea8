"""grid_extension: the root extension `TOON25D_view_grid` (docs/file-format.md section 4).

Its JSON schema is `TOON25D_view_grid.schema.json` next to this file; `tests/test_export_file.py`
checks every exported file against it.
"""
import json
from importlib import resources

import toon25d

from .bake import Bake

NAME = "TOON25D_view_grid"
VERSION = 1
EULER_ORDER = "Rz*Rx*Ry"
CELL_ORDER = ["yaw", "pitch", "roll"]
CELL_DURATION = 1.0
SAMPLE_OFFSET = 0.5


def _num(x, digits=9):
    """A JSON number with `digits` significant digits (short, exact enough, deterministic)."""
    return float(f"{float(x):.{digits}g}")


def _vec(v, digits=9):
    return [_num(x, digits) for x in v]


def grid_extension(bake: Bake, indices: dict) -> dict:
    """The extension object for a bake.

    Parameters
    ----------
    bake : toon25d.exporter.bake.Bake
    indices : dict
        Where the writer put things: ``root``, ``camera``, ``animations`` (per pose),
        ``view_weights`` and ``colors`` (accessor per pose), ``nodes``, ``meshes``,
        ``materials`` (per part).
    """
    grid, model = bake.grid, bake.model
    return {
        "version": VERSION,
        "generator": f"toon25d {toon25d.__version__}",
        "model": model.name,
        "modelScale": _num(bake.scale),
        "height": _num(bake.height),
        "eulerOrder": EULER_ORDER,
        "axes": {axis.name: axis.as_json() for axis in grid.axes},
        "cellOrder": list(CELL_ORDER),
        "cellCount": int(grid.count),
        "cellDuration": CELL_DURATION,
        "sampleOffset": SAMPLE_OFFSET,
        "rollMode": grid.roll_mode,
        "alpha": _num(model.alpha),
        "weighting": "frobenius",
        "hiddenAlpha": _num(bake.options.hidden_alpha),
        "layering": _layering(bake.options.layering, bake.height),
        "colorSpace": "sRGB",
        "root": indices["root"],
        "camera": indices["camera"],
        "baseView": bake.base["name"],
        "keyViews": [{"name": k.name, "pose": k.pose, "yaw": _num(k.yaw), "pitch": _num(k.pitch), "roll": _num(k.roll),
                      "target": k.target} for k in bake.key_views],
        "poses": [{"name": p.name, "time": _num(p.time), "animation": indices["animations"][i],
                   "viewWeights": indices["view_weights"][i], "colors": indices["colors"][i]}
                  for i, p in enumerate(bake.poses)],
        "loop": bool(model.loop),
        "duration": _num(model.duration),
        "parts": [{
            "name": part.name,
            "node": indices["nodes"][i],
            "mesh": indices["meshes"][i],
            "material": indices["materials"][i],
            "anchors3d": [_vec(a) for a in part.anchors3d],
            "distortions": [_vec(d) for d in part.distortions],
            "depthBias": _num(part.depth_bias),
            "keyTargets": part.key_targets,
            "correctives": part.correctives,
            "colorAnimated": part.color_varies,
            "fidelity": {"maxError": _num(part.fidelity["maxError"], 4), "meanError": _num(part.fidelity["meanError"], 4),
                         "keyOnlyMaxError": _num(part.fidelity["keyOnlyMaxError"], 4)},
        } for i, part in enumerate(bake.parts)],
        "fidelity": _fidelity(bake.fidelity),
    }


def load_schema() -> dict:
    """The extension's JSON schema (package data)."""
    text = resources.files("toon25d.exporter").joinpath(f"{NAME}.schema.json").read_text(encoding="utf-8")
    return json.loads(text)


def _layering(options, height):
    """The file's layering record: mode and spacing (scene units); "depth" mode adds its least gap."""
    out = {"mode": options.mode, "spacing": _num(options.spacing * height)}
    if options.mode == "depth":
        out["minGap"] = _num(options.min_gap * options.spacing * height)
    return out


def _fidelity(f):
    """The file's fidelity record; `betweenCells` when the bake checked smooth mode."""
    out = {"tolerance": _num(f["tolerance"]), "maxError": _num(f["maxError"], 4), "meanError": _num(f["meanError"], 4),
           "cells": int(f["cells"])}
    b = f.get("betweenCells")
    if b is not None:
        out["betweenCells"] = {"views": b["views"], "maxError": _num(b["maxError"], 4), "p95Error": _num(b["p95Error"], 4),
                               "worstView": _vec(b["worstView"]), "worstPart": b["worstPart"]}
    return out
