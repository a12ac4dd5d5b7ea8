"""Issue 23, hardening: outputs that would destroy inputs, and what the earlier `.glb` battery left.

- An output that is one of the command's inputs (the same path, another path, a symbolic link or a
  hard link to it) is refused before any work: exit status 1, one line naming both paths, the
  input byte for byte as it was, nothing written (`toon25d.cli.output_paths.check_not_inputs`).
- A node hierarchy with a cycle is refused by the loader, located (``nodes[12].children: ...``),
  by `render` and `inspect` alike: every glTF reader walks the nodes from the scene and would never stop.
- Morph targets too large to hold are refused before their table is allocated (the run under a
  4 GiB address space, the battery's bound, answered with a MemoryError).
- `export -j N`: a model whose worker process dies (the kernel's out-of-memory killer, say) takes
  no other model with it. A ``sitecustomize`` on the command's PYTHONPATH (so in every worker)
  makes the write of ``bad.glb`` fail in its fsync, after the bake: with ENOSPC (a full disk), or
  with SIGKILL of its own process (as the out-of-memory killer does); the write of ``good.glb``
  waits, the first time, until ``bad.glb``'s write has failed, so that it is under way when it does.
"""
import copy
import os
import resource
import shutil
import subprocess
import sys
import textwrap

import pytest

from export_models import posed_doc, two_view_doc, write_doc
from sample_files import REPO, doc_glb, pack_glb, split_glb
from toon25d.cli.main import main
from toon25d.runtime import LoadError, load_character

TOON25D = [sys.executable, "-m", "toon25d"]
QUICK = 60  # seconds: each run takes a few; a hang or a runaway allocation takes far longer
DRAWING = os.path.join(REPO, "samples", "drawings", "pebble.svg")


def run_in_process(capsys, *args):
    """(status, stdout, stderr) of `toon25d.cli.main.main(args)`."""
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


# ---- outputs that are inputs -------------------------------------------------------------------

def _model(folder):
    return write_doc(folder, two_view_doc(), "m").name  # m.toon.json


def _glb_named(name):
    def make(folder):
        shutil.copyfile(doc_glb("two_view")[0], folder / name)
        return name
    return make


def _drawing(folder):
    shutil.copyfile(DRAWING, folder / "pebble.svg")
    return "pebble.svg"


def _samples(folder):
    (folder / "s").mkdir()
    write_doc(folder / "s", two_view_doc(), "m")
    return "s/m.toon.json"


def _json_model_named_glb(folder):
    write_doc(folder, two_view_doc(), "m")
    os.rename(folder / "m.toon.json", folder / "m.glb")
    return "m.glb"


# (id, make the input in the folder -> its name, how the output names it, the command line with
# {input} and {output}, the option in the message)
SAME = [
    ("export-svg same path", _drawing, "same", ["export-svg", "{input}", "-o", "{output}"], "-o"),
    ("export-svg another path", _drawing, "other path", ["export-svg", "{input}", "-o", "{output}"], "-o"),
    ("export-svg symbolic link", _drawing, "symlink", ["export-svg", "{input}", "-o", "{output}"], "-o"),
    ("export-svg hard link", _drawing, "hard link", ["export-svg", "{input}", "-o", "{output}"], "-o"),
    ("sheet drawing", _drawing, "same", ["sheet", "{input}", "-o", "{output}", "--size", "32"], "-o"),
    ("sheet model", _model, "same", ["sheet", "{input}", "-o", "{output}", "--size", "32"], "-o"),
    ("sheet model hard link", _model, "hard link", ["sheet", "{input}", "-o", "{output}", "--size", "32"], "-o"),
    ("export same path", _json_model_named_glb, "same", ["export", "{input}", "-o", "{output}"], "-o"),
    ("export symbolic link", _model, "symlink.glb", ["export", "{input}", "-o", "{output}"], "-o"),
    ("export into a folder", _model, "folder", ["export", "{input}", "-o", "out"], "-o"),
    ("render png", _glb_named("x.png"), "same", ["render", "{input}", "-o", "{output}", "--size", "32x32"], "-o"),
    ("render gif", _glb_named("x.gif"), "same",
     ["render", "{input}", "--turntable", "{output}", "--frames", "2", "--size", "32x32"], "--turntable"),
    ("render png frames", _glb_named("turn_1.png"), "frame",
     ["render", "{input}", "--turntable", "turn_%d.png", "--frames", "3", "--size", "32x32"], "--turntable"),
    ("paper report", _samples, "same",
     ["paper", "figures", "--samples", "s", "--quick", "--no-bench", "--report", "{output}"], "--report"),
    ("edit trace", _model, "same", ["edit", "{input}", "--trace", "{output}", "--frames", "1"], "--trace"),
    ("view trace", _model, "same", ["view", "{input}", "--trace", "{output}", "--frames", "1"], "--trace"),
    ("preview page", _glb_named("x.html"), "same", ["preview", "{input}", "-o", "{output}"], "-o"),
]


