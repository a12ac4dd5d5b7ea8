#!/usr/bin/env node
// Play a toon25d .glb in three.js (GLTFLoader + AnimationMixer, in Node, no browser) and print what
// three.js shows at given cells of the view grid, as JSON: for the tests of three.js as a client
// (tests/test_client_threejs.py).
//
//   node tools/web/play_cells.mjs FILE.glb [CELLS] [--color-tracks]
//
// CELLS (the argument, or stdin when it is left out) is JSON: a list of cell indices for every
// pose, or a list of such lists, one per pose in the order of the TOON25D_view_grid extension's
// `poses`. Each pose's clip (the file's animation `poses[p].animation`: "view_grid" or
// "view_grid:<pose>") is played alone by an AnimationMixer on the scene, seeked to
// (k + 0.5) * cellDuration for every cell k. For every part node (the root node's children with a
// mesh, in order) it records the node's local position, quaternion (x, y, z, w), scale, the mesh's
// morphTargetInfluences, the material's color (three.js's working space, linear) and opacity, and
// the CPU-morphed vertices in the root node's frame: the node matrix applied to
// position + sum_t w_t * morphAttributes.position[t] (relative targets, as glTF's are).
// With --color-tracks the clips are played a second time after color_tracks.mjs's addColorTracks,
// and the colors are recorded again under "recipe". Per part it also records the vertex colors
// (COLOR_0) three.js holds and whether the material uses them (`vertexColors`), before and after.
//
// GLTFLoader.parse needs an ArrayBuffer (not a Node Buffer); no other shim is needed for files
// without textures (images would need a DOM or ImageBitmap loader, which toon25d files never use).
import { readFileSync } from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { addColorTracks } from "./color_tracks.mjs";

const args = process.argv.slice(2);
const colorTracks = args.includes("--color-tracks");
const [file, cellsArg] = args.filter((a) => a !== "--color-tracks");
if (!file) {
  console.error("usage: node tools/web/play_cells.mjs FILE.glb [CELLS_JSON] [--color-tracks]");
  process.exit(2);
}

const data = readFileSync(file);
const gltf = await new GLTFLoader().parseAsync(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), "");
const grid = gltf.parser.json.extensions?.TOON25D_view_grid;
if (!grid) throw new Error(`${file}: no TOON25D_view_grid extension`);
let cells = JSON.parse(cellsArg ?? readFileSync(0, "utf8"));
if (!Array.isArray(cells[0])) cells = grid.poses.map(() => cells);
if (cells.length !== grid.poses.length) throw new Error(`${cells.length} cell lists for ${grid.poses.length} poses`);

const root = await gltf.parser.getDependency("node", grid.root);
const parts = root.children.filter((o) => o.isMesh);
const sampleOffset = grid.sampleOffset ?? 0.5;

function morphed(mesh) {
  // position + sum_t w_t * target_t (relative targets), then the node's local matrix: root frame.
  const g = mesh.geometry;
  const pos = g.attributes.position;
  const targets = g.morphAttributes.position ?? [];
  const w = mesh.morphTargetInfluences ?? [];
  if (targets.length && !g.morphTargetsRelative) throw new Error(`${mesh.name}: absolute morph targets`);
  mesh.updateMatrix();
  const out = new Array(3 * pos.count);
  const v = new THREE.Vector3();
  for (let j = 0; j < pos.count; j++) {
    v.fromBufferAttribute(pos, j);
    for (let t = 0; t < targets.length; t++) {
      v.x += w[t] * targets[t].getX(j);
      v.y += w[t] * targets[t].getY(j);
      v.z += w[t] * targets[t].getZ(j);
    }
    v.applyMatrix4(mesh.matrix);
    out[3 * j] = v.x; out[3 * j + 1] = v.y; out[3 * j + 2] = v.z;
  }
  return out;
}

function play(clip, poseCells, record) {
  const mixer = new THREE.AnimationMixer(gltf.scene);
  mixer.clipAction(clip).play();
  const rows = parts.map(() => ({}));
  for (const k of poseCells) {
    mixer.setTime((k + sampleOffset) * grid.cellDuration);
    parts.forEach((mesh, i) => {
      for (const [key, value] of Object.entries(record(mesh))) (rows[i][key] ??= []).push(value);
    });
  }
  mixer.stopAllAction(); // gives the bindings back: the nodes return to their original state
  mixer.uncacheRoot(gltf.scene);
  return rows;
}

// A part's vertex colors as three.js holds them: whether its material multiplies by them
// (GLTFLoader sets vertexColors where the primitive has COLOR_0) and the geometry's "color"
// attribute (itemSize and values, linear), when it has one.
function vertexColorsOf(mesh) {
  const attr = mesh.geometry.attributes.color;
  const out = { vertexColors: mesh.material.vertexColors };
  if (attr) out.colorAttribute = { itemSize: attr.itemSize, normalized: attr.normalized, values: Array.from(attr.array) };
  return out;
}

const colorOf = (mesh) => ({ color: mesh.material.color.toArray(), opacity: mesh.material.opacity });
const everything = (mesh) => ({
  position: mesh.position.toArray(),
  quaternion: mesh.quaternion.toArray(),
  scale: mesh.scale.toArray(),
  weights: Array.from(mesh.morphTargetInfluences ?? []),
  vertices: morphed(mesh),
  ...colorOf(mesh),
});

const out = {
  three: THREE.REVISION,
  root: root.name,
  parts: parts.map((mesh) => ({
    name: mesh.name,
    node: gltf.parser.associations.get(mesh)?.nodes ?? null,
    vertexCount: mesh.geometry.attributes.position.count,
    targetCount: (mesh.geometry.morphAttributes.position ?? []).length,
    morphTargetsRelative: mesh.geometry.morphTargetsRelative,
    color: mesh.material.color.toArray(),
    opacity: mesh.material.opacity,
    transparent: mesh.material.transparent,
    ...vertexColorsOf(mesh),
  })),
  poses: grid.poses.map((pose, p) => {
    const clip = gltf.animations[pose.animation];
    return {
      name: pose.name, animation: pose.animation, clip: clip.name, duration: clip.duration,
      tracks: clip.tracks.map((t) => t.name), cells: cells[p], parts: play(clip, cells[p], everything),
    };
  }),
};
if (colorTracks) {
  await addColorTracks(gltf);
  grid.poses.forEach((pose, p) => {
    out.poses[p].recipe = play(gltf.animations[pose.animation], cells[p], (mesh) => ({
      ...colorOf(mesh), vertexColors: mesh.material.vertexColors,
    }));
  });
}
process.stdout.write(JSON.stringify(out));
