"""The one exception type for bad input: the command line prints it as one line, exit 2."""


class InputError(ValueError):
    """A user-facing error: names the field, what was given and what is allowed."""


class BeyondRange(InputError):
    """A load point beyond what a model holds or affords (dem_ref.sizing): the slider buried,
    or more bumps, cells, nodes or steps than the scene's budget key; refused before anything
    is built. A study records it for that point (the F_trans search stops below it)."""
