"""No input crashes: hostile source models, export options and render sizes get a located one-line
error, run for real through the command line (issue 13, "structure and hardening").

Each test is one finding: what used to crash (or to write a visibly wrong file) and the message it
now gives. Every command runs in a subprocess with a timeout; it must exit with the status the
command line documents (1 for a refused input, 2 for a bad argument), print the message on one
line and no traceback.
"""
import copy
import json
import os
import struct
import subprocess
import sys

import numpy as np
import pytest

from factory import disc_mesh, two_view_doc, walk_doc_for_validation
from toon25d.core import ModelError, parse_model
from toon25d.core.memory import format_bytes, memory_limit, parse_bytes
from toon25d.exporter import BakeOptions, ExportOptions, GridOptions, export_bytes
from toon25d.exporter.bake_limits import BakeLimitError, check_bake, estimate_bake_memory
from toon25d.exporter.grid_refine import RefineOptions

TOON25D = [sys.executable, "-m", "toon25d"]


def cli(*args, timeout=120, env=None):
    full = dict(os.environ, **(env or {}))
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=timeout, env=full)


def write(tmp_path, doc_or_text, name="m.toon.json"):
    path = tmp_path / name
    path.write_text(doc_or_text if isinstance(doc_or_text, str) else json.dumps(doc_or_text))
    return path


def refused(res, prefix, fragment, status=1):
    """The one line of `res`'s output that starts with `prefix` and holds `fragment`; no traceback."""
    out = res.stdout + res.stderr
    assert res.returncode == status, out
    assert "Traceback" not in out, out
    lines = [line for line in out.splitlines() if line.startswith(prefix) and fragment in line]
    assert lines, out
    return lines[0]


def hostile(fn, doc=None):
    doc = copy.deepcopy(two_view_doc() if doc is None else doc)
    fn(doc)
    return doc


# -- source models: magnitudes and nesting ------------------------------------------------

BIG = int("1" + "0" * 400)


def test_a_400_digit_integer_coordinate_is_located(tmp_path):
    """Was: OverflowError (int too large to convert to float) from `validate` and `export`."""
    text = json.dumps(two_view_doc()).replace("[0.0, 0.0]", f"[{BIG}, 0.0]", 1)
    path = write(tmp_path, text)
    for args in (["validate", path], ["export", path, "-o", tmp_path / "m.glb"]):
        line = refused(cli(*args), f"{path}: ", "parts[head].mesh.vertices[0][0]")
        assert line == (f"{path}: parts[head].mesh.vertices[0][0]: number too large: an integer of 401 digits "
                        f"(a float64 holds at most 1.8e+308)")
    assert not (tmp_path / "m.glb").exists()


@pytest.mark.parametrize("where", ["alpha", "time", "duration"])
def test_400_digit_integers_for_times_and_alpha_are_located(tmp_path, where):
    if where == "alpha":
        doc, path_in_doc = hostile(lambda d: d.update(alpha=-BIG)), "alpha"
    elif where == "time":
        doc, path_in_doc = hostile(lambda d: d["poses"][1].update(time=BIG), walk_doc_for_validation()), "poses[b].time"
    else:
        doc, path_in_doc = hostile(lambda d: d.update(loop=True, duration=BIG), walk_doc_for_validation()), "duration"
    path = write(tmp_path, doc)
    line = refused(cli("validate", path), f"{path}: {path_in_doc}: ", "number too large")
    assert "an integer of 401 digits" in line


def test_alpha_minus_1e9_is_refused(tmp_path):
    """Was: eq. 3's weights 0/0 (NaN) and the bake's SVD did not converge (or wrote non-finite JSON)."""
    path = write(tmp_path, hostile(lambda d: d.update(alpha=-1e9)))
    line = refused(cli("export", path, "-o", tmp_path / "m.glb"), f"{path}: alpha: ", "expected -50 or more")
    assert line == (f"{path}: alpha: expected -50 or more, got -1e+09: eq. 3 raises view distances down to 1e-06 "
                    f"to this power, which overflows float64 under -51")


def test_alpha_minus_50_still_bakes_a_finite_file():
    model = parse_model(hostile(lambda d: d.update(alpha=-50)))
    data, b = export_bytes(model, ExportOptions(bake=BakeOptions(grid=GridOptions(step=30))))
    assert_finite_glb(data)
    assert np.isfinite(b.fidelity["maxError"])


