"""Reports made from the solver's results: the paper reproduction and contact sheets.

Drawing with Pillow only (no GL, no matplotlib):

- `rasterize`: one view of a model from plain arrays (the reference image of the render tests).
- `contact_sheet`: a model in its named, key and oblique views on one page (``toon25d sheet``).

The paper reproduction, `paper.write_paper_reproduction` (``toon25d paper``), needs matplotlib (the
``paper`` extra). One module per section of the report, each split into a *numbers* function (what is
measured, returned as a dataclass; no drawing, no text), a *figure* function (matplotlib, from the numbers)
and a *prose* function (Markdown, from the numbers):

- `weights`: key views that differ only by roll, the paper's weights (eq. 3) against three older methods.
- `anchors_key_views`: anchors at the key views, 3D anchors without distortion against ours (eq. 4).
- `anchors_oblique`: anchors between key views, 2D interpolation (eq. 8) against ours.
- `shapes`: linear vertex blending against ARAP (eq. 5), area ratios of every triangle.
- `weight_fields`: eq. (3)'s weights over the view sphere.
- `table1`: the paper's Table 1 for our samples (bake time, GLB size, player FPS).
- `roll`: roll compensation, its behaviour near pitch +-90, and the baked files' in-plane roll.
- `departures`: where we depart from the paper, with what can be measured of it.

Shared by the sections: `settings` (how finely a run samples), `section` (what a section returns),
`samples` (reading and choosing the sample models), `views` (sets of views), `text` (number formatting)
and `figures` (matplotlib plumbing and character panels).
"""
