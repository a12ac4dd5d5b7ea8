// pose_blend.mjs: a posed toon25d .glb's pose blend in three.js, the file format's way.
//
// docs/file-format.md section 5: at time t a posed file shows its two neighbouring poses blended
// linearly (translations, morph weights, colors), the part rotations blended on the circle (the
// weighted sum of (cos a, sin a), then atan2) and visibility read from the blended alpha. three.js's
// AnimationMixer, given the pose clips with weights 1 - u and u, slerps the rotations instead (the
// angle moves linearly along the arc) and blends the 0/1 scale keys into a shrink, and no blend mode
// of the mixer changes either. createPoseBlend sets the part nodes directly, from the pose clips'
// keys and the file's color table; no mixer.
//
//   import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
//   import { createPoseBlend } from "./pose_blend.mjs";
//   const gltf = await new GLTFLoader().loadAsync("robot.glb");
//   const blend = await createPoseBlend(gltf);
//   blend.apply(k, t);                      // cell k (section 2.2) at time t, seconds
//   blend.apply([[k0, w0], [k1, w1]], t);   // or smooth mode's cells and weights (section 2.3)
//
// For every part node it sets position, quaternion (about +Z), scale (1, or 0 where the blended
// alpha is at most hiddenAlpha), morphTargetInfluences, material.color (the blended sRGB table color,
// given as "srgb": three.js converts it to its linear working space) and material.opacity (straight
// alpha; shown on BLEND materials). It leaves the root node alone: in "inPlane" files the camera's
// roll turns the root (section 2.1). Do not also play the pose clips with an AnimationMixer on the
// same nodes: the mixer would overwrite these values.
//
// No imports: it calls only methods of the objects GLTFLoader returns (three.js r152 or later, for
// Color.setRGB's color space; tested with 0.170.0), so it never pulls in a second copy of three.
// .mjs: an ES module in Node and browsers alike, and not one of the preview page's modules (the
// page's player.js blends poses itself).
// docs/file-format.md section 5 holds the code below verbatim (a test checks it).

/** The poses around time t as [pose index, weight] pairs, weights summing to 1 (section 5). */
export function poseShares(t, times, loop, duration) {
  const n = times.length;
  if (n === 1) return [[0, 1]];
  if (loop && duration > 0) {
    t = times[0] + ((t - times[0]) % duration); // % keeps the sign, like C's fmod
    if (t < times[0]) t += duration;
    if (t >= times[n - 1]) {
      const gap = times[0] + duration - times[n - 1];
      const u = gap > 0 ? (t - times[n - 1]) / gap : 0;
      return [[n - 1, 1 - u], [0, u]];
    }
  }
  if (t <= times[0]) return [[0, 1]];
  if (t >= times[n - 1]) return [[n - 1, 1]];
  let p = 0;
  while (p + 1 < n && times[p + 1] <= t) p++;
  const u = (t - times[p]) / (times[p + 1] - times[p]);
  return [[p, 1 - u], [p + 1, u]];
}

/**
 * A posed file's pose blend. `gltf`: what GLTFLoader returns for a toon25d .glb. Resolves to
 * {parts, times, shares, apply}: the part nodes in the extension's order, the pose times,
 * shares(t) (poseShares of the file) and apply(cells, t, {colors = true}), which sets every part
 * node for cell k (a number) or for [cell, weight] pairs, at time t.
 */