def test_a_transform_scale_of_1e300_is_refused(tmp_path):
    """Was: the bake's SVD did not converge. The shape check at read time refuses it."""
    path = write(tmp_path, hostile(lambda d: d["views"][1]["parts"]["head"]["transform"].update(scale=1e300)))
    refused(cli("export", path, "-o", tmp_path / "m.glb"), f"{path}: views[right].parts.head.transform: ",
            "moves the shape too far (coordinates over 1e+09 in magnitude)")


def test_json_nested_100000_deep_is_located(tmp_path):
    """Was: RecursionError from Python's JSON decoder."""
    path = write(tmp_path, "[" * 100_000 + "]" * 100_000)
    for args in (["validate", path], ["export", path, "-o", tmp_path / "m.glb"]):
        line = refused(cli(*args), f"{path}: ", "nested deeper")
        assert line == f"{path}: invalid JSON: nested deeper than 32 levels at line 1 column 33 (a source model nests at most 9)"


def test_brackets_inside_strings_do_not_count_as_nesting(tmp_path):
    doc = two_view_doc()
    doc["name"] = "[" * 100 + "{" * 100 + '"\\"' + "]" * 50
    path = write(tmp_path, json.dumps(doc, indent=1))
    res = cli("validate", path)
    assert res.returncode == 0, res.stdout + res.stderr


@pytest.mark.parametrize("case,where,fragment", [
    ("translate", "views[right].parts.ear.transform: ", "moves vertex 20 to (1e+08, 1.83462) 2.24e+07 model heights"),
    ("anchor", "views[right].parts.ear.anchor: ", "(1e+09, 0) is 2.24e+08 model heights from the origin"),
    ("vertices", "views[right].parts.ear.vertices[3]: ", "model heights from the origin"),
    ("mesh", "parts[ear].mesh.vertices[", "model heights from the origin"),
])
def test_coordinates_float32_cannot_hold_are_refused(tmp_path, case, where, fragment):
    """Was: a file written 99% (translation 1e8) or 3800% (anchor 1e9) of the height off, with only a
    warning. Float32 rounds by up to 2^-24 of a value: past 1e4 model heights that is over 0.06% of the
    height, and by 1.7e4 the whole 0.1% tolerance."""
    def far(d):
        ear = d["views"][1]["parts"]["ear"]
        if case == "translate":
            ear["transform"]["translate"] = [1e8, 0.0]
        elif case == "anchor":
            ear["anchor"] = [1e9, 0.0]
        elif case == "vertices":
            v = copy.deepcopy(d["parts"][1]["mesh"]["vertices"])
            v[3] = [v[3][0] + 1e6, v[3][1]]
            ear.pop("transform")
            ear["vertices"] = v
        else:
            d["parts"][1]["mesh"]["vertices"] = (np.array(d["parts"][1]["mesh"]["vertices"]) + [1e6, 0.0]).tolist()
    path = write(tmp_path, hostile(far))
    line = refused(cli("export", path, "-o", tmp_path / "m.glb"), f"{path}: {where}", fragment)
    assert "a model stays within 10000 heights of the origin, where that rounding is inside the 0.1% tolerance" in line
    assert not (tmp_path / "m.glb").exists()


def test_coordinates_within_the_bound_still_export(tmp_path):
    # 100 heights away: float32 rounds by 6e-6 of the height, and the file meets the tolerance.
    doc = hostile(lambda d: d["views"][1]["parts"]["ear"]["transform"].update(translate=[400.0, 0.0]))
    data, b = export_bytes(parse_model(doc), ExportOptions(bake=BakeOptions(grid=GridOptions(step=30))))
    assert_finite_glb(data)
    assert b.fidelity["met"], b.fidelity


def _million_vertex_doc(path):
    """One valid part of 1,000,001 vertices (a 500-ring disc), written without building Python lists of lists."""
    v, t = disc_mesh(rings=500, segments=2000)
    verts = ",".join(f"[{x:.6f},{y:.6f}]" for x, y in v)
    tris = ",".join(f"[{a},{b},{c}]" for a, b, c in t.tolist())
    doc = two_view_doc()
    head = {"name": "head", "mesh": {"vertices": "V", "triangles": "T"}}
    doc["parts"] = [head]
    for view in doc["views"]:
        view["parts"] = {"head": view["parts"]["head"]}
    text = json.dumps(doc).replace('"V"', f"[{verts}]").replace('"T"', f"[{tris}]")
    path.write_text(text)
    return len(v)


