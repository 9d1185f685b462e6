"""The one exception type for bad input: the command line prints it as one line, exit 2."""


class InputError(ValueError):
    """A user-facing error: names the field, what was given and what is allowed."""


class OutOfRange(RuntimeError):
    """A state a solver reached beyond its model's range (the half-space reduction's
    microcontacts too large for its point-load coupling): found by solving, so not an input
    error; the F_trans search ends on it with a note."""


class BeyondRange(InputError):
    """A load point beyond what a model holds or affords (dem_ref.sizing): the slider buried,
    or more bumps, cells, nodes or steps than the scene's budget key; refused before anything
    is built. A study records it for that point (the F_trans search stops below it)."""
