// load.js: a toon25d .glb into plain typed arrays, trusting nothing.
//
// The JavaScript port of toon25d.runtime's loader, check for check and in the same order, so
// that a file the Python player refuses is refused here too, at the same place
// ("accessors[12].count: ..."). Its modules mirror the Python loader's one to one, so that each
// can be read beside the module it ports:
//   load.js           load.py: the root extension TOON25D_view_grid read against its schema and
//                     the rest of the file, the node hierarchy and camera, and `loadGlb`;
//   glb_container.js  glb_container.py: the GLB header and chunks, the JSON parsed;
//   json_at.js        json_at.py: `At`, typed and located reads of the glTF JSON;
//   gltf_data.js      gltf_data.py: buffers, buffer views and accessors, bounds-checked;
//   grid_axis.js      file_format/grid_axis.py's coarse_nodes: a refined axis's rules;
//   errors.js         errors.py: `LoadError`;
//   python_builtins.js  what the Python messages get from Python itself (format(x, "g"), repr, round).
// Any problem is one `LoadError`; a last-resort guard turns anything else into one. It reads only
// the bytes it is given: external buffers are refused unless they are data: URIs (the Python
// loader's `load_bytes`, which has no folder to read side files from), so it never makes a
// request. No DOM, no three.js: the page and the tests import it alike, by the bare names of the
// page's import map (runtime/preview_page.py's MODULES).

import { LoadError } from "toon25d-errors";
import { MAX_FILE_BYTES, parseGlb, parseJson } from "toon25d-glb-container";
import { FLOAT, GltfData, INDEX_TYPES } from "toon25d-gltf-data";
import { At } from "toon25d-json-at";
import { fmtG, pyRound, repr } from "toon25d-python-builtins";
import { NODE_TOLERANCE, coarseNodes } from "toon25d-grid-axis";

// The loader's public names in one place: the page and the tests import them from here.
export { At, LoadError, MAX_FILE_BYTES, NODE_TOLERANCE, coarseNodes, fmtG, parseGlb, parseJson };

export const EXTENSION = "TOON25D_view_grid";
export const FORMAT_MAJOR = 1;

const FRACTIONS = [FLOAT, 5121, 5123];
const SUPPORTED_REQUIRED = ["KHR_materials_unlit"];

const MAX_PARTS = 4096;
const MAX_TARGETS = 256;
const MAX_VERTICES = 2 ** 21;
const MAX_TRIANGLES = 2 ** 22;
const MAX_CELLS = 2 ** 20;
const MAX_AXIS_VALUES = 65536; // cells of one refined axis (the cell limit still bounds the whole grid)
const MAX_TABLE_FLOATS = 2 ** 26;
const MAX_POSES = 256;
// Entries of any top-level glTF list (and of an animation's channels or samplers): load.py's MAX_ENTRIES.
export const MAX_ENTRIES = 2 ** 18;
const TOP_LEVEL_LISTS = ["accessors", "animations", "buffers", "bufferViews", "cameras", "extensionsRequired",
  "extensionsUsed", "images", "materials", "meshes", "nodes", "samplers", "scenes", "skins", "textures"];
const COLOR_POINTER = /^\/materials\/([0-9]{1,9})\/pbrMetallicRoughness\/baseColorFactor$/;

// ---- node matrices (column-major 4x4 as Float64Array(16), glTF's layout) ----------------------

function matMul(a, b) {
  const out = new Float64Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  }
  return out;
}

function identity() {
  const m = new Float64Array(16);
  m[0] = m[5] = m[10] = m[15] = 1;
  return m;
}

function quatMatrix(q, at) {
  let [x, y, z, w] = q;
  let n = Math.sqrt(x * x + y * y + z * z + w * w);
  if (!(n > 0.99 && n < 1.01)) {
    if (at) throw at.error(`rotation quaternion is not unit length (norm ${fmtG(n)})`);
    n = n || 1.0;
  }
  x /= n; y /= n; z /= n; w /= n;
  return [
    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
  ];
}

function nodeMatrix(node) {
  if (node.has("matrix")) return Float64Array.from(node.key("matrix").asNumbers(16));
  const t = node.key("translation", [0, 0, 0]).asNumbers(3);
  const q = node.key("rotation", [0, 0, 0, 1]).asNumbers(4);
  const s = node.key("scale", [1, 1, 1]).asNumbers(3);
  const r = quatMatrix(q, node);
  const m = identity();
  for (let row = 0; row < 3; row++) {
    for (let col = 0; col < 3; col++) m[col * 4 + row] = r[row][col] * s[col];
  }
  m[12] = t[0]; m[13] = t[1]; m[14] = t[2];
  return m;
}

// ---- the reader -------------------------------------------------------------------------------

/** An error record (load.py's `errors`): each of `names` a number >= 0, no mean or percentile over the max. */
function errorRecord(at, names) {
  const values = {};
  for (const name of names) values[name] = at.key(name).asNumber(0.0);
  for (const name of ["meanError", "p95Error"]) {
    if (name in values && values[name] > values.maxError) {
      throw at.key(name).error(`${fmtG(values[name])} is over maxError ${fmtG(values.maxError)}`);
    }
  }
}

