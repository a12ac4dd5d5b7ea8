#!/usr/bin/env bash
# Set up everything the tests need, then run the whole test suite.
#   bash tools/test.sh [pytest args...]
#   bash tools/test.sh --without-tools [pytest args...]
#       everything but the tests that drive an outside tool (Blender, Chromium, Godot,
#       Inkscape, Node, an X display): for a contributor without them; CI runs them all.
# TOON25D_UNLOCKED=1 bash tools/test.sh runs the suite on the newest Python packages instead of
# the locked ones (requirements/lock.txt); the next plain run installs the lock again.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--without-tools" ]; then
  shift
  bash tools/setup.sh --test-without-tools
  exec .venv/bin/python -m pytest -m "not needs_tool" "$@"
fi
bash tools/setup.sh --test
exec .venv/bin/python -m pytest "$@"
