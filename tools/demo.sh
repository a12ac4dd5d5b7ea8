#!/usr/bin/env bash
# Set up, then run the main job on the samples: import the SVG drawings into
# source models, validate every model, bake each into a .glb (checked by nothing
# but the file's own data afterwards), inspect one, render a view and a turntable
# GIF of each through the player, headless, and write every model back as a drawing.
#   bash tools/demo.sh [OUT_DIR]      (default: out/)
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
out="${1:-out}"
mkdir -p "$out"
shopt -s nullglob
models=(samples/*.toon.json)
t=.venv/bin/toon25d
# Drawings first: each becomes OUT/NAME.toon.json and joins the samples.
for d in samples/drawings/*.svg; do
  name=$(basename "$d" .svg)
  $t import "$d" -o "$out/$name.toon.json"
  models+=("$out/$name.toon.json")
done
if [ "${#models[@]}" -eq 0 ]; then
  echo "demo: no samples in samples/" >&2
  exit 1
fi
$t validate "${models[@]}"
$t export "${models[@]}" -o "$out" -j 2
$t inspect "$out/parade.glb" --no-validator
for m in "${models[@]}"; do
  name=$(basename "$m" .toon.json)
  $t export-svg "$m" -o "$out/$name.svg"
  $t render "$out/$name.glb" --view 30,15,0 -o "$out/$name.png"
  $t render "$out/$name.glb" --turntable "$out/$name.gif" --frames 36 --size 256x256 --play
done
echo "demo: files in $out/: one .glb, .png, turntable .gif and .svg drawing per sample" >&2