class Reader {
  constructor(doc, data) {
    this.doc = doc;
    this.data = data;
  }

  character() {
    const doc = this.doc;
    this.sizes(doc);
    const asset = doc.key("asset");
    const version = asset.key("version").asStr();
    if (version.split(".")[0] !== "2") throw asset.key("version").error(`glTF version ${repr(version)}, only 2.x is supported`);
    const required = doc.key("extensionsRequired", []).items().map((a) => a.asStr());
    const unknown = required.filter((r) => !SUPPORTED_REQUIRED.includes(r));
    if (unknown.length) throw doc.key("extensionsRequired").error(`requires ${unknown.join(", ")}, which the player does not support`);
    const exts = doc.key("extensions", {});
    if (!exts.has(EXTENSION)) {
      throw exts.error(`no ${EXTENSION} extension: not a toon25d view-grid file (export it with toon25d export)`);
    }
    const usedAt = doc.key("extensionsUsed", []);
    const used = usedAt.items().map((a) => a.asStr());
    for (const name of [EXTENSION, ...required]) {
      if (!used.includes(name)) throw usedAt.error(`does not list ${name}, which the file uses`);
    }
    const ext = exts.key(EXTENSION);
    this.ext = ext;
    const major = ext.key("version").asNumber();
    if (major !== FORMAT_MAJOR) {
      throw ext.key("version").error(`format version ${fmtG(major)}, this player reads version ${FORMAT_MAJOR}`);
    }
    this.fields(ext);

    const grid = this.grid(ext);
    this.cells = grid.count;
    const partsAt = ext.key("parts").items(1, MAX_PARTS);
    this.partCount = partsAt.length;
    const root = ext.key("root").asIndex("nodes", doc);
    const nNodes = doc.key("nodes").asList().length;
    this.parent = this.nodeParents(); // (before anything walks the hierarchy)
    const rootNode = doc.key("nodes").item(root, "node");
    const children = rootNode.key("children", []).items(0, nNodes).map((c) => c.asInt());
    const keyViews = this.keyViews(ext);
    const nPoses = ext.key("poses").asList(1).length;

    const parts = [];
    const meta = [];
    let totalVertices = 0;
    partsAt.forEach((p) => {
      const info = this.partInfo(p, children);
      const mesh = this.partMesh(info, p);
      totalVertices += mesh.vertexCount;
      if (totalVertices > MAX_VERTICES) throw p.error(`the parts' meshes add up to over ${MAX_VERTICES} vertices`);
      parts.push(mesh);
      meta.push(info);
    });
    const nodes = meta.map((m) => m.node);
    if (new Set(nodes).size !== nodes.length) throw ext.key("parts").error("two parts share a node");
    const maxTargets = Math.max(...parts.map((m) => m.targets.length));
    const perCell = this.partCount * (10 + maxTargets);
    if (perCell * this.cells * nPoses > MAX_TABLE_FLOATS) {
      throw ext.error(`${nPoses} poses x ${this.cells} cells x ${this.partCount} parts is more table than the player will hold`);
    }
    const poses = this.poses(ext, meta, parts, keyViews, maxTargets);
    const loop = ext.key("loop").asBool();
    const duration = ext.key("duration").asNumber(0.0);
    if (loop && poses.length > 1 && !(duration > poses[poses.length - 1].time - poses[0].time)) {
      const span = poses[poses.length - 1].time - poses[0].time;
      throw ext.key("duration").error(`${fmtG(duration)} must be longer than the poses' span (${fmtG(span)}) for a loop`);
    }

    let rootT = rootNode.key("translation", [0, 0, 0]).asNumbers(3);
    let rootS = rootNode.key("scale", [1, 1, 1]).asNumbers(3);
    if (rootNode.has("matrix")) {
      const m = nodeMatrix(rootNode);
      for (let r = 0; r < 3; r++) {
        for (let c = 0; c < 3; c++) {
          if (r !== c && Math.abs(m[c * 4 + r]) > 1e-8) {
            throw rootNode.error("the root node's matrix must be a translation and scale (the player sets its rotation)");
          }
        }
      }
      rootT = [m[12], m[13], m[14]];
      rootS = [m[0], m[5], m[10]];
    }
    const camera = this.camera(ext);
    const height = ext.key("height").asNumber(null, null, 0.0);
    const fidelity = ext.key("fidelity");
    fidelity.asDict();
    const name = ext.key("model").asStr();
    const modelScale = ext.key("modelScale").asNumber(null, null, 0.0);
    const hiddenAlpha = ext.key("hiddenAlpha").asNumber(0.0, 1.0);
    const layerSpacing = ext.key("layering").key("spacing").asNumber(null, null, 0.0);
    const extension = {};
    for (const [k, v] of Object.entries(ext.value)) if (k !== "parts") extension[k] = v;
    return {
      name, height, modelScale, grid, cellCount: this.cells, hiddenAlpha, layerSpacing, parts, keyViews, poses,
      loop, duration, rootTranslation: rootT, rootScale: rootS, camera, maxTargets, fidelity: fidelity.value, extension,
      partCount: parts.length,
      triangleCount: parts.reduce((s, p) => s + p.triangles.length / 3, 0),
      vertexCount: totalVertices,
    };
  }

