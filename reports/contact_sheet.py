"""Contact sheets: a model as the exact solver draws it in many views, on one page.

`render_sheet` lays out the six named views, every key view and a few oblique views of a model, each drawn
by `toon25d.reports.rasterize.rasterize_view` (gradient fills as their vertex colors) and labelled with its
name and yaw / pitch / roll; key views are labelled in blue.
"""
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from toon25d.core import NAMED_VIEWS, Model, ModelSolver, euler_to_matrix, model_precompute

from .rasterize import rasterize_view

# Page colors (RGB); the cells' background is the rasterizer's `BACKGROUND`.
PAGE = (255, 255, 255)
GRID = (200, 198, 192)
TEXT = (40, 40, 48)
KEY_TEXT = (20, 80, 170)

# A few in-between views, chosen off every axis so they show blending:
# above front-right, below left, above back-right, and one with a roll.
OBLIQUE_VIEWS = (
    ("oblique", 35.0, 20.0, 0.0),
    ("oblique", -60.0, -15.0, 0.0),
    ("oblique", 140.0, 30.0, 0.0),
    ("oblique", 25.0, 10.0, 35.0),
)


@dataclass(frozen=True)
class SheetCell:
    """One view on a contact sheet.

    Attributes
    ----------
    label : str
        View name (a named view, a key view's name, or "oblique").
    yaw, pitch, roll : float
        Degrees.
    time : float
        Animation time the view is drawn at.
    key : str or None
        Name of the key view this cell shows exactly, if any.
    """

    label: str
    yaw: float
    pitch: float
    roll: float
    time: float = 0.0
    key: Optional[str] = None

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) model to camera."""
        return euler_to_matrix(self.yaw, self.pitch, self.roll)


def sheet_cells(model: Model) -> list[SheetCell]:
    """The views a contact sheet shows, in order.

    The six named views (at time 0), then every key view of every pose (at
    its pose's time) that is not already one of them, then `OBLIQUE_VIEWS`.
    A named view that is also a key view is marked with the key view's name.

    Parameters
    ----------
    model : toon25d.core.Model

    Returns
    -------
    cells : list of SheetCell
    """
    cells = [SheetCell(name, *NAMED_VIEWS[name], time=0.0) for name in NAMED_VIEWS]
    for pose in model.poses:
        for view in pose.views:
            same = [k for k, c in enumerate(cells)
                    if c.time == pose.time and np.linalg.norm(c.rotation - view.rotation) < 1e-6]
            if same:
                c = cells[same[0]]
                cells[same[0]] = SheetCell(c.label, c.yaw, c.pitch, c.roll, c.time, key=view.name)
            else:
                cells.append(SheetCell(view.name, view.yaw, view.pitch, view.roll, pose.time, key=view.name))
    cells += [SheetCell(label, yaw, pitch, roll, 0.0) for label, yaw, pitch, roll in OBLIQUE_VIEWS]
    return cells


def solve_cells(model: Model, cells: Sequence[SheetCell], solver: Optional[ModelSolver] = None) -> list[dict]:
    """The exact solution of every cell.

    Returns
    -------
    views : list of dict
        Per cell: ``shapes`` (list of P (n_i, 2) arrays), ``colors`` (P, 4),
        ``depths`` (P,).
    """
    solver = model_precompute(model) if solver is None else solver
    out = [None] * len(cells)
    for time in sorted({c.time for c in cells}):
        index = [k for k, c in enumerate(cells) if c.time == time]
        sol = solver.evaluate(np.stack([cells[k].rotation for k in index]), time=time)
        shapes = sol.shapes
        for n, k in enumerate(index):
            out[k] = {"shapes": [s[n] for s in shapes], "colors": sol.colors[n], "depths": sol.depths[n]}
    return out


def framing(views: Sequence[dict], cell_size: float, margin: float = 0.06) -> tuple[np.ndarray, float]:
    """One center and scale that fit every view's visible parts into a cell.

    Returns
    -------
    center : (2,) array
    scale : float
        Pixels per model unit.
    """
    points = [s for v in views for s, c in zip(v["shapes"], v["colors"]) if c[3] > 0]
    if not points:
        return np.zeros(2), 1.0
    allp = np.concatenate(points)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    extent = max(float((hi - lo).max()), 1e-9)
    return 0.5 * (lo + hi), cell_size * (1.0 - 2 * margin) / extent


def _font(px):
    try:
        return ImageFont.load_default(size=px)
    except (TypeError, OSError):  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def sheet_layout(n_cells: int, size: int = 256, columns: int = 6) -> dict:
    """Geometry of a sheet.

    Returns
    -------
    layout : dict
        ``width``, ``height`` (pixels), ``columns``, ``rows``, ``title`` (title
        strip height), ``label`` (label strip height under each cell).
    """
    columns = max(1, min(int(columns), n_cells))
    rows = -(-n_cells // columns)
    label = max(24, round(size * 0.15))
    title = max(22, round(size * 0.12))
    return {"width": columns * size, "height": title + rows * (size + label),
            "columns": columns, "rows": rows, "title": title, "label": label}


def _fmt(a):
    return f"{a:.0f}" if abs(a - round(a)) < 1e-9 else f"{a:.1f}"


def render_sheet(model: Model, size: int = 256, columns: int = 6, supersample: int = 2,
                 solver: Optional[ModelSolver] = None) -> Image.Image:
    """A contact sheet of a model's exact solution (see `sheet_cells` for the views).

    Parameters
    ----------
    model : toon25d.core.Model
    size : int
        Width and height of each view's drawing, pixels.
    columns : int
    supersample : int
        Anti-aliasing factor (1 draws hard edges).
    solver : toon25d.core.ModelSolver, optional
        Reused if given.

    Returns
    -------
    image : PIL.Image.Image
        RGB, ``sheet_layout(len(sheet_cells(model)), size, columns)`` pixels.
    """
    cells = sheet_cells(model)
    views = solve_cells(model, cells, solver)
    layout = sheet_layout(len(cells), size, columns)
    page = Image.new("RGB", (layout["width"], layout["height"]), PAGE)
    draw = ImageDraw.Draw(page)
    center, scale = framing(views, size)
    triangles = [p.triangles for p in model.parts]
    vertex_colors = [p.vertex_colors for p in model.parts]
    n_keys = sum(len(p.views) for p in model.poses)
    poses = f", {len(model.poses)} poses" if model.posed else ""
    n_tri = sum(len(t) for t in triangles)
    title = f"{model.name}: {len(model.parts)} parts, {n_keys} key views{poses}, {n_tri} triangles"
    draw.text((8, layout["title"] // 2), title, fill=TEXT, font=_font(max(11, layout["title"] // 2)), anchor="lm")
    font = _font(max(10, layout["label"] // 3))
    for k, (cell, view) in enumerate(zip(cells, views)):
        col, row = k % layout["columns"], k // layout["columns"]
        x0 = col * size
        y0 = layout["title"] + row * (size + layout["label"])
        image = rasterize_view(triangles, view["shapes"], view["colors"], view["depths"],
                               size=size, center=center, scale=scale, supersample=supersample,
                               vertex_colors=vertex_colors)
        page.paste(image, (x0, y0))
        name = cell.label if cell.key is None or cell.key == cell.label else f"{cell.label} = {cell.key}"
        if cell.key is not None:
            name += " (key)"
        angles = f"yaw {_fmt(cell.yaw)}  pitch {_fmt(cell.pitch)}  roll {_fmt(cell.roll)}"
        if model.posed:
            angles += f"  t {cell.time:g}"
        color = KEY_TEXT if cell.key is not None else TEXT
        draw.text((x0 + 6, y0 + size + layout["label"] * 0.30), name, fill=color, font=font, anchor="lm")
        draw.text((x0 + 6, y0 + size + layout["label"] * 0.72), angles, fill=TEXT, font=font, anchor="lm")
        draw.rectangle([x0, y0, x0 + size - 1, y0 + size + layout["label"] - 1], outline=GRID)
    return page
