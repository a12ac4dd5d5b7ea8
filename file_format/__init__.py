"""toon25d.file_format: the rules of the .glb file shared by its writer and its readers.

A leaf: it imports numpy and the standard library only, never another toon25d layer, so the
solver (`toon25d.core`), the writer (`toon25d.exporter`) and the players (`toon25d.runtime`)
can all import it and the runtime stays solver-free. One module per rule
(docs/file-format.md):

- `angles`        the rotation convention for one view, canonical angles, wrapping (2.1)
- `named_views`   the six named views (front, right, left, back, top, bottom)
- `grid_axis`     a grid axis's cells and lookups, scalar (`ScalarAxis`) and array (`ArrayAxis`) (2.2, 2.3)
- `pose_timeline` which poses a time reads, and their shares (5)
- `srgb`          the sRGB transfer function of the color table (2.3, 4)
- `part_table`    one row per (pose, cell) of every part's values, as players blend and upload them
- `key_view`      one ``keyViews`` entry (`KeyViewRecord`) (4)
"""