  /** Bound the work before it starts: no top-level list longer than MAX_ENTRIES. */
  sizes(doc) {
    for (const name of TOP_LEVEL_LISTS) {
      if (doc.has(name) && Array.isArray(doc.value[name]) && doc.value[name].length > MAX_ENTRIES) {
        throw doc.key(name).error(`${doc.value[name].length} entries, over the player's limit of ${MAX_ENTRIES}`);
      }
    }
  }

  /** Every field of the extension: its type and range (the schema), then how the fields agree (load.py's fields). */
  fields(ext) {
    ext.key("generator").asStr();
    ext.key("model").asStr();
    ext.key("modelScale").asNumber(null, null, 0.0);
    ext.key("height").asNumber(null, null, 0.0); // the schema allows 0; a drawing 0 high cannot be shown
    ext.key("eulerOrder").asStr(["Rz*Rx*Ry"]);
    const axes = ext.key("axes");
    for (const name of ["yaw", "pitch", "roll"]) {
      const a = axes.key(name);
      a.key("start").asNumber();
      a.key("step").asNumber(null, null, 0.0);
      a.key("count").asInt(1);
      a.key("wrap").asBool();
    }
    const order = ext.key("cellOrder").items(3, 3).map((a) => a.asStr());
    if (order.join() !== "yaw,pitch,roll") {
      throw ext.key("cellOrder").error(`expected ["yaw", "pitch", "roll"], got ${JSON.stringify(order)}`);
    }
    const made = ["yaw", "pitch", "roll"].reduce((m, name) => m * axes.key(name).key("count").value, 1);
    if (made > MAX_CELLS) throw axes.error(`${made} cells is over the ${MAX_CELLS}-cell limit`);
    const count = ext.key("cellCount").asInt(1);
    if (count !== made) throw ext.key("cellCount").error(`${count}, but the axes make ${made} cells`);
    ext.key("cellDuration").asNumber(null, null, 0.0);
    ext.key("sampleOffset").asNumber(0.0, 1.0);
    ext.key("rollMode").asStr(["baked", "inPlane"]);
    ext.key("alpha").asNumber(null, null, null, 0.0);
    ext.key("weighting").asStr(["frobenius"]);
    ext.key("hiddenAlpha").asNumber(0.0, 1.0);
    const layering = ext.key("layering");
    layering.key("mode").asStr(["depth", "rank"]);
    layering.key("spacing").asNumber(null, null, 0.0);
    if (layering.has("minGap")) layering.key("minGap").asNumber(null, null, 0.0);
    ext.key("colorSpace").asStr(["sRGB"]);
    ext.key("root").asInt(0);
    ext.key("camera").asInt(0);
    const baseView = ext.key("baseView").asStr();
    const keyViews = ext.key("keyViews").items(1, MAX_TARGETS);
    for (const kv of keyViews) {
      kv.key("name").asStr();
      kv.key("pose").asInt(0);
      kv.key("yaw").asNumber();
      kv.key("pitch").asNumber(-90.0, 90.0);
      kv.key("roll").asNumber();
      kv.key("target").asInt(0);
    }
    const poses = ext.key("poses").items(1, MAX_POSES);
    for (const pose of poses) {
      pose.key("name").asStr();
      pose.key("time").asNumber();
      pose.key("animation").asInt(0);
      pose.key("viewWeights").asInt(0);
      pose.key("colors").asInt(0);
    }
    ext.key("loop").asBool();
    ext.key("duration").asNumber(0.0);
    const K = keyViews.length;
    const nPoses = poses.length;
    let lastPose = 0;
    keyViews.forEach((kv, j) => {
      const target = kv.key("target").value;
      const pose = kv.key("pose").asInt();
      if (target !== j) throw kv.key("target").error(`must be ${j}: the key views are listed in morph-target order, got ${target}`);
      if (pose >= nPoses) throw kv.key("pose").error(`poses index ${pose} out of range (the file has ${nPoses} poses)`);
      if (pose < lastPose) {
        throw kv.key("pose").error(`the key views must be listed pose by pose (pose ${pose} after pose ${lastPose})`);
      }
      lastPose = pose;
    });
    const names = keyViews.map((kv) => kv.key("name").value);
    if (!names.some((n) => n === baseView || n.endsWith(`/${baseView}`))) {
      throw ext.key("baseView").error(`${repr(baseView)} is not one of the key views`);
    }
    const parts = ext.key("parts").items(1, MAX_PARTS);
    for (const p of parts) {
      p.key("name").asStr();
      p.key("node").asInt(0);
      p.key("mesh").asInt(0);
      p.key("material").asInt(0);
      const anchors = p.key("anchors3d");
      if (anchors.asList().length !== nPoses) {
        throw anchors.error(`one anchor per pose: expected ${nPoses}, got ${anchors.value.length}`);
      }
      for (const a of anchors.items()) a.asNumbers(3);
      const distortions = p.key("distortions");
      if (distortions.asList().length !== K) {
        throw distortions.error(`one distortion per key view: expected ${K}, got ${distortions.value.length}`);
      }
      for (const d of distortions.items()) d.asNumbers(2);
      p.key("depthBias").asNumber();
      const keyTargets = p.key("keyTargets").asInt(1);
      if (keyTargets !== K) throw p.key("keyTargets").error(`must be ${K}, one per key view, got ${keyTargets}`);
      p.key("correctives").asInt(0);
      p.key("colorAnimated").asBool();
      errorRecord(p.key("fidelity"), ["maxError", "meanError", "keyOnlyMaxError"]);
    }
    const fidelity = ext.key("fidelity");
    fidelity.key("tolerance").asNumber(null, null, 0.0);
    errorRecord(fidelity, ["maxError", "meanError"]);
    const cells = fidelity.key("cells").asInt(1);
    if (cells !== count * nPoses) {
      throw fidelity.key("cells").error(`${cells}, but ${count} cells x ${nPoses} poses make ${count * nPoses}`);
    }
    if (fidelity.has("betweenCells")) {
      const between = fidelity.key("betweenCells");
      between.key("views").asInt(1);
      errorRecord(between, ["maxError", "p95Error"]);
      between.key("worstView").asNumbers(3);
      const worst = between.key("worstPart").asStr();
      if (!parts.map((p) => p.key("name").value).includes(worst)) {
        throw between.key("worstPart").error(`${repr(worst)} is not one of the parts`);
      }
    }
  }

