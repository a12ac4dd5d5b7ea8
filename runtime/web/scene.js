// scene.js: a loaded character as a three.js scene, and a frame's values applied to it.
//
// What an engine does with the file (docs/file-format.md 3 and 6), and what toon25d.runtime's
// renderer does on the GPU: one mesh per part under a root node, the rest shape with its morph
// targets (relative deltas, every part padded to the same target count so that all parts share
// one shader program), node translation (anchor, layer z), rotation about +Z (the part's roll),
// morph weights, and an unlit material whose color comes from the file's sRGB color table, times
// the part's vertex colors (COLOR_0, linear) where it has them.
// Draw order is the frame's: opaque parts nearest first with depth writes, translucent parts
// farthest first without, blended over what is behind (three.js sorts by renderOrder).

import * as THREE from "three";
import { A, B, COS, G, R, SIN, W0, X, Y, Z } from "toon25d-player";

const RAD = Math.PI / 180;
// At or over this alpha a part is drawn opaque: no visible difference in 8 bits (runtime/renderer.py).
export const OPAQUE_ALPHA = 1.0 - 0.5 / 255;

/** The orthographic camera of the file, fitted to a w x h image as toon25d.runtime.ViewCamera does. */
export function fitCamera(camera, fileCamera, w, h, zoom = 1) {
  let xmag = fileCamera.xmag, ymag = fileCamera.ymag;
  const aspect = w / h;
  if (aspect >= xmag / ymag) xmag = ymag * aspect;
  else ymag = xmag / aspect;
  camera.left = -xmag / zoom;
  camera.right = xmag / zoom;
  camera.top = ymag / zoom;
  camera.bottom = -ymag / zoom;
  camera.near = fileCamera.znear;
  camera.far = fileCamera.zfar;
  camera.updateProjectionMatrix();
}

function makeCamera(ch) {
  const camera = new THREE.OrthographicCamera(-1, 1, 1, -1, ch.camera.znear, ch.camera.zfar);
  camera.matrixAutoUpdate = false;
  camera.matrix.fromArray(ch.camera.world); // glTF's column-major world matrix of the camera node
  camera.updateMatrixWorld(true);
  return camera;
}

/**
 * A part's COLOR_0 (load.js: linear RGBA per vertex, or null) as the geometry's "color" attribute;
 * true when it has one. three.js multiplies a material's color (and opacity) by it, as glTF says the
 * base color factor multiplies COLOR_0; a part without vertex colors keeps materials without them.
 */
function setVertexColors(geometry, part) {
  if (!part.colors) return false;
  geometry.setAttribute("color", new THREE.BufferAttribute(part.colors, 4));
  return true;
}

function indexAttribute(triangles, vertexCount) {
  const data = vertexCount <= 65536 ? Uint16Array.from(triangles) : triangles;
  return new THREE.BufferAttribute(data, 1);
}

/** The part meshes, materials and root of a character, ready to take frames. */
export class CharacterScene {
  constructor(character) {
    const ch = character;
    this.character = ch;
    this.F = Math.ceil((9 + ch.maxTargets) / 4) * 4;
    this.scene = new THREE.Scene();
    this.root = new THREE.Group();
    this.root.name = ch.name;
    this.root.position.fromArray(ch.rootTranslation);
    this.root.scale.fromArray(ch.rootScale);
    this.scene.add(this.root);
    this.camera = makeCamera(ch);
    const T = ch.maxTargets;
    this.meshes = ch.parts.map((part, i) => {
      const n = part.vertexCount;
      const geometry = new THREE.BufferGeometry();
      const pos = new Float32Array(3 * n);
      for (let k = 0; k < n; k++) { pos[3 * k] = part.rest[2 * k]; pos[3 * k + 1] = part.rest[2 * k + 1]; }
      geometry.setAttribute("position", new THREE.BufferAttribute(pos, 3));
      geometry.setIndex(indexAttribute(part.triangles, n));
      if (T) {
        const zero = new Float32Array(3 * n);
        geometry.morphAttributes.position = Array.from({ length: T }, (_, t) => {
          if (t >= part.targets.length) return new THREE.BufferAttribute(zero, 3);
          const d = new Float32Array(3 * n);
          const src = part.targets[t];
          for (let k = 0; k < n; k++) { d[3 * k] = src[2 * k]; d[3 * k + 1] = src[2 * k + 1]; }
          return new THREE.BufferAttribute(d, 3);
        });
        geometry.morphTargetsRelative = true; // targets are deltas from the rest shape
      }
      const vertexColors = setVertexColors(geometry, part);
      const opaque = new THREE.MeshBasicMaterial({ side: THREE.DoubleSide, depthFunc: THREE.LessDepth, vertexColors });
      const translucent = new THREE.MeshBasicMaterial({
        side: THREE.DoubleSide, transparent: true, depthWrite: false, depthFunc: THREE.LessEqualDepth, forceSinglePass: true,
        vertexColors,
      });
      const mesh = new THREE.Mesh(geometry, opaque);
      mesh.name = part.name;
      mesh.frustumCulled = false; // the bounds of the rest shape say nothing of the morphed one
      mesh.userData.materials = { opaque, translucent };
      if (T) mesh.morphTargetInfluences = new Array(T).fill(0);
      this.root.add(mesh);
      return mesh;
    });
    this.order = Array.from({ length: ch.partCount }, (_, i) => i);
    this.counts = [0, 0];
  }

