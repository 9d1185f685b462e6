"""Tethered-particle reduction of friction on patterned superlubric surfaces.

docs/model.md sections 1-3: Hertz microcontacts between a large spherical slider and a
hexagonal (or square) lattice of spherical bumps on springs, a pressure-switched Mindlin friction
law, as a fast quasi-static solver (quasistatic.py), the paper's dynamic protocol
(dynamic.py) and closed-form scaling limits (analytic.py). SI units throughout.
"""