  grid(ext) {
    const mode = ext.key("rollMode").asStr(["baked", "inPlane"]);
    const axes = ext.key("axes");
    const out = {};
    for (const [name, wrapNeeded] of [["yaw", true], ["pitch", false], ["roll", null]]) {
      const a = axes.key(name);
      const step = a.key("step").asNumber();
      if (!(step >= 0.1 && step <= 360)) throw a.key("step").error(`step ${fmtG(step)} degrees is out of range (0.1 to 360)`);
      const refined = a.has("values");
      // A refined axis may hold more cells than 360 / step: its extra nodes (the format's cap).
      const count = a.key("count").asInt(1, refined ? MAX_AXIS_VALUES : 3601);
      const axis = { start: a.key("start").asNumber(-360, 360), step, count, wrap: a.key("wrap").asBool() };
      if (wrapNeeded !== null && axis.wrap !== wrapNeeded) {
        throw a.key("wrap").error(`the ${name} axis must ${wrapNeeded ? "" : "not "}wrap`);
      }
      if (!refined) {
        if (axis.wrap && Math.abs(count * step - 360.0) > 1e-6) {
          throw a.error(`a wrapping axis must cover 360 degrees, ${count} x ${fmtG(step)} does not`);
        }
        out[name] = axis;
        continue;
      }
      const coarse = pyRound(360.0 / step); // a refined axis: its coarse steps cover the circle
      if (axis.wrap && Math.abs(coarse * step - 360.0) > 1e-6) {
        throw a.error(`a wrapping axis must cover 360 degrees, ${coarse} coarse steps x ${fmtG(step)} do not`);
      }
      out[name] = this.refinedAxis(a, axis);
    }
    if (mode === "inPlane" && (out.roll.count !== 1 || out.roll.start !== 0.0)) {
      throw axes.key("roll").error("in inPlane roll mode the roll axis must be the single value 0");
    }
    if (mode === "baked" && !out.roll.wrap) throw axes.key("roll").error("in baked roll mode the roll axis must wrap");
    // (The cell limit and cellCount are checked once, in `fields`, which runs first: grid.count is
    // the same product of the axes' counts.)
    const grid = { yaw: out.yaw, pitch: out.pitch, roll: out.roll, rollMode: mode, count: out.yaw.count * out.pitch.count * out.roll.count };
    this.cellDuration = ext.key("cellDuration").asNumber(null, null, 0.0);
    return grid;
  }

  /** A refined axis: its "values", each a number, and the format's rules (`coarseNodes`). */
  refinedAxis(a, axis) {
    const valuesAt = a.key("values");
    const n = valuesAt.asList().length;
    if (n !== axis.count) { // (before the walk: count is capped, so the list is too)
      throw valuesAt.error(`${n} values, but count is ${axis.count} (one value per cell)`);
    }
    const values = valuesAt.items().map((v) => v.asNumber());
    let coarse;
    try {
      coarse = coarseNodes(axis.start, axis.step, axis.count, axis.wrap, values);
    } catch (e) {
      if (e instanceof RangeError) throw valuesAt.error(e.message);
      throw e;
    }
    return { ...axis, values, coarse };
  }

