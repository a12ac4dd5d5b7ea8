#!/usr/bin/env bash
# Set up, then run the main job on the samples.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
shopt -s nullglob
models=(samples/*.toon.json)
if [ "${#models[@]}" -eq 0 ]; then
  echo "demo: no samples in samples/" >&2
  exit 1
fi
.venv/bin/toon25d validate "${models[@]}"
for m in "${models[@]}"; do
  .venv/bin/toon25d solve "$m" --view 30,15,0
done
