"""The loader checked against the reference reader (tests/reference_reader.py,
pygltflib-based) on real exports."""
import os

import numpy as np
import pytest

from sample_files import SAMPLES, sample_glb, sample_model
from reference_reader import read_glb
from toon25d.runtime import load_character


@pytest.mark.parametrize("name", ["chick", "robot", "ghost"])
def test_loader_matches_reference_reader(name):
    path = sample_glb(name)
    ch = load_character(path)
    ref = read_glb(path)
    assert ch.cell_count == ref.cell_count
    assert [p.name for p in ch.parts] == [p.name for p in ref.parts]
    for mine, theirs in zip(ch.parts, ref.parts):
        np.testing.assert_allclose(mine.rest, theirs.rest, atol=0)
        np.testing.assert_array_equal(mine.triangles, theirs.triangles)
        np.testing.assert_allclose(mine.targets, theirs.targets, atol=0)
    C = ch.cell_count
    for pose, rp in zip(ch.poses, ref.poses):
        np.testing.assert_allclose(pose.translation, rp.translation[:C], atol=0)
        np.testing.assert_allclose(pose.colors, rp.colors[:C], atol=1e-12)
        np.testing.assert_allclose(pose.view_weights, rp.view_weights[:C], atol=1e-12)
        for i in range(ch.part_count):
            T = len(ch.parts[i].targets)
            np.testing.assert_allclose(pose.weights[:, i, :T], rp.weights[i][:C], atol=0)
            assert not np.any(pose.weights[:, i, T:])
            roll = np.degrees(pose.roll[:, i])
            ref_roll = [ref.roll_degrees(ch.poses.index(pose), k, i) for k in range(0, C, max(1, C // 50))]
            np.testing.assert_allclose(roll[::max(1, C // 50)], ref_roll, atol=1e-9)
            np.testing.assert_array_equal(pose.visible[:, i], rp.scale[:C, i, 0] > 0.5)


def test_every_sample_loads():
    for f in sorted(os.listdir(SAMPLES)):
        if f.endswith(".toon.json"):
            name = f[:-len(".toon.json")]
            ch = load_character(sample_glb(name))
            assert ch.part_count == len(sample_model(name).parts)
            g = ch.grid  # 684 coarse cells (24,624 with a roll axis), more where smooth mode needed extra nodes
            assert ch.cell_count == g.yaw.count * g.pitch.count * g.roll.count and ch.cell_count >= 684