  /** Set every node, morph weight and material from a frame (Player.update's result). */
  apply(frame) {
    const v = frame.values, F = this.F, ch = this.character, T = ch.maxTargets;
    const order = this.order;
    order.sort((a, b) => v[a * F + Z] - v[b * F + Z] || a - b); // farthest first; ties: the later part on top
    const P = order.length;
    let nOpaque = 0, nTranslucent = 0;
    for (let rank = 0; rank < P; rank++) {
      const i = order[rank];
      const o = i * F;
      const mesh = this.meshes[i];
      const alpha = Math.min(1, Math.max(0, v[o + A]));
      mesh.visible = v[o + A] > ch.hiddenAlpha;
      if (!mesh.visible) continue;
      const opaque = alpha >= OPAQUE_ALPHA;
      const material = opaque ? mesh.userData.materials.opaque : mesh.userData.materials.translucent;
      mesh.material = material;
      material.color.setRGB(v[o + R], v[o + G], v[o + B], THREE.SRGBColorSpace); // the table is sRGB; materials linear
      material.opacity = opaque ? 1 : alpha;
      mesh.renderOrder = opaque ? P - rank : rank; // opaque: nearest first; translucent: farthest first
      if (opaque) nOpaque++;
      else nTranslucent++;
      mesh.position.set(v[o + X], v[o + Y], v[o + Z]);
      mesh.rotation.z = Math.atan2(v[o + SIN], v[o + COS]); // the roll, blended on the circle
      const w = mesh.morphTargetInfluences;
      for (let t = 0; t < T; t++) w[t] = v[o + W0 + t];
    }
    this.root.rotation.z = frame.rootRoll * RAD;
    this.counts = [nOpaque, nTranslucent];
  }

  setSize(w, h) {
    fitCamera(this.camera, this.character.camera, w, h);
  }

  dispose() {
    for (const m of this.meshes) {
      m.geometry.dispose();
      m.userData.materials.opaque.dispose();
      m.userData.materials.translucent.dispose();
    }
  }
}

/**
 * The benchmark's static baseline: one frame's parts placed and colored once on the CPU
 * (no morph targets, nothing updated per frame), as plain three.js meshes in the frame's order.
 */
export function staticGroup(character, frame) {
  const v = frame.values, F = Math.ceil((9 + character.maxTargets) / 4) * 4;
  const group = new THREE.Group();
  group.position.fromArray(character.rootTranslation);
  group.scale.fromArray(character.rootScale);
  group.rotation.z = frame.rootRoll * RAD;
  const P = character.partCount;
  const order = Array.from({ length: P }, (_, i) => i).sort((a, b) => v[a * F + Z] - v[b * F + Z] || a - b);
  order.forEach((i, rank) => {
    const o = i * F;
    const alpha = Math.min(1, Math.max(0, v[o + A]));
    if (!(v[o + A] > character.hiddenAlpha)) return;
    const part = character.parts[i];
    const n = part.vertexCount;
    const nrm = Math.hypot(v[o + COS], v[o + SIN]) || 1;
    const c = v[o + COS] / nrm, s = v[o + SIN] / nrm;
    const pos = new Float32Array(3 * n);
    for (let k = 0; k < n; k++) {
      let x = part.rest[2 * k], y = part.rest[2 * k + 1];
      part.targets.forEach((d, t) => { x += v[o + W0 + t] * d[2 * k]; y += v[o + W0 + t] * d[2 * k + 1]; });
      pos[3 * k] = c * x - s * y + v[o + X];
      pos[3 * k + 1] = s * x + c * y + v[o + Y];
      pos[3 * k + 2] = v[o + Z];
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    geometry.setIndex(indexAttribute(part.triangles, n));
    const opaque = alpha >= OPAQUE_ALPHA;
    const vertexColors = setVertexColors(geometry, part);
    const material = new THREE.MeshBasicMaterial(opaque
      ? { side: THREE.DoubleSide, depthFunc: THREE.LessDepth, vertexColors }
      : { side: THREE.DoubleSide, transparent: true, depthWrite: false, depthFunc: THREE.LessEqualDepth, forceSinglePass: true, opacity: alpha, vertexColors });
    material.color.setRGB(v[o + R], v[o + G], v[o + B], THREE.SRGBColorSpace);
    const mesh = new THREE.Mesh(geometry, material);
    mesh.frustumCulled = false;
    mesh.renderOrder = opaque ? P - rank : rank;
    group.add(mesh);
  });
  return group;
}
