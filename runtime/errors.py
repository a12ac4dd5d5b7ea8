"""The one exception the loader raises: a located problem in a `.glb` file."""


class LoadError(ValueError):
    """A file the player cannot use.

    ``str(e)`` is ``"<where>: <message>"``, where `where` is a JSON path into the
    glTF document (``accessors[12]``, ``extensions.TOON25D_view_grid.axes.yaw``)
    or a part of the container (``header``, ``JSON chunk``).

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
        return f"{self.source}: {text}" if self.source else text