def _output_for(folder, source, how):
    """The output path that names the input `source` the way `how` says; (path, what the message adds)."""
    if how == "same":
        return source, ""
    if how == "other path":
        (folder / "sub").mkdir()
        return f"sub/../{source}", " (by another path)"
    if how == "hard link":
        os.link(folder / source, folder / ("hard" + os.path.splitext(source)[1]))
        return "hard" + os.path.splitext(source)[1], " (a hard link to it)"
    if how.startswith("symlink"):
        name = "link.glb" if how == "symlink.glb" else "link" + os.path.splitext(source)[1]
        os.symlink(source, folder / name)
        return name, " (through a symbolic link)"
    if how == "folder":
        (folder / "out").mkdir()
        os.link(folder / source, folder / "out" / "m.glb")
        return "out/m.glb", " (a hard link to it)"
    if how == "frame":
        return "turn_1.png", ""
    raise ValueError(how)


def _tree(folder):
    """Every path under `folder` with its bytes (a link: where it points)."""
    out = {}
    for base, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = os.path.join(base, name)
            if os.path.islink(p):
                out[os.path.relpath(p, folder)] = ("link", os.readlink(p))
            elif os.path.isfile(p):
                out[os.path.relpath(p, folder)] = open(p, "rb").read()
    return out


@pytest.mark.parametrize("make, how, command, option", [c[1:] for c in SAME], ids=[c[0] for c in SAME])
def test_an_output_that_is_an_input_is_refused(tmp_path, monkeypatch, capsys, make, how, command, option):
    """Finding: `export-svg X.svg -o X.svg` and `sheet X.svg -o X.svg` overwrote the drawing (its #notes
    layer gone, or a PNG now); the same for a model, and for every command with an input and an output."""
    monkeypatch.chdir(tmp_path)
    source = make(tmp_path)
    output, how_said = _output_for(tmp_path, source, how)
    before = _tree(tmp_path)
    args = [a.format(input=source, output=output) for a in command]
    status, out, err = run_in_process(capsys, *args)
    assert status == 1, (status, out, err)
    lines = [line for line in err.splitlines() if not line.startswith("exporting ")]
    assert lines == [f"toon25d {args[0]}: {source}: {option} {output} is this input file{how_said}: "
                     f"writing it would destroy the input; give another output path"], err
    assert _tree(tmp_path) == before  # the input byte for byte, nothing written beside it
    if make is _drawing:
        assert b"#notes" in (tmp_path / source).read_bytes()


def test_an_output_that_is_not_an_input_is_written(tmp_path, monkeypatch, capsys):
    """The check refuses only the inputs themselves: a copy of one (another file of the same bytes) is written over."""
    monkeypatch.chdir(tmp_path)
    source = _model(tmp_path)
    shutil.copyfile(source, "copy.json")
    before = (tmp_path / source).read_bytes()
    status, _, err = run_in_process(capsys, "sheet", source, "-o", "copy.json", "--size", "32")
    assert status == 0, err
    assert (tmp_path / "copy.json").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / source).read_bytes() == before


# ---- a node hierarchy with a cycle ---------------------------------------------------------------

@pytest.fixture(scope="module")
def small():
    """(JSON dict, BIN) of a real export of two parts (root node 0, the parts 1 and 2, the camera 3)."""
    doc, bin_chunk = split_glb(open(doc_glb("two_view")[0], "rb").read())
    assert [n.get("children") for n in doc["nodes"]] == [[1, 2], None, None, None]
    return doc, bin_chunk


