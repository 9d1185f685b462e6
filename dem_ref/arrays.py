"""The type name of the laws' arguments (docs/model.md sections 2-3): the laws broadcast, so
most take and give a float or a numpy array of floats alike."""
from __future__ import annotations

from typing import TypeVar

import numpy as np

# A law that broadcasts gives back the kind it is given: a float for floats (numpy's float64
# is a float), an array for arrays. Its other arguments are floats, or arrays alike.
Floats = TypeVar("Floats", float, np.ndarray)
