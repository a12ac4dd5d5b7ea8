"""`toon25d inspect` on hostile files: each finding of the review and of the adversarial run,
reproduced from a real export (the chick), through the real command.

`inspect` reads through the player's loader (`toon25d.runtime.load_character`, the one GLB
reader): every refusal is one located line, ``toon25d inspect: FILE: where: what``, exit status 1,
no traceback. Nothing outside the file's folder is opened: the targets outside are FIFOs that a
thread watches (a writer's open returns as soon as anyone opens the FIFO for reading, blocking or
not; a blocking open would also hang the command past its timeout). FIFOs and devices never block
it, sizes are bounded before anything is allocated (the size tests run under an 8 GiB address
space limit), and the glTF-Validator reads only regular files of the same folder. A valid file
whose buffer is a base64 data: URI is accepted.
"""
import base64
import copy
import json
import os
import resource
import struct
import subprocess
import sys
import threading
import time

import pytest

from sample_files import pack_glb, sample_glb, split_glb
from test_runtime_loader import axis_values, corpus, values_cases
from toon25d.cli.main import main

EXT = "TOON25D_view_grid"
X = f"extensions.{EXT}"
INSPECT = [sys.executable, "-m", "toon25d", "inspect"]
SENTINEL = "TOON25D-SENTINEL-OUTSIDE-THE-FOLDER"
QUICK = 60  # seconds: a run takes one or two; a hang or a runaway allocation takes far longer


@pytest.fixture(scope="module")
def good():
    """(bytes, JSON dict, BIN) of a real export (the chick: 9 parts, 2 key views, 36 x 19 coarse cells)."""
    data = open(sample_glb("chick"), "rb").read()
    doc, bin_chunk = split_glb(data)
    return data, doc, bin_chunk


class WatchedFifo:
    """A FIFO that tells whether anything opened it for reading."""

    def __init__(self, path):
        self.path = str(path)
        os.mkfifo(self.path)
        self.opened = False
        self._closing = False
        self._thread = threading.Thread(target=self._wait, daemon=True)
        self._thread.start()

    def _wait(self):
        fd = os.open(self.path, os.O_WRONLY)  # returns once a reader has opened the FIFO
        if not self._closing:
            self.opened = True
        os.close(fd)

    def close(self):
        """Stop watching (our own open for reading releases the writer); True if something else opened it."""
        self._closing = True
        fd = os.open(self.path, os.O_RDONLY | os.O_NONBLOCK)
        self._thread.join(10)
        os.close(fd)
        return self.opened


@pytest.fixture
def box(tmp_path):
    """The folder the .glb goes in (tmp/a/b), with watched FIFOs and sentinel files outside it."""
    inside = tmp_path / "a" / "b"
    inside.mkdir(parents=True)
    watched = {"near": WatchedFifo(tmp_path / "a" / "outside.fifo"), "far": WatchedFifo(tmp_path / "outside.fifo")}
    for f in (tmp_path / "outside.bin", tmp_path / "a" / "outside.bin"):
        f.write_text(SENTINEL * 64)
    yield inside, watched
    opened = [w.path for w in watched.values() if w.close()]
    assert not opened, f"something opened {opened} (outside the file's folder)"


def use_buffer(doc, uri, length=16):
    """A copy of `doc` whose first mesh's POSITION buffer view reads a new buffer at `uri`."""
    d = copy.deepcopy(doc)
    d["buffers"].append({"uri": uri, "byteLength": length})
    pos = d["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
    d["bufferViews"][d["accessors"][pos]["bufferView"]]["buffer"] = len(d["buffers"]) - 1
    return d


def inspect(path, *args, timeout=QUICK, limit_memory=False):
    """Run `toon25d inspect` as a user would; returns the CompletedProcess (fails the test on a hang)."""
    def limits():
        resource.setrlimit(resource.RLIMIT_AS, (8 * 2**30, 8 * 2**30))
    start = time.monotonic()
    done = subprocess.run(INSPECT + [str(path), *args], capture_output=True, text=True, timeout=timeout,
                          preexec_fn=limits if limit_memory else None)
    done.seconds = time.monotonic() - start
    return done


def assert_refused(done, path, where):
    """Exit status 1, one line on stderr `toon25d inspect: PATH: WHERE...`, nothing else."""
    assert "Traceback" not in done.stderr, done.stderr[-3000:]
    assert done.returncode == 1, (done.returncode, done.stdout[-500:], done.stderr[-500:])
    lines = done.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"toon25d inspect: {path}: {where}"), lines[0]
    assert done.stdout == ""
    assert SENTINEL not in done.stderr


