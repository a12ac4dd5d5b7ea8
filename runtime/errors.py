"""The one exception the loader raises: a located problem in a `.glb` file."""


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
    """

    def __init__(self, where, message, source=None):
        self.where = where
        self.message = message
        self.source = source
        super().__init__(f"{where}: {message}" if where else message)

    def located(self, source):
        """The same error, naming the file it came from."""
        return LoadError(self.where, self.message, source)

    def __str__(self):
        text = f"{self.where}: {self.message}" if self.where else self.message
        text = f"{self.source}: {text}" if self.source else text
        # One line, whatever a file name or a value quoted in the message holds.
        return text.translate(_ONE_LINE)


_ONE_LINE = {c: f"\\x{c:02x}" for c in (*range(0x20), 0x7F) if c != 0x09}
