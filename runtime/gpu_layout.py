"""gpu_layout: a character's meshes as GPU-ready arrays (pure numpy, no GL).

All parts share one vertex buffer and one index buffer, parts contiguous in
source order, so the whole character is one draw call (a multi-draw of
per-part index ranges in the frame's depth order). Morph targets live in one
float texture, read by the vertex shader with `texelFetch`.

Vertex layout (24 bytes): ``rest`` (2 float32, the part's rest shape) and
``info`` (4 int32): the part index, the texel of the vertex's first target
pair, the part's number of target pairs, and the stride between pairs (its
vertex count). Targets go two to a texel (RGBA32F: dx, dy of target 2g, dx,
dy of target 2g + 1; an odd last target is paired with zeros): pair g of vertex
v of part i is texel ``delta_base[i] + g * n_i + v``, laid out row by row in a
texture `DELTA_WIDTH` texels wide.
"""
from dataclasses import dataclass

import numpy as np

from .character import Character
from .frame_update import Frame

DELTA_WIDTH = 2048
VERTEX_DTYPE = np.dtype([("rest", "<f4", 2), ("info", "<i4", 4)])


@dataclass(frozen=True)
class GpuMeshes:
    """Arrays to upload once per character.

    Attributes
    ----------
    vertices : (V,) VERTEX_DTYPE array
    indices : (3 * F,) uint32 array
        Global vertex indices, part after part.
    first_index, index_count : (P,) int arrays
        Each part's range in `indices`.
    deltas : (H, DELTA_WIDTH, 4) float32 array
        Morph target deltas, two targets per texel (texture rows).
    commands : (P, 5) uint32 array
        Each part's indirect draw command (count, instances = 1, first index,
        base vertex = 0, base instance = 0), for ``glMultiDrawElementsIndirect``.
    """

    vertices: np.ndarray
    indices: np.ndarray
    first_index: np.ndarray
    index_count: np.ndarray
    deltas: np.ndarray
    commands: np.ndarray


def pack_meshes(character: Character) -> GpuMeshes:
    """One vertex buffer, one index buffer and one delta texture for all parts.

    Parameters
    ----------
    character : Character

    Returns
    -------
    meshes : GpuMeshes
    """
    parts = character.parts
    V = sum(len(p.rest) for p in parts)
    vertices = np.zeros(V, dtype=VERTEX_DTYPE)
    indices, first, count = [], [], []
    pairs = [-(-len(p.targets) // 2) for p in parts]
    n_deltas = sum(g * len(p.rest) for g, p in zip(pairs, parts))
    rows = max(1, -(-n_deltas // DELTA_WIDTH))
    deltas = np.zeros((rows * DELTA_WIDTH, 4), dtype=np.float32)
    v0 = d0 = i0 = 0
    for i, p in enumerate(parts):
        n, T, G = len(p.rest), len(p.targets), pairs[i]
        vs = vertices[v0:v0 + n]
        vs["rest"] = p.rest
        vs["info"][:, 0] = i
        vs["info"][:, 1] = d0 + np.arange(n)
        vs["info"][:, 2] = G
        vs["info"][:, 3] = n
        if T:
            padded = np.zeros((2 * G, n, 2), dtype=np.float32)
            padded[:T] = p.targets
            # (G, 2, n, 2) -> (G, n, 2, 2): texel (g, v) holds targets 2g, 2g + 1 of vertex v.
            deltas[d0:d0 + G * n] = padded.reshape(G, 2, n, 2).transpose(0, 2, 1, 3).reshape(G * n, 4)
        idx = (p.triangles.reshape(-1) + v0).astype(np.uint32)
        indices.append(idx)
        first.append(i0)
        count.append(len(idx))
        v0, d0, i0 = v0 + n, d0 + G * n, i0 + len(idx)
    first, count = np.array(first), np.array(count)
    commands = np.zeros((len(parts), 5), dtype=np.uint32)
    commands[:, 0] = count
    commands[:, 1] = 1
    commands[:, 2] = first
    return GpuMeshes(vertices, np.concatenate(indices), first, count, deltas.reshape(rows, DELTA_WIDTH, 4), commands)


COLOR_DTYPE = np.dtype([("color", "<f4", 4), ("plain", "<i4")])


def pack_vertex_colors(character: Character) -> np.ndarray:
    """Every vertex's color, in `pack_meshes`' vertex order: a second vertex buffer (20 bytes a vertex).

    Parameters
    ----------
    character : Character

    Returns
    -------
    colors : (V,) COLOR_DTYPE array
        ``color``: the part's vertex colors (sRGB, straight alpha), white where
        it has none; ``plain``: 1 where it has none (the shader then draws the
        part's color alone, bit for bit as without this buffer).
    """
    parts = character.parts
    out = np.zeros(sum(len(p.rest) for p in parts), dtype=COLOR_DTYPE)
    v0 = 0
    for p in parts:
        n = len(p.rest)
        if p.vertex_colors is None:
            out["color"][v0:v0 + n] = 1.0
            out["plain"][v0:v0 + n] = 1
        else:
            out["color"][v0:v0 + n] = p.vertex_colors
        v0 += n
    return out


def translucent_vertex_colors(character: Character) -> np.ndarray:
    """(P,) bool: parts whose vertex colors have an alpha under 1 (drawn with the translucent parts)."""
    return np.array([p.vertex_colors is not None and bool(np.any(p.vertex_colors[:, 3] < OPAQUE_VERTEX_ALPHA))
                     for p in character.parts], dtype=bool)


# A vertex alpha at or over this draws opaque (as `renderer.OPAQUE_ALPHA`: no visible difference in 8 bits).
OPAQUE_VERTEX_ALPHA = 1.0 - 0.5 / 255


def static_vertices(frame: Frame, character: Character) -> np.ndarray:
    """(V, 3) float32: every vertex placed (x, y in the root frame, layer z) at one frame, on the CPU.

    The static baseline of the benchmark draws these with no morphing and no
    table look-ups.
    """
    out = []
    for i in range(character.part_count):
        p = frame.placed(i)
        out.append(np.column_stack([p, np.full(len(p), frame.values[i, 2])]))
    return np.concatenate(out).astype(np.float32)
