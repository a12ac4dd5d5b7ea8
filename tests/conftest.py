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

HERE = pathlib.Path(__file__).parent
REPO = HERE.parent
