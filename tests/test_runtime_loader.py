"""The loader trusts nothing: a corpus of broken files made from a real export, and a fuzzer.

Every broken file must give exactly one `LoadError` naming the place (and the CLI one line, exit
status 1, no traceback); any mutation the fuzzer makes must either load into finite, in-range
tables or raise `LoadError`, never anything else. Also: the runtime never imports the solver.
"""
import ast
import base64
import copy
import os
import struct
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sample_files import REPO, pack_glb, sample_glb, split_glb
from toon25d.runtime import LoadError, Player, load_bytes, load_character
from toon25d.runtime.gpu_layout import pack_meshes
from toon25d.runtime.load import MAX_ENTRIES

EXT = "TOON25D_view_grid"


@pytest.fixture(scope="module")
def good():
    """(bytes, JSON dict, BIN) of a real export (the chick: 9 parts, 2 key views)."""
    data = open(sample_glb("chick"), "rb").read()
    doc, bin_chunk = split_glb(data)
    return data, doc, bin_chunk


def first(doc, kind, pred):
    return next(i for i, a in enumerate(doc[kind]) if pred(a))


# ---- the runtime reads only the file ------------------------------------------------------------

def test_runtime_never_imports_the_solver():
    code = ("import sys, toon25d.runtime, toon25d.runtime.viewer_window, toon25d.runtime.bench, "
            "toon25d.runtime.images\n"
            "from toon25d.runtime import Player, load_character, Offscreen\n"
            f"c = load_character({sample_glb('chick')!r}); Player(c).update(10, 20, 0)\n"
            "bad = sorted(m for m in sys.modules if m.startswith(('toon25d.core', 'toon25d.exporter', 'toon25d.authoring',"
            " 'toon25d.reports', 'toon25d.cli')) or m.split('.')[0] == 'scipy')\n"
            "print(','.join(bad))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "", f"the runtime imported {done.stdout.strip()}"


def test_runtime_source_has_no_solver_imports():
    folder = os.path.join(REPO, "runtime")
    godot = os.path.join(folder, "godot")  # the Godot addon (GDScript, its own engineer's) is not Python runtime
    files = [os.path.join(d, f) for d, _, fs in os.walk(folder) for f in fs
             if f.endswith(".py") and not d.startswith(godot)]
    assert len(files) > 10
    for path in files:
        tree = ast.parse(open(path, encoding="utf-8").read(), path)
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [("." * node.level) + (node.module or "")]
            for n in names:
                assert not n.startswith(("toon25d.core", "toon25d.exporter", "toon25d.authoring", "toon25d.reports",
                                         "..core", "..exporter", "..authoring", "..reports")), (path, n)


# ---- the corpus ------------------------------------------------------------------------------------

def corpus(good):
    """(name, file bytes, expected location) of every broken file."""
    data, doc, bin_chunk = good
    out = []

    def json_case(name, change, where, bin_override=None):
        d = copy.deepcopy(doc)
        change(d)
        out.append((name, pack_glb(d, bin_chunk if bin_override is None else bin_override), where))

    # The container.
    for cut in (0, 5, 11, 12, 19, 20 + 40, len(data) // 2, len(data) - 1):
        out.append((f"truncated at {cut}", data[:cut], "header"))
    out.append(("bad magic", b"glTf" + data[4:], "header: not a GLB"))
    out.append(("GLB version 1", data[:4] + struct.pack("<I", 1) + data[8:], "header: GLB version 1"))
    out.append(("trailing bytes", data + b"\0\0\0\0", "header: length field"))
    big = bytearray(data)
    struct.pack_into("<I", big, 12, len(data))  # JSON chunk length past the end
    out.append(("JSON chunk length past the end", bytes(big), "chunk 0: length"))
    out.append(("JSON not JSON", pack_glb(None, bin_chunk, json_bytes=b"{\"asset\": [1, 2"), "JSON chunk: not valid JSON"))
    out.append(("JSON a list", pack_glb(None, bin_chunk, json_bytes=b"[1, 2, 3]"), "JSON chunk: the top level"))
    out.append(("JSON NaN", pack_glb(None, bin_chunk, json_bytes=b"{\"asset\": NaN}"), "JSON chunk: NaN"))
    out.append(("JSON not UTF-8", pack_glb(None, bin_chunk, json_bytes=b"{\"a\": \"\xff\xfe\"}"), "JSON chunk: not UTF-8"))
    out.append(("JSON nested", pack_glb(None, bin_chunk, json_bytes=b"[" * 100000 + b"]" * 100000), "JSON chunk"))
    out.append(("no BIN chunk", pack_glb(doc, b""), "buffers[0]"))

    # Accessors, buffer views, buffers.
    pos = doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
    bv = doc["accessors"][pos]["bufferView"]
    json_case("accessor byteOffset past its buffer view",
              lambda d: d["accessors"][pos].update(byteOffset=10**6),
              f"accessors[{pos}].byteOffset: 1000000 is past the end of bufferView {bv}")
    json_case("accessor runs past its buffer view",
              lambda d: d["accessors"][pos].update(count=d["accessors"][pos]["count"] + 1), f"accessors[{pos}]")
    json_case("absurd accessor count", lambda d: d["accessors"][pos].update(count=10**12), f"accessors[{pos}].count")
    json_case("negative count", lambda d: d["accessors"][pos].update(count=-3), f"accessors[{pos}].count")
    json_case("count is a string", lambda d: d["accessors"][pos].update(count="12"),
              f"accessors[{pos}].count: expected an integer")
    json_case("wrong component type", lambda d: d["accessors"][pos].update(componentType=5123),
              f"accessors[{pos}]: componentType")
    json_case("unknown component type", lambda d: d["accessors"][pos].update(componentType=1), f"accessors[{pos}]: componentType")
    json_case("wrong type", lambda d: d["accessors"][pos].update(type="VEC2"), f"accessors[{pos}]: type VEC2")
    json_case("sparse accessor", lambda d: d["accessors"][pos].update(sparse={"count": 1}), f"accessors[{pos}]: sparse")
    json_case("buffer view past its buffer", lambda d: d["bufferViews"][bv].update(byteOffset=len(bin_chunk)),
              f"bufferViews[{bv}]")
    json_case("buffer view index out of range", lambda d: d["accessors"][pos].update(bufferView=10**6),
              "bufferViews: no bufferView 1000000")
    json_case("buffer longer than the BIN chunk", lambda d: d["buffers"][0].update(byteLength=len(bin_chunk) + 64),
              "buffers[0]: byteLength")
    json_case("absurd buffer", lambda d: d["buffers"][0].update(byteLength=2**40), "buffers[0]: byteLength")
    json_case("byteStride not a multiple of 4", lambda d: d["bufferViews"][bv].update(byteStride=13),
              f"bufferViews[{bv}].byteStride")
    json_case("mesh index out of range", lambda d: d["extensions"][EXT]["parts"][0].update(mesh=999),
              f"extensions.{EXT}.parts[0].mesh: meshes index 999 out of range")

    # External buffers.
    def external(uri):
        def change(d):
            d["buffers"].append({"uri": uri, "byteLength": 16})
            d["bufferViews"][bv]["buffer"] = len(d["buffers"]) - 1
        return change
    n = len(doc["buffers"])
    for uri in ("../x.bin", "sub/../../x.bin", "http://example.com/x.bin", "https://example.com/x.bin",
                "//example.com/x.bin", "file:///etc/passwd", "/etc/passwd", "C:/x.bin", "%2e%2e/x.bin"):
        json_case(f"external uri {uri}", external(uri), f"buffers[{n}].uri: refusing")
    json_case("missing external file", external("missing.bin"), f"buffers[{n}].uri: cannot read")
    json_case("bad data URI", external("data:application/octet-stream;base64,@@@@"),
              f"buffers[{n}].uri: data URI is not valid base64")

    # The glTF and the extension.
    json_case("glTF 3", lambda d: d["asset"].update(version="3.0"), "asset.version")
    json_case("required extension", lambda d: d.update(extensionsRequired=["KHR_draco_mesh_compression"]),
              "extensionsRequired: requires KHR_draco_mesh_compression")
    json_case("no extension", lambda d: d["extensions"].pop(EXT), f"extensions: no {EXT}")
    json_case("extension version 2", lambda d: d["extensions"][EXT].update(version=2), f"extensions.{EXT}.version")
    json_case("cell count mismatch", lambda d: d["extensions"][EXT].update(cellCount=685), f"extensions.{EXT}.cellCount")
    def absurd_grid(d):
        d["extensions"][EXT]["axes"]["yaw"].update(count=3600, step=0.1)
        d["extensions"][EXT]["axes"]["pitch"].update(count=1801, step=0.1)
        d["extensions"][EXT]["cellCount"] = 3600 * 1801
    json_case("absurd grid", absurd_grid, f"extensions.{EXT}.axes: 6483600 cells is over")
    json_case("yaw axis that does not wrap", lambda d: d["extensions"][EXT]["axes"]["yaw"].update(wrap=False),
              f"extensions.{EXT}.axes.yaw.wrap")
    json_case("unknown roll mode", lambda d: d["extensions"][EXT].update(rollMode="spin"), f"extensions.{EXT}.rollMode")
    json_case("parts not a list", lambda d: d["extensions"][EXT].update(parts={"a": 1}),
              f"extensions.{EXT}.parts: expected a list")
    # Every field of the extension against its schema (exporter/TOON25D_view_grid.schema.json), and
    # against the rest of the file.
    X = f"extensions.{EXT}"
    N = doc["extensions"][EXT]["cellCount"]
    for path, value, where in EXTENSION_CASES:
        json_case(f"extension {'.'.join(map(str, path))} = {value!r}"[:120], set_in_extension(path, value),
                  where.format(X=X, N=N))
    for name, change, where in values_cases(doc):
        json_case(f"axis values: {name}", change, where.format(X=X))
    json_case("extensionsUsed without the extension", lambda d: d["extensionsUsed"].remove(EXT),
              f"extensionsUsed: does not list {EXT}")
    def required_not_used(d):
        d["extensionsRequired"] = ["KHR_materials_unlit"]
        d["extensionsUsed"].remove("KHR_materials_unlit")
    json_case("required but not used", required_not_used, "extensionsUsed: does not list KHR_materials_unlit")
    json_case("mesh weights of the wrong length", lambda d: d["meshes"][0].update(weights=[1.0]),
              "meshes[0].weights: 1 weights for 2 morph targets")
    json_case("mesh weight not a number", lambda d: d["meshes"][0].update(weights=[1.0, "0"]),
              "meshes[0].weights[1]: expected a number")
    json_case("primitive material not the part's", lambda d: d["meshes"][0]["primitives"][0].update(material=1),
              "meshes[0].primitives[0].material: material 1, but the part says 0")
    json_case("attributes a list", lambda d: d["meshes"][0]["primitives"][0].update(attributes=[]),
              "meshes[0].primitives[0].attributes: expected an object, got a list")
    json_case("attributes without POSITION", lambda d: d["meshes"][0]["primitives"][0].update(attributes={}),
              "meshes[0].primitives[0].attributes: missing required field 'POSITION'")
    json_case("POSITION a string", lambda d: d["meshes"][0]["primitives"][0].update(attributes={"POSITION": "0"}),
              "meshes[0].primitives[0].attributes.POSITION: expected an integer, got a string")
    json_case("accessor count 2^31", lambda d: d["accessors"][pos].update(count=2**31), f"accessors[{pos}].count: 2147483648")
    json_case("accessor count 2^60", lambda d: d["accessors"][pos].update(count=2**60), f"accessors[{pos}].count: too large")
    json_case("too many nodes", lambda d: d["nodes"].extend([{}] * (MAX_ENTRIES + 1 - len(d["nodes"]))),
              f"nodes: {MAX_ENTRIES + 1} entries, over the player's limit of {MAX_ENTRIES}")
    root = doc["extensions"][EXT]["root"]
    json_case("a child listed twice", lambda d: d["nodes"][root]["children"].append(d["nodes"][root]["children"][0]),
              f"nodes[{root}].children[{len(doc['nodes'][root]['children'])}]: node 1 is listed twice")
    json_case("animation target not an object", lambda d: d["animations"][0]["channels"][0].update(target=7),
              "animations[0].channels[0].target: expected an object")
    anim = doc["animations"][0]
    color = next(c for c, ch in enumerate(anim["channels"]) if "node" not in ch["target"])
    cs = anim["channels"][color]["sampler"]
    json_case("color channel LINEAR", lambda d: d["animations"][0]["samplers"][cs].update(interpolation="LINEAR"),
              f"animations[0].samplers[{cs}].interpolation: view-grid samplers must be STEP")
    other = anim["samplers"][anim["channels"][0]["sampler"]]["output"]  # a VEC3 translation track
    json_case("color channel of VEC3", lambda d: d["animations"][0]["samplers"][cs].update(output=other),
              f"accessors[{other}]: type VEC3 where VEC4 is needed (used as animations[0].samplers[{cs}].output "
              f"(color of part 'eye_l'))")
    json_case("two color channels", lambda d: d["animations"][0]["channels"].append(d["animations"][0]["channels"][color]),
              f"animations[0].channels[{len(anim['channels'])}]: a second color channel for material 4")
    longer = bytearray(data + b"\0\0\0\0")
    struct.pack_into("<I", longer, 8, len(longer))
    out.append(("trailing bytes inside the length", bytes(longer), "chunk 2: header at byte"))
    json_case("LINEAR sampler", lambda d: d["animations"][0]["samplers"][0].update(interpolation="LINEAR"),
              "animations[0].samplers[0].interpolation")
    json_case("missing channel", lambda d: d["animations"][0].update(channels=d["animations"][0]["channels"][1:]),
              "animations[0].channels: no translation channel")
    json_case("camera with a cycle", lambda d: d["nodes"][d["extensions"][EXT]["camera"]].update(
        children=[d["extensions"][EXT]["camera"]]), "cycle")
    json_case("perspective camera", lambda d: d["cameras"][0].update(type="perspective"), "cameras[0].type")

    # The binary data.
    idx = doc["meshes"][0]["primitives"][0]["indices"]
    ibv = doc["bufferViews"][doc["accessors"][idx]["bufferView"]]
    bad = bytearray(bin_chunk)
    struct.pack_into("<H", bad, ibv.get("byteOffset", 0), 65535)
    out.append(("index out of range", pack_glb(doc, bytes(bad)), "meshes[0].primitives[0].indices: index 65535 is out of range"))
    bad = bytearray(bin_chunk)
    pbv = doc["bufferViews"][bv]
    struct.pack_into("<f", bad, pbv.get("byteOffset", 0), float("nan"))
    out.append(("NaN vertex", pack_glb(doc, bytes(bad)), f"accessors[{pos}]: holds NaN"))
    return out


def axis_values(doc, name):
    """An axis's cells' angles: its "values" (a refined axis), else start + i * step."""
    ax = doc["extensions"][EXT]["axes"][name]
    return list(ax.get("values") or [ax["start"] + i * ax["step"] for i in range(ax["count"])])


def values_cases(doc):
    """(name, change, expected "where: message" start) of bad "values" on a grid axis (format: 2.1).

    Made from the file's own axes, refined or not: the cell count never changes, so every case reaches
    the grid's checks (the cell count agrees with the tables).
    """
    yaw, pitch = axis_values(doc, "yaw"), axis_values(doc, "pitch")
    n = len(yaw)
    node = yaw.index(40.0)  # a coarse node with a neighbour on each side
    cases = []

    def case(name, axis, values, where, **fields):
        def change(d):
            ax = d["extensions"][EXT]["axes"][axis]
            ax.update(fields)
            if values is DROP:
                ax.pop("values", None)
            else:
                ax["values"] = values
        cases.append((name, change, where))

    Y = "{X}.axes.yaw"
    case("one too few", "yaw", yaw[:-1], f"{Y}.values: {n - 1} values, but count is {n} (one value per cell)")
    case("one too many", "yaw", yaw + [175.0], f"{Y}.values: {n + 1} values, but count is {n} (one value per cell)")
    case("not increasing", "yaw", yaw[:3] + [yaw[4], yaw[3]] + yaw[5:],
         f"{Y}.values: values must increase: values[4] = {yaw[3]:g} after {yaw[4]:g}")
    case("repeated", "yaw", yaw[:5] + [yaw[4]] + yaw[6:], f"{Y}.values: values must increase: values[5] = {yaw[4]:g}")
    case("first is not start", "yaw", [-179.5] + yaw[1:], f"{Y}.values: values[0] is -179.5, but the axis starts at -180")
    case("a coarse node missing", "yaw", yaw[:node] + [(yaw[node] + yaw[node + 1]) / 2] + yaw[node + 1:],
         f"{Y}.values: the coarse node 40 (start + 22 x 10) is not one of the values")
    case("last at start + 360", "yaw", yaw[:-1] + [180.0],
         f"{Y}.values: a wrapping axis's values must stay under start + 360 = 180, values[{n - 1}] is 180")
    case("past start + 360", "yaw", yaw[:-1] + [200.0], f"{Y}.values: a wrapping axis's values must stay under")
    case("a string", "yaw", yaw[:3] + ["0"] + yaw[4:], f"{Y}.values[3]: expected a number, got a string")
    case("null in the list", "yaw", yaw[:3] + [None] + yaw[4:], f"{Y}.values[3]: expected a number, got null")
    case("a boolean", "yaw", yaw[:-1] + [True], f"{Y}.values[{n - 1}]: expected a number, got a boolean")
    case("an object", "yaw", {"0": -180.0}, f"{Y}.values: expected a list, got an object")
    case("null", "yaw", None, f"{Y}.values: expected a list, got null")
    case("coarse steps short of 360", "yaw", yaw, f"{Y}: a wrapping axis must cover 360 degrees, 34 coarse steps x "
                                                  f"10.5 do not", step=10.5)
    case("uniform, short of 360", "yaw", DROP, f"{Y}: a wrapping axis must cover 360 degrees, {n} x 10.5 does not",
         step=10.5)
    P = "{X}.axes.pitch"
    case("pitch ends off a coarse node", "pitch", pitch[:-1] + [89.5],
         f"{P}.values: the last value 89.5 is not a coarse node (start + m x 10)")
    case("pitch past its coarse nodes", "pitch", pitch[:-1] + [1e300], f"{P}.values: values[{len(pitch) - 1}] = 1e+300 "
                                                                      f"is past the {len(pitch)} coarse nodes")
    case("pitch coarse node missing", "pitch", [1.0 if v == 0.0 else v for v in pitch],
         f"{P}.values: the coarse node 0 (start + 9 x 10) is not one of the values")
    case("pitch of extra nodes only", "pitch", [-90.0 + 0.25 * i for i in range(len(pitch) - 1)] + [-70.0],
         f"{P}.values: the coarse node -80 (start + 1 x 10) is not one of the values")

    def over_the_cap(d):
        # 65,537 yaw cells of one pitch: under the cell limit, over the axis's (its values never walked).
        e = d["extensions"][EXT]
        e["axes"]["yaw"].update(count=65537, values=[0.0])
        e["axes"]["pitch"].update(count=1)
        e["cellCount"] = e["fidelity"]["cells"] = 65537
    cases.append(("a refined axis over 65536 cells", over_the_cap, f"{Y}.count: must be at most 65536, got 65537"))
    return cases


DROP = object()  # a field removed


def set_in_extension(path, value):
    """A change to the extension: the value at `path` (keys and indices) set, or removed (DROP)."""
    def change(d):
        node = d["extensions"][EXT]
        for k in path[:-1]:
            node = node[k]
        if value is DROP:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return change


# (path in the extension, new value or DROP, expected "where: message" start; {X} is the extension's place).
# The chick: one pose, N cells (36 x 19 x 1 coarse, more where the exporter refines the grid), 2 key views
# (front, right), 9 parts; part 4 (eye_l) is the only one whose color is animated. {N} is its cell count.
EXTENSION_CASES = [
    (("version",), "1", "{X}.version: expected a number, got a string"),
    (("version",), 1.5, "{X}.version: format version 1.5, this player reads version 1"),
    (("generator",), DROP, "{X}: missing required field 'generator'"),
    (("generator",), 7, "{X}.generator: expected a string"),
    (("model",), DROP, "{X}: missing required field 'model'"),
    (("modelScale",), 0, "{X}.modelScale: must be over 0, got 0"),
    (("height",), 0, "{X}.height: must be over 0, got 0"),
    (("height",), -1, "{X}.height: must be over 0, got -1"),
    (("eulerOrder",), "Ry*Rx*Rz", "{X}.eulerOrder: expected one of 'Rz*Rx*Ry', got 'Ry*Rx*Rz'"),
    (("axes",), DROP, "{X}: missing required field 'axes'"),
    (("axes", "pitch"), DROP, "{X}.axes: missing required field 'pitch'"),
    (("axes", "yaw", "step"), 0, "{X}.axes.yaw.step: must be over 0, got 0"),
    (("axes", "yaw", "step"), -10, "{X}.axes.yaw.step: must be over 0, got -10"),
    (("axes", "pitch", "start"), "0", "{X}.axes.pitch.start: expected a number, got a string"),
    (("axes", "roll", "wrap"), "yes", "{X}.axes.roll.wrap: expected true or false"),
    (("axes", "roll", "count"), 0, "{X}.axes.roll.count: must be at least 1, got 0"),
    (("cellOrder",), ["roll", "pitch", "yaw"], "{X}.cellOrder: expected [\"yaw\", \"pitch\", \"roll\"]"),
    (("cellOrder",), DROP, "{X}: missing required field 'cellOrder'"),
    (("cellCount",), "684", "{X}.cellCount: expected an integer, got a string"),
    (("cellCount",), DROP, "{X}: missing required field 'cellCount'"),
    (("cellCount",), 10**12, "{X}.cellCount: 1000000000000, but the axes make {N} cells"),
    (("cellDuration",), 0, "{X}.cellDuration: must be over 0, got 0"),
    (("sampleOffset",), 1.5, "{X}.sampleOffset: must be at most 1, got 1.5"),
    (("sampleOffset",), DROP, "{X}: missing required field 'sampleOffset'"),
    (("rollMode",), 3, "{X}.rollMode: expected a string"),
    (("alpha",), 4, "{X}.alpha: must be under 0, got 4"),
    (("weighting",), "euclid", "{X}.weighting: expected one of 'frobenius', got 'euclid'"),
    (("hiddenAlpha",), 2, "{X}.hiddenAlpha: must be at most 1, got 2"),
    (("layering",), [], "{X}.layering: expected an object, got a list"),
    (("layering", "mode"), "z", "{X}.layering.mode: expected one of 'depth', 'rank', got 'z'"),
    (("layering", "spacing"), 0, "{X}.layering.spacing: must be over 0, got 0"),
    (("layering", "minGap"), -1, "{X}.layering.minGap: must be over 0, got -1"),
    (("colorSpace",), "linear", "{X}.colorSpace: expected one of 'sRGB', got 'linear'"),
    (("root",), -1, "{X}.root: must be at least 0, got -1"),
    (("camera",), "camera", "{X}.camera: expected an integer, got a string"),
    (("baseView",), "back", "{X}.baseView: 'back' is not one of the key views"),
    (("keyViews",), [], "{X}.keyViews: expected at least 1 element, got 0"),
    (("keyViews", 0, "pitch"), 120, "{X}.keyViews[0].pitch: must be at most 90, got 120"),
    (("keyViews", 0, "roll"), DROP, "{X}.keyViews[0]: missing required field 'roll'"),
    (("keyViews", 1, "target"), 0, "{X}.keyViews[1].target: must be 1: the key views are listed in morph-target order"),
    (("keyViews", 1, "pose"), 3, "{X}.keyViews[1].pose: poses index 3 out of range (the file has 1 poses)"),
    (("poses",), [], "{X}.poses: expected at least 1 element, got 0"),
    (("poses", 0, "time"), "0", "{X}.poses[0].time: expected a number, got a string"),
    (("poses", 0, "name"), DROP, "{X}.poses[0]: missing required field 'name'"),
    (("poses", 0, "viewWeights"), DROP, "{X}.poses[0]: missing required field 'viewWeights'"),
    (("loop",), "no", "{X}.loop: expected true or false, got a string"),
    (("duration",), -1, "{X}.duration: must be at least 0, got -1"),
    (("parts", 0, "anchors3d"), [], "{X}.parts[0].anchors3d: one anchor per pose: expected 1, got 0"),
    (("parts", 0, "anchors3d", 0), [0, 0], "{X}.parts[0].anchors3d[0]: expected 3 elements, got 2"),
    (("parts", 0, "distortions"), [[0, 0]], "{X}.parts[0].distortions: one distortion per key view: expected 2, got 1"),
    (("parts", 0, "distortions", 1), [0, "x"], "{X}.parts[0].distortions[1][1]: expected a number"),
    (("parts", 0, "depthBias"), None, "{X}.parts[0].depthBias: expected a number, got null"),
    (("parts", 0, "keyTargets"), 3, "{X}.parts[0].keyTargets: must be 2, one per key view, got 3"),
    (("parts", 0, "correctives"), -1, "{X}.parts[0].correctives: must be at least 0, got -1"),
    (("parts", 0, "correctives"), 1, "{X}.parts[0]: keyTargets + correctives = 3, but mesh 0 has 2 targets"),
    (("parts", 0, "material"), DROP, "{X}.parts[0]: missing required field 'material'"),
    (("parts", 4, "colorAnimated"), False, "{X}.parts[4].colorAnimated: false, but animations[0] animates the color "
                                           "of material 4"),
    (("parts", 0, "fidelity"), DROP, "{X}.parts[0]: missing required field 'fidelity'"),
    (("parts", 0, "fidelity", "maxError"), -1, "{X}.parts[0].fidelity.maxError: must be at least 0, got -1"),
    (("parts", 0, "fidelity", "meanError"), 1.0, "{X}.parts[0].fidelity.meanError: 1 is over maxError"),
    (("fidelity",), DROP, "{X}: missing required field 'fidelity'"),
    (("fidelity", "tolerance"), 0, "{X}.fidelity.tolerance: must be over 0, got 0"),
    (("fidelity", "cells"), 100, "{X}.fidelity.cells: 100, but {N} cells x 1 poses make {N}"),
    (("fidelity", "betweenCells"), 1, "{X}.fidelity.betweenCells: expected an object, got an integer"),
    (("fidelity", "betweenCells", "views"), 0, "{X}.fidelity.betweenCells.views: must be at least 1, got 0"),
    (("fidelity", "betweenCells", "p95Error"), 1.0, "{X}.fidelity.betweenCells.p95Error: 1 is over maxError"),
    (("fidelity", "betweenCells", "worstView"), [1, 2], "{X}.fidelity.betweenCells.worstView: expected 3 elements, got 2"),
    (("fidelity", "betweenCells", "worstPart"), "nobody", "{X}.fidelity.betweenCells.worstPart: 'nobody' is not one of "
                                                          "the parts"),
]


def test_every_broken_file_gives_one_located_error(good, tmp_path):
    cases = corpus(good)
    assert len(cases) > 50
    for name, data, where in cases:
        path = tmp_path / "broken.glb"
        path.write_bytes(data)
        with pytest.raises(LoadError) as e:
            load_character(path)
        message = str(e.value)
        assert message.startswith(f"{path}: "), (name, message)
        assert where in message, f"{name}: expected {where!r} in {message!r}"
        assert "\n" not in message, name


def test_cli_prints_one_line_without_a_traceback(good, tmp_path):
    _, doc, bin_chunk = good
    d = copy.deepcopy(doc)
    d["accessors"][0]["byteOffset"] = 10**6
    path = tmp_path / "broken.glb"
    path.write_bytes(pack_glb(d, bin_chunk))
    for args in (["render", str(path), "-o", str(tmp_path / "x.png")], ["bench", str(path)]):
        done = subprocess.run([sys.executable, "-m", "toon25d", *args], capture_output=True, text=True, timeout=120)
        assert done.returncode == 1, done.stderr
        assert "Traceback" not in done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"toon25d {args[0]}: {path}: accessors[0]"), lines
        assert not (tmp_path / "x.png").exists()


def test_buffers_in_data_uris_and_side_files_load(good, tmp_path):
    """The checks refuse what is unsafe, not every external buffer."""
    _, doc, bin_chunk = good
    ref = load_bytes(pack_glb(doc, bin_chunk))
    d = copy.deepcopy(doc)
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bin_chunk).decode()
    a = load_bytes(pack_glb(d))
    d["buffers"][0]["uri"] = "side%20car.bin"
    (tmp_path / "side car.bin").write_bytes(bin_chunk)
    (tmp_path / "char.glb").write_bytes(pack_glb(d))
    b = load_character(tmp_path / "char.glb")
    for c in (a, b):
        np.testing.assert_array_equal(c.poses[0].translation, ref.poses[0].translation)
    with pytest.raises(LoadError, match="need the file's folder"):
        load_bytes(pack_glb(d))
    os.symlink("/etc/hostname", tmp_path / "link.bin")
    d["buffers"][0]["uri"] = "link.bin"
    (tmp_path / "char.glb").write_bytes(pack_glb(d))
    with pytest.raises(LoadError, match="outside the file's folder"):
        load_character(tmp_path / "char.glb")


