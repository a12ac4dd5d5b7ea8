"""Messages an artist reads: import warnings (each once, also when the import fails), notes on parts
left out of a view against warnings on parts likely forgotten, the export summary's two lines, and
`preview -o` into a folder that does not exist yet.

Drawings are built here as SVG text (as tests/test_authoring_svg.py does). Tolerances: a summary's
pixel figure is printed to 0.1 px, so it matches the report's figure within half of that.
"""
import json
import re

import numpy as np
import pytest

from export_models import two_view_doc, write_doc
from test_authoring_svg import PEBBLE, blob, layer, simple_drawing, svg
from toon25d.authoring import DrawingError, ImportOptions, import_drawing
from toon25d.authoring.infer_missing import FACING_DEPTH, InferredPart
from toon25d.cli.cmd_export import SUMMARY_HEIGHT_PX, export_summary
from toon25d.cli.cmd_import import left_out_notes
from toon25d.exporter import ExportReport
from toon25d.cli.main import main

SPIN = "seems to start 1 node along"


def blob_from_bottom(name, cx, cy, rx, ry, fill="#3366cc"):
    """`blob` with its path started one node along (at the bottom node): the start-node warning's case."""
    k = 0.5523
    d = (f"M {cx},{cy + ry} C {cx - k * rx},{cy + ry} {cx - rx},{cy + k * ry} {cx - rx},{cy} "
         f"C {cx - rx},{cy - k * ry} {cx - k * rx},{cy - ry} {cx},{cy - ry} "
         f"C {cx + k * rx},{cy - ry} {cx + rx},{cy - k * ry} {cx + rx},{cy} "
         f"C {cx + rx},{cy + k * ry} {cx + k * rx},{cy + ry} {cx},{cy + ry} Z")
    return f'<path inkscape:label="{name}" id="{name}-{cx}-{cy}" style="fill:{fill}" d="{d}"/>'


def ring(name, cx, cy, r_out, r_in):
    """A square with a square hole (even-odd): one outline and one hole."""
    d = (f"M {cx - r_out},{cy - r_out} h {2 * r_out} v {2 * r_out} h {-2 * r_out} Z "
         f"M {cx - r_in},{cy - r_in} h {2 * r_in} v {2 * r_in} h {-2 * r_in} Z")
    return f'<path inkscape:label="{name}" id="{name}" style="fill:#884422;fill-rule:evenodd" d="{d}"/>'


def spun_brow_drawing(broken=False):
    """A thin brow (tight ends: the default mesh is refined, every view matched again) started one node
    along in the side view; `broken`: the side view's body is drawn with a hole the front's has not."""
    side_body = ring("body", 205, 220, 60, 20) if broken else blob("body", 205, 220, 60, 110)
    return svg(layer("front", blob("body", 200, 220, 80, 110) + blob("brow", 200, 100, 60, 6))
               + layer("right", side_body + blob_from_bottom("brow", 215, 100, 40, 6)))


def run_in_process(capsys, *args):
    """(status, stdout, stderr) of `toon25d.cli.main.main(args)`."""
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


# -- warnings: each once, and also when the import fails ------------------------------------------

def test_a_spin_warning_is_given_once_though_the_mesh_is_refined(tmp_path, capsys):
    result = import_drawing(spun_brow_drawing())
    spins = [w for w in result.warnings if SPIN in w]
    assert len(spins) == 1, result.warnings
    assert "view 'right' > part 'brow'" in spins[0]
    drawing = tmp_path / "brow.svg"
    drawing.write_bytes(spun_brow_drawing())
    status, out, err = run_in_process(capsys, "import", drawing, "-o", tmp_path / "brow.toon.json")
    assert status == 0, err
    assert err.count(SPIN) == 1, err
    assert f"toon25d import: warning: {spins[0]}\n" in err


