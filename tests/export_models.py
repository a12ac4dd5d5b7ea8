"""Source models built in code for the exporter's tests and benchmark.

Every builder returns a plain JSON-ready document (what a ``*.toon.json`` holds), so
tests can write it to disk and run the CLI on it, or corrupt it on purpose.
"""
import glob
import json
import pathlib

import numpy as np

from factory import disc_mesh, two_view_doc  # noqa: F401  (re-exported for the tests)

# Eight key views around and above the character, the largest sample's layout.
EIGHT_VIEWS = [
    ("front", 0, 0), ("front_right", 45, 0), ("right", 90, 0), ("back_right", 135, 0),
    ("back", 180, 0), ("left", -90, 0), ("front_left", -45, 0), ("top", 0, 90),
]


def _warp(vertices, center, rng, strength):
    """A smooth, flip-free distortion of a part: an affine map plus a low-frequency bend."""
    a = np.eye(2) + rng.uniform(-strength, strength, (2, 2))
    t = rng.uniform(-strength, strength, 2)
    rel = vertices - center
    size = float(np.max(np.linalg.norm(rel, axis=1))) or 1.0
    phase = rng.uniform(0, 2 * np.pi)
    # The bend's gradient is strength * 2 / size * size / 2 = strength: small next to 1, so no flips.
    bend = 0.5 * strength * size * np.sin(2.0 * rel[:, ::-1] / size + phase)
    return center + rel @ a.T + bend + t * size


def _hex(rgba):
    return "#" + "".join(f"{int(round(255 * c)):02x}" for c in rgba)


def big_doc(n_parts=27, rings=5, segments=32, seed=0, views=EIGHT_VIEWS, hidden_every=5):
    """A synthetic character the size of the largest sample: 27 parts, 8 key views, ~8k triangles.

    Parts are discs scattered over a body-sized area, each distorted, recolored and (every
    `hidden_every`-th part in the back view) hidden differently per view.
    """
    rng = np.random.default_rng(seed)
    parts, entries = [], {name: {} for name, _, _ in views}
    for i in range(n_parts):
        center = rng.uniform([-3.0, -5.0], [3.0, 5.0])
        radius = float(rng.uniform(0.4, 1.5))
        v, t = disc_mesh(rings, segments, radius, center)
        color = rng.uniform(0.1, 1.0, 4)
        color[3] = 1.0 if i % 3 else 0.8
        name = f"part{i:02d}"
        parts.append({"name": name, "color": _hex(color), "depth_bias": round(float(rng.uniform(-0.05, 0.05)), 4),
                      "mesh": {"vertices": v.round(6).tolist(), "triangles": t.tolist()}})
        for j, (view, _yaw, _pitch) in enumerate(views):
            if j == 0:
                entries[view][name] = {}
                continue
            entry = {"vertices": _warp(v, center, rng, 0.12).round(6).tolist()}
            if j % 2 == 0:
                c = np.clip(color + rng.uniform(-0.2, 0.2, 4), 0.0, 1.0)
                c[3] = color[3]
                entry["color"] = _hex(c)
            if view == "back" and i % hidden_every == 0:
                entry["hidden"] = True
            entries[view][name] = entry
    return {
        "format": "toon25d/model", "version": 1, "name": "big",
        "parts": parts,
        "views": [{"name": name, "rotation": {"yaw": yaw, "pitch": pitch, "roll": 0}, "parts": entries[name]}
                  for name, yaw, pitch in views],
    }


def roll_doc():
    """The paper's ghost: a front view and the same view rolled by 90 degrees, redrawn."""
    doc = two_view_doc()
    doc["name"] = "ghost"
    doc["views"][1] = {
        "name": "rolled", "rotation": {"yaw": 0, "pitch": 0, "roll": 90},
        "parts": {"head": {"transform": {"scale": [1.0, 0.7]}},
                  "ear": {"transform": {"translate": [-0.2, 0.3], "rotate": 95}, "color": "#aa2222ff"}},
    }
    return doc


def posed_doc(loop=True):
    """Three poses of the two-view character (the paper's walking cycle, much reduced)."""
    base = two_view_doc()
    poses = []
    for p, (name, shift) in enumerate([("contact", 0.0), ("passing", 0.4), ("up", -0.3)]):
        views = []
        for v in base["views"]:
            parts = {}
            for part_name, entry in v["parts"].items():
                entry = dict(entry)
                tr = dict(entry.get("transform", {}))
                if part_name == "ear":
                    tr["translate"] = [tr.get("translate", [0, 0])[0] + shift, tr.get("translate", [0, 0])[1] + 0.5 * shift]
                if tr:
                    entry["transform"] = tr
                if p == 0 and v["name"] == "front":
                    entry = {}
                parts[part_name] = entry
            views.append({"name": v["name"], "rotation": v["rotation"], "parts": parts})
        poses.append({"name": name, "time": float(p), "views": views})
    doc = {"format": "toon25d/model", "version": 1, "name": "walker", "parts": base["parts"], "poses": poses}
    if loop:
        doc["loop"] = True
    return doc


def single_view_doc():
    """One key view only: depth 0 everywhere, every target zero, nothing to correct."""
    doc = two_view_doc()
    doc["name"] = "flat"
    doc["views"] = doc["views"][:1]
    return doc


def fading_doc():
    """A part hidden in the side view and translucent in front: BLEND, hidden cells, color channels."""
    doc = two_view_doc()
    doc["name"] = "fading"
    doc["parts"][1]["color"] = "#22222280"
    doc["views"][1]["parts"]["ear"]["hidden"] = True
    return doc


# -- helpers shared by tests/test_export*.py ---------------------------------------------------

REPO = pathlib.Path(__file__).resolve().parent.parent
SAMPLES = sorted(glob.glob(str(REPO / "samples" / "*.toon.json")))

# Every model the file tests run on, built in code (samples come on top, from samples/).
BUILT = {"twoview": two_view_doc, "walker": posed_doc, "ghostlike": roll_doc, "flat": single_view_doc,
         "fading": fading_doc}


def write_doc(folder, doc, name=None):
    """Write a model document as ``<name>.toon.json`` in `folder`; returns the path."""
    path = pathlib.Path(folder) / f"{name or doc['name']}.toon.json"
    path.write_text(json.dumps(doc))
    return path


def export_doc(folder, doc, options=None, name=None):
    """Write and export a document; returns (glb path, report)."""
    from toon25d.exporter import export_model
    src = write_doc(folder, doc, name)
    out = pathlib.Path(folder) / (src.name[: -len(".toon.json")] + ".glb")
    return out, export_model(src, out, options)
