"""Exported files: the Khronos glTF-Validator, trimesh and pygltflib load them, and the glTF layout of docs/file-format.md.

Every sample in samples/ and every model of export_models.BUILT is exported once (module fixture).
"""
import json
import os

import numpy as np
import pygltflib
import pytest
import trimesh

from export_models import BUILT, SAMPLES, export_doc
from toon25d.core import read_model
from toon25d.exporter import EXTENSION_NAME, ValidatorUnavailable, export_model, validate_glb
from toon25d.exporter.grid_extension import load_schema

CASES = [("sample", os.path.basename(p)[: -len(".toon.json")]) for p in SAMPLES] + [("built", n) for n in BUILT]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """name -> (glb path, report, model) for every case, exported once."""
    folder = tmp_path_factory.mktemp("exported")
    out = {}
    for kind, name in CASES:
        if kind == "sample":
            src = next(p for p in SAMPLES if os.path.basename(p) == f"{name}.toon.json")
            glb = folder / f"{name}.glb"
            out[name] = (glb, export_model(src, glb), read_model(src))
        else:
            glb, report = export_doc(folder, BUILT[name](), name=name)
            out[name] = (glb, report, read_model(str(glb)[: -len(".glb")] + ".toon.json"))
    return out


def _validate(path):
    try:
        return validate_glb(path)
    except ValidatorUnavailable as e:
        # Not a skip: the validator is part of the project's setup (npm ci --prefix tools/gltf-validator).
        pytest.fail(f"glTF-Validator unavailable: {e}")


@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
@pytest.mark.parametrize("kind,name", CASES, ids=[n for _, n in CASES])
def test_validator_no_errors_no_warnings(exported, kind, name):
    report = _validate(exported[name][0])
    issues = report["issues"]
    bad = [m for m in issues["messages"] if m["severity"] <= 1]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, bad
    # The only infos we accept, each explained in the report: our extension is unknown to the
    # validator, its KHR_animation_pointer support is partial, and the extension's tables are
    # accessors that no standard glTF object references.
    allowed = {"UNSUPPORTED_EXTENSION", "INCOMPLETE_EXTENSION_SUPPORT", "UNUSED_OBJECT"}
    assert {m["code"] for m in issues["messages"]} <= allowed
    unsupported = [m for m in issues["messages"] if m["code"] == "UNSUPPORTED_EXTENSION"]
    assert [EXTENSION_NAME in m["message"] for m in unsupported] == [True]


@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
def test_validator_catches_a_broken_file(exported, tmp_path):
    """The validator check can fail: a file whose POSITION bounds are wrong gets an error."""
    glb = exported["twoview"][0]
    gltf = pygltflib.GLTF2.load(glb)
    gltf.accessors[0].max = [123.0, 123.0, 123.0]
    bad = tmp_path / "bad.glb"
    gltf.save_binary(str(bad))
    assert _validate(bad)["issues"]["numErrors"] > 0


@pytest.mark.parametrize("kind,name", CASES, ids=[n for _, n in CASES])
def test_trimesh_loads(exported, kind, name):
    glb, report, model = exported[name]
    scene = trimesh.load(glb, force="scene")
    assert len(scene.geometry) == len(model.parts)
    faces = sum(len(g.faces) for g in scene.geometry.values())
    assert faces == sum(len(p.triangles) for p in model.parts)


