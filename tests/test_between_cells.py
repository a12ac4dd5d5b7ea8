"""The bake's own check of smooth mode between cells (exporter/between_cells.py) against the player.

The exporter blends the cells around a view from the bake's float32 values as the runtime contract
says; `toon25d.runtime.Player` does the same from the file. Both must agree, and at the cells
themselves the blend is the cell (within the file's fidelity).
"""
import numpy as np
import pytest

from sample_files import sample_glb, sample_model
from toon25d.core import model_precompute
from toon25d.exporter import bake
from toon25d.exporter.between_cells import BetweenCellsOptions, between_cell_errors, sample_views, smooth_cells
from toon25d.reports.smooth_mode import player_errors
from toon25d.runtime import load_character


@pytest.mark.parametrize("name", ["chick", "ghost"])
def test_the_bakes_figure_is_the_players(name):
    model = sample_model(name)
    options = BetweenCellsOptions(views=40, seed=5)
    b = bake(model)
    report = between_cell_errors(b, model_precompute(model), options)
    views = sample_views(b.grid, 40, 5, options.pole)
    mine = player_errors(load_character(sample_glb(name)), model, views)
    # float32 tables blended in float32 by the player, in float64 here: 1e-6 of the height.
    assert report["maxError"] == pytest.approx(mine.max(), abs=1e-6)
    assert report["p95Error"] == pytest.approx(np.percentile(mine, 95), abs=1e-6)
    assert report["views"] == 40
    assert report["worstPart"] in [p.name for p in model.parts]


def test_at_cells_the_blend_is_the_cell():
    model = sample_model("mouse")
    b = bake(model)
    angles = b.grid.angles()[::37]
    cells, w = smooth_cells(b.grid, angles)
    # One corner carries all the weight, and it is the cell itself.
    np.testing.assert_allclose(w.max(axis=1), 1.0)
    np.testing.assert_array_equal(cells[np.arange(len(cells)), np.argmax(w, axis=1)], np.arange(0, b.grid.count, 37))
    assert np.allclose(w.sum(axis=1), 1.0)


def test_the_file_records_it_and_zero_views_skip_it():
    from toon25d.exporter import BakeOptions
    model = sample_model("chick")
    b = bake(model, BakeOptions(between_cells=BetweenCellsOptions(views=16)))
    rec = b.fidelity["betweenCells"]
    assert rec["views"] == 16 and 0 <= rec["p95Error"] <= rec["maxError"]
    assert "betweenCells" not in bake(model, BakeOptions(between_cells=BetweenCellsOptions(views=0))).fidelity
    with pytest.raises(ValueError, match="views"):
        BetweenCellsOptions(views=-1)
