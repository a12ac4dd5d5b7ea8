"""glb_container: the GLB binary container, parsed and checked (glTF 2.0, section 4.4).

A GLB is a 12-byte header (magic ``glTF``, version 2, total length), a JSON
chunk, and optionally a BIN chunk. Every length is checked against what is
really there before anything is read, the JSON must be UTF-8 with an object at
the top, and sizes are capped so that a hostile file cannot make the loader
allocate without bound. `read_regular` reads a file from disk the same
guarded way (regular files only, never a FIFO or a device, size-bounded).
"""
import json
import os
import stat
import struct
from typing import Optional, Union

from .errors import LoadError

MAGIC = 0x46546C67  # b"glTF"
CHUNK_JSON = 0x4E4F534A  # b"JSON"
CHUNK_BIN = 0x004E4942  # b"BIN\0"

MAX_FILE_BYTES = 512 * 2**20
MAX_JSON_BYTES = 64 * 2**20


class NotARegularFile(ValueError):
    """`read_regular` refused a path: a folder, FIFO, device or socket, or a file over the limit."""


def _what(mode):
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_regular(path: str, limit: int, length: Optional[int] = None, follow: bool = True) -> bytes:
    """The bytes of a regular file, never blocking on or reading anything else.

    The path is stat'ed before it is opened (a FIFO would block the open, a
    device such as /dev/zero never ends), opened non-blocking, and checked again
    on the open descriptor (the path may have been swapped in between).

    Parameters
    ----------
    path : str
    limit : int
        The largest size accepted (bytes).
    length : int, optional
        Read only the first `length` bytes (the file must have that many).
    follow : bool
        Follow a symbolic link in the last component (False: refuse one).

    Returns
    -------
    data : bytes

    Raises
    ------
    NotARegularFile
        Not a regular file, too big, or shorter than `length`.
    OSError
        The file cannot be opened or read.
    """
    st = os.stat(path, follow_symlinks=follow)
    if not stat.S_ISREG(st.st_mode):
        raise NotARegularFile(f"is {_what(st.st_mode)}, not a regular file")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    if not follow:
        flags |= getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotARegularFile(f"is {_what(st.st_mode)}, not a regular file")
        if st.st_size > limit:
            raise NotARegularFile(f"is {st.st_size} bytes, over the {limit}-byte limit")
        want = st.st_size if length is None else length
        if st.st_size < want:
            raise NotARegularFile(f"has {st.st_size} bytes, {want} are needed")
        chunks, got = [], 0
        while got < want:
            block = os.read(fd, min(want - got, 2**24))
            if not block:
                raise NotARegularFile(f"shrank to {got} bytes while it was read")
            chunks.append(block)
            got += len(block)
        return b"".join(chunks)
    finally:
        os.close(fd)


def _reject_constant(name):
    raise ValueError(f"{name} is not valid JSON")


def parse_json(data: bytes, where: str = "JSON chunk") -> dict:
    """The glTF JSON object from bytes.

    Parameters
    ----------
    data : bytes
    where : str
        Location for errors.

    Returns
    -------
    doc : dict

    Raises
    ------
    LoadError
        Not UTF-8, not JSON (NaN and Infinity included), nested too deeply, or
        not an object at the top.
    """
    try:
        text = bytes(data).decode("utf-8")
    except UnicodeDecodeError as e:
        raise LoadError(where, f"not UTF-8 text (byte {e.start})", code="bad-container") from None
    text = text.rstrip(" \t\r\n\x00")  # the spec pads the chunk with spaces
    try:
        doc = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as e:
        raise LoadError(where, f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}",
                        code="bad-container") from None
    except ValueError as e:
        raise LoadError(where, str(e), code="bad-container") from None
    except RecursionError:
        raise LoadError(where, "JSON nested too deeply", code="over-limit") from None
    if not isinstance(doc, dict):
        raise LoadError(where, f"the top level must be a JSON object, got {type(doc).__name__}", code="bad-container")
    return doc


def parse_glb(data: Union[bytes, memoryview]) -> tuple[dict, Optional[memoryview]]:
    """Split a GLB into its JSON document and BIN chunk.

    Parameters
    ----------
    data : bytes or memoryview
        The whole file.

    Returns
    -------
    doc : dict
        The glTF JSON.
    bin_chunk : memoryview or None
        The BIN chunk's bytes (with its padding), if there is one.

    Raises
    ------
    LoadError
        Located at ``header``, ``JSON chunk``, ``chunk N``.
    """
    view = memoryview(data).cast("B")
    size = len(view)
    if size > MAX_FILE_BYTES:
        raise LoadError("header", f"file is {size} bytes, over the {MAX_FILE_BYTES}-byte limit", code="over-limit")
    if size < 12:
        raise LoadError("header", f"file is {size} bytes, too short for a GLB header (12 bytes)", code="bad-container")
    magic, version, length = struct.unpack_from("<III", view, 0)
    if magic != MAGIC:
        raise LoadError("header", f"not a GLB file (magic {bytes(view[:4])!r}, expected b'glTF')", code="bad-container")
    if version != 2:
        raise LoadError("header", f"GLB version {version}, only version 2 is supported", code="unsupported")
    if length != size:
        what = "truncated" if length > size else "has trailing bytes"
        raise LoadError("header", f"length field says {length} bytes but the file has {size} ({what})",
                        code="bad-container")
    chunks = []
    offset = 12
    while offset < size:
        n = len(chunks)
        if size - offset < 8:
            raise LoadError(f"chunk {n}", f"header at byte {offset} cut off ({size - offset} bytes left, need 8)",
                            code="bad-container")
        chunk_length, chunk_type = struct.unpack_from("<II", view, offset)
        start = offset + 8
        if chunk_length > size - start:
            raise LoadError(f"chunk {n}", f"length {chunk_length} at byte {offset} runs past the end of the file "
                                          f"({size - start} bytes left)", code="bad-container")
        chunks.append((chunk_type, view[start:start + chunk_length]))
        offset = start + chunk_length
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise LoadError("JSON chunk", "the first chunk must be the JSON chunk", code="bad-container")
    json_bytes = chunks[0][1]
    if len(json_bytes) > MAX_JSON_BYTES:
        raise LoadError("JSON chunk", f"{len(json_bytes)} bytes, over the {MAX_JSON_BYTES}-byte limit",
                        code="over-limit")
    doc = parse_json(json_bytes)
    bin_chunk = None
    for n, (chunk_type, payload) in enumerate(chunks[1:], start=1):
        if chunk_type == CHUNK_JSON:
            raise LoadError(f"chunk {n}", "a second JSON chunk", code="bad-container")
        if chunk_type == CHUNK_BIN:
            if n != 1:
                raise LoadError(f"chunk {n}", "the BIN chunk must come right after the JSON chunk",
                                code="bad-container")
            bin_chunk = payload
        # Chunks of other types are ignored, as the spec says.
    return doc, bin_chunk