def test_axis_values_that_follow_the_rules_load(good):
    """The uniform axes written out as "values" (one coarse node 1e-7 off, as a writer may round it) play the same."""
    _, doc, bin_chunk = good
    ref = load_bytes(pack_glb(doc, bin_chunk))
    d = copy.deepcopy(doc)
    axes = d["extensions"][EXT]["axes"]
    for name in ("yaw", "pitch", "roll"):
        axes[name]["values"] = axis_values(doc, name)
    axes["pitch"]["values"][axes["pitch"]["values"].index(0.0)] += 1e-7
    ch = load_bytes(pack_glb(d, bin_chunk))
    for name in ("yaw", "pitch", "roll"):
        assert list(getattr(ch.grid, name).values) == axes[name]["values"]
    a, b = Player(ref), Player(ch)
    rng = np.random.default_rng(4)
    for yaw, pitch, roll in rng.uniform([-180, -89, -30], [180, 89, 30], (50, 3)):
        for mode in ("smooth", "limited"):
            fa, fb = a.update(yaw, pitch, roll, mode=mode), b.update(yaw, pitch, roll, mode=mode)
            assert [k for k, w in fa.cells if w > 1e-6] == [k for k, w in fb.cells if w > 1e-6]
            np.testing.assert_allclose(fb.values, fa.values, atol=1e-5)


