"""The float32-rounding comparison of two files (glb_compare): it passes the same character and
fails a real difference, so the tests that use it can fail."""
import struct

import pytest

from glb_compare import EPS32, FLOAT32_STEPS, character_differences, file_scale
from sample_files import pack_glb, sample_glb, split_glb
from pygltflib import GLTF2


def _chick():
    with open(sample_glb("chick"), "rb") as f:
        return f.read()


def _nudge(data, accessor, steps):
    """The file with one float of a float accessor moved by `steps` float32 steps of the file's scale."""
    doc, blob = split_glb(data)
    gltf = GLTF2.load_from_bytes(data)
    acc = doc["accessors"][accessor]
    view = doc["bufferViews"][acc["bufferView"]]
    at = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    (value,) = struct.unpack_from("<f", blob, at)
    blob = bytearray(blob)
    struct.pack_into("<f", blob, at, value + steps * EPS32 * file_scale(gltf))
    return pack_glb(doc, bytes(blob))


def _float_accessor(data):
    doc, _ = split_glb(data)
    return next(i for i, a in enumerate(doc["accessors"]) if a["componentType"] == 5126 and a["count"] > 1
                and "min" not in a)  # no min/max to keep in step with the nudged value


def test_a_file_is_the_same_character_as_itself():
    data = _chick()
    assert character_differences(data, data) == []


def test_a_float_within_the_steps_passes_and_past_them_fails():
    data = _chick()
    i = _float_accessor(data)
    assert character_differences(data, _nudge(data, i, FLOAT32_STEPS / 2)) == []
    diffs = character_differences(data, _nudge(data, i, 4 * FLOAT32_STEPS))
    assert len(diffs) == 1 and diffs[0].startswith(f"accessors[{i}]: floats"), diffs


@pytest.mark.parametrize("change, expect", [
    (lambda doc: doc["nodes"][1].update(name="other"), ".nodes[1].name"),
    (lambda doc: None, None),  # taken apart and packed again, unchanged
    (lambda doc: doc["extensions"]["TOON25D_view_grid"].update(cellDuration=2.0), ".extensions.TOON25D_view_grid.cellDuration"),
])
def test_the_json_must_agree_but_for_rounding(change, expect):
    data = _chick()
    doc, blob = split_glb(data)
    change(doc)
    diffs = character_differences(data, pack_glb(doc, blob))
    if expect is None:
        assert diffs == []
    else:
        assert len(diffs) == 1 and diffs[0].startswith(expect), diffs