export async function createPoseBlend(gltf) {
  const parser = gltf.parser;
  const grid = parser.json.extensions?.TOON25D_view_grid;
  if (!grid) throw new Error("not a toon25d file: no TOON25D_view_grid extension");
  if (grid.version !== 1) throw new Error(`TOON25D_view_grid version ${grid.version}: this reads version 1`);
  const C = grid.cellCount, P = grid.parts.length;
  const cellTime = (k) => (k + (grid.sampleOffset ?? 0.5)) * grid.cellDuration;
  const parts = await Promise.all(grid.parts.map((part) => parser.getDependency("node", part.node)));
  const targetCounts = parts.map((node) => node.morphTargetInfluences?.length ?? 0);

  // Every pose's cells, per part: translation (3), cos and sin of the angle (2), sRGB color and
  // alpha (4; alpha 0 where the scale key hides the part), morph weights (T).
  const poses = [];
  for (const pose of grid.poses) {
    const clip = gltf.animations[pose.animation];
    const colors = await parser.getDependency("accessor", pose.colors); // getX..W: 0..1
    poses.push(parts.map((node, i) => {
      const keys = (property, size) => { // GLTFLoader names a track "<node name>.<property>"
        const track = clip.tracks.find((tr) => tr.name === `${node.name}.${property}`);
        if (!track) throw new Error(`${clip.name}: no ${property} track for ${grid.parts[i].name}`);
        const interpolant = track.createInterpolant(); // STEP: cell k's key at its middle
        const out = new Float64Array(C * size);
        for (let k = 0; k < C; k++) out.set(interpolant.evaluate(cellTime(k)).subarray(0, size), k * size);
        return out;
      };
      const T = targetCounts[i];
      const translation = keys("position", 3), q = keys("quaternion", 4), scale = keys("scale", 3);
      const weights = T ? keys("morphTargetInfluences", T) : new Float64Array(0);
      const circle = new Float64Array(2 * C), color = new Float64Array(4 * C);
      for (let k = 0; k < C; k++) {
        // The full angle's cos and sin: nlerping the half-angle quaternions is another curve.
        const a = 2 * Math.atan2(q[4 * k + 2], q[4 * k + 3]);
        circle.set([Math.cos(a), Math.sin(a)], 2 * k);
        const e = k * P + i, shown = Math.max(scale[3 * k], scale[3 * k + 1], scale[3 * k + 2]) > 0.5;
        color.set([colors.getX(e), colors.getY(e), colors.getZ(e), shown ? colors.getW(e) : 0], 4 * k);
      }
      return { translation, circle, color, weights };
    }));
  }

  const times = grid.poses.map((pose) => pose.time);
  const shares = (t) => poseShares(t, times, grid.loop ?? false, grid.duration ?? 0);
  const sum = new Float64Array(9 + Math.max(0, ...targetCounts)); // x y z, cos sin, r g b a, weights

  function apply(cells, t, { colors = true } = {}) {
    const rows = []; // [pose, cell, weight]: every pose's share times every cell's weight
    for (const [p, u] of shares(t)) {
      for (const [k, c] of typeof cells === "number" ? [[cells, 1]] : cells) {
        if (!(k >= 0 && k < C)) throw new RangeError(`cell ${k} is not in 0..${C - 1}`);
        if (u * c !== 0) rows.push([p, k, u * c]);
      }
    }
    parts.forEach((node, i) => {
      const T = targetCounts[i];
      sum.fill(0);
      for (const [p, k, w] of rows) {
        const v = poses[p][i];
        for (let j = 0; j < 3; j++) sum[j] += w * v.translation[3 * k + j];
        for (let j = 0; j < 2; j++) sum[3 + j] += w * v.circle[2 * k + j];
        for (let j = 0; j < 4; j++) sum[5 + j] += w * v.color[4 * k + j];
        for (let j = 0; j < T; j++) sum[9 + j] += w * v.weights[T * k + j];
      }
      node.position.set(sum[0], sum[1], sum[2]);
      const half = Math.atan2(sum[4], sum[3]) / 2; // the circle blend's angle, halved
      node.quaternion.set(0, 0, Math.sin(half), Math.cos(half));
      node.scale.setScalar(sum[8] > grid.hiddenAlpha ? 1 : 0);
      for (let j = 0; j < T; j++) node.morphTargetInfluences[j] = sum[9 + j];
      if (colors) {
        node.material.color.setRGB(sum[5], sum[6], sum[7], "srgb"); // THREE.SRGBColorSpace
        node.material.opacity = sum[8];
      }
    });
  }

  return { parts, times, shares, apply };
}