# ---- fuzzing -----------------------------------------------------------------------------------

def check_loaded(ch):
    """A file that loads must be usable: finite tables, indices in range, a frame evaluates."""
    assert ch.part_count >= 1 and ch.cell_count == ch.grid.count
    for p in ch.parts:
        assert np.all(np.isfinite(p.rest)) and np.all(np.isfinite(p.targets))
        assert p.triangles.min() >= 0 and p.triangles.max() < len(p.rest)
    for pose in ch.poses:
        for a in (pose.translation, pose.roll, pose.weights, pose.colors, pose.view_weights):
            assert np.all(np.isfinite(a))
    pack_meshes(ch)
    f = Player(ch).update(37.0, -12.0, 5.0, 0.3)
    assert np.all(np.isfinite(f.values))


def load_or_error(data):
    try:
        ch = load_bytes(data)
    except LoadError as e:
        assert str(e) and "\n" not in str(e)
        # The last-resort guard of load_bytes must never be what catches a bad file: every
        # problem should be found by a check that names its place.
        assert "unreadable file" not in str(e), str(e)
        return
    check_loaded(ch)


FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                        HealthCheck.function_scoped_fixture])


@FUZZ
@given(data=st.data())
def test_fuzz_bytes(good, data):
    raw, _, _ = good
    b = bytearray(raw)
    edits = data.draw(st.lists(st.tuples(st.integers(0, len(b) - 1), st.integers(0, 255)), min_size=1, max_size=8))
    for i, v in edits:
        b[i] = v
    if data.draw(st.booleans()):
        b = b[:data.draw(st.integers(0, len(b)))]
    load_or_error(bytes(b))


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node[:6]):  # the first few elements of long lists are enough
            yield from _paths(v, prefix + (i,))


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-2**40, 2**40) | st.floats(allow_nan=False, allow_infinity=False)
    | st.sampled_from([0, 1, -1, 2**31, 2**32 + 1, 10**9, 0.5, "", "VEC3", "STEP", "../x.bin", "http://x/y"]),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=8)