@pytest.mark.parametrize("kind,name", CASES, ids=[n for _, n in CASES])
def test_pygltflib_loads_and_layout(exported, kind, name):
    glb, report, model = exported[name]
    gltf = pygltflib.GLTF2.load(glb)
    ext = gltf.extensions[EXTENSION_NAME]
    assert gltf.asset.version == "2.0"
    assert EXTENSION_NAME in gltf.extensionsUsed and "KHR_materials_unlit" in gltf.extensionsUsed
    assert not gltf.extensionsRequired  # never required: plain viewers still show the character
    # One scene: the root (named after the model) with the parts in source order, and a camera.
    scene = gltf.scenes[gltf.scene]
    root = gltf.nodes[ext["root"]]
    assert root.name == model.name and scene.nodes == [ext["root"], ext["camera"]]
    assert [gltf.nodes[c].name for c in root.children] == [p.name for p in model.parts]
    cam = gltf.cameras[gltf.nodes[ext["camera"]].camera]
    assert cam.type == "orthographic" and cam.orthographic.xmag > 0 and cam.orthographic.zfar > cam.orthographic.znear
    # Per part: one mesh, one triangle primitive, z = 0 rest shape, targets named, unlit material.
    n_keys = sum(len(p.views) for p in model.poses)
    for i, part in enumerate(model.parts):
        node = gltf.nodes[root.children[i]]
        mesh = gltf.meshes[node.mesh]
        prim = mesh.primitives[0]
        assert len(mesh.primitives) == 1 and prim.mode == pygltflib.TRIANGLES
        pos = gltf.accessors[prim.attributes.POSITION]
        assert pos.type == "VEC3" and pos.componentType == pygltflib.FLOAT and pos.count == len(part.vertices)
        assert pos.min[2] == 0.0 and pos.max[2] == 0.0
        names = mesh.extras["targetNames"]
        assert len(names) == len(prim.targets) == len(mesh.weights)
        assert len(names) == n_keys + ext["parts"][i]["correctives"]
        assert names[:n_keys] == [k["name"] for k in ext["keyViews"]]
        mat = gltf.materials[prim.material]
        assert "KHR_materials_unlit" in mat.extensions and mat.doubleSided is True
        # BLEND if translucent, else MASK where a pointer channel animates the color (Blender's
        # importer needs an alpha socket for it; alpha 1 over the cutoff draws as OPAQUE), else OPAQUE.
        pointer = f"/materials/{prim.material}/pbrMetallicRoughness/baseColorFactor"
        animated = any(c.target.path == "pointer" and c.target.extensions["KHR_animation_pointer"]["pointer"] == pointer
                       for a in gltf.animations for c in a.channels)
        assert mat.alphaMode == "BLEND" or mat.alphaMode == ("MASK" if animated else "OPAQUE")
    # Animations: one per pose, named view_grid[:pose], four STEP channels per part.
    assert [gltf.animations[p["animation"]].name for p in ext["poses"]] == (
        ["view_grid"] if not model.posed else [f"view_grid:{p.name}" for p in model.poses])
    for p in ext["poses"]:
        anim = gltf.animations[p["animation"]]
        assert all(s.interpolation == "STEP" for s in anim.samplers)
        paths = [(c.target.node, c.target.path) for c in anim.channels if c.target.path != "pointer"]
        assert sorted(paths) == sorted((n, path) for n in root.children
                                       for path in ("translation", "rotation", "scale", "weights"))
        times = gltf.accessors[anim.samplers[0].input]
        assert times.count == ext["cellCount"] + 1 and times.min == [0.0] and times.max == [float(ext["cellCount"])]


@pytest.mark.parametrize("kind,name", CASES, ids=[n for _, n in CASES])
def test_extension_matches_schema(exported, kind, name):
    ext = pygltflib.GLTF2.load(exported[name][0]).extensions[EXTENSION_NAME]
    errors = schema_errors(ext, load_schema())
    assert errors == []


def test_schema_check_can_fail(exported):
    ext = json.loads(json.dumps(pygltflib.GLTF2.load(exported["twoview"][0]).extensions[EXTENSION_NAME]))
    ext["rollMode"] = "sideways"
    ext["parts"][0]["node"] = -1
    del ext["cellCount"]
    ext["surprise"] = 1
    errors = schema_errors(ext, load_schema())
    assert len(errors) == 4, errors