def test_a_million_vertex_mesh_is_refused_before_the_bake_allocates(tmp_path):
    """Was: numpy's MemoryError allocating the 5.1 GiB remainder (684 cells x 2,000,002 float32), after a
    minute and a half of factoring. Now refused with the estimate before anything is allocated."""
    path = tmp_path / "million.toon.json"
    assert _million_vertex_doc(path) == 1_000_001
    res = cli("export", path, "-o", tmp_path / "m.glb", env={"TOON25D_MEMORY_LIMIT": "4GiB"}, timeout=300)
    line = refused(res, "toon25d export: ", "the bake needs about")
    assert "684 cells x 1,000,001 vertices" in line
    assert ("over the limit of 4 GiB (TOON25D_MEMORY_LIMIT=4GiB); fewer vertices per part lowers it "
            "(the largest has 1,000,001)") in line
    # The largest terms named: the refinement's node shapes (16 bytes x 684 nodes x 1,000,001 vertices, twice
    # while a level merges) next to the solver's chunk.
    assert "the grid refinement's node shapes (--refine off drops them) 20.4 GiB" in line, line
    assert not (tmp_path / "m.glb").exists()


# -- export options ---------------------------------------------------------------------------

def test_step_under_one_degree_is_refused(tmp_path):
    """Was: --step 1e-300 passed "divides 180" and failed with a ValueError in the bake."""
    path = write(tmp_path, two_view_doc())
    line = refused(cli("export", path, "-o", tmp_path / "m.glb", "--step", "1e-300"), "toon25d export: error: ",
                   "--step", status=2)
    assert line == ("toon25d export: error: argument --step: step must be at least 1 degree, got 1e-300: the grid "
                    "would have over 65,160 cells a pose (23,457,600 with a roll axis)")
    with pytest.raises(ValueError, match="at least 1 degree"):
        GridOptions(step=0.5)
    GridOptions(step=1)


def test_step_1_with_roll_is_refused_with_the_estimate(tmp_path):
    """Was: numpy asked for 26.9 GiB and died. Now the estimate, the limit and what lowers it."""
    path = write(tmp_path, two_view_doc())
    res = cli("export", path, "-o", tmp_path / "m.glb", "--step", "1", "--roll", "on", env={"TOON25D_MEMORY_LIMIT": "8G"})
    line = refused(res, "toon25d export: ", "the bake needs about")
    n = sum(len(p["mesh"]["vertices"]) for p in two_view_doc()["parts"])
    assert f"GiB (23,457,600 cells x {n} vertices;" in line
    assert ("over the limit of 8 GiB (TOON25D_MEMORY_LIMIT=8G); a coarser --step than 1, --roll off "
            "or fewer vertices lowers it") in line
    # With memory enough, the grid is still more cells than float32 keyframe times count.
    res = cli("export", path, "-o", tmp_path / "m.glb", "--step", "1", "--roll", "on", env={"TOON25D_MEMORY_LIMIT": "1000T"})
    line = refused(res, "toon25d export: ", "cells per pose")
    assert "the grid has 23,457,600 cells per pose, over the 16,777,215 that a glTF file's float32 keyframe times " \
           "can count; a coarser --step or --roll off lowers it" in line


@pytest.mark.parametrize("scale", ["1e300", "1e-300"])
def test_scale_that_float32_cannot_hold_is_refused(tmp_path, scale):
    """Was: --scale 1e300 wrote non-finite JSON (and float32 infinities)."""
    path = write(tmp_path, two_view_doc())
    line = refused(cli("export", path, "-o", tmp_path / "m.glb", "--scale", scale), "toon25d export: ", "scene units tall")
    assert f"scale {float(scale):g} makes the model" in line
    assert "a float32 .glb holds 1e-15 to 1e+15" in line
    assert not (tmp_path / "m.glb").exists()


def test_a_bad_memory_limit_setting_is_an_error(tmp_path):
    path = write(tmp_path, two_view_doc())
    res = cli("export", path, "-o", tmp_path / "m.glb", env={"TOON25D_MEMORY_LIMIT": "lots"})
    refused(res, "toon25d export: ", "TOON25D_MEMORY_LIMIT: expected a size in bytes such as 8G or 512MiB, got 'lots'")


