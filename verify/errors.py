"""Errors the user can fix. The CLI prints their message and exits 2; bugs keep tracebacks."""


class UserError(Exception):
    """Bad usage or bad input: the message names the file, the field and the value."""