def inspect_in_process(path, capsys, *args):
    """(status, stdout, stderr) of `toon25d.cli.main.main(["inspect", ...])`."""
    status = main(["inspect", str(path), *args])
    out, err = capsys.readouterr()
    return status, out, err


# ---- reading outside the file's folder ----------------------------------------------------------

# (buffer URI, from a .glb in tmp/a/b; the expected message after "buffers[1].uri: ")
OUTSIDE = [
    ("../outside.fifo", "refusing '../outside.fifo': it points outside the file's folder"),
    ("../../outside.fifo", "refusing '../../outside.fifo': it points outside the file's folder"),
    ("%2e%2e/%2e%2e/outside.fifo", "refusing '%2e%2e/%2e%2e/outside.fifo': it points outside the file's folder"),
    ("sub/../../outside.fifo", "refusing 'sub/../../outside.fifo': it points outside the file's folder"),
    ("sub/../../../outside.bin", "refusing 'sub/../../../outside.bin': it points outside the file's folder"),
    ("..\\..\\outside.fifo", "refusing '..\\\\..\\\\outside.fifo': a backslash is not a path separator in a URI"),
    ("{far}", "refusing '{far}': absolute paths are not allowed"),
    ("/etc/passwd", "refusing '/etc/passwd': absolute paths are not allowed"),
    ("/dev/zero", "refusing '/dev/zero': absolute paths are not allowed"),
    ("file://{far}", "refusing 'file://{far}': only files next to the .glb can be read"),
    ("http://example.com/x.bin", "refusing 'http://example.com/x.bin': only files next to the .glb can be read"),
    ("//example.com/x.bin", "refusing '//example.com/x.bin': only files next to the .glb can be read"),
    ("C:/x.bin", "refusing 'C:/x.bin': only files next to the .glb can be read"),
    ("link.bin", "refusing 'link.bin': it points outside the file's folder"),
]


@pytest.mark.parametrize("uri, message", OUTSIDE, ids=[u for u, _ in OUTSIDE])
def test_buffer_uri_outside_the_folder_is_never_opened(good, box, uri, message):
    """Finding: inspect followed ../../x.bin, /etc/passwd, %2e%2e/..., sub/../../... and ..\\..\\..."""
    inside, watched = box
    far = watched["far"].path
    uri, message = uri.format(far=far), message.format(far=far)
    os.symlink("../outside.fifo", inside / "link.bin")
    path = inside / "char.glb"
    path.write_bytes(pack_glb(use_buffer(good[1], uri), good[2]))
    assert_refused(inspect(path), path, f"buffers[1].uri: {message}")


def test_fifo_device_and_folder_buffers_do_not_hang(good, box):
    """Finding: a FIFO buffer URI made inspect wait forever. Regular files only, stat'ed before they are opened."""
    inside, _ = box
    fifo = WatchedFifo(inside / "inside.fifo")
    os.symlink("/dev/zero", inside / "zero.bin")
    (inside / "sub").mkdir()
    path = inside / "char.glb"
    try:
        for uri, message in (("inside.fifo", "'inside.fifo' is a FIFO, not a regular file"),
                             ("zero.bin", "refusing 'zero.bin': it points outside the file's folder"),
                             ("sub", "'sub' is a folder, not a regular file"),
                             ("sub/", "'sub/' is a folder, not a regular file"),
                             (".", "refusing '.': it names the file's folder, not a file in it")):
            path.write_bytes(pack_glb(use_buffer(good[1], uri), good[2]))
            done = inspect(path)
            assert_refused(done, path, f"buffers[1].uri: {message}")
        # The .glb itself a FIFO (or a folder): refused without opening it for a blocking read.
        done = inspect(fifo.path)
        assert_refused(done, fifo.path, "is a FIFO, not a regular file")
        assert_refused(inspect(inside / "sub"), inside / "sub", "is a folder, not a regular file")
    finally:
        assert not fifo.close(), "the FIFO was opened"