# -- render sizes -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def glb(tmp_path_factory):
    from toon25d.exporter import export_model
    out = tmp_path_factory.mktemp("render") / "m.glb"
    export_model(parse_model(two_view_doc()), out, ExportOptions(bake=BakeOptions(grid=GridOptions(step=30))))
    return out


def test_render_8192_square_at_16_samples_is_refused(glb, tmp_path):
    """Was: a MemoryError (8 GiB of multisampled framebuffer)."""
    res = cli("render", glb, "-o", tmp_path / "a.png", "--size", "8192x8192", "--samples", "16")
    line = refused(res, "toon25d render: ", "framebuffer")
    assert line == ("toon25d render: --size 8192x8192 --samples 16: the multisampled framebuffer needs 8 GiB "
                    "(8192 x 8192 pixels x 16 samples x 8 bytes), over the 2 GiB limit; fewer --samples or a smaller --size")
    assert not (tmp_path / "a.png").exists()


@pytest.mark.parametrize("args,fragment", [
    (["--samples", "17"], "argument --samples: expected a number of samples (0 for none), from 0 to 16, got 17"),
    (["--samples", "-1"], "argument --samples: expected a number of samples (0 for none), from 0 to 16, got -1"),
    (["--size", "9000x10"], "argument --size: size must be 1 to 8192 pixels a side, got 9000x10"),
    (["--fps", "1e-300"], "argument --fps: expected frames per second from 0.01 to 1000, got '1e-300'"),
])
def test_render_arguments_out_of_range(glb, tmp_path, args, fragment):
    res = cli("render", glb, "-o", tmp_path / "a.png", *args)
    refused(res, "toon25d render: error: ", fragment, status=2)


def test_render_over_the_memory_limit_is_refused(glb, tmp_path):
    """A turntable keeps every frame: 3600 frames of 2048^2 are over 100 GiB."""
    res = cli("render", glb, "--turntable", tmp_path / "t.gif", "--size", "2048", "--frames", "3600",
              env={"TOON25D_MEMORY_LIMIT": "16G"})
    line = refused(res, "toon25d render: ", "the render needs about")
    assert line.startswith("toon25d render: --size 2048x2048 --samples 4 --frames 3600: the render needs about ")
    assert "(2048 x 2048 pixels x 3600 frames kept), over the limit of 16 GiB (TOON25D_MEMORY_LIMIT=16G); " \
           "a smaller --size, fewer --samples or fewer --frames lowers it" in line


# -- the memory estimate against a real bake ---------------------------------------------------

_PEAK = r"""
import gc, json, sys
from toon25d.core import read_model
from toon25d.exporter import BakeOptions, ExportOptions, GridOptions, export_bytes
from toon25d.exporter.bake_limits import estimate_bake_memory
def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) * 1024
model = read_model(sys.argv[1])
options = BakeOptions(grid=GridOptions(step=float(sys.argv[2])))
estimate = estimate_bake_memory(model, options)[0]
export_bytes(model, ExportOptions(bake=BakeOptions(grid=GridOptions(step=90))))  # everything imported
gc.collect()
open("/proc/self/clear_refs", "w").write("5")
before = status("VmRSS:")
export_bytes(model, ExportOptions(bake=options))
print(json.dumps({"estimate": estimate, "peak": status("VmHWM:") - before}))
"""


