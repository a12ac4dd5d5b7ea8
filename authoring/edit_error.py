"""edit_error: the error of an edit the editor refuses."""


class EditError(ValueError):
    """An edit that cannot be made (the message says why)."""
