// player.js: a view (yaw, pitch, roll), a time and a mode into every part's values.
//
// The JavaScript port of toon25d.runtime's per-frame math (angles.py, view_cells.py,
// pose_timeline.py, part_table.py, frame_update.py): canonical angles, the nearest cell
// (limited) or the 4 / 8 cells around the view (smooth) with multilinear weights, the one or
// two poses around the time, then one weighted sum of at most 16 table rows. No solver, no
// three.js, no DOM; docs/file-format.md is the contract.

export const NAMED_VIEWS = {
  front: [0, 0, 0],
  right: [90, 0, 0],
  left: [-90, 0, 0],
  back: [180, 0, 0],
  top: [0, 90, 0],
  bottom: [0, -90, 0],
};
export const NAMED_ORDER = ["front", "right", "left", "back", "top", "bottom"];
export const MODES = ["smooth", "limited"];
const GIMBAL = 1e-9;
const RAD = Math.PI / 180;

// Row layout of a part (file_format/part_table.py): x, y, z, cos roll, sin roll, r, g, b (sRGB),
// alpha (0 where the scale track hides the part), then the morph weights, padded to a multiple of 4.
export const X = 0, Y = 1, Z = 2, COS = 3, SIN = 4, R = 5, G = 6, B = 7, A = 8, W0 = 9;
export const rowWidth = (maxTargets) => Math.ceil((9 + maxTargets) / 4) * 4;

/** R = Rz(roll) Rx(pitch) Ry(yaw), degrees in, rows out ([[...], [...], [...]]). */
export function eulerToMatrix(yaw, pitch, roll) {
  const y = yaw * RAD, p = pitch * RAD, r = roll * RAD;
  const cy = Math.cos(y), sy = Math.sin(y), cp = Math.cos(p), sp = Math.sin(p), cr = Math.cos(r), sr = Math.sin(r);
  return [
    [cr * cy - sr * sp * sy, -sr * cp, cr * sy + sr * sp * cy],
    [sr * cy + cr * sp * sy, cr * cp, sr * sy - cr * sp * cy],
    [-cp * sy, sp, cp * cy],
  ];
}

/** Canonical (yaw, pitch, roll) of a rotation (file-format.md 2.1); roll folds into yaw at the poles. */
export function matrixAngles(Rm) {
  const s = Math.max(-1, Math.min(1, Rm[2][1]));
  const pitch = Math.asin(s) / RAD;
  if (Math.abs(Math.abs(s) - 1) < GIMBAL) return [Math.atan2(Rm[0][2], Rm[0][0]) / RAD, pitch, 0];
  return [Math.atan2(-Rm[2][0], Rm[2][2]) / RAD, pitch, Math.atan2(-Rm[0][1], Rm[1][1]) / RAD];
}

/** An angle in degrees wrapped into (-180, 180]. */
export function wrap180(a) {
  a %= 360; // fmod: the sign of a, as Python's math.fmod
  if (a <= -180) a += 360;
  else if (a > 180) a -= 360;
  return a;
}

/** Any angles brought to the canonical ones of the same rotation (angles.canonical_angles). */
export function canonicalAngles(yaw, pitch, roll) {
  const p = pitch * RAD;
  const s = Math.sin(p), c = Math.cos(p);
  if (Math.abs(Math.abs(s) - 1) < GIMBAL) return matrixAngles(eulerToMatrix(yaw, pitch, roll));
  if (c < 0) { // beyond the pole: the same rotation has pitch 180 - p, and yaw and roll turned by 180
    yaw += 180;
    roll += 180;
  }
  return [wrap180(yaw), Math.asin(Math.max(-1, Math.min(1, s))) / RAD, wrap180(roll)];
}

// An axis (load.js's grid): {start, step, count, wrap}, cell i at start + i * step; a refined axis also has
// `values` (cell i at values[i], every coarse node start + m * step among them) and `coarse` (coarse[m]: the
// index of node m). Limited mode snaps to the coarse nodes only; smooth mode blends between any two values.

/** The angle of cell i of an axis, degrees. */
export function axisValue(axis, i) {
  return axis.values ? axis.values[i] : axis.start + i * axis.step;
}

