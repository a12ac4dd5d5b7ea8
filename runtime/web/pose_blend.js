// pose_blend.js: a posed toon25d .glb's pose blend in three.js, the file format's way.
//
// docs/file-format.md section 5: at time t a posed file shows its two neighbouring poses blended
// linearly (translations, morph weights, colors), the part rotations blended on the circle (the
// weighted sum of (cos a, sin a), then atan2) and visibility read from the blended alpha. three.js's
// AnimationMixer, given the two pose clips with weights 1 - u and u, slerps the rotations instead
// (the angle moves linearly along the arc, where the format and the exact solver follow the chord's
// direction) and blends the 0/1 scale flags into a shrink; nothing in the mixer's configuration
// changes either. createPoseBlend sets the part nodes directly, from the pose clips' keys and the
// file's color table, and needs no mixer.
//
//   import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
//   import { createPoseBlend } from "./pose_blend.js";
//   const gltf = await new GLTFLoader().loadAsync("robot.glb");
//   const blend = await createPoseBlend(gltf);
//   blend.apply(k, t);                      // cell k (section 2.2) at time t, seconds
//   blend.apply([[k0, w0], [k1, w1]], t);   // or the smooth-mode cells and weights (section 2.3)
//
// It sets, for every part node: position, quaternion (about +Z), scale (1 or 0: visible when the
// blended alpha is over hiddenAlpha), morphTargetInfluences, and material.color (the blended sRGB
// table color, set with the "srgb" color space: three.js converts it to its linear working space)
// and material.opacity (straight alpha; shown on BLEND materials). It leaves the root node alone: in
// "inPlane" files the camera's roll turns the root (section 2.1). Do not also play the pose clips
// with an AnimationMixer on the same nodes: the mixer would overwrite these values.
//
// No imports: it calls only methods of the objects GLTFLoader returns (any three.js from r152,
// where Color.setRGB took its color space argument; tested with 0.170.0), so it does not pull in
// a second copy of three.

/**
 * The poses around time t and their blend weights (file-format.md section 5).
 * @param {number} t seconds
 * @param {number[]} times the poses' times, increasing
 * @param {boolean} loop whether the last pose blends back into the first
 * @param {number} duration one loop's length, seconds
 * @returns {Array<[number, number]>} one or two [pose index, weight], weights summing to 1
 */