def test_the_memory_estimate_is_above_a_real_bakes_peak():
    """Parade (27 parts, 3,438 vertices) at step 5: the estimate is over the measured peak and within 2x."""
    from conftest import REPO
    if not os.access("/proc/self/clear_refs", os.W_OK):
        pytest.skip("needs Linux's /proc/self/clear_refs to measure a peak")
    res = subprocess.run([sys.executable, "-c", _PEAK, str(REPO / "samples" / "parade.toon.json"), "5"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout.strip().splitlines()[-1])
    print({k: format_bytes(v) for k, v in got.items()})
    assert got["peak"] < got["estimate"] < 2 * got["peak"], {k: format_bytes(v) for k, v in got.items()}


def test_the_estimate_grows_with_cells_and_vertices():
    model = parse_model(two_view_doc())
    coarse = estimate_bake_memory(model, BakeOptions(grid=GridOptions(step=30)))
    fine = estimate_bake_memory(model, BakeOptions(grid=GridOptions(step=5)))
    assert coarse[2] == 12 * 7 and fine[2] == 72 * 37
    assert fine[0] > coarse[0]
    V = sum(len(p.vertices) for p in model.parts)
    assert fine[1]["node shapes"] == 2 * 16 * fine[2] * V  # the refinement's phase is the largest here
    plain = estimate_bake_memory(model, BakeOptions(grid=GridOptions(step=5), refine=RefineOptions(enabled=False)))
    assert plain[1]["remainder"] == 8 * fine[2] * V and plain[0] < fine[0]


def test_check_bake_refuses_in_the_library_too(monkeypatch):
    monkeypatch.setenv("TOON25D_MEMORY_LIMIT", "1M")
    model = parse_model(two_view_doc(), source="x.toon.json")
    with pytest.raises(BakeLimitError, match="over the limit of 1 MiB") as info:
        check_bake(model, BakeOptions(grid=GridOptions(step=5)))
    assert info.value.source == "x.toon.json" and isinstance(info.value, ValueError)
    monkeypatch.delenv("TOON25D_MEMORY_LIMIT")
    limit, source = memory_limit()
    assert limit is None or (limit > 0 and "available" in source)


def test_parse_bytes():
    assert parse_bytes("8G") == parse_bytes("8GiB") == 8 << 30
    assert parse_bytes("512 MB") == 512 << 20 and parse_bytes("1000") == 1000 and parse_bytes("1.5k") == 1536
    for bad in ("", "lots", "-1G", "0", "1e999"):
        with pytest.raises(ValueError):
            parse_bytes(bad)


# -- extreme values through the whole export ------------------------------------------------

def assert_finite_glb(data):
    """The GLB's JSON has no non-finite number, its float accessors are finite, and the player loads it."""
    from toon25d.runtime import load_bytes
    n = struct.unpack_from("<I", data, 12)[0]

    def constant(name):
        raise AssertionError(f"non-finite JSON: {name}")
    doc = json.loads(data[20:20 + n].decode(), parse_constant=constant)
    blob = data[20 + n + 8:]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
    for a in doc["accessors"]:
        if a["componentType"] != 5126 or "bufferView" not in a or a["type"] not in width:
            continue
        view = doc["bufferViews"][a["bufferView"]]
        if "byteStride" in view:
            continue
        values = np.frombuffer(blob, np.float32, count=a["count"] * width[a["type"]],
                               offset=view.get("byteOffset", 0) + a.get("byteOffset", 0))
        assert np.all(np.isfinite(values)), a
    load_bytes(data)


_VALUES = [1e308, -1e308, 1e30, 1e-300, 5e-324, BIG]
_FIELDS = {
    "alpha": lambda d, v: d.update(alpha=-abs(v)),
    "depth_bias": lambda d, v: d["parts"][0].update(depth_bias=v),
    "depth": lambda d, v: [d["views"][j]["parts"]["head"].update(depth=v if j else 0.0) for j in range(2)],
    "rotate": lambda d, v: d["views"][1]["parts"]["ear"]["transform"].update(rotate=v),
    "scale": lambda d, v: d["views"][1]["parts"]["ear"]["transform"].update(scale=[v, 1.0]),
    "translate": lambda d, v: d["views"][1]["parts"]["ear"]["transform"].update(translate=[v, 0.0]),
    "yaw": lambda d, v: d["views"][1].update(rotation={"yaw": v, "pitch": 0, "roll": 0}),
    "anchor": lambda d, v: d["views"][1]["parts"]["ear"].update(anchor=[v, 0.0]),
}
_POSED = {
    "time": lambda d, v: d["poses"][1].update(time=v),
    "duration": lambda d, v: d.update(loop=True, duration=v),
}


@pytest.mark.parametrize("value", _VALUES, ids=lambda v: "10**400" if v is BIG else f"{v:g}")
@pytest.mark.parametrize("field", list(_FIELDS) + list(_POSED))
def test_extreme_values_are_refused_or_bake_a_finite_file(field, value):
    """Every number field at the edges of float64: a ModelError, or a file a player loads with every
    number finite. (Was: crashes for big integers, alpha and pose times near 1e308.)"""
    doc = hostile(lambda d: _FIELDS[field](d, value)) if field in _FIELDS else \
        hostile(lambda d: _POSED[field](d, value), walk_doc_for_validation())
    try:
        model = parse_model(doc)
    except ModelError as e:
        assert e.problems and all("\n" not in str(p) for p in e.problems)
        return
    data, _ = export_bytes(model, ExportOptions(bake=BakeOptions(grid=GridOptions(step=30))))
    assert_finite_glb(data)