/** Limited mode on one axis: the nearest (coarse) cell, wrapping or clamped (ties go up: floor(f + 0.5)). */
export function axisNearest(axis, angle) {
  const i = Math.floor((angle - axis.start) / axis.step + 0.5);
  if (axis.values) {
    const M = axis.coarse.length;
    return axis.coarse[axis.wrap ? ((i % M) + M) % M : Math.min(Math.max(i, 0), M - 1)];
  }
  return axis.wrap ? ((i % axis.count) + axis.count) % axis.count : Math.min(Math.max(i, 0), axis.count - 1);
}

/** The last index i with values[i] <= x (Python's bisect_right minus one); values ascending, values[0] <= x. */
function lastAtOrBelow(values, x) {
  let lo = 0, hi = values.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (x < values[mid]) hi = mid;
    else lo = mid + 1;
  }
  return lo - 1;
}

function refinedNeighbours(axis, angle) {
  const values = axis.values, n = axis.count;
  if (axis.wrap) {
    let a = (angle - axis.start) % 360; // Python's non-negative %: in [start, start + 360], the top by rounding only
    if (a < 0) a += 360;
    a = axis.start + a;
    const i0 = lastAtOrBelow(values, a);
    const v0 = values[i0];
    const v1 = i0 + 1 < n ? values[i0 + 1] : axis.start + 360; // the last interval wraps to cell 0
    const t = (a - v0) / (v1 - v0);
    return [[i0, 1 - t], [(i0 + 1) % n, t]];
  }
  if (angle <= values[0]) return [[0, 1], [0, 0]];
  if (angle >= values[n - 1]) return [[n - 1, 1], [n - 1, 0]];
  const i0 = lastAtOrBelow(values, angle);
  const v0 = values[i0];
  const t = (angle - v0) / (values[i0 + 1] - v0);
  return [[i0, 1 - t], [i0 + 1, t]];
}

/** Smooth mode on one axis: [[i0, 1 - t], [i1, t]], the two cells around the angle and their linear weights. */
export function axisNeighbours(axis, angle) {
  if (axis.values) return refinedNeighbours(axis, angle);
  const f = (angle - axis.start) / axis.step;
  const i0 = Math.floor(f);
  const t = f - i0;
  if (axis.wrap) {
    const n = axis.count;
    return [[((i0 % n) + n) % n, 1 - t], [(((i0 + 1) % n) + n) % n, t]];
  }
  if (i0 < 0) return [[0, 1], [0, 0]];
  if (i0 >= axis.count - 1) return [[axis.count - 1, 1], [axis.count - 1, 0]];
  return [[i0, 1 - t], [i0 + 1, t]];
}

/** Limited mode: [[k, 1]], the nearest cell (file-format.md 2.2). */
export function limitedCells(grid, yaw, pitch, roll) {
  const ir = grid.rollMode === "baked" ? axisNearest(grid.roll, roll) : 0;
  return [[(axisNearest(grid.yaw, yaw) * grid.pitch.count + axisNearest(grid.pitch, pitch)) * grid.roll.count + ir, 1]];
}

/** Smooth mode: the 4 (8 with a baked roll) cells around the view, multilinear weights (2.3). */
export function smoothCells(grid, yaw, pitch, roll) {
  const rolls = grid.rollMode === "baked" ? axisNeighbours(grid.roll, roll) : [[0, 1]];
  const out = [];
  for (const [iy, wy] of axisNeighbours(grid.yaw, yaw)) {
    for (const [ip, wp] of axisNeighbours(grid.pitch, pitch)) {
      const base = (iy * grid.pitch.count + ip) * grid.roll.count;
      for (const [ir, wr] of rolls) out.push([base + ir, wy * wp * wr]);
    }
  }
  return out;
}