def test_side_files_in_the_folder_still_load(good, box, capsys):
    """The containment refuses what leaves the folder, not a buffer next to the file."""
    inside, _ = box
    (inside / "sub").mkdir()
    (inside / "sub" / "side car.bin").write_bytes(good[2])
    d = copy.deepcopy(good[1])
    d["buffers"][0]["uri"] = "sub/../sub/side%20car.bin"
    path = inside / "char.glb"
    path.write_bytes(pack_glb(d))
    status, out, err = inspect_in_process(path, capsys, "--no-validator")
    assert status == 0 and err == "" and "9 parts" in out


# ---- crashes on broken fields, and sizes that asked for terabytes ---------------------------------

BROKEN = [
    ("missing cellCount", lambda d: d["extensions"][EXT].pop("cellCount"), f"{X}: missing required field 'cellCount'"),
    ("attributes a list", lambda d: d["meshes"][0]["primitives"][0].update(attributes=[]),
     "meshes[0].primitives[0].attributes: expected an object, got a list"),
    ("attributes null", lambda d: d["meshes"][0]["primitives"][0].update(attributes=None),
     "meshes[0].primitives[0].attributes: expected an object, got null"),
    ("attributes without POSITION", lambda d: d["meshes"][0]["primitives"][0].update(attributes={"NORMAL": 0}),
     "meshes[0].primitives[0].attributes: missing required field 'POSITION'"),
    ("POSITION not an index", lambda d: d["meshes"][0]["primitives"][0].update(attributes={"POSITION": {"a": 1}}),
     "meshes[0].primitives[0].attributes.POSITION: expected an integer, got an object"),
]


@pytest.mark.parametrize("name, change, where", BROKEN, ids=[b[0] for b in BROKEN])
def test_broken_fields_are_one_line(good, tmp_path, name, change, where):
    """Finding: tracebacks on a missing cellCount and on a broken attributes object."""
    d = copy.deepcopy(good[1])
    change(d)
    path = tmp_path / "char.glb"
    path.write_bytes(pack_glb(d, good[2]))
    assert_refused(inspect(path, "--no-validator"), path, where)


def test_huge_counts_are_refused_before_anything_is_allocated(good, tmp_path):
    """Finding: accessors of count 2^31 and cellCount 10^12 made inspect allocate 24 GiB and 196 TiB."""
    from toon25d.runtime import LoadError, load_character

    doc, bin_chunk = good[1], good[2]
    pos = doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
    path = tmp_path / "char.glb"
    cases = []
    for a in range(len(doc["accessors"])):  # every accessor, whatever it is used for
        d = copy.deepcopy(doc)
        d["accessors"][a]["count"] = 2**31
        cases.append((d, f"accessors[{a}].count: 2147483648 elements is over the"))
    d = copy.deepcopy(doc)
    d["extensions"][EXT]["cellCount"] = 10**12
    cases.append((d, f"{X}.cellCount: 1000000000000, but the axes make {doc['extensions'][EXT]['cellCount']} cells"))
    for a in (pos,):
        d = copy.deepcopy(doc)
        d["accessors"][a]["count"] = 10**15
        cases.append((d, f"accessors[{a}].count: 1000000000000000 elements is over the"))
    # In process for the many accessors (each run is milliseconds), as a user for a few.
    for k, (d, where) in enumerate(cases):
        path.write_bytes(pack_glb(d, bin_chunk))
        if k in (0, pos, len(cases) - 2, len(cases) - 1):
            assert_refused(inspect(path, "--no-validator", limit_memory=True), path, where)
        else:
            with pytest.raises(LoadError) as e:
                load_character(path)
            assert str(e.value).startswith(f"{path}: {where}"), str(e.value)


def test_a_million_accessors_answers_at_once(good, tmp_path):
    """Finding: 1,000,000 accessors in the JSON, no answer in 120 s. The lists are bounded before they are walked."""
    doc, bin_chunk = good[1], good[2]
    for table, entry in (("accessors", {"componentType": 5126, "count": 1, "type": "SCALAR"}), ("nodes", {})):
        d = copy.deepcopy(doc)
        d[table] += [entry] * (10**6 - len(d[table]))
        path = tmp_path / f"many-{table}.glb"
        path.write_bytes(pack_glb(None, bin_chunk, json_bytes=json.dumps(d, separators=(",", ":")).encode()))
        done = inspect(path, limit_memory=True)
        assert_refused(done, path, f"{table}: 1000000 entries, over the player's limit of 262144")
        assert done.seconds < 20, done.seconds


