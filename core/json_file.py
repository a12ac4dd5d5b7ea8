"""Reading a JSON file that nothing about can be trusted: its kind, its size, its nesting.

A source model is read only when the path is a regular file of at most `MAX_FILE_BYTES`
(a FIFO or a device would block or never end), and decoded only when it nests at most
`MAX_NESTING` levels (Python's decoder recurses once a level) and holds no NaN or Infinity
(which are not JSON).
"""
import os
import re
import stat
from typing import NoReturn

import numpy as np

# How deep JSON may nest: the format's deepest value is 9 levels down
# (poses[].views[].parts.NAME.transform.scale[]), and Python's decoder recurses once a level.
MAX_NESTING = 32
# Source files bigger than this are refused before they are read: a character is kilobytes to a
# few megabytes (the largest sample is 0.5 MB, a million-vertex mesh 63 MB), and at 64 MiB the
# worst JSON ([{}, {}, ...]) decodes to under 2 GB of Python objects.
MAX_FILE_BYTES = 64 * 2**20


class NotARegularFile(ValueError):
    """`read_regular_file` refused a path: a folder, FIFO, device or socket, or a file over the limit."""


def file_kind(mode: int) -> str:
    """What a file of stat mode `mode` is, for messages: ``a folder``, ``a FIFO``, ``a device``, ``a socket``."""
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_regular_file(path: str, limit: int) -> bytes:
    """The bytes of a regular file of at most `limit` bytes, never blocking on or reading anything else.

    The path is stat'ed before it is opened (opening a FIFO would block, a device such as
    /dev/zero never ends), opened non-blocking, and checked again on the open descriptor (the
    path may have been swapped in between); at most ``limit + 1`` bytes are ever read.

    Parameters
    ----------
    path : str
    limit : int
        The largest size accepted (bytes).

    Returns
    -------
    data : bytes

    Raises
    ------
    NotARegularFile
        Not a regular file, or over `limit` bytes.
    OSError
        The file cannot be opened or read.
    """
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise NotARegularFile(f"is {file_kind(st.st_mode)}, not a regular file")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotARegularFile(f"is {file_kind(st.st_mode)}, not a regular file")
        too_big = f"over the {limit}-byte limit (a source model is kilobytes to a few megabytes)"
        if st.st_size > limit:
            raise NotARegularFile(f"is {st.st_size} bytes, {too_big}")
        chunks, got = [], 0
        # Up to one byte past the limit: a file that grows while it is read is refused, not read on.
        while got <= limit:
            block = os.read(fd, min(limit + 1 - got, 2**24))
            if not block:
                break
            chunks.append(block)
            got += len(block)
        if got > limit:
            raise NotARegularFile(f"grew past {limit} bytes while it was read, {too_big}")
        return b"".join(chunks)
    finally:
        os.close(fd)


def reject_constant(name: str) -> NoReturn:
    """`json.loads`'s `parse_constant`: NaN, Infinity and -Infinity are not JSON, so they are refused."""
    raise ValueError(f"invalid JSON: {name} is not a number in JSON")


_JSON_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"')


def too_deep(raw: bytes, limit: int = MAX_NESTING) -> str | None:
    """The problem of JSON bytes nested deeper than `limit` (with its line and column), else None.

    Brackets inside strings do not count; the strings are blanked out, keeping every offset.
    """
    if raw.count(b"[") + raw.count(b"{") <= limit:
        return None
    blank = _JSON_STRING.sub(lambda m: b'"' + b"." * (len(m.group()) - 2) + b'"', raw)
    a = np.frombuffer(blank, dtype=np.uint8)
    opens = (a == ord("[")) | (a == ord("{"))
    where = np.flatnonzero(opens | (a == ord("]")) | (a == ord("}")))
    depth = np.cumsum(np.where(opens[where], 1, -1).astype(np.int32))
    over = np.flatnonzero(depth > limit)
    if not len(over):
        return None
    pos = int(where[over[0]])
    start = raw.rfind(b"\n", 0, pos) + 1
    line = raw.count(b"\n", 0, pos) + 1
    column = len(raw[start:pos].decode("utf-8", "replace")) + 1
    return (f"invalid JSON: nested deeper than {limit} levels at line {line} column {column} "
            f"(a source model nests at most 9)")
