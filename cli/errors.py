"""The one exception type the command line shows without a traceback."""


class UserError(Exception):
    """An error caused by the input or the environment: printed as ``toon25d COMMAND: message``, exit 1."""
