"""The command line's exceptions: the one it shows without a traceback, and SIGTERM's."""


class UserError(Exception):
    """An error caused by the input or the environment: printed as ``toon25d COMMAND: message``, exit 1."""


class Terminated(BaseException):
    """SIGTERM, raised in the main thread as KeyboardInterrupt is for SIGINT (so `except Exception`
    does not catch it, and cleanups run)."""
