"""Two `.glb` files that must hold the same character, compared within float32 rounding.

Byte identity is the promise for the same input on the same build (tests/test_export_cli.py
checks it). Two *different* computations of the same file, such as the refined bake against the
bake of its nodes given explicitly, group their floating-point work differently (another BLAS
call, another chunking of the same solve), and a new OpenBLAS then rounds a few values to the
neighbouring float32. `assert_same_character` checks what must still hold exactly (the JSON's
structure, every string, integer and index, every integer accessor) and lets each float differ
by `FLOAT32_STEPS` steps of float32 at the file's own scale.
"""
import json

import numpy as np
from pygltflib import GLTF2

from reference_reader import read_accessor

# Both files are float32 roundings of float64 results that agree to about 1e-12 of the model
# height (summation order only; the least-squares weight fit amplifies that by its condition
# number, well under 1e3 here). Rounded to float32 they land at most a step or two apart: 2.0
# steps measured on cat and 1.2 on chick with OpenBLAS 0.3.31. 8 leaves a factor of 4.
FLOAT32_STEPS = 8
EPS32 = float(np.finfo(np.float32).eps)


def file_scale(gltf):
    """The largest magnitude a value of the file is measured against: the model height for lengths
    (scene units), 1 for weights, colors and errors given as fractions of the height."""
    grid = (gltf.extensions or {}).get("TOON25D_view_grid", {})
    return max(1.0, float(grid.get("height", 1.0)))


def _compare_json(a, b, path, tol, out):
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            out.append(f"{path}: keys {sorted(a.keys() ^ b.keys())} in one file only")
            return
        for key in a:
            _compare_json(a[key], b[key], f"{path}.{key}", tol, out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items against {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            _compare_json(x, y, f"{path}[{i}]", tol, out)
    elif isinstance(a, float) and isinstance(b, (int, float)) or isinstance(b, float) and isinstance(a, int):
        if not abs(a - b) <= tol:
            out.append(f"{path}: {a!r} against {b!r} (tolerance {tol:.3g})")
    elif type(a) is not type(b) or a != b:
        out.append(f"{path}: {a!r} against {b!r}")


def character_differences(a_bytes, b_bytes, steps=FLOAT32_STEPS):
    """What differs between two GLBs beyond float32 rounding, one line each (empty: the same)."""
    a, b = GLTF2.load_from_bytes(a_bytes), GLTF2.load_from_bytes(b_bytes)
    tol = steps * EPS32 * file_scale(a)
    out = []
    _compare_json(json.loads(a.to_json()), json.loads(b.to_json()), "", tol, out)
    if out:  # a different layout: the accessors cannot be paired
        return out
    blob_a, blob_b = a.binary_blob(), b.binary_blob()
    if len(blob_a) != len(blob_b):
        return [f"BIN chunk: {len(blob_a)} bytes against {len(blob_b)}"]
    for i in range(len(a.accessors)):
        x, y = read_accessor(a, blob_a, i), read_accessor(b, blob_b, i)
        if x.dtype.kind in "iu":
            if not np.array_equal(x, y):
                out.append(f"accessors[{i}]: integers differ at {int(np.argmax((x != y).any(axis=1)))}")
        elif x.size:
            worst = float(np.max(np.abs(x.astype(float) - y.astype(float))))
            if not worst <= tol:
                out.append(f"accessors[{i}]: floats {worst:.3g} apart (tolerance {tol:.3g})")
    return out


def assert_same_character(a_bytes, b_bytes, steps=FLOAT32_STEPS):
    """Fail with every difference beyond float32 rounding (see `character_differences`)."""
    diffs = character_differences(a_bytes, b_bytes, steps)
    assert not diffs, "\n".join(diffs[:20])