  keyViews(ext) {
    return ext.key("keyViews").items(1, MAX_TARGETS).map((kv) => ({
      name: kv.key("name").asStr(),
      pose: kv.key("pose").asInt(0),
      yaw: kv.key("yaw").asNumber(),
      pitch: kv.key("pitch").asNumber(),
      roll: kv.key("roll").asNumber(),
      target: kv.key("target").asInt(0, MAX_TARGETS - 1),
    }));
  }

  partInfo(p, rootChildren) {
    const doc = this.doc;
    const info = { name: p.key("name").asStr(), node: p.key("node").asIndex("nodes", doc), mesh: p.key("mesh").asIndex("meshes", doc) };
    if (!rootChildren.includes(info.node)) throw p.key("node").error(`node ${info.node} is not a child of the root node`);
    const node = doc.key("nodes").item(info.node, "node");
    if (node.key("mesh", null).value !== info.mesh) throw p.key("mesh").error(`node ${info.node} does not have mesh ${info.mesh}`);
    info.material = p.key("material").asIndex("materials", doc);
    info.colorAnimated = p.key("colorAnimated").asBool();
    info.at = p;
    return info;
  }

  partMesh(info, p) {
    const mesh = this.doc.key("meshes").item(info.mesh, "mesh");
    const prim = mesh.key("primitives").items(1, 1)[0];
    const mode = prim.key("mode", 4).asInt();
    if (mode !== 4) throw prim.key("mode").error(`only TRIANGLES (4) are supported, got ${mode}`);
    if (prim.has("material") && prim.key("material").asInt(0) !== info.material) {
      throw prim.key("material").error(`material ${prim.key("material").value}, but the part says ${info.material}`);
    }
    const attrs = prim.key("attributes");
    const where = `${mesh.where}.primitives[0]`;
    const pos = this.data.accessor(attrs.key("POSITION").asInt(0), ["VEC3"], { usedAs: `${where}.attributes.POSITION`, maxCount: MAX_VERTICES });
    const n = pos.count;
    let idx;
    if (prim.has("indices")) {
      idx = this.data.accessor(prim.key("indices").asInt(0), ["SCALAR"], {
        components: INDEX_TYPES, usedAs: `${where}.indices`, maxCount: 3 * MAX_TRIANGLES,
      }).data;
    } else {
      idx = Float64Array.from({ length: n }, (_, i) => i);
    }
    if (idx.length % 3 || idx.length === 0) throw prim.error(`${idx.length} indices is not a positive multiple of 3 (triangles)`);
    let max = 0;
    for (let k = 0; k < idx.length; k++) if (idx[k] > max) max = idx[k];
    if (max >= n) throw prim.key("indices", null).error(`index ${max} is out of range for ${n} vertices`);
    const colors = attrs.has("COLOR_0") ? this.vertexColors(attrs.key("COLOR_0"), n, `${where}.attributes.COLOR_0`) : null;
    const targetsAt = prim.key("targets", []).items(0, MAX_TARGETS);
    const targets = targetsAt.map((tg) => {
      const a = tg.key("POSITION").asInt(0);
      const v = this.data.accessor(a, ["VEC3"], { count: n, usedAs: `${tg.where}.POSITION` }).data;
      const xy = new Float32Array(2 * n);
      for (let k = 0; k < n; k++) { xy[2 * k] = v[3 * k]; xy[2 * k + 1] = v[3 * k + 1]; }
      return xy;
    });
    const want = p.key("keyTargets").asInt(0) + p.key("correctives").asInt(0);
    if (want !== targetsAt.length) {
      throw p.error(`keyTargets + correctives = ${want}, but mesh ${info.mesh} has ${targetsAt.length} targets`);
    }
    if (mesh.has("weights")) {
      const w = mesh.key("weights");
      if (w.asList().length !== targetsAt.length) throw w.error(`${w.value.length} weights for ${targetsAt.length} morph targets`);
      for (const a of w.items()) a.asNumber();
    }
    const names = mesh.key("extras", {}).key("targetNames", null);
    let targetNames = targetsAt.map((_, t) => `target.${t}`);
    if (Array.isArray(names.value) && names.value.length === targetsAt.length) targetNames = names.items().map((a) => a.asStr());
    const mat = this.doc.key("materials").item(info.material, "material");
    const translucent = mat.key("alphaMode", "OPAQUE").asStr(["OPAQUE", "BLEND", "MASK"]) === "BLEND";
    const rest = new Float32Array(2 * n);
    for (let k = 0; k < n; k++) { rest[2 * k] = pos.data[3 * k]; rest[2 * k + 1] = pos.data[3 * k + 1]; }
    return { name: info.name, rest, triangles: Uint32Array.from(idx), targets, targetNames, translucent, vertexCount: n, colors };
  }

