"""The test suite. Test modules are ``test_*.py``; the helpers they share live next to them, each a
module of its own (pytest's rootdir insertion puts this folder on sys.path for them):

- `factory.py`: small source models built in code (discs, blobs) with known answers;
- `export_models.py`: the synthetic models the exporter tests use, and writing/exporting them;
- `sample_files.py`: every sample and synthetic model exported once per session, GLB byte helpers;
- `client_cells.py`: what a glTF client (three.js, Blender) must show at a cell;
- `xwindow.py`: Xvfb displays and window processes for the window tests;
- `preview_browser.py`: headless Chromium for the web preview's tests.
"""
import pathlib

import pytest

import xwindow

HERE = pathlib.Path(__file__).parent
REPO = HERE.parent

# Outside tools some tests drive for real, each a marker (pyproject.toml registers them). CI and
# `bash tools/test.sh` run them all, and a missing tool fails with what to install; a contributor
# without them runs everything else with `bash tools/test.sh --without-tools` (-m "not needs_tool").
TOOL_MARKERS = {
    "needs_blender": "Blender 4.2 as the bpy module in .venv-blender",
    "needs_browser": "Chromium driven by puppeteer-core (Node, tools/web)",
    "needs_godot": "the Godot 3 headless server (godot3-server)",
    "needs_inkscape": "Inkscape",
    "needs_node": "Node with tools/web or tools/gltf-validator installed (three.js, the Khronos glTF-Validator)",
    "needs_window": "an X display: Xvfb and xdotool",
}

# The window tests' Xvfb display (a module-scoped fixture of xwindow.py), shared here so a test
# module asks for it by name without importing it.
display = xwindow.display


def pytest_collection_modifyitems(config, items):
    for item in items:
        if any(item.get_closest_marker(name) for name in TOOL_MARKERS):
            item.add_marker(pytest.mark.needs_tool)
