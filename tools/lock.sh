#!/usr/bin/env bash
# Lock the Python stacks: resolve the newest versions pip finds today in fresh virtual
# environments and write them, exact, to
#   requirements/lock.txt          .venv: toon25d[runtime,test,paper] and its build backend
#   requirements/blender-lock.txt  .venv-blender: requirements/blender.in (bpy 4.2 LTS)
#
#   bash tools/lock.sh
#
# tools/setup.sh installs through these files; pyproject.toml keeps its ranges for people who
# install toon25d into an environment of their own. After locking, run the whole suite
# (bash tools/test.sh) and commit the new locks only if it passes.
set -euo pipefail
cd "$(dirname "$0")/.."
log() { printf 'lock: %s\n' "$*" >&2; }

py=$(command -v python3.11 || command -v python3)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

header() {
  printf '# Locked by tools/lock.sh on %s with %s (%s); do not edit by hand.\n' \
    "$(date -u +%Y-%m-%d)" "$("$1" -c 'import platform; print("Python " + platform.python_version())')" "$(uname -m)"
  printf '# %s\n' "$2"
}

freeze() {  # the exact versions of everything in a venv, pip itself and the project left out
  "$1" -m pip freeze --all --disable-pip-version-check | grep -v -i -E '^(pip|toon25d)(==| @)' | LC_ALL=C sort -f
}

log "resolving toon25d[runtime,test,paper] (newest versions)"
"$py" -m venv "$tmp/main"
# The build backend too: tools/setup.sh installs toon25d editable, which builds it with setuptools.
"$tmp/main/bin/python" -m pip install -q --disable-pip-version-check --upgrade "setuptools>=68" wheel
"$tmp/main/bin/python" -m pip install -q --disable-pip-version-check ".[runtime,test,paper]"
{ header "$tmp/main/bin/python" "Installed by tools/setup.sh as constraints (pip -c, and PIP_CONSTRAINT for the build)."
  freeze "$tmp/main/bin/python"; } > "$tmp/lock.txt"

log "resolving requirements/blender.in"
"$py" -m venv "$tmp/blender"
"$tmp/blender/bin/python" -m pip install -q --disable-pip-version-check -r requirements/blender.in
{ header "$tmp/blender/bin/python" "Installed by tools/setup.sh into .venv-blender (pip -r)."
  freeze "$tmp/blender/bin/python"; } > "$tmp/blender-lock.txt"

mv "$tmp/lock.txt" requirements/lock.txt
mv "$tmp/blender-lock.txt" requirements/blender-lock.txt
log "wrote requirements/lock.txt and requirements/blender-lock.txt: now run bash tools/test.sh"
