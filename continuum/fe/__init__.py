"""The continuum cross-check (docs/model.md section 4): dolfinx frictional penalty contact."""
from .jitlog import install as _quiet_jit_log

_quiet_jit_log()
