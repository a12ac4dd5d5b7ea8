"""Drawings through the real Inkscape (Debian's package, installed by tools/setup.sh --test).

Every drawing goes through ``inkscape --export-plain-svg`` with Object to Path
applied to everything: Inkscape rewrites every number (8 significant digits),
drops its own labels and turns circles, ellipses and rects into paths. The
re-import must give the same model as the original, within 1e-6 of the height.
"""
import shutil
import subprocess

import pytest

from test_authoring_svg import PEBBLE, SAMPLES, assert_same_model
from toon25d.authoring import import_drawing
from toon25d.authoring.export_svg import export_svg
from toon25d.core import read_model

pytestmark = pytest.mark.needs_inkscape


def inkscape_plain(source, out):
    """Run Inkscape: select everything, objects to paths, save as plain SVG."""
    exe = shutil.which("inkscape")
    if exe is None:
        pytest.fail("Inkscape is not installed: run bash tools/setup.sh --test (it installs Debian's inkscape)")
    actions = f"select-all:all;object-to-path;export-filename:{out};export-plain-svg;export-do"
    r = subprocess.run([exe, f"--actions={actions}", str(source)], capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    assert out.exists(), r.stderr
    return out


def test_inkscape_keeps_the_sample_drawing(tmp_path):
    out = inkscape_plain(PEBBLE, tmp_path / "pebble-plain.svg")
    text = out.read_text()
    # Inkscape really rewrote it: no labels, no ellipses left.
    assert "inkscape:label" not in text and "<ellipse" not in text and "<circle" not in text
    assert_same_model(import_drawing(PEBBLE).model, import_drawing(out).model)


@pytest.mark.parametrize("sample", SAMPLES, ids=lambda p: p.name.split(".")[0])
def test_inkscape_keeps_every_exported_sample(tmp_path, sample):
    model = read_model(sample)
    drawing = tmp_path / f"{sample.name.split('.')[0]}.svg"
    drawing.write_bytes(export_svg(model))
    out = inkscape_plain(drawing, tmp_path / "plain.svg")
    assert "inkscape:label" not in out.read_text()
    back = import_drawing(out).model
    assert_same_model(import_drawing(drawing).model, back)
    assert_same_model(model, back)