def test_warnings_are_printed_when_the_import_fails(tmp_path, capsys):
    with pytest.raises(DrawingError) as refused:
        import_drawing(spun_brow_drawing(broken=True))
    assert [w for w in refused.value.warnings if SPIN in w], refused.value.warnings
    assert any("1 hole" in str(p) for p in refused.value.problems), refused.value.problems
    drawing = tmp_path / "broken.svg"
    drawing.write_bytes(spun_brow_drawing(broken=True))
    status, out, err = run_in_process(capsys, "import", drawing, "-o", tmp_path / "broken.toon.json")
    assert status == 1 and not (tmp_path / "broken.toon.json").exists()
    lines = err.splitlines()
    spin = [k for k, line in enumerate(lines) if SPIN in line]
    problem = [k for k, line in enumerate(lines) if "hole" in line]
    assert len(spin) == 1 and lines[spin[0]].startswith("toon25d import: warning: view 'right' > part 'brow'")
    assert problem and spin[0] < problem[0]  # the warning first, then the problems, then the verdict
    assert re.fullmatch(re.escape("toon25d import: ") + r"\d+ problems? in " + re.escape(f"{drawing}; nothing written"),
                        lines[-1]), lines[-1]
    # Every command that reads a drawing says them too (`export`, `view`, `sheet`...).
    status, out, err = run_in_process(capsys, "export", drawing, "-o", tmp_path / "broken.glb")
    assert status == 1 and err.count(SPIN) == 1 and f"toon25d: {drawing}: warning: view 'right'" in err


def test_a_reader_warning_is_printed_when_a_later_step_fails(tmp_path, capsys):
    """A warning of the SVG reader (a text is not drawn) and a problem of the matching."""
    text = '<text id="note1" x="10" y="10">hello</text>'
    drawing = tmp_path / "t.svg"
    data = spun_brow_drawing(broken=True).decode().replace("</g></svg>", f"{text}</g></svg>")
    drawing.write_text(data)
    status, out, err = run_in_process(capsys, "import", drawing, "-o", tmp_path / "t.toon.json")
    assert status == 1
    assert err.count("toon25d import: warning: not drawn (only filled shapes become parts): <text id='note1'>") == 1, err


# -- parts left out of a view: notes, and a warning where one is likely forgotten ------------------

# No view made by mirroring: the drawn views' notes alone.
DRAWN_ONLY = ImportOptions(auto_mirror=False)


def test_parts_left_out_are_one_note_per_view_naming_where_their_shape_comes_from(tmp_path, capsys):
    result = import_drawing(simple_drawing(), DRAWN_ONLY)
    assert not [w for w in result.warnings if "leaves out" in w]
    assert [(i, i.shape_view, i.facing) for i in result.inferred] == [
        (("right", "eye_l"), "front", False), (("back", "eye_l"), "front", False), (("back", "eye_r"), "right", False)]
    assert left_out_notes(result.inferred) == [
        "view 'right' leaves out 'eye_l': hidden there, shaped as in view 'front', placed where the other views put it",
        "view 'back' leaves out 'eye_l' (shaped as in view 'front'), 'eye_r' (shaped as in view 'right'): hidden "
        "there, placed where the other views put them"]
    drawing = tmp_path / "simple.svg"
    drawing.write_bytes(simple_drawing())
    status, out, err = run_in_process(capsys, "import", drawing, "-o", tmp_path / "simple.toon.json", "--mirror",
                                      "none")
    assert status == 0
    notes = [f"toon25d import: note: {line}" for line in left_out_notes(result.inferred)]
    assert [line for line in err.splitlines() if "leaves out" in line] == notes
    assert "warning" not in err
    # The importer's other notes (given as warnings starting "note: ") are printed as notes too.
    assert all(line.startswith("toon25d import: note: ") for line in err.splitlines()), err


def test_a_view_made_by_mirroring_says_so_in_its_note():
    result = import_drawing(simple_drawing())  # right, no left: the left view is the right one mirrored
    made = [i for i in result.inferred if i.view == "left"]
    assert [(i, i.mirror_of, i.shape_view) for i in made] == [(("left", "eye_r"), "right", "front")]
    assert ("view 'left' (mirrored from 'right') leaves out 'eye_r': hidden there, shaped as in view 'front', "
            "placed where the other views put it") in left_out_notes(result.inferred)