  /**
   * A part's COLOR_0 (glTF: linear RGB or RGBA, float or normalized unsigned byte / short, one per
   * vertex) as a Float32Array of n RGBA values in 0..1 (alpha 1 for VEC3); the material's color
   * multiplies it.
   */
  vertexColors(at, n, usedAs) {
    // The same checks and messages as load.py's.
    const index = at.asInt(0);
    const values = this.data.accessor(index, ["VEC3", "VEC4"], { components: FRACTIONS, count: n, usedAs, allowNormalized: true });
    const acc = this.doc.key("accessors").item(index, "accessor");
    if (acc.key("componentType").asInt() !== FLOAT && !acc.key("normalized", false).asBool()) {
      throw at.error("COLOR_0 of integer components must be normalized (glTF 3.7.2.1)");
    }
    const d = values.data, m = values.ncomp;
    let lo = Infinity, hi = -Infinity;
    for (let k = 0; k < d.length; k++) { if (d[k] < lo) lo = d[k]; if (d[k] > hi) hi = d[k]; }
    if (lo < -1e-6 || hi > 1 + 1e-6) throw at.error("COLOR_0 must lie in 0..1");
    const out = new Float32Array(4 * n).fill(1);
    for (let k = 0; k < n; k++) {
      for (let c = 0; c < m; c++) out[4 * k + c] = Math.min(1, Math.max(0, d[k * m + c]));
    }
    return out;
  }

  poses(ext, meta, parts, keyViews, maxTargets) {
    const out = [];
    let lastTime = -Infinity;
    ext.key("poses").items(1).forEach((pose, p) => {
      const time = pose.key("time").asNumber();
      if (time <= lastTime) throw pose.key("time").error(`pose times must increase (${fmtG(time)} after ${fmtG(lastTime)})`);
      lastTime = time;
      const mine = [];
      keyViews.forEach((k, j) => { if (k.pose === p) mine.push(j); });
      const animIndex = pose.key("animation").asIndex("animations", this.doc);
      const tables = this.animation(animIndex, meta, parts, maxTargets);
      const C = this.cells;
      const P = this.partCount;
      const vw = mine.length
        ? this.data.accessor(pose.key("viewWeights").asInt(0), ["SCALAR"], {
          components: FRACTIONS, count: C * mine.length, usedAs: `${pose.where}.viewWeights`, allowNormalized: true,
        }).data
        : new Float64Array(0);
      const colors = this.data.accessor(pose.key("colors").asInt(0), ["VEC4"], {
        components: FRACTIONS, count: C * P, usedAs: `${pose.where}.colors`, allowNormalized: true,
      }).data;
      let lo = Infinity;
      let hi = -Infinity;
      for (let k = 0; k < colors.length; k++) { if (colors[k] < lo) lo = colors[k]; if (colors[k] > hi) hi = colors[k]; }
      if (lo < -1e-6 || hi > 1 + 1e-6) throw pose.key("colors").error("colors must lie in 0..1");
      for (let k = 0; k < colors.length; k++) colors[k] = Math.min(1, Math.max(0, colors[k]));
      out.push({
        name: pose.key("name").asStr(), time, translation: tables.translation, roll: tables.roll,
        visible: tables.visible, weights: tables.weights, colors, viewWeights: vw, keyViews: mine,
      });
    });
    return out;
  }