export function poseShares(t, times, loop, duration) {
  const n = times.length;
  if (n === 1) return [[0, 1]];
  if (loop && duration > 0) {
    t = times[0] + ((t - times[0]) % duration); // % keeps the sign, as Python's math.fmod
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

/** Every key of a pose clip's track, read at the cells' middles: (C * size) values, cell by cell. */
function trackTable(track, C, sampleTime, size) {
  const interpolant = track.createInterpolant(); // STEP keys: the value of cell k at its middle
  const out = new Float64Array(C * size);
  for (let k = 0; k < C; k++) {
    const value = interpolant.evaluate(sampleTime(k));
    for (let j = 0; j < size; j++) out[k * size + j] = value[j];
  }
  return out;
}

/**
 * A posed file's pose blend, ready to play.
 * @param {object} gltf what GLTFLoader returns for a toon25d .glb
 * @returns {Promise<{parts: object[], times: number[], shares: function(number): Array<[number, number]>,
 *   apply: function((number|Array<[number, number]>), number, {colors?: boolean}=): void}>}
 *   `parts`: the part nodes (meshes), in the extension's part order; `shares(t)`: `poseShares` of the
 *   file; `apply(cells, t, {colors = true})`: sets every part node for cell k (a number) or for
 *   [cell, weight] pairs, at time t.
 */
export async function createPoseBlend(gltf) {
  const parser = gltf.parser;
  const grid = parser.json.extensions?.TOON25D_view_grid;
  if (!grid) throw new Error("not a toon25d file: the glTF has no TOON25D_view_grid extension");
  if (grid.version !== 1) throw new Error(`TOON25D_view_grid version ${grid.version}: this player reads version 1`);
  const C = grid.cellCount, P = grid.parts.length;
  const offset = grid.sampleOffset ?? 0.5;
  const sampleTime = (k) => (k + offset) * grid.cellDuration;
  const parts = await Promise.all(grid.parts.map((part) => parser.getDependency("node", part.node)));
  const targetCounts = parts.map((node) => node.morphTargetInfluences?.length ?? 0);

  // Per pose and part, every cell's values: translation (3), cos and sin of the angle (2), sRGB color
  // and alpha (4; alpha 0 where the scale track hides the part, as toon25d.runtime's table has it) and
  // the morph weights (T_i).
  const poses = [];
  for (const pose of grid.poses) {
    const clip = gltf.animations[pose.animation];
    const tracks = new Map(clip.tracks.map((track) => [track.name, track]));
    const colors = await parser.getDependency("accessor", pose.colors); // sRGB; getX..W denormalize
    poses.push(parts.map((node, i) => {
      // GLTFLoader names a node's tracks "<node.name>.<property>".
      const track = (property) => {
        const found = tracks.get(`${node.name}.${property}`);
        if (!found) throw new Error(`${clip.name}: no ${property} track for part ${grid.parts[i].name}`);
        return found;
      };
      const translation = trackTable(track("position"), C, sampleTime, 3);
      const quaternion = trackTable(track("quaternion"), C, sampleTime, 4);
      const scale = trackTable(track("scale"), C, sampleTime, 3);
      const T = targetCounts[i];
      const weights = T ? trackTable(track("morphTargetInfluences"), C, sampleTime, T) : new Float64Array(0);
      const circle = new Float64Array(2 * C), color = new Float64Array(4 * C);
      for (let k = 0; k < C; k++) {
        // The part's angle about +Z is 2 atan2(z, w) of its key; the circle blend needs the full angle's
        // cos and sin (not the half-angle quaternion: nlerping those is a different curve).
        const a = 2 * Math.atan2(quaternion[4 * k + 2], quaternion[4 * k + 3]);
        circle[2 * k] = Math.cos(a);
        circle[2 * k + 1] = Math.sin(a);
        const e = k * P + i; // the color table's element k * partCount + i
        const shown = Math.max(scale[3 * k], scale[3 * k + 1], scale[3 * k + 2]) > 0.5 ? 1 : 0;
        color.set([colors.getX(e), colors.getY(e), colors.getZ(e), colors.getW(e) * shown], 4 * k);
      }
      return { translation, circle, color, weights };
    }));
  }

  const times = grid.poses.map((pose) => pose.time);
  const shares = (t) => poseShares(t, times, grid.loop ?? false, grid.duration ?? 0);
  const hiddenAlpha = grid.hiddenAlpha;
  const sum = new Float64Array(9 + Math.max(0, ...targetCounts)); // x y z, cos sin, r g b a, weights

  function apply(cells, t, { colors = true } = {}) {
    const cellList = typeof cells === "number" ? [[cells, 1]] : cells;
    const rows = []; // [pose, cell, weight]: every pose share times every cell weight
    for (const [p, u] of shares(t)) {
      for (const [k, c] of cellList) {
        if (!(k >= 0 && k < C)) throw new RangeError(`cell ${k} out of range 0..${C - 1}`);
        if (u * c !== 0) rows.push([p, k, u * c]);
      }
    }
    parts.forEach((node, i) => {
      const T = targetCounts[i];
      sum.fill(0);
      for (const [p, k, w] of rows) {
        const v = poses[p][i];
        for (let j = 0; j < 3; j++) sum[j] += w * v.translation[3 * k + j];
        sum[3] += w * v.circle[2 * k];
        sum[4] += w * v.circle[2 * k + 1];
        for (let j = 0; j < 4; j++) sum[5 + j] += w * v.color[4 * k + j];
        for (let j = 0; j < T; j++) sum[9 + j] += w * v.weights[T * k + j];
      }
      node.position.set(sum[0], sum[1], sum[2]);
      const half = Math.atan2(sum[4], sum[3]) / 2; // the circle blend's angle
      node.quaternion.set(0, 0, Math.sin(half), Math.cos(half));
      node.scale.setScalar(sum[8] > hiddenAlpha ? 1 : 0);
      for (let j = 0; j < T; j++) node.morphTargetInfluences[j] = sum[9 + j];
      if (colors) {
        node.material.color.setRGB(sum[5], sum[6], sum[7], "srgb"); // THREE.SRGBColorSpace: to linear
        node.material.opacity = sum[8];
      }
    });
  }

  return { parts, times, shares, apply };
}