def test_notes_group_the_parts_of_one_view_with_one_source():
    made = [InferredPart("back", name, None, "right", False) for name in ("belly", "cheek_l", "cheek_r")]
    made.append(InferredPart("walk_back", "tail", "walk", "walk_side", False))
    made.append(InferredPart("back", "nose", None, "right", True))  # a warning instead: no note
    made.append(InferredPart("left", "arm_l", None, "front", True, "right"))  # its source view's warning: a note
    assert left_out_notes(made) == [
        "view 'back' leaves out 'belly', 'cheek_l', 'cheek_r': hidden there, shaped as in view 'right', placed "
        "where the other views put them",
        "pose 'walk' > view 'walk_back' leaves out 'tail': hidden there, shaped as in view 'walk_side', placed "
        "where the other views put it",
        "view 'left' (mirrored from 'right') leaves out 'arm_l': hidden there, shaped as in view 'front', placed "
        "where the other views put it"]
    assert made[0] == ("back", "belly") and made[0].view == "back" and made[0].part == "belly"


def side_drawing(eye_x):
    """Front: body, head and one eye at page x `eye_x` (the body's middle is x 200); right: the eye left out."""
    front = layer("front", blob("body", 200, 220, 80, 110) + blob("head", 200, 100, 50, 45, "#ffcc88")
                  + blob("eye", eye_x, 95, 8, 10, "#111111"))
    right = layer("right", blob("body", 205, 220, 60, 110) + blob("head", 215, 100, 40, 45, "#ffcc88"))
    return svg(front + right)


# The drawing's height: the body's bottom (y 330) to the head's top (y 55).
SIDE_HEIGHT = 275.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_part_left_out_on_the_side_facing_the_view_is_a_warning(seed):
    """The right view (yaw 90) looks at the character's right, which the front view draws on the page's
    left: an eye at page x 200 - d is d in front of the turning point there (camera z = d)."""
    rng = np.random.default_rng(seed)
    for d in rng.uniform(-60.0, 60.0, size=3):
        if abs(abs(d) / SIDE_HEIGHT - FACING_DEPTH) < 0.005:
            continue  # too close to the threshold to tell by the drawing's rounding
        result = import_drawing(side_drawing(200.0 - d), DRAWN_ONLY)
        (left_out,) = result.inferred
        facing = d / SIDE_HEIGHT > FACING_DEPTH
        assert left_out == ("right", "eye") and left_out.facing == facing, d
        warned = [w for w in result.warnings if "leaves out part 'eye'" in w]
        if facing:
            (warning,) = warned
            assert warning.startswith("view 'right' leaves out part 'eye', though its place")
            assert f"is {100 * d / SIDE_HEIGHT:.0f}% of the height in front of the turning point" in warning
            assert "(hint: draw it in layer 'right', or draw it there with display:none" in warning
            assert left_out_notes(result.inferred) == []
        else:
            assert warned == [] and len(left_out_notes(result.inferred)) == 1


def test_the_sample_drawing_gives_a_note_and_no_warning():
    result = import_drawing(str(PEBBLE), DRAWN_ONLY)
    assert [w for w in result.warnings if not w.startswith("note: ")] == []
    assert left_out_notes(result.inferred) == [
        "view 'back' leaves out 'belly': hidden there, shaped as in view 'right', placed where the other views put it"]


# -- the export summary -------------------------------------------------------------------------

def report(**changed):
    fields = dict(source="frog.svg", output="out/frog.glb", model="frog", cells=684, poses=1, parts=17,
                  key_targets=4, correctives=9, max_error=0.000802, mean_error=0.000065, tolerance=0.001, met=True,
                  size=1_234_567, seconds=2.5, roll_mode="inPlane", timings={}, weight_range=(0.0, 1.0),
                  between_cells={"views": 128, "maxError": 0.0041, "p95Error": 0.0025})
    fields.update(changed)
    return ExportReport(**fields)