  animation(index, meta, parts, maxTargets) {
    const anim = this.doc.key("animations").item(index, "animation");
    anim.key("samplers").items(1, MAX_ENTRIES);
    const C = this.cells;
    const P = this.partCount;
    const byNode = new Map(meta.map((m, i) => [m.node, i]));
    const found = new Map();
    const PATHS = ["translation", "rotation", "scale", "weights"];
    const colored = new Map(); // material: its color channel
    for (const ch of anim.key("channels").items(1, MAX_ENTRIES)) {
      const target = ch.key("target");
      if (!target.has("node")) {
        // KHR_animation_pointer channels: the material colors (the color table has the values).
        if (target.key("path", null).value === "pointer") {
          const pointer = target.key("extensions", {}).key("KHR_animation_pointer", {}).key("pointer", null).value;
          const m = typeof pointer === "string" ? COLOR_POINTER.exec(pointer) : null;
          if (m) {
            const material = parseInt(m[1], 10);
            if (colored.has(material)) throw ch.error(`a second color channel for material ${material}`);
            colored.set(material, ch);
          }
        }
        continue;
      }
      const node = target.key("node").asInt(0);
      const path = target.key("path").asStr();
      if (!byNode.has(node) || !PATHS.includes(path)) continue;
      const i = byNode.get(node);
      const key = `${i}/${path}`;
      if (found.has(key)) throw ch.error(`a second ${path} channel for part ${repr(meta[i].name)}`);
      found.set(key, [ch, anim.key("samplers").item(ch.key("sampler").asInt(0), "sampler")]);
    }
    for (const m of meta) { // (an animated color may have no channel: toon25d export --no-color-channels)
      if (!m.colorAnimated && colored.has(m.material)) {
        throw m.at.key("colorAnimated").error(`false, but animations[${index}] animates the color of material ${m.material}`);
      }
    }
    const T = maxTargets;
    const translation = new Float64Array(C * P * 3);
    const roll = new Float64Array(C * P);
    const visible = new Uint8Array(C * P).fill(1);
    const weights = new Float64Array(C * P * T);
    const timesChecked = new Set();
    meta.forEach((m, i) => {
      for (const path of PATHS) {
        const key = `${i}/${path}`;
        if (!found.has(key)) throw anim.key("channels").error(`no ${path} channel for part ${repr(m.name)} (node ${m.node})`);
        const [, sampler] = found.get(key);
        this.checkSampler(sampler, timesChecked);
        const outIndex = sampler.key("output").asInt(0);
        const usedAs = `${sampler.where}.output (${path} of part ${repr(m.name)})`;
        if (path === "translation") {
          const v = this.data.accessor(outIndex, ["VEC3"], { count: C + 1, usedAs }).data;
          for (let k = 0; k < C; k++) for (let c = 0; c < 3; c++) translation[(k * P + i) * 3 + c] = v[k * 3 + c];
        } else if (path === "rotation") {
          const q = this.data.accessor(outIndex, ["VEC4"], { components: [FLOAT, 5120, 5122], count: C + 1, usedAs, allowNormalized: true }).data;
          let xy = 0;
          let nlo = Infinity;
          let nhi = -Infinity;
          for (let k = 0; k < C; k++) {
            xy = Math.max(xy, Math.abs(q[4 * k]), Math.abs(q[4 * k + 1]));
            const norm = Math.hypot(q[4 * k + 2], q[4 * k + 3]);
            nlo = Math.min(nlo, norm);
            nhi = Math.max(nhi, norm);
          }
          if (xy > 1e-4) throw sampler.key("output").error(`rotations of part ${repr(m.name)} must be about +Z only`);
          if (nlo < 0.9 || nhi > 1.1) throw sampler.key("output").error(`rotations of part ${repr(m.name)} are not unit quaternions`);
          for (let k = 0; k < C; k++) roll[k * P + i] = 2.0 * Math.atan2(q[4 * k + 2], q[4 * k + 3]);
        } else if (path === "scale") {
          const s = this.data.accessor(outIndex, ["VEC3"], { count: C + 1, usedAs }).data;
          for (let k = 0; k < C; k++) {
            visible[k * P + i] = Math.max(s[3 * k], s[3 * k + 1], s[3 * k + 2]) > 0.5 ? 1 : 0;
          }
        } else {
          const Ti = parts[i].targets.length;
          if (Ti) {
            const w = this.data.accessor(outIndex, ["SCALAR"], { count: (C + 1) * Ti, usedAs }).data;
            for (let k = 0; k < C; k++) for (let t = 0; t < Ti; t++) weights[(k * P + i) * T + t] = w[k * Ti + t];
          }
        }
      }
    });
    for (const m of meta) {
      if (!colored.has(m.material)) continue; // what three.js and Blender play: the table's colors, linear
      const ch = colored.get(m.material);
      const sampler = anim.key("samplers").item(ch.key("sampler").asInt(0), "sampler");
      this.checkSampler(sampler, timesChecked);
      const c = this.data.accessor(sampler.key("output").asInt(0), ["VEC4"], {
        count: C + 1, usedAs: `${sampler.where}.output (color of part ${repr(m.name)})`,
      }).data;
      let lo = Infinity;
      let hi = -Infinity;
      for (let k = 0; k < c.length; k++) { if (c[k] < lo) lo = c[k]; if (c[k] > hi) hi = c[k]; }
      if (lo < -1e-6 || hi > 1 + 1e-6) throw sampler.key("output").error(`colors of part ${repr(m.name)} must lie in 0..1`);
    }
    let big = 0;
    for (let k = 0; k < translation.length; k++) big = Math.max(big, Math.abs(translation[k]));
    for (let k = 0; k < weights.length; k++) big = Math.max(big, Math.abs(weights[k]));
    if (big > 1e6) throw anim.error("translations or weights of absurd size (over 1e6)");
    return { translation, roll, visible, weights };
  }

  /** A view-grid sampler: STEP, and key times of the grid (each input accessor checked once). */
  checkSampler(sampler, timesChecked) {
    const interp = sampler.key("interpolation", "LINEAR").asStr();
    if (interp !== "STEP") throw sampler.key("interpolation").error(`view-grid samplers must be STEP, got ${interp}`);
    const inp = sampler.key("input").asInt(0);
    if (!timesChecked.has(inp)) {
      this.checkTimes(inp, sampler.key("input"));
      timesChecked.add(inp);
    }
  }

