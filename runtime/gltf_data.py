"""gltf_data: buffers, buffer views and accessors of an untrusted glTF, bounds-checked.

`GltfData` resolves buffers (the GLB's BIN chunk, ``data:`` URIs, or files in
the same folder as the ``.glb``; never the network, an absolute path, a path
that leaves the folder, or anything but a regular file: a FIFO or a device is
refused before it is opened), reads only the buffers that accessors use,
checks every buffer view against its buffer and every accessor against its
buffer view before reading a byte, caps sizes, and returns accessors as numpy
arrays. Sparse accessors are refused.
"""
import base64
import binascii
import os
import re
import urllib.parse
from typing import Optional, Sequence

import numpy as np
from numpy.typing import DTypeLike

from .glb_container import NotARegularFile, read_regular
from .json_at import At

COMPONENTS = {  # componentType: (numpy dtype, bytes, name)
    5120: (np.int8, 1, "BYTE"),
    5121: (np.uint8, 1, "UNSIGNED_BYTE"),
    5122: (np.int16, 2, "SHORT"),
    5123: (np.uint16, 2, "UNSIGNED_SHORT"),
    5125: (np.uint32, 4, "UNSIGNED_INT"),
    5126: (np.float32, 4, "FLOAT"),
}
FLOAT = 5126
INDEX_TYPES = (5121, 5123, 5125)
TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}

MAX_BUFFER_BYTES = 512 * 2**20  # one buffer
MAX_ELEMENTS = 2**25  # components in one accessor (256 MiB as float64)
MAX_TOTAL_ELEMENTS = 2**26  # components of all accessors read from one file
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")