def test_the_summary_says_file_size_and_closeness_first_then_the_figures():
    first, second = export_summary(report(), outline_distance=0.00226).split("\n")
    assert first == ("frog.svg -> out/frog.glb: 1.23 MB; on a character 1000 px tall, outlines within 2.3 px of the "
                     "drawing, every view checked within 4.1 px of the model")
    assert second == "  " + report().summary()[len("frog.svg -> out/frog.glb: "):]
    for piece in ("684 cells", "17 parts", "77 morph targets (4 key views x 17 parts + 9 correctives)",
                  "error max 0.0802% mean 0.0065% of height", "between cells 0.41%", "1.23 MB", "2.50 s"):
        assert piece in second, piece
    # A source model has no drawing; without a between-cells check the cells' error is the figure;
    # a file over its tolerance says so on the first line.
    first = export_summary(report(between_cells=None, max_error=0.0123, met=False)).split("\n")[0]
    assert first == ("frog.svg -> out/frog.glb: 1.23 MB; on a character 1000 px tall, every view checked within "
                     "12 px of the model (over the 0.1% tolerance)")


@pytest.mark.needs_node  # `inspect --json` reads the file's fidelity record (its validator runs in Node)
def test_the_exported_summary_matches_the_file(tmp_path, capsys):
    drawing = tmp_path / "simple.svg"
    drawing.write_bytes(simple_drawing())
    out = tmp_path / "simple.glb"
    status, stdout, err = run_in_process(capsys, "export", drawing, "-o", out)
    assert status == 0, err
    first, second = stdout.splitlines()
    m = re.fullmatch(re.escape(f"{drawing} -> {out}: ") + r"(\d+\.\d\d) MB; on a character 1000 px tall, outlines "
                     r"within (\d+\.\d) px of the drawing, every view checked within (\d+(?:\.\d)?) px of the model",
                     first)
    assert m, first
    assert abs(float(m.group(1)) - out.stat().st_size / 1e6) <= 0.005  # printed to 0.01 MB
    distance = import_drawing(str(drawing)).outline_distance
    assert abs(float(m.group(2)) - SUMMARY_HEIGHT_PX * distance) <= 0.05  # printed to 0.1 px
    status, shown, err = run_in_process(capsys, "inspect", out, "--json")
    fidelity = json.loads(shown)["fidelity"]
    worst = max(fidelity["maxError"], fidelity.get("betweenCells", {}).get("maxError", 0.0))
    # The file keeps 4 significant digits of its errors (grid_extension), the line 0.1 px.
    assert abs(float(m.group(3)) - SUMMARY_HEIGHT_PX * worst) <= 0.05 + 1e-3 * SUMMARY_HEIGHT_PX * worst
    assert re.match(r"  \d+ cells.*, 4 parts, .* morph targets .*error max .*% of height.*MB, \d+\.\d\d s$", second)


# -- preview -o into a new folder ---------------------------------------------------------------

def test_preview_makes_a_missing_folder_and_says_so(tmp_path, capsys):
    model = write_doc(tmp_path, two_view_doc(), "m")
    page = tmp_path / "site" / "deep" / "page.html"
    status, out, err = run_in_process(capsys, "preview", model, "-o", page)
    assert status == 0, err
    assert sorted(p.name for p in page.parent.iterdir()) == ["page.glb", "page.glb.js", "page.html"]
    assert f"toon25d preview: made the folder {page.parent} for page.html\n" in err
    # A folder already there: nothing said.
    status, out, err = run_in_process(capsys, "preview", model, "-o", page)
    assert status == 0 and "made the folder" not in err
    # A file where a folder is needed, or an input that is refused: nothing made.
    (tmp_path / "afile").write_text("x")
    status, out, err = run_in_process(capsys, "preview", model, "-o", tmp_path / "afile" / "x" / "page.html")
    assert status == 1 and f"{tmp_path / 'afile'} is a file, not a folder" in err
    status, out, err = run_in_process(capsys, "preview", tmp_path / "missing.glb", "-o", tmp_path / "new" / "p.html")
    assert status == 1 and not (tmp_path / "new").exists()