@FUZZ
@given(data=st.data())
def test_fuzz_json(good, data):
    _, doc, bin_chunk = good
    d = copy.deepcopy(doc)
    paths = [p for p in _paths(d) if p]
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        parent = d
        try:
            for key in path[:-1]:
                parent = parent[key]
            if data.draw(st.booleans()) or not isinstance(parent, dict):
                parent[path[-1]] = data.draw(JSON_VALUES)
            else:
                parent.pop(path[-1], None)
        except (KeyError, IndexError, TypeError):
            continue
    load_or_error(pack_glb(d, bin_chunk))


@FUZZ
@given(data=st.data())
def test_fuzz_binary_data(good, data):
    """Garbage in the BIN chunk (floats, indices, times): the numbers themselves must be checked."""
    _, doc, bin_chunk = good
    b = bytearray(bin_chunk)
    for _ in range(data.draw(st.integers(1, 20))):
        i = data.draw(st.integers(0, len(b) - 4)) & ~3
        struct.pack_into("<I", b, i, data.draw(st.sampled_from([0xFFFFFFFF, 0x7FC00000, 0x7F800000, 0, 0xFFFF,
                                                                 0x4E6E6B28, data.draw(st.integers(0, 2**32 - 1))])))
    load_or_error(pack_glb(doc, bytes(b)))