# ---- what the old reader accepted silently ---------------------------------------------------------

def _absurd_grid(d):
    d["extensions"][EXT]["axes"]["yaw"].update(count=3600, step=0.1)
    d["extensions"][EXT]["axes"]["pitch"].update(count=1801, step=0.1)
    d["extensions"][EXT]["cellCount"] = 3600 * 1801


ACCEPTED_BEFORE = [
    ("cellCount a string", lambda d: d["extensions"][EXT].update(cellCount="684"),
     f"{X}.cellCount: expected an integer, got a string"),
    ("version a string", lambda d: d["extensions"][EXT].update(version="1"), f"{X}.version: expected a number, got a string"),
    ("yaw step 0", lambda d: d["extensions"][EXT]["axes"]["yaw"].update(step=0), f"{X}.axes.yaw.step: must be over 0, got 0"),
    ("no poses", lambda d: d["extensions"][EXT].update(poses=[]), f"{X}.poses: expected at least 1 element, got 0"),
    ("unknown rollMode", lambda d: d["extensions"][EXT].update(rollMode="spin"),
     f"{X}.rollMode: expected one of 'baked', 'inPlane', got 'spin'"),
    ("height 0", lambda d: d["extensions"][EXT].update(height=0), f"{X}.height: must be over 0, got 0"),
    ("3600 x 1801 cells", _absurd_grid, f"{X}.axes: 6483600 cells is over the 1048576-cell limit"),
    ("layering mode unknown", lambda d: d["extensions"][EXT]["layering"].update(mode="z"),
     f"{X}.layering.mode: expected one of 'depth', 'rank', got 'z'"),
    ("layering minGap 0", lambda d: d["extensions"][EXT]["layering"].update(minGap=0),
     f"{X}.layering.minGap: must be over 0, got 0"),
    ("betweenCells of another part", lambda d: d["extensions"][EXT]["fidelity"]["betweenCells"].update(worstPart="tail"),
     f"{X}.fidelity.betweenCells.worstPart: 'tail' is not one of the parts"),
]


@pytest.mark.parametrize("name, change, where", ACCEPTED_BEFORE, ids=[a[0] for a in ACCEPTED_BEFORE])
def test_fields_accepted_before_are_refused(good, tmp_path, capsys, name, change, where):
    """Finding: cellCount or version as strings, a yaw step of 0, poses [], an unknown rollMode, height 0,
    3,600 x 1,801 cells (and the lead's new layering and betweenCells fields) were accepted."""
    d = copy.deepcopy(good[1])
    change(d)
    path = tmp_path / "char.glb"
    path.write_bytes(pack_glb(d, good[2]))
    status, out, err = inspect_in_process(path, capsys, "--no-validator")
    assert status == 1 and out == ""
    assert err.splitlines() == [err.strip()] and err.startswith(f"toon25d inspect: {path}: {where}"), err


def test_bad_axis_values_are_one_located_line(good, tmp_path, capsys):
    """A refined axis's "values" (format 2.1): wrong length, not increasing, not from start, a coarse node
    missing, past start + 360, not numbers: each refused at its place, in process; a few as a user runs it."""
    cases = values_cases(good[1])
    assert len(cases) >= 15
    path = tmp_path / "char.glb"
    for k, (name, change, where) in enumerate(cases):
        d = copy.deepcopy(good[1])
        change(d)
        path.write_bytes(pack_glb(d, good[2]))
        where = where.format(X=X)
        if k in (0, 2, 5, 8):
            assert_refused(inspect(path, "--no-validator"), path, where)
            continue
        status, out, err = inspect_in_process(path, capsys, "--no-validator")
        assert status == 1 and out == "", name
        assert err.splitlines() == [err.strip()] and err.startswith(f"toon25d inspect: {path}: {where}"), (name, err)


