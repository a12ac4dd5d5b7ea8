"""The one exception the loader raises: a located problem in a `.glb` file."""

LOAD_CODES = {
    "unreadable-file": "the file cannot be read (missing, not a regular file, an OS error)",
    "bad-container": "the GLB container is broken: header, chunks, or the JSON text itself",
    "missing-field": "a required field is absent",
    "wrong-type": "a value is of the wrong JSON type, or not one of the allowed strings",
    "out-of-range": "a number or an index lies outside its allowed range",
    "wrong-count": "a list has the wrong number of elements",
    "over-limit": "the file asks for more than the player's caps allow",
    "unsupported": "a version or required extension the player does not read",
    "not-toon25d": "a glTF without the TOON25D_view_grid extension",
    "inconsistent": "fields that must agree with each other do not",
    "bad-data": "binary data (buffers, views, accessors) that breaks its layout or value rules",
    "refused-uri": "a buffer URI the player will not follow (network, absolute, outside the folder)",
    "external-needs-folder": "an external buffer in a file loaded from bytes, with no folder to read it from",
    "bad-node-tree": "the node hierarchy is not a forest (a cycle, two parents, a child out of range)",
    "unexpected": "the last-resort guard: an unexpected exception, turned into a LoadError",
}
"""Every `LoadError.code`, with what it means: callers react to the code, never to the wording."""


class LoadError(ValueError):
    """A file the player cannot use.

    ``str(e)`` is one line, ``"<file>: <where>: <message>"`` (control characters
    escaped; no file when loaded from bytes), where `where` is a JSON path into
    the glTF document (``accessors[12]``, ``extensions.TOON25D_view_grid.axes.yaw``)
    or a part of the container (``header``, ``JSON chunk``), or empty when the
    file itself cannot be read.

    Attributes
    ----------
    where : str
    message : str
    source : str or None
        The file, when known (set by `load_character`).
    code : str
        What kind of problem it is, one of `LOAD_CODES` (kebab-case, stable:
        code that reacts to an error tests this, not the message).
    """

    def __init__(self, where: str, message: str, source: str | None = None, code: str = "inconsistent"):
        self.where = where
        self.message = message
        self.source = source
        self.code = code
        super().__init__(f"{where}: {message}" if where else message)

    def located(self, source: str) -> "LoadError":
        """The same error, naming the file it came from."""
        return LoadError(self.where, self.message, source, self.code)

    def __str__(self):
        text = f"{self.where}: {self.message}" if self.where else self.message
        text = f"{self.source}: {text}" if self.source else text
        # One line, whatever a file name or a value quoted in the message holds.
        return text.translate(_ONE_LINE)


_ONE_LINE = {c: f"\\x{c:02x}" for c in (*range(0x20), 0x7F) if c != 0x09}