class GltfData:
    """Located, checked access to a glTF document's binary data.

    Parameters
    ----------
    doc : At
        The document root.
    bin_chunk : memoryview or None
        The GLB's BIN chunk.
    base_dir : str or None
        Folder of the file, for relative buffer URIs; None refuses every
        external file.
    """

    def __init__(self, doc: At, bin_chunk: Optional[memoryview] = None, base_dir: Optional[str] = None) -> None:
        self.doc = doc
        self.bin_chunk = bin_chunk
        self.base_dir = base_dir
        self._buffers = {}
        self.elements_read = 0

    # ---- buffers ----------------------------------------------------------
    def buffer(self, index: int) -> memoryview:
        """Bytes of buffer `index`, exactly ``byteLength`` long."""
        if index in self._buffers:
            return self._buffers[index]
        b = self.doc.key("buffers").item(index, "buffer")
        length = b.key("byteLength").as_int(lo=1)
        if length > MAX_BUFFER_BYTES:
            raise b.error(f"byteLength {length} is over the {MAX_BUFFER_BYTES}-byte limit", "over-limit")
        if not b.has("uri"):
            if index != 0 or self.bin_chunk is None:
                raise b.error("has no uri and is not the GLB's BIN chunk (only buffer 0 can be)", "bad-data")
            data = self.bin_chunk
            if len(data) < length:
                raise b.error(f"byteLength {length} is more than the BIN chunk's {len(data)} bytes", "bad-data")
        else:
            data = self._external(b.key("uri"), length)
        data = memoryview(data)[:length]
        self._buffers[index] = data
        return data

    def _external(self, uri_at, length):
        uri = uri_at.as_str()
        if uri.startswith("data:"):
            head, sep, payload = uri.partition(",")
            if not sep or not head.endswith(";base64"):
                raise uri_at.error("data URI must be base64 (data:...;base64,...)", "bad-data")
            if len(payload) > 4 * (MAX_BUFFER_BYTES // 3) + 4:
                raise uri_at.error("data URI is over the size limit", "over-limit")
            try:
                data = base64.b64decode(payload, validate=True)
            except (binascii.Error, ValueError):
                raise uri_at.error("data URI is not valid base64", "bad-data") from None
            if len(data) < length:
                raise uri_at.error(f"data URI holds {len(data)} bytes, byteLength says {length}", "bad-data")
            return data
        if _SCHEME.match(uri) or uri.startswith("//"):
            raise uri_at.error(f"refusing {uri!r}: only files next to the .glb can be read (no network, no URL schemes)",
                               "refused-uri")
        path = urllib.parse.unquote(uri)
        if "\x00" in path or path.startswith(("/", "\\")) or os.path.isabs(path):
            raise uri_at.error(f"refusing {uri!r}: absolute paths are not allowed", "refused-uri")
        if "\\" in path:
            # Not a separator in a URI (RFC 3986), but one on Windows: "..\\..\\x.bin" must not leave the folder there.
            raise uri_at.error(f"refusing {uri!r}: a backslash is not a path separator in a URI (use /)", "refused-uri")
        if self.base_dir is None:
            raise uri_at.error(f"refusing {uri!r}: external files need the file's folder (loaded from bytes)",
                               "external-needs-folder")
        base = os.path.realpath(self.base_dir)
        full = os.path.realpath(os.path.join(base, path))
        if os.path.commonpath([base, full]) != base:
            raise uri_at.error(f"refusing {uri!r}: it points outside the file's folder", "refused-uri")
        if full == base:
            raise uri_at.error(f"refusing {uri!r}: it names the file's folder, not a file in it", "refused-uri")
        try:
            # realpath resolved every link, so the last component must not be one now.
            return read_regular(full, MAX_BUFFER_BYTES, length=length, follow=False)
        except NotARegularFile as e:
            raise uri_at.error(f"{uri!r} {e}", "unreadable-file") from None
        except OSError as e:
            raise uri_at.error(f"cannot read {uri!r}: {e.strerror or e}", "unreadable-file") from None

    # ---- buffer views -----------------------------------------------------
    def buffer_view(self, index: int) -> tuple[memoryview, Optional[int]]:
        """(bytes, byteStride or None) of buffer view `index`, checked against its buffer."""
        bv = self.doc.key("bufferViews").item(index, "bufferView")
        buffer_index = bv.key("buffer").as_int(lo=0)
        offset = bv.key("byteOffset", 0).as_int(lo=0)
        length = bv.key("byteLength").as_int(lo=1)
        stride = None
        if bv.has("byteStride"):
            stride = bv.key("byteStride").as_int(lo=4, hi=252)
            if stride % 4:
                raise bv.key("byteStride").error(f"must be a multiple of 4, got {stride}", "bad-data")
        data = self.buffer(buffer_index)
        if offset + length > len(data):
            raise bv.error(f"byteOffset {offset} + byteLength {length} runs past the end of buffer "
                           f"{buffer_index} ({len(data)} bytes)", "bad-data")
        return data[offset:offset + length], stride

    # ---- accessors --------------------------------------------------------
    def check_room(self, elements: int, at: At, what: str) -> None:
        """Refuse, before a caller allocates for them, `elements` components more than the file may still read.

        Parameters
        ----------
        elements : int
            Components the caller is about to read (and allocate for).
        at : At
            Where the request comes from, for the error.
        what : str
            How the figure is made (``"200 morph targets x 2097150 vertices x 3"``), for the error.

        Raises
        ------
        LoadError
            Located at `at`.
        """
        left = MAX_TOTAL_ELEMENTS - self.elements_read
        if elements > left:
            raise at.error(f"{what} is {elements} components to read, over the {left} that the player still "
                           f"reads from this file (it reads {MAX_TOTAL_ELEMENTS} in all)", "over-limit")

    def accessor_at(self, index: int) -> At:
        return self.doc.key("accessors").item(index, "accessor")

    def accessor(self, index: int, types: Sequence[str], components: Sequence[int] = (FLOAT,),
                 count: Optional[int] = None, used_as: str = "", allow_normalized: bool = False,
                 dtype: DTypeLike = np.float64, max_count: Optional[int] = None) -> np.ndarray:
        """Read accessor `index` as an array, checking it fits its use.

        Parameters
        ----------
        index : int
        types : tuple of str
            Allowed ``type`` values ("SCALAR", "VEC3", ...).
        components : tuple of int
            Allowed ``componentType`` values.
        count : int, optional
            Required element count.
        max_count : int, optional
            Largest element count accepted (checked before anything is allocated).
        used_as : str
            What it is used for, for errors ("meshes[0].primitives[0].indices").
        allow_normalized : bool
            Accept normalized integer components (returned as floats in [-1, 1]).
        dtype : numpy dtype
            Result type (float64 for data, int64 for indices).

        Returns
        -------
        values : (count, n) array
            n is the type's component count.
        """
        acc = self.accessor_at(index)
        suffix = f" (used as {used_as})" if used_as else ""
        kind = acc.key("type").as_str()
        if kind not in types:
            raise acc.error(f"type {kind} where {' or '.join(types)} is needed{suffix}", "wrong-type")
        comp = acc.key("componentType").as_int()
        if comp not in COMPONENTS or comp not in components:
            names = " or ".join(COMPONENTS[c][2] for c in components)
            got = COMPONENTS[comp][2] if comp in COMPONENTS else comp
            raise acc.error(f"componentType {got} where {names} is needed{suffix}", "wrong-type")
        normalized = acc.key("normalized", False).as_bool()
        if normalized and (comp == FLOAT or not allow_normalized):
            raise acc.error(f"normalized components are not allowed here{suffix}", "bad-data")
        if acc.has("sparse"):
            raise acc.error("sparse accessors are not supported", "unsupported")
        ncomp = TYPES[kind]
        n = acc.key("count").as_int(lo=1)
        if n * ncomp > MAX_ELEMENTS:
            raise acc.key("count").error(f"{n} elements is over the {MAX_ELEMENTS // ncomp}-element limit",
                                         "over-limit")
        if max_count is not None and n > max_count:
            raise acc.key("count").error(f"{n} elements is over the {max_count}-element limit{suffix}", "over-limit")
        if count is not None and n != count:
            raise acc.key("count").error(f"expected {count} elements, got {n}{suffix}", "wrong-count")
        self.elements_read += n * ncomp
        if self.elements_read > MAX_TOTAL_ELEMENTS:
            raise acc.error("the file's accessors add up to more data than the player will read", "over-limit")
        np_type, size, _ = COMPONENTS[comp]
        if not acc.has("bufferView"):
            return np.zeros((n, ncomp), dtype=dtype)  # glTF: an accessor without a buffer view is zeros
        bv_index = acc.key("bufferView").as_int(lo=0)
        data, stride = self.buffer_view(bv_index)
        offset = acc.key("byteOffset", 0).as_int(lo=0)
        element = size * ncomp
        stride = element if stride is None else stride
        if stride < element:
            raise acc.error(f"bufferView {bv_index}'s byteStride {stride} is less than the element size {element}",
                            "bad-data")
        if offset >= len(data):
            raise acc.key("byteOffset").error(f"{offset} is past the end of bufferView {bv_index} ({len(data)} bytes)",
                                              "bad-data")
        end = offset + stride * (n - 1) + element
        if end > len(data):
            raise acc.error(f"{n} elements from byteOffset {offset} need {end} bytes, bufferView {bv_index} "
                            f"has {len(data)}", "bad-data")
        raw = np.ndarray((n, ncomp), dtype=np.dtype(np_type).newbyteorder("<"), buffer=data, offset=offset,
                         strides=(stride, size))
        out = raw.astype(dtype)
        if normalized:
            info = np.iinfo(np_type)
            out = np.maximum(out / info.max, -1.0)
        if comp == FLOAT and not np.all(np.isfinite(out)):
            raise acc.error(f"holds NaN or infinite values{suffix}", "bad-data")
        return out