def _two_nodes_each_the_other_s_child(d):
    d["nodes"] += [{"name": "a", "children": [5]}, {"name": "b", "children": [4]}]
    d["scenes"][0]["nodes"].append(4)


def _a_node_its_own_child(d):
    d["nodes"].append({"name": "a", "children": [4]})
    d["scenes"][0]["nodes"].append(4)


def _the_root_a_child_of_its_part(d):
    d["nodes"][1]["children"] = [0]


def _a_ring_of_three(d):
    d["nodes"] += [{"children": [5]}, {"children": [6]}, {"children": [4]}]


CYCLES = [
    ("two nodes each the other's child", _two_nodes_each_the_other_s_child,
     "nodes[5].children: node 5 -> 4 -> 5 (each a child of the one before): the node hierarchy has a cycle"),
    ("a node its own child", _a_node_its_own_child,
     "nodes[4].children: node 4 is its own child: the node hierarchy has a cycle"),
    ("the root a child of its part", _the_root_a_child_of_its_part,
     "nodes[1].children: node 1 -> 0 -> 1 (each a child of the one before): the node hierarchy has a cycle"),
    ("a ring of three", _a_ring_of_three,
     "nodes[5].children: node 5 -> 6 -> 4 -> 5 (each a child of the one before): the node hierarchy has a cycle"),
]


@pytest.mark.parametrize("change, where", [c[1:] for c in CYCLES], ids=[c[0] for c in CYCLES])
def test_a_node_hierarchy_with_a_cycle_is_refused(small, tmp_path, capsys, change, where):
    """Finding: `render` accepted a .glb whose nodes' children make a cycle (A's children include B and
    B's include A, or a node its own child): the loader refuses it, located, and so `inspect` and `render` do."""
    doc, bin_chunk = small
    d = copy.deepcopy(doc)
    change(d)
    path = tmp_path / "cycle.glb"
    path.write_bytes(pack_glb(d, bin_chunk))
    with pytest.raises(LoadError) as e:
        load_character(path)
    assert str(e.value) == f"{path}: {where}"
    for command in (["inspect", path, "--no-validator"], ["render", path, "-o", tmp_path / "x.png", "--size", "32x32"]):
        status, out, err = run_in_process(capsys, *command)
        assert (status, out, err) == (1, "", f"toon25d {command[0]}: {path}: {where}\n")
    assert not (tmp_path / "x.png").exists()


# ---- morph targets too large to hold --------------------------------------------------------------

# Vertices of the hostile mesh: a multiple of 3 (its triangles are unindexed) under the loader's 2^21.
HUGE_VERTICES = 2**21 - 2


def test_huge_morph_targets_are_refused_before_they_are_allocated(small, tmp_path):
    """Finding: `inspect` of a file with 256 morph targets on a mesh of 2 million vertices (accessors
    without buffer views: a few kB of JSON) answered with a MemoryError under a 4 GiB address space:
    the loader allocated their table (256 x 2097150 x 2 floats, 8 GiB) before reading a target."""
    doc, bin_chunk = small
    d = copy.deepcopy(doc)
    part = d["extensions"]["TOON25D_view_grid"]["parts"][0]
    mesh = d["meshes"][part["mesh"]]
    prim = mesh["primitives"][0]
    first = len(d["accessors"])
    d["accessors"] += [{"componentType": 5126, "count": HUGE_VERTICES, "type": "VEC3"} for _ in range(257)]
    prim["attributes"]["POSITION"] = first
    prim.pop("indices", None)
    prim["targets"] = [{"POSITION": first + 1 + t} for t in range(256)]
    part["correctives"] = 256 - part["keyTargets"]
    mesh["weights"] = [0.0] * 256
    mesh.get("extras", {}).pop("targetNames", None)
    path = tmp_path / "huge-targets.glb"
    path.write_bytes(pack_glb(d, bin_chunk))

    def limits():
        resource.setrlimit(resource.RLIMIT_AS, (4 * 2**30, 4 * 2**30))
    done = subprocess.run(TOON25D + ["inspect", str(path), "--no-validator"], capture_output=True, text=True,
                          timeout=QUICK, preexec_fn=limits)
    where = f"meshes[{part['mesh']}].primitives[0].targets"
    assert (done.returncode, done.stdout) == (1, ""), done.stderr[-2000:]
    assert done.stderr == (f"toon25d inspect: {path}: {where}: 256 morph targets x {HUGE_VERTICES} vertices x 3 "
                           f"is {256 * HUGE_VERTICES * 3} components to read, over the {2**26 - HUGE_VERTICES * 3} "
                           f"that the player still reads from this file (it reads {2**26} in all)\n")


