"""The package root is the library's public face: light to import, its names load their layer on
first use, and `toon25d.open` plays any file the players take."""
import subprocess
import sys
from pathlib import Path

import pytest

import toon25d
from toon25d.exporter import export_bytes
from toon25d.runtime import load_bytes, load_character

REPO = Path(__file__).resolve().parents[1]
CHICK = REPO / "samples" / "chick.toon.json"


def _modules_after(code):
    """The toon25d modules (and scipy) loaded by `code` in a fresh interpreter."""
    probe = code + "\nimport sys\nprint(' '.join(sorted(m for m in sys.modules if m.startswith(('toon25d', 'scipy')))))"
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert res.returncode == 0, res.stderr
    return set(res.stdout.split())


def test_importing_the_root_loads_no_layer():
    loaded = _modules_after("import toon25d")
    assert loaded == {"toon25d"}, loaded


def test_building_the_command_line_loads_neither_exporter_nor_authoring():
    """Every `toon25d COMMAND` builds the whole parser first: the commands import their layers in `run`."""
    loaded = _modules_after("from toon25d.cli.main import build_parser\nbuild_parser()")
    heavy = {m for m in loaded if m.startswith(("toon25d.exporter", "toon25d.authoring", "toon25d.runtime",
                                                 "toon25d.reports"))}
    assert not heavy, sorted(heavy)


def test_lazy_names_resolve_to_their_modules():
    from toon25d.batch_export import ExportJob, export_batch
    from toon25d.errors import InputError
    from toon25d.open_character import open_character
    from toon25d.source_files import read_source

    assert toon25d.open is open_character
    assert toon25d.read_source is read_source
    assert toon25d.export_batch is export_batch and toon25d.ExportJob is ExportJob
    assert toon25d.InputError is InputError
    assert {"open", "read_source", "export_batch", "ExportJob", "InputError", "__version__"} <= set(dir(toon25d))
    with pytest.raises(AttributeError, match="no attribute 'opne'"):
        toon25d.opne  # noqa: B018  (the attribute access is the test)


def test_open_bakes_a_source_as_export_does(tmp_path):
    """A source model opens as the character of its exported bytes; a .glb as the loader reads it."""
    character = toon25d.open(CHICK)
    data, _ = export_bytes(toon25d.read_source(CHICK))
    expected = load_bytes(data)
    assert character.part_count == expected.part_count == len(toon25d.read_source(CHICK).parts)
    assert character.cell_count == expected.cell_count
    glb = tmp_path / "chick.glb"
    glb.write_bytes(data)
    assert toon25d.open(glb).cell_count == load_character(glb).cell_count == expected.cell_count


def test_open_and_read_source_raise_input_error_with_the_place(tmp_path):
    with pytest.raises(toon25d.InputError, match="no such file"):
        toon25d.read_source(tmp_path / "missing.toon.json")
    bad = tmp_path / "bad.toon.json"
    bad.write_text('{"name": "x"}', encoding="utf-8")
    with pytest.raises(toon25d.InputError, match=r"bad\.toon\.json: "):
        toon25d.open(bad)