def test_materials_linear_and_alpha_modes(exported):
    gltf = pygltflib.GLTF2.load(exported["fading"][0])
    # fading: the ear is "#22222280" (alpha 0.5): BLEND; its sRGB 0x22 is linear 0.0159.
    ear = gltf.materials[1]
    assert ear.alphaMode == "BLEND"
    srgb = 0x22 / 255
    assert ear.pbrMetallicRoughness.baseColorFactor[0] == pytest.approx(((srgb + 0.055) / 1.055) ** 2.4, rel=1e-6)
    assert ear.pbrMetallicRoughness.baseColorFactor[3] == pytest.approx(0x80 / 255, rel=1e-6)
    assert gltf.materials[0].alphaMode == "OPAQUE"
    # The ear's color varies with the view: a KHR_animation_pointer channel on its material.
    pointers = [c.target.extensions["KHR_animation_pointer"]["pointer"]
                for c in gltf.animations[0].channels if c.target.path == "pointer"]
    assert pointers == ["/materials/1/pbrMetallicRoughness/baseColorFactor"]
    assert "KHR_animation_pointer" in gltf.extensionsUsed


def test_no_pointer_extension_when_colors_are_fixed(exported):
    gltf = pygltflib.GLTF2.load(exported["flat"][0])
    assert "KHR_animation_pointer" not in gltf.extensionsUsed
    assert not any(c.target.path == "pointer" for a in gltf.animations for c in a.channels)


def test_buffer_views_are_aligned(exported):
    for name, (glb, _, _) in exported.items():
        gltf = pygltflib.GLTF2.load(glb)
        assert all(v.byteOffset % 4 == 0 for v in gltf.bufferViews), name
        data = glb.read_bytes()
        json_len = int.from_bytes(data[12:16], "little")
        assert (20 + json_len) % 4 == 0 and len(data) % 4 == 0, name


# -- a small JSON-schema checker (the keywords our schema uses), as jsonschema is not a dependency --

def schema_errors(value, schema, root=None, path="$"):
    """Errors of `value` against `schema` (draft 2020-12 subset: type, const, enum, required,
    properties, additionalProperties, items, prefixItems, minItems, maxItems, minimum, maximum,
    exclusiveMinimum, exclusiveMaximum, $ref to #/$defs)."""
    root = schema if root is None else root
    if "$ref" in schema:
        name = schema["$ref"].split("/")[-1]
        merged = dict(root["$defs"][name], **{k: v for k, v in schema.items() if k != "$ref"})
        return schema_errors(value, merged, root, path)
    errors = []
    types = {"object": dict, "array": list, "string": str, "boolean": bool}
    t = schema.get("type")
    if t in types and not isinstance(value, types[t]):
        return [f"{path}: expected {t}"]
    if t in ("number", "integer") and (isinstance(value, bool) or not isinstance(value, (int, float))
                                        or (t == "integer" and not float(value).is_integer())):
        return [f"{path}: expected {t}"]
    if "const" in schema and value != schema["const"]:
        errors.append(f"{path}: expected {schema['const']!r}")
    if "enum" in schema and value not in schema["enum"]:
        errors.append(f"{path}: not one of {schema['enum']}")
    for key, test in (("minimum", lambda v, m: v >= m), ("maximum", lambda v, m: v <= m),
                      ("exclusiveMinimum", lambda v, m: v > m), ("exclusiveMaximum", lambda v, m: v < m)):
        if key in schema and isinstance(value, (int, float)) and not test(value, schema[key]):
            errors.append(f"{path}: {key} {schema[key]}")
    if isinstance(value, dict):
        for key in schema.get("required", []):
            if key not in value:
                errors.append(f"{path}: missing {key}")
        props = schema.get("properties", {})
        for key, v in value.items():
            if key in props:
                errors += schema_errors(v, props[key], root, f"{path}.{key}")
            elif schema.get("additionalProperties") is False:
                errors.append(f"{path}: unexpected {key}")
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0) or len(value) > schema.get("maxItems", np.inf):
            errors.append(f"{path}: {len(value)} items")
        prefix = schema.get("prefixItems", [])
        for k, item in enumerate(value):
            sub = prefix[k] if k < len(prefix) else schema.get("items")
            if sub is not None:
                errors += schema_errors(item, sub, root, f"{path}[{k}]")
    return errors