  checkTimes(index, at) {
    const t = this.data.accessor(index, ["SCALAR"], { count: this.cells + 1, usedAs: `${at.where} (key times)` }).data;
    let worst = -1;
    let worstK = 0;
    for (let k = 0; k <= this.cells; k++) {
      const d = Math.abs(t[k] - k * this.cellDuration);
      if (d > worst) { worst = d; worstK = k; }
    }
    if (worst > 1e-3 * this.cellDuration) {
      throw at.error(`key ${worstK} is at time ${fmtG(t[worstK])}, expected ${fmtG(worstK * this.cellDuration)} (k * cellDuration)`);
    }
  }

  camera(ext) {
    const doc = this.doc;
    const nodeIndex = ext.key("camera").asIndex("nodes", doc);
    const node = doc.key("nodes").item(nodeIndex, "node");
    const cam = doc.key("cameras").item(node.key("camera").asInt(0), "camera");
    if (cam.key("type").asStr() !== "orthographic") throw cam.key("type").error("the player needs an orthographic camera");
    const o = cam.key("orthographic");
    const xmag = o.key("xmag").asNumber();
    const ymag = o.key("ymag").asNumber();
    const znear = o.key("znear").asNumber(0.0);
    const zfar = o.key("zfar").asNumber();
    if (!(xmag > 0 && ymag > 0 && zfar > znear)) {
      throw o.error(`need xmag, ymag > 0 and zfar > znear, got ${fmtG(xmag)}, ${fmtG(ymag)}, ${fmtG(znear)}, ${fmtG(zfar)}`);
    }
    const world = this.worldMatrix(nodeIndex);
    // The camera's rotation must be none (a uniform scale at most): compare with cbrt(det) * I.
    const a = (r, c) => world[c * 4 + r];
    const det = a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) - a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0))
      + a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
    const s = Math.cbrt(det);
    let off = 0;
    for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) off = Math.max(off, Math.abs(a(r, c) - (r === c ? s : 0)));
    if (off > 1e-4) throw node.error("the camera must look straight down -Z (no rotation)");
    return { xmag, ymag, znear, zfar, world };
  }

  /**
   * Each node's parent (child index -> parent index), the hierarchy checked to be a forest, as
   * glTF requires: every child in range, no node with two parents or listed twice, no cycle.
   * (runtime/load.py node_parents; the same checks in the same order, the same messages.)
   * @returns {Map<number, number>}
   */
  nodeParents() {
    const nodes = this.doc.key("nodes").items();
    const parent = new Map();
    nodes.forEach((n, i) => {
      for (const c of n.key("children", []).items(0, nodes.length)) {
        const ci = c.asInt(0);
        if (ci >= nodes.length) throw c.error(`child ${ci} out of range (the file has ${nodes.length} nodes)`);
        if (ci === i) throw n.key("children").error(`node ${i} is its own child: the node hierarchy has a cycle`);
        if (parent.has(ci)) { // (so the children of all nodes together are at most the nodes)
          throw c.error(parent.get(ci) !== i ? `node ${ci} has two parents` : `node ${ci} is listed twice`);
        }
        parent.set(ci, i);
      }
    });
    // With at most one parent each, a cycle is a walk up the parents that comes back to a node of
    // the same walk; each node is walked through once (a walk stops at a node seen before).
    const walkOf = new Map();
    for (let start = 0; start < nodes.length; start++) {
      const path = [];
      let i = start;
      while (i !== undefined && !walkOf.has(i)) {
        walkOf.set(i, start);
        path.push(i);
        i = parent.get(i);
      }
      if (i !== undefined && walkOf.get(i) === start) {
        const ring = path.slice(path.indexOf(i)).reverse(); // each node the parent of the next
        const chain = ring.concat(ring.slice(0, 1)).join(" -> ");
        throw nodes[ring[0]].key("children").error(`node ${chain} (each a child of the one before): the node hierarchy has a cycle`);
      }
    }
    return parent;
  }

  worldMatrix(nodeIndex) {
    const nodes = this.doc.key("nodes").items();
    let m = identity();
    let i = nodeIndex;
    while (i !== undefined) { // (nodeParents has refused every cycle)
      m = matMul(nodeMatrix(nodes[i]), m);
      i = this.parent.get(i);
    }
    return m;
  }
}

/**
 * Load a toon25d .glb from its bytes.
 * @param {Uint8Array|ArrayBuffer} input
 * @returns {object} the character: meshes, grid, per-pose tables (see docs/preview.md)
 * @throws {LoadError} located ("accessors[12]: ..."); nothing else escapes
 */
export function loadGlb(input) {
  try {
    const bytes = input instanceof Uint8Array ? input : new Uint8Array(input);
    const [doc, bin] = parseGlb(bytes);
    const root = new At(doc);
    return new Reader(root, new GltfData(root, bin)).character();
  } catch (e) {
    if (e instanceof LoadError) throw e;
    if (e instanceof RangeError) {
      throw new LoadError("glTF", `the file asks for more than the player can hold (${e.message})`);
    }
    throw new LoadError("glTF", `unreadable file (${e && e.name}: ${e && e.message})`); // the guard promised above
  }
}
