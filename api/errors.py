"""The library's error for what a caller names that cannot be used."""


class InputError(ValueError):
    """A file named by the caller cannot be used: missing, unreadable, or invalid.

    The message holds every located problem, one per line (``parade.toon.json: views[right]...``).
    """