def test_trailing_bytes_are_refused(good, tmp_path):
    """Finding: bytes after the GLB's chunks were accepted (outside the header's length, or inside it)."""
    data = good[0]
    path = tmp_path / "char.glb"
    path.write_bytes(data + b"junk")
    assert_refused(inspect(path, "--no-validator"), path,
                   f"header: length field says {len(data)} bytes but the file has {len(data) + 4} (has trailing bytes)")
    longer = bytearray(data + b"junk")
    struct.pack_into("<I", longer, 8, len(longer))
    path.write_bytes(bytes(longer))
    assert_refused(inspect(path, "--no-validator"), path, f"chunk 2: header at byte {len(data)} cut off")


def test_every_file_the_loader_refuses_is_one_located_line(good, tmp_path, capsys):
    """The loader's whole hostile corpus (test_runtime_loader), through inspect: its message, one line."""
    from toon25d.runtime import LoadError, load_character

    cases = corpus(good)
    assert len(cases) > 100
    path = tmp_path / "char.glb"
    for name, data, where in cases:
        path.write_bytes(data)
        with pytest.raises(LoadError) as e:
            load_character(path)
        status, out, err = inspect_in_process(path, capsys, "--no-validator")
        assert status == 1 and out == "", name
        assert err == f"toon25d inspect: {e.value}\n", (name, err)
        assert where in err, (name, where, err)


# ---- accepted -------------------------------------------------------------------------------------

@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
def test_a_data_uri_buffer_is_accepted(good, tmp_path):
    """Finding: inspect refused a valid file whose buffer is a base64 data: URI."""
    data, doc, bin_chunk = good
    ref = tmp_path / "ref.glb"
    ref.write_bytes(data)
    d = copy.deepcopy(doc)
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bin_chunk).decode()
    path = tmp_path / "char.glb"
    path.write_bytes(pack_glb(d))
    done = inspect(path, "--json")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    got = json.loads(done.stdout)
    want = json.loads(inspect(ref, "--json", "--no-validator").stdout)
    assert got["validator"]["available"] and got["validator"]["errors"] == 0
    for key in ("model", "grid", "parts", "poses", "morphTargets", "weightRange", "fidelity", "triangles"):
        assert got[key] == want[key], key
    assert got["size"] == path.stat().st_size


def test_inspect_describes_what_the_loader_returns(good, tmp_path):
    """One GLB reader: inspect's description is the loader's Character (and the raw per-part entries it keeps)."""
    from toon25d.runtime import load_character

    c = load_character(sample_glb("chick"))
    done = inspect(sample_glb("chick"), "--json", "--no-validator")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["size"] == c.file_size == os.path.getsize(sample_glb("chick"))
    assert [p["name"] for p in d["parts"]] == [p.name for p in c.parts]
    assert [p["fidelity"] for p in d["parts"]] == [p.info["fidelity"] for p in c.parts]
    assert [p["colorAnimated"] for p in d["parts"]] == [p.info["colorAnimated"] for p in c.parts]
    assert [p["alphaMode"] for p in d["parts"]] == [p.alpha_mode for p in c.parts]
    assert [p["animationName"] for p in d["poses"]] == [p.animation_name for p in c.poses] == ["view_grid"]
    assert d["extensionsUsed"] == c.extensions_used and EXT in d["extensionsUsed"]
    assert d["grid"]["cellCount"] == c.cell_count == c.grid.count
    assert c.grid.count >= 36 * 19  # the coarse grid, and extra nodes where the exporter refined it


