"""toon25d.file_format: a leaf that every layer imports, and whose two forms of a grid axis agree.

The scalar axis (the players, one angle a frame) and the array axis (the bake, thousands of
views) must give the same cells and the same weights, ties included: the nearest coarse node
rounds half up in both.
"""
import ast
import importlib
import os
import random
import subprocess
import sys

import numpy as np
import pytest

from toon25d.file_format.grid_axis import ArrayAxis, ScalarAxis
from toon25d.file_format.key_view import KeyViewRecord
from toon25d.file_format.named_views import NAMED_VIEWS

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODULES = ("angles", "grid_axis", "key_view", "named_views", "part_table", "pose_timeline", "srgb")


# ---- a leaf --------------------------------------------------------------------------------------

def test_importing_the_file_format_loads_no_other_layer():
    code = ("import sys\n"
            + "".join(f"import toon25d.file_format.{m}\n" for m in MODULES)
            + "bad = sorted(m for m in sys.modules if m.startswith('toon25d.') and not m.startswith('toon25d.file_format')"
              " or m.split('.')[0] in ('scipy', 'pygltflib', 'PIL'))\n"
              "print(','.join(bad))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "", f"toon25d.file_format imported {done.stdout.strip()}"


def test_file_format_source_imports_numpy_and_the_standard_library_only():
    folder = os.path.join(REPO, "file_format")
    files = sorted(f for f in os.listdir(folder) if f.endswith(".py"))
    assert {f[:-3] for f in files} >= set(MODULES)
    for name in files:
        path = os.path.join(folder, name)
        for node in ast.walk(ast.parse(open(path, encoding="utf-8").read(), path)):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [("." * node.level) + (node.module or "")]
            else:
                continue
            for n in names:
                top = n.split(".")[0]
                assert n.startswith((".", "toon25d.file_format")) or top == "numpy" or top in sys.stdlib_module_names, \
                    (path, n)


def test_one_table_of_named_views_and_one_key_view_record():
    from toon25d import core, runtime
    from toon25d.runtime import load

    bake = importlib.import_module("toon25d.exporter.bake")  # the module (the package exports the function `bake`)
    assert core.NAMED_VIEWS is NAMED_VIEWS and runtime.NAMED_VIEWS is NAMED_VIEWS
    assert bake.KeyViewRecord is KeyViewRecord and load.KeyViewRecord is KeyViewRecord


# ---- the two forms of an axis ----------------------------------------------------------------------

UNIFORM = [(-180.0, 10.0, 36, True), (-90.0, 10.0, 19, False), (-180.0, 30.0, 12, True), (0.0, 10.0, 1, False),
           (-90.0, 5.0, 37, False), (-180.0, 7.5, 48, True)]
REFINED = [((-180.0, 10.0, 36, True), (35.0, 42.5, 175.0, -175.0, 5.0)),
           ((-90.0, 10.0, 19, False), (-85.0, -87.5, 5.0, 2.5, 62.5, 87.5)),
           ((-90.0, 15.0, 13, False), (-89.0, 1.0, 44.0)),
           ((-180.0, 30.0, 12, True), (-179.0, 0.5, 179.5))]


def axis_pairs():
    """(ArrayAxis, ScalarAxis) of the same axis: uniform ones, and refined ones built as the bake builds them."""
    out = [(ArrayAxis("a", *spec), ScalarAxis(*spec)) for spec in UNIFORM]
    for spec, extra in REFINED:
        array = ArrayAxis("a", *spec).refined(extra)
        out.append((array, ScalarAxis(array.start, array.step, array.count, array.wrap, array.nodes)))
    return out


def probe_angles(axis, rng):
    """Seeded random angles, and the ties: every coarse node, every half step, every node and midpoint, +-360."""
    start, step = axis.start, axis.step
    m = np.arange(-3, axis.count + 3)
    nodes = axis.values
    special = np.concatenate([start + m * step, start + (m + 0.5) * step, nodes, (nodes[:-1] + nodes[1:]) / 2,
                              [start + 360.0, start - 360.0, 180.0, -180.0, 90.0, -90.0, 0.0]])
    special = np.concatenate([special, special + 360.0, special - 360.0])
    return np.concatenate([special, [rng.uniform(-540.0, 540.0) for _ in range(400)]])


def weights(pairs):
    """{cell: weight} of the nonzero weights (an end cell's zero-weight partner is either form's choice)."""
    out = {}
    for i, w in pairs:
        if w != 0.0:
            out[int(i)] = out.get(int(i), 0.0) + float(w)
    return out


@pytest.mark.parametrize("pair", axis_pairs(), ids=lambda p: f"{p[0].start:g}:{p[0].step:g}x{p[0].count}")
def test_scalar_and_array_axes_give_the_same_cells_and_weights(pair):
    array, scalar = pair
    angles = probe_angles(array, random.Random(2211))
    nearest = array.nearest(angles)
    i0, i1, t = array.neighbours(angles)
    for k, a in enumerate(angles.tolist()):
        assert scalar.nearest(a) == int(nearest[k]), a
        assert weights(scalar.neighbours(a)) == weights(((i0[k], 1.0 - t[k]), (i1[k], t[k]))), a  # the same bits


def test_ties_round_up_in_both_forms():
    array, scalar = ArrayAxis("yaw", -180.0, 10.0, 36, True), ScalarAxis(-180.0, 10.0, 36, True)
    for a, expect in ((45.0, 50.0), (-45.0, -40.0), (-175.0, -170.0), (175.0, -180.0)):
        assert scalar.value(scalar.nearest(a)) == expect
        assert array.values[array.nearest(a)] == expect
