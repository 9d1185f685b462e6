"""The one exception type for bad input: the command line prints it as one line, exit 2."""


class InputError(ValueError):
    """A user-facing error: names the field, what was given and what is allowed."""