/** The poses around time t and their linear weights (file-format.md 5). */
export function poseShares(t, times, loop, duration) {
  const n = times.length;
  if (n === 1) return [[0, 1]];
  if (loop && duration > 0) {
    t = times[0] + ((t - times[0]) % duration);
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

/** Every pose's cells in one Float32Array: row p * C + k holds cell k of pose p, P * F floats. */
export function packTables(ch) {
  const C = ch.cellCount, P = ch.partCount, T = ch.maxTargets, F = rowWidth(T);
  const table = new Float32Array(ch.poses.length * C * P * F);
  ch.poses.forEach((pose, p) => {
    for (let k = 0; k < C; k++) {
      for (let i = 0; i < P; i++) {
        const o = ((p * C + k) * P + i) * F;
        const c = k * P + i;
        table[o + X] = pose.translation[3 * c];
        table[o + Y] = pose.translation[3 * c + 1];
        table[o + Z] = pose.translation[3 * c + 2];
        table[o + COS] = Math.cos(pose.roll[c]);
        table[o + SIN] = Math.sin(pose.roll[c]);
        table[o + R] = pose.colors[4 * c];
        table[o + G] = pose.colors[4 * c + 1];
        table[o + B] = pose.colors[4 * c + 2];
        table[o + A] = pose.colors[4 * c + 3] * pose.visible[c];
        for (let t = 0; t < T; t++) table[o + W0 + t] = pose.weights[c * T + t];
      }
    }
  });
  return table;
}

/** Turns a view and a time into part values (frame_update.Player). */
export class Player {
  constructor(character) {
    this.character = character;
    this.grid = character.grid;
    this.table = packTables(character);
    this.F = rowWidth(character.maxTargets);
    this.rowLength = character.partCount * this.F;
    this.times = character.poses.map((p) => p.time);
    this.values = new Float32Array(this.rowLength);
  }

  /**
   * The frame for a view: {yaw, pitch, roll (canonical), rootRoll, mode, time, cells, poses, values}.
   * `values` is this player's buffer (the next update overwrites it).
   */
  update(yaw, pitch, roll, time = 0, mode = "smooth") {
    [yaw, pitch, roll] = canonicalAngles(yaw, pitch, roll);
    const grid = this.grid;
    let rootRoll = grid.rollMode === "inPlane" ? roll : 0;
    let cells;
    if (mode === "smooth") {
      cells = smoothCells(grid, yaw, pitch, roll);
    } else if (mode === "limited") {
      cells = limitedCells(grid, yaw, pitch, roll);
      if (grid.rollMode === "inPlane") { // the limited-style camera snaps the roll too
        const step = grid.yaw.step;
        rootRoll = Math.floor(roll / step + 0.5) * step;
      }
    } else {
      throw new Error(`mode must be one of ${MODES.join(", ")}, got ${mode}`);
    }
    const poses = this.times.length > 1 ? poseShares(time, this.times, this.character.loop, this.character.duration) : [[0, 1]];
    const out = this.values;
    const L = this.rowLength, C = this.character.cellCount, table = this.table;
    out.fill(0);
    for (const [p, u] of poses) {
      for (const [k, c] of cells) {
        const w = u * c;
        if (w === 0) continue;
        const base = (p * C + k) * L;
        for (let j = 0; j < L; j++) out[j] += w * table[base + j];
      }
    }
    return { yaw, pitch, roll, rootRoll, mode, time, cells, poses, values: out };
  }

  /** The eq. 3 view weights at a frame: [[key view name, weight], ...] of the frame's poses. */
  viewWeights(frame) {
    const out = [];
    const ch = this.character;
    for (const [p, u] of frame.poses) {
      const pose = ch.poses[p];
      const K = pose.keyViews.length;
      if (!K) continue;
      const w = new Float64Array(K);
      for (const [k, c] of frame.cells) for (let j = 0; j < K; j++) w[j] += c * pose.viewWeights[k * K + j];
      pose.keyViews.forEach((kv, j) => out.push([ch.keyViews[kv].name, u * w[j]]));
    }
    return out;
  }

  /** The key view with the largest weight (null without key views). */
  nearestKeyView(frame) {
    let best = null;
    for (const nw of this.viewWeights(frame)) if (best === null || nw[1] > best[1]) best = nw;
    return best ? best[0] : null;
  }

  /** Visible parts, farthest first (ties: source order, the later part on top). */
  drawOrder(frame) {
    const v = frame.values, F = this.F, hidden = this.character.hiddenAlpha;
    const order = Array.from({ length: this.character.partCount }, (_, i) => i);
    order.sort((a, b) => v[a * F + Z] - v[b * F + Z] || a - b);
    return order.filter((i) => v[i * F + A] > hidden);
  }
}
