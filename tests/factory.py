"""Small source models built in code, for tests: discs and blobs with known answers."""
import copy

import numpy as np


def disc_mesh(rings=3, segments=12, radius=1.0, center=(0.0, 0.0)):
    """A triangulated disc: a center vertex and `rings` rings of `segments` vertices.

    Returns
    -------
    vertices : (1 + rings * segments, 2) array
    triangles : (segments * (2 * rings - 1), 3) int array, counter-clockwise
    """
    verts = [np.zeros(2)]
    for r in range(1, rings + 1):
        a = 2 * np.pi * (np.arange(segments) + 0.5 * (r % 2)) / segments
        verts.extend(np.column_stack([np.cos(a), np.sin(a)]) * radius * r / rings)
    verts = np.array(verts) + np.asarray(center, dtype=float)
    tris = []

    def ring(r, k):
        return 1 + (r - 1) * segments + (k % segments)

    for k in range(segments):
        tris.append([0, ring(1, k), ring(1, k + 1)])
    for r in range(1, rings):
        for k in range(segments):
            # Ring r+1 is offset by half a step against ring r when r is odd.
            if r % 2 == 1:
                tris.append([ring(r, k), ring(r + 1, k), ring(r + 1, k + 1)])
                tris.append([ring(r, k), ring(r + 1, k + 1), ring(r, k + 1)])
            else:
                tris.append([ring(r, k), ring(r + 1, k - 1), ring(r + 1, k)])
                tris.append([ring(r, k), ring(r + 1, k), ring(r, k + 1)])
    tris = np.array(tris)
    # Fix orientation to counter-clockwise where the ring ordering made it clockwise.
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    tris[cross < 0] = tris[cross < 0][:, [0, 2, 1]]
    return verts, tris


def part_doc(name, center, radius=1.0, color="#ff8800ff", rings=2, segments=10, **extra):
    v, t = disc_mesh(rings, segments, radius, center)
    return {"name": name, "color": color, "mesh": {"vertices": v.round(6).tolist(), "triangles": t.tolist()}, **extra}


def two_view_doc():
    """A head and an ear seen from the front and the right (yaw 90), the ear distorted."""
    head = part_doc("head", (0.0, 0.0), radius=2.0)
    ear = part_doc("ear", (1.5, 2.0), radius=0.6, color="#222222ff")
    return {
        "format": "toon25d/model", "version": 1, "name": "twoview",
        "parts": [head, ear],
        "views": [
            {"name": "front", "rotation": {"preset": "front"}, "parts": {"head": {}, "ear": {}}},
            {"name": "right", "rotation": {"preset": "right"},
             "parts": {"head": {"transform": {"scale": [0.8, 1.0]}},
                       "ear": {"transform": {"translate": [0.3, 0.1], "rotate": 20}, "color": "#444444ff"}}},
        ],
    }


def copy_doc(doc):
    return copy.deepcopy(doc)


def walk_doc_for_validation():
    """Two poses of `two_view_doc`'s views, 0.5 apart, looping."""
    doc = two_view_doc()
    views = doc.pop("views")
    doc["poses"] = [{"name": "a", "time": 0.0, "views": views}, {"name": "b", "time": 0.5, "views": copy.deepcopy(views)}]
    doc["loop"] = True
    return doc
