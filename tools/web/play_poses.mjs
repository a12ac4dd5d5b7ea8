#!/usr/bin/env node
// Play a posed toon25d .glb's pose blend in three.js (GLTFLoader in Node, no browser) two ways and
// print what the part nodes show, as JSON: for the tests of the pose blend recipe
// (tests/test_threejs_poses.py).
//
//   node tools/web/play_poses.mjs FILE.glb [QUERIES]
//
// QUERIES (the argument, or stdin when it is left out) is JSON: a list of {"cells": [[k, w], ...],
// "time": t}, the grid cells and their weights and the time in seconds. Every query is played by
//   - "recipe": runtime/web/pose_blend.mjs's createPoseBlend(gltf).apply(cells, time), the format's
//     blend (docs/file-format.md section 5);
//   - "mixer" (queries on one cell only; null for the others): one AnimationMixer on the scene playing every pose's
//     clip, each action's effective weight its pose's share at the time (pose_blend.mjs's poseShares),
//     seeked to (k + 0.5) * cellDuration: the plain AnimationMixer blend.
// For every part node (the extension's parts, in order) and query it records the node's local
// position, quaternion (x, y, z, w), scale, morphTargetInfluences, the material's color (linear) and
// opacity (recipe only; the mixer has no color tracks), and the CPU-morphed vertices in the root
// node's frame: the node matrix applied to position + sum_t w_t * morphAttributes.position[t].
import { readFileSync } from "node:fs";
import * as THREE from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { createPoseBlend } from "../../runtime/web/pose_blend.mjs";

const [file, queriesArg] = process.argv.slice(2);
if (!file) {
  console.error("usage: node tools/web/play_poses.mjs FILE.glb [QUERIES_JSON]");
  process.exit(2);
}
const data = readFileSync(file);
const gltf = await new GLTFLoader().parseAsync(data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), "");
const grid = gltf.parser.json.extensions?.TOON25D_view_grid;
if (!grid) throw new Error(`${file}: no TOON25D_view_grid extension`);
const queries = JSON.parse(queriesArg ?? readFileSync(0, "utf8"));
const blend = await createPoseBlend(gltf);
const parts = blend.parts;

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

const record = (withColor) => parts.map((mesh) => ({
  position: mesh.position.toArray(),
  quaternion: mesh.quaternion.toArray(),
  scale: mesh.scale.toArray(),
  weights: Array.from(mesh.morphTargetInfluences ?? []),
  vertices: morphed(mesh),
  ...(withColor ? { color: mesh.material.color.toArray(), opacity: mesh.material.opacity } : {}),
}));

// The plain mixer: every pose clip playing at once, the pose shares as the actions' weights.
const mixer = new THREE.AnimationMixer(gltf.scene);
const actions = grid.poses.map((pose) => mixer.clipAction(gltf.animations[pose.animation]).play());
const mixed = queries.map(({ cells, time }) => {
  // STEP tracks: one clip time shows one cell. A query whose weight is all on one cell (up to the
  // rounding of a smooth-mode lookup at a cell's own angles) plays that cell; others are skipped.
  const [k, w] = cells.reduce((best, c) => (c[1] > best[1] ? c : best));
  if (!(w > 1 - 1e-9)) return null;
  const weight = grid.poses.map(() => 0);
  for (const [p, u] of blend.shares(time)) weight[p] += u;
  actions.forEach((action, p) => action.setEffectiveWeight(weight[p]));
  mixer.setTime((k + (grid.sampleOffset ?? 0.5)) * grid.cellDuration);
  return record(false);
});
mixer.stopAllAction();
mixer.uncacheRoot(gltf.scene);

const recipe = queries.map(({ cells, time }) => {
  blend.apply(cells, time);
  return record(true);
});

process.stdout.write(JSON.stringify({
  three: THREE.REVISION,
  parts: parts.map((mesh) => mesh.name),
  shares: queries.map(({ time }) => blend.shares(time)),
  recipe,
  mixer: mixed,
}));
