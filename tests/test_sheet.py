"""`toon25d sheet`: the contact sheet of the exact solver, and the 2D rasterizer behind it."""
import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from toon25d.core import read_model
from toon25d.cli.main import main
from toon25d.reports import contact_sheet as sheet
from toon25d.reports.rasterize import BACKGROUND, rasterize_view

REPO = Path(__file__).resolve().parent.parent
SAMPLES = REPO / "samples"


def write_doc(tmp_path, doc, name="m.toon.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def square(cx, cy, r):
    """Vertices and triangles of an axis-aligned square (two counter-clockwise triangles)."""
    v = np.array([[cx - r, cy - r], [cx + r, cy - r], [cx + r, cy + r], [cx - r, cy + r]], dtype=float)
    return v, np.array([[0, 1, 2], [0, 2, 3]])


def rgb(color):
    return np.array([round(c * 255) for c in color[:3]], dtype=int)


def pixels_near(image, color, tol):
    """How many pixels are within `tol` of `color` in every channel."""
    a = np.asarray(image.convert("RGB"), dtype=int)
    return int(np.all(np.abs(a - np.asarray(color)) <= tol, axis=-1).sum())


# -- the rasterizer --------------------------------------------------------------

def test_nearer_part_is_drawn_on_top_whatever_the_part_order():
    a_v, tri = square(0, 0, 10)
    b_v, _ = square(5, 0, 10)
    colors = np.array([[1, 0, 0, 1], [0, 0, 1, 1]], dtype=float)
    for depths, expected in (([0.0, 1.0], (0, 0, 255)), ([1.0, 0.0], (255, 0, 0))):
        image = rasterize_view([tri, tri], [a_v, b_v], colors, np.array(depths),
                               size=40, center=(0, 0), scale=1.0, background=(255, 255, 255))
        # (20 + 2, 20) is inside both squares: the larger depth wins there.
        assert image.getpixel((22, 20)) == expected
        assert image.getpixel((12, 20)) == (255, 0, 0)  # only the first square
        assert image.getpixel((33, 20)) == (0, 0, 255)  # only the second
        assert image.getpixel((2, 2)) == (255, 255, 255)


def test_straight_alpha_is_composited_over_what_is_below():
    v, tri = square(0, 0, 10)
    colors = np.array([[0, 0, 1, 1], [1, 0, 0, 0.5], [0, 1, 0, 0.0]], dtype=float)
    image = rasterize_view([tri] * 3, [v] * 3, colors, np.array([0.0, 1.0, 2.0]),
                           size=40, center=(0, 0), scale=1.0, background=(255, 255, 255))
    r, g, b = image.getpixel((20, 20))
    # Half red over opaque blue: (0.5 * 255, 0, 0.5 * 255); the alpha-0 green is not drawn.
    # One unit of slack: the mask is 8-bit (alpha 0.5 -> 128/255).
    assert abs(r - 128) <= 1 and g == 0 and abs(b - 127) <= 1
    r, g, b = image.getpixel((2, 2))
    assert (r, g, b) == (255, 255, 255)


def test_y_is_up_and_the_center_and_scale_place_the_drawing():
    v, tri = square(0, 10, 2)  # above the center
    image = rasterize_view([tri], [v], np.array([[0, 0, 0, 1.0]]), np.zeros(1),
                           size=(60, 40), center=(0, 0), scale=2.0, background=(255, 255, 255))
    assert image.size == (60, 40)
    assert image.getpixel((30, 20 - 20)) == (0, 0, 0)  # y = 10 units is 20 px above the middle
    assert image.getpixel((30, 21)) == (255, 255, 255)


# -- the sheet -------------------------------------------------------------------

def test_cells_are_the_named_views_then_other_key_views_then_obliques():
    model = read_model(SAMPLES / "parade.toon.json")
    cells = sheet.sheet_cells(model)
    assert [c.label for c in cells[:6]] == ["front", "right", "left", "back", "top", "bottom"]
    assert all(c.key == c.label for c in cells[:6])  # parade has all six as key views
    assert [c.key for c in cells[6:8]] == ["front_right", "back_left"]
    assert len(cells) == 8 + len(sheet.OBLIQUE_VIEWS) and all(c.key is None for c in cells[8:])
    robot = read_model(SAMPLES / "robot.toon.json")
    second = [c for c in sheet.sheet_cells(robot) if c.time == 0.5]
    assert sorted(c.key for c in second) == ["front", "right"]


def test_sheet_command_writes_an_image_of_the_expected_size(tmp_path):
    out = tmp_path / "ghost.png"
    assert main(["sheet", str(SAMPLES / "ghost.toon.json"), "-o", str(out), "--size", "96"]) == 0
    model = read_model(SAMPLES / "ghost.toon.json")
    layout = sheet.sheet_layout(len(sheet.sheet_cells(model)), size=96, columns=6)
    with Image.open(out) as image:
        assert image.format == "PNG"
        assert image.size == (layout["width"], layout["height"])
    assert [p.name for p in tmp_path.iterdir()] == ["ghost.png"]  # no temporary left


@pytest.mark.parametrize("name", ["cat", "ghost", "robot"])
def test_sheet_shows_every_visible_part_in_its_color(tmp_path, name):
    out = tmp_path / f"{name}.png"
    assert main(["sheet", str(SAMPLES / f"{name}.toon.json"), "-o", str(out), "--size", "160"]) == 0
    model = read_model(SAMPLES / f"{name}.toon.json")
    with Image.open(out) as image:
        image.load()
    background = np.array(BACKGROUND)
    for i, part in enumerate(model.parts):
        colors = [v.colors[i] for p in model.poses for v in p.views if v.colors[i][3] > 0]
        assert colors, f"{part.name} is hidden in every key view"
        # Straight alpha over the cell background, where the part lies on it.
        expected = [rgb(c) * c[3] + background * (1 - c[3]) for c in colors]
        # Inside a part the box filter averages equal pixels, so the color is
        # exact; 1 unit of slack for the 8-bit alpha mask of see-through parts.
        found = max(pixels_near(image, e, 1) for e in expected)
        assert found >= 4, f"{name}.{part.name}: color {expected[0]} not on the sheet"


def test_sheet_differs_between_views():
    model = read_model(SAMPLES / "mouse.toon.json")
    front = sheet.solve_cells(model, [sheet.SheetCell("a", 0, 0, 0)])[0]
    side = sheet.solve_cells(model, [sheet.SheetCell("b", 90, 0, 0)])[0]

    def draw(v):
        return np.asarray(rasterize_view([p.triangles for p in model.parts], v["shapes"], v["colors"],
                                         v["depths"], size=64, center=(0, 0), scale=0.2))

    assert np.abs(draw(front).astype(int) - draw(side)).sum() > 1000


# -- errors ----------------------------------------------------------------------

def test_missing_model_is_a_user_error(tmp_path, capsys):
    out = tmp_path / "x.png"
    assert main(["sheet", str(tmp_path / "nope.toon.json"), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("toon25d sheet:") and "no such file" in err and "Traceback" not in err
    assert not out.exists()


def test_invalid_model_reports_located_problems_and_writes_nothing(tmp_path, capsys):
    doc = json.loads((SAMPLES / "ghost.toon.json").read_text())
    doc["views"][1]["parts"]["eye_l"] = {"vertices": [[0, 0]]}
    path = write_doc(tmp_path, doc)
    out = tmp_path / "x.png"
    assert main(["sheet", str(path), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "views[roll_90].parts.eye_l.vertices" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toon.json"]


@pytest.mark.parametrize("args, message", [
    (["--size", "8"], "--size"),
    (["--columns", "0"], "--columns"),
])
def test_bad_options_are_user_errors(tmp_path, capsys, args, message):
    out = tmp_path / "x.png"
    assert main(["sheet", str(SAMPLES / "ghost.toon.json"), "-o", str(out)] + args) == 1
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_missing_output_folder_is_a_user_error(tmp_path, capsys):
    assert main(["sheet", str(SAMPLES / "ghost.toon.json"), "-o", str(tmp_path / "no" / "x.png")]) == 1
    assert "no folder" in capsys.readouterr().err


def test_a_failed_write_leaves_neither_file_nor_temporary(tmp_path, capsys, monkeypatch):
    out = tmp_path / "x.png"
    out.write_bytes(b"old")

    def full_disk(self, fp, *args, **kwargs):
        fp.write(b"partial")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Image.Image, "save", full_disk)
    assert main(["sheet", str(SAMPLES / "ghost.toon.json"), "-o", str(out), "--size", "64"]) == 1
    assert "No space left" in capsys.readouterr().err
    assert out.read_bytes() == b"old"  # the old file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]
