"""One line instead of the JIT compiler's build log.

dolfinx compiles every new form with cffi, whose setuptools build sets the root logger to
INFO and logs some forty lines of gcc commands per form ("INFO:root:running build_ext",
...) through the handler ffcx installs. ``install`` puts a filter on the root logger that
drops its INFO and DEBUG records and prints, once per process, that forms are being
compiled (they are cached in ~/.cache/fenics afterwards). Warnings and errors pass.
"""
import logging
import sys


class JitLogFilter(logging.Filter):
    """Drops the root logger's records below WARNING; says once that forms compile."""

    def __init__(self, stream=None):
        super().__init__()
        self.stream = stream
        self.said = False

    def filter(self, record):
        if record.levelno >= logging.WARNING:
            return True
        if not self.said:
            print("      compiling forms (first run only, cached afterwards)",
                  file=self.stream or sys.stderr, flush=True)
            self.said = True
        return False


def install():
    """Put one JitLogFilter on the root logger (idempotent)."""
    root = logging.getLogger()
    if not any(isinstance(f, JitLogFilter) for f in root.filters):
        root.addFilter(JitLogFilter())