# ---- a batch in which one model fails late --------------------------------------------------------

BAD_WRITE = textwrap.dedent("""
    import errno, os, signal, time
    _fsync = os.fsync

    def fsync(fd):
        try:
            name = os.path.basename(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:
            name = ""
        marks = os.environ["BAD_WRITE_MARKS"]
        if name.startswith(".bad.glb."):
            open(os.path.join(marks, "bad"), "w").close()
            if os.environ["BAD_WRITE"] == "kill":
                os.kill(os.getpid(), signal.SIGKILL)  # as the kernel's out-of-memory killer does
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        if name.startswith(".good.glb.") and not os.path.exists(os.path.join(marks, "delayed")):
            open(os.path.join(marks, "delayed"), "w").close()
            for _ in range(600):  # until bad.glb's write has failed, then a moment more
                if os.path.exists(os.path.join(marks, "bad")):
                    break
                time.sleep(0.05)
            time.sleep(1.0)
        _fsync(fd)

    os.fsync = fsync
""")


def _batch(tmp_path, how, jobs):
    """`toon25d export bad good -o out -j JOBS` with bad.glb's write failing `how` (kill or enospc)."""
    site, marks, out = tmp_path / "site", tmp_path / "marks", tmp_path / "out"
    for folder in (site, marks, out):
        folder.mkdir()
    (site / "sitecustomize.py").write_text(BAD_WRITE)
    bad = write_doc(tmp_path, two_view_doc(), "bad")
    good = write_doc(tmp_path, posed_doc(), "good")
    path = os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH")) if p)
    env = dict(os.environ, PYTHONPATH=path, BAD_WRITE_MARKS=str(marks), BAD_WRITE=how)
    done = subprocess.run(TOON25D + ["export", str(bad), str(good), "-o", str(out), "-j", str(jobs)],
                          capture_output=True, text=True, timeout=2 * QUICK, env=env)
    return done, bad, good, out


@pytest.mark.parametrize("how, jobs, reason", [
    ("kill", 2, "its worker process died"),
    ("enospc", 2, "cannot write {out}/bad.glb: No space left on device"),
    ("enospc", 1, "cannot write {out}/bad.glb: No space left on device"),
], ids=["-j 2, its worker killed", "-j 2, its disk full", "-j 1, its disk full"])
def test_a_model_failing_late_leaves_the_good_one_written(tmp_path, how, jobs, reason):
    """Finding: with `export -j 2`, a batch in which one model failed late did not write the good one:
    a worker that dies breaks the whole process pool, and every model still under way was lost with it."""
    done, bad, good, out = _batch(tmp_path, how, jobs)
    reason = reason.format(out=out)
    assert done.returncode == 1, done.stderr[-3000:]
    assert "Traceback" not in done.stderr, done.stderr[-3000:]
    lines = done.stdout.splitlines()
    assert len(lines) == 3, done.stdout  # the failed model's line, the good one's two summary lines
    assert lines[0] == f"{bad} -> {out}/bad.glb: failed, not written: {reason}"
    assert lines[1].startswith(f"{good} -> {out}/good.glb: "), lines[1]
    assert lines[2].startswith("  ") and " cells" in lines[2], lines[2]
    assert f"toon25d export: {bad}: {reason}" in done.stderr.splitlines()
    assert done.stderr.splitlines()[-1] == (f"toon25d export: 1 of 2 models failed; the other one was written "
                                            f"and is kept (a whole file): {out}/good.glb")
    # good.glb is whole and loads; nothing else is left in the folder (the dead writers' temporary files are removed).
    assert sorted(os.listdir(out)) == ["good.glb"]
    assert load_character(out / "good.glb").part_count == 2
