#!/usr/bin/env bash
# Set up toon25d on a fresh Debian machine with Python 3.11.
#
#   bash tools/setup.sh          # the package and the player (.venv)
#   bash tools/setup.sh --test   # also what the tests need: Node + the glTF
#                                # validator, Xvfb and xdotool for window tests,
#                                # Godot 3 (server) for the engine tests,
#                                # Inkscape for the drawing tests, Chromium
#                                # and puppeteer-core for the preview tests
#
# Idempotent: it installs only what is missing. Debian packages need root
# (or sudo); everything Python goes into ./.venv.
set -euo pipefail
cd "$(dirname "$0")/.."

want_test=0
[ "${1:-}" = "--test" ] && want_test=1

log() { printf 'setup: %s\n' "$*" >&2; }

apt_missing=()
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
python3 -c 'import ensurepip, venv' 2>/dev/null || apt_missing+=(python3-venv)
# Mesa's EGL and software rasterizer: headless rendering (player, tests).
have_lib 'libEGL_mesa.so' || apt_missing+=(libegl-mesa0 libegl1)
have_lib 'libGL.so.1' || apt_missing+=(libgl1)
have_lib 'libgallium\|swrast_dri' || [ -e /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so ] || apt_missing+=(libgl1-mesa-dri)
if [ "$want_test" = 1 ]; then
  command -v node >/dev/null || apt_missing+=(nodejs)
  command -v npm >/dev/null || apt_missing+=(npm)
  command -v Xvfb >/dev/null || apt_missing+=(xvfb)
  command -v xdotool >/dev/null || apt_missing+=(xdotool)
  have_lib 'libGLU.so.1' || apt_missing+=(libglu1-mesa)
  # Godot 3.2 (headless server build): imports exported files in the Godot tests.
  command -v godot3-server >/dev/null || apt_missing+=(godot3-server)
  # Inkscape: the drawing tests pass drawings through it (plain SVG, objects to paths).
  command -v inkscape >/dev/null || apt_missing+=(inkscape)
  # Chromium: the preview page's tests drive it headless (puppeteer-core, from tools/web).
  command -v chromium >/dev/null || apt_missing+=(chromium)
fi

if [ "${#apt_missing[@]}" -gt 0 ]; then
  log "installing Debian packages: ${apt_missing[*]}"
  sudo=""
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { log "need root (or sudo) to install: ${apt_missing[*]}"; exit 1; }
    sudo=sudo
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${apt_missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  log "creating .venv"
  python3 -m venv .venv
fi
extras="runtime"
[ "$want_test" = 1 ] && extras="runtime,test"
log "installing toon25d[$extras] into .venv"
if ! .venv/bin/python -m pip install -q --disable-pip-version-check -e ".[$extras]" >.venv/pip-install.log 2>&1; then
  cat .venv/pip-install.log >&2
  log "pip install failed (log: .venv/pip-install.log)"
  exit 1
fi
.venv/bin/python -c "import toon25d.core" || { log "toon25d did not install"; exit 1; }

if [ "$want_test" = 1 ] && [ -f tools/gltf-validator/package-lock.json ]; then
  if [ ! -d tools/gltf-validator/node_modules/gltf-validator ]; then
    log "installing the Khronos glTF-Validator (npm ci)"
    npm ci --prefix tools/gltf-validator --no-audit --no-fund --loglevel=error >&2
  fi
fi
if [ "$want_test" = 1 ] && [ -f tools/web/package-lock.json ]; then
  if [ ! -d tools/web/node_modules/puppeteer-core ] || [ ! -d tools/web/node_modules/three ]; then
    log "installing puppeteer-core and three.js for the preview tests (npm ci)"
    # puppeteer-core drives the system Chromium: it never downloads a browser.
    npm ci --prefix tools/web --no-audit --no-fund --loglevel=error >&2
  fi
fi
log "ready"