def test_a_refined_axis_is_summed_up_in_one_line(good, tmp_path, capsys):
    """The grid line says a refined axis's extra nodes and its finest interval; a uniform axis reads as before."""
    from toon25d.cli.cmd_inspect import _axis_text

    uniform = {"start": -180.0, "step": 10.0, "count": 36, "wrap": True}
    assert _axis_text("yaw", uniform) == "yaw -180..170 step 10 (36, wraps)"
    assert _axis_text("pitch", {"start": -90.0, "step": 10.0, "count": 19, "wrap": False}) == \
        "pitch -90..90 step 10 (19)"
    yaw = dict(uniform, count=39, values=sorted([-180.0 + 10 * m for m in range(36)] + [35.0, 42.5, 175.0]))
    assert _axis_text("yaw", yaw) == "yaw -180..170 step 10 (39 cells, refined: 3 extra, finest 2.5, wraps)"
    pitch = {"start": -90.0, "step": 10.0, "count": 20, "wrap": False,
             "values": sorted([-90.0 + 10 * m for m in range(19)] + [88.75])}
    assert _axis_text("pitch", pitch) == "pitch -90..90 step 10 (20 cells, refined: 1 extra, finest 1.25)"
    # Through the command, on a file whose pitch axis lists its values (none extra).
    d = copy.deepcopy(good[1])
    d["extensions"][EXT]["axes"]["pitch"]["values"] = axis_values(good[1], "pitch")
    path = tmp_path / "char.glb"
    path.write_bytes(pack_glb(d, good[2]))
    status, out, err = inspect_in_process(path, capsys, "--no-validator")
    n = len(d["extensions"][EXT]["axes"]["pitch"]["values"])
    assert status == 0 and err == ""
    assert f" x pitch -90..90 step 10 ({n} cells, refined: {n - 19} extra, finest " in out.splitlines()[1]


# ---- the glTF-Validator ------------------------------------------------------------------------------

@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
def test_the_validator_reads_only_regular_files_in_the_folder(good, box):
    """Finding: the validator's externalResourceFunction opened any URI, even of unused buffers (/dev/zero: 4.9 GB).

    The buffers below are used by nothing, so the player (and inspect's description) never reads
    them; the validator asks for every one, and each is refused, quickly, at its URI.
    """
    inside, watched = box
    fifo = WatchedFifo(inside / "inside.fifo")
    os.symlink("../../outside.bin", inside / "link.bin")
    os.symlink("/dev/zero", inside / "zero.bin")
    (inside / "side.bin").write_bytes(b"\0" * 16)
    unused = {
        "/dev/zero": "refusing '/dev/zero': absolute paths are not allowed",
        "../outside.fifo": "refusing '../outside.fifo': it points outside the file's folder",
        "../../outside.bin": "refusing '../../outside.bin': it points outside the file's folder",
        "%2e%2e/outside.fifo": "refusing '../outside.fifo': it points outside the file's folder",
        "..\\outside.fifo": "refusing '../outside.fifo': it points outside the file's folder",
        "inside.fifo": "refusing 'inside.fifo': it is a FIFO, not a regular file",
        "link.bin": "refusing 'link.bin': it points outside the file's folder",
        "zero.bin": "refusing 'zero.bin': it points outside the file's folder",
        "file:///etc/passwd": "refusing 'file:///etc/passwd': only files next to the file can be read",
    }
    d = copy.deepcopy(good[1])
    for uri in [*unused, "side.bin"]:
        d["buffers"].append({"uri": uri, "byteLength": 16})
    path = inside / "char.glb"
    path.write_bytes(pack_glb(d, good[2]))
    try:
        done = inspect(path, "--json", timeout=QUICK)
        assert "Traceback" not in done.stderr and done.stderr == "", done.stderr
        assert done.seconds < 30, done.seconds
        assert SENTINEL not in done.stdout
        report = json.loads(done.stdout)
        assert done.returncode == 1  # the validator's errors
        assert report["parts"] and report["validator"]["available"]
        io = {m["pointer"]: m["message"] for m in report["validator"]["messages"] if m["code"] == "IO_ERROR"}
        for k, (uri, message) in enumerate(unused.items(), start=1):
            assert message in io.get(f"/buffers/{k}/uri", ""), (uri, io)
        assert f"/buffers/{len(unused) + 1}/uri" not in io  # the side file in the folder is read
        # The text form says the same, one message a line.
        text = inspect(path).stdout
        assert "IO_ERROR: Node Exception: Error: refusing '../outside.fifo': it points outside the file's folder" in text
    finally:
        assert not fifo.close(), "the validator opened the FIFO"


@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
def test_the_validator_refuses_a_fifo_as_the_file(box):
    from toon25d.exporter import validate_glb

    inside, _ = box
    fifo = WatchedFifo(inside / "char.glb")
    try:
        start = time.monotonic()
        with pytest.raises(RuntimeError, match="is a FIFO, not a regular file"):
            validate_glb(fifo.path, timeout=QUICK)
        assert time.monotonic() - start < 30
    finally:
        assert not fifo.close(), "the validator opened the FIFO"
