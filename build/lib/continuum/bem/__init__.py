"""Boundary elements for frictionless normal contact of the patterned surface (docs/bem.md).

influence (Love's coefficients, the zero-padded FFT operator), surface (the gap of caps and
slider on the grid), solver (Polonsky-Keer constrained CG), grid (cell size and domain from
the scene), point (one load point -> the FE's record and per-bump arrays), params ([bem]).
numpy and scipy only: no dolfinx, petsc4py or mpi4py.
"""
