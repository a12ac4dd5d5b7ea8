"""The test suite's files: every sample exported once per session, the synthetic models of
`export_models` exported once, and GLB byte helpers for the broken-file corpora.

`sample_glb(name)` exports ``samples/<name>.toon.json`` with the default options;
`doc_glb(name)` exports one of the synthetic models; `split_glb` / `pack_glb` take a
file apart into (JSON, BIN) and put it back together, padded as the spec says.
"""
import atexit
import functools
import json
import os
import shutil
import struct
import tempfile

from export_models import fading_doc, posed_doc, single_view_doc, two_view_doc, write_doc
from toon25d.core import read_model
from toon25d.exporter import export_model

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(REPO, "samples")
_FOLDER = tempfile.mkdtemp(prefix="toon25d-runtime-tests-")
atexit.register(shutil.rmtree, _FOLDER, True)

DOCS = {"two_view": two_view_doc, "fading": fading_doc, "posed": posed_doc, "flat": single_view_doc}


def sample_path(name):
    return os.path.join(SAMPLES, f"{name}.toon.json")


@functools.lru_cache(maxsize=None)
def sample_glb(name):
    """Path of ``samples/<name>.toon.json`` exported with the default options (cached per session)."""
    out = os.path.join(_FOLDER, f"{name}.glb")
    export_model(sample_path(name), out)
    return out


@functools.lru_cache(maxsize=None)
def sample_model(name):
    return read_model(sample_path(name))


@functools.lru_cache(maxsize=None)
def doc_glb(name):
    """(glb path, source path) of a synthetic model from `export_models` (cached per session)."""
    folder = os.path.join(_FOLDER, f"doc-{name}")
    os.makedirs(folder, exist_ok=True)
    src = write_doc(folder, DOCS[name]())
    out = os.path.join(folder, f"{name}.glb")
    export_model(src, out)
    return out, str(src)


def largest_sample():
    """The sample with the most triangles (the benchmark's and the design's "largest sample")."""
    names = [f[:-len(".toon.json")] for f in os.listdir(SAMPLES) if f.endswith(".toon.json")]
    return max(sorted(names), key=lambda n: sum(len(p.triangles) for p in sample_model(n).parts))


def split_glb(data):
    """(JSON dict, BIN bytes) of a well-formed GLB."""
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    rest = data[20 + n:]
    bin_chunk = b""
    if rest:
        m = struct.unpack_from("<I", rest, 0)[0]
        bin_chunk = rest[8:8 + m]
    return doc, bin_chunk


def pack_glb(doc, bin_chunk=b"", json_bytes=None):
    """A GLB from a JSON dict (or raw JSON bytes) and a BIN chunk, padded as the spec says."""
    j = json.dumps(doc).encode() if json_bytes is None else json_bytes
    j += b" " * (-len(j) % 4)
    out = struct.pack("<II", len(j), 0x4E4F534A) + j
    if bin_chunk:
        b = bytes(bin_chunk) + b"\0" * (-len(bin_chunk) % 4)
        out += struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<III", 0x46546C67, 2, 12 + len(out)) + out


# ---- the loader against the exporter's reference reader ----------------------------------------
