// Color tracks for three.js from a toon25d file's color table (docs/file-format.md, section 4).
//
// three.js's GLTFLoader drops KHR_animation_pointer channels, so the view_grid clips move the
// parts but leave every material at its base color. addColorTracks puts the colors back: per
// pose and part, a STEP (InterpolateDiscrete) track on `<node>.material.color` (linear RGB) and
// `<node>.material.opacity`, one key per cell, read from the pose's `colors` accessor (RGBA per
// cell and part, sRGB, straight alpha, normalized UNSIGNED_SHORT). Playing a clip then sets the
// colors too. setRGB(..., SRGBColorSpace) converts to three.js's working space, linear sRGB (with
// THREE.ColorManagement enabled, the default), as the loader's base colors are. Materials of parts
// whose alpha is under 1 somewhere are already transparent (alphaMode BLEND).
//
//   const gltf = await new GLTFLoader().parseAsync(arrayBuffer, "");
//   await addColorTracks(gltf);
//   mixer.clipAction(gltf.animations[0]).play();
import * as THREE from "three";

export async function addColorTracks(gltf) {
  const grid = gltf.parser.json.extensions.TOON25D_view_grid;
  const { cellCount: C, cellDuration, parts } = grid;
  const P = parts.length;
  // Key k at k * cellDuration holds cell k; the extra last key repeats cell C - 1, like the file's.
  const times = Float32Array.from({ length: C + 1 }, (_, k) => k * cellDuration);
  const color = new THREE.Color();
  for (const pose of grid.poses) {
    const table = await gltf.parser.getDependency("accessor", pose.colors); // getX..W divide by 65535
    const clip = gltf.animations[pose.animation];
    for (let i = 0; i < P; i++) {
      const node = await gltf.parser.getDependency("node", parts[i].node);
      const rgb = new Float32Array(3 * (C + 1));
      const alpha = new Float32Array(C + 1);
      for (let k = 0; k <= C; k++) {
        const e = Math.min(k, C - 1) * P + i; // element k * partCount + i
        color.setRGB(table.getX(e), table.getY(e), table.getZ(e), THREE.SRGBColorSpace); // sRGB -> linear
        color.toArray(rgb, 3 * k);
        alpha[k] = table.getW(e);
      }
      clip.tracks.push(
        new THREE.ColorKeyframeTrack(`${node.name}.material.color`, times, rgb, THREE.InterpolateDiscrete),
        new THREE.NumberKeyframeTrack(`${node.name}.material.opacity`, times, alpha, THREE.InterpolateDiscrete));
    }
    clip.resetDuration();
  }
}
