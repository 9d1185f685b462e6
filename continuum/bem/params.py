"""The ``[bem]`` scene section: the boundary-element solver's numerical choices (docs/bem.md).

Values in SI or dimensionless; the scene reader validates a TOML file against these fields.
The refinement level is the FE's ([mesh] refinement, or ``--level``): level L divides the
cell size by 2^L.
"""
from dataclasses import dataclass

from dem_ref.params import closed, param


@dataclass(frozen=True)
class Bem:
    cells_per_radius: float = param(8.0, lo=0, hi=1000.0, hi_open=False,
                                    doc="cells of the grid per predicted largest microcontact "
                                        "radius (flat: per Hertz contact radius) at level 0")
    domain: float = param(1.25, **closed(1.0, 100.0),
                          doc="grid half-width over the predicted macroscopic contact radius "
                              "(patterned: plus one pitch)")
    tolerance: float = param(1e-6, lo=0, hi=1,
                             doc="CG stop: sum |p - p_previous| / sum p per iteration")
    max_iterations: int = param(5000, **closed(1, 10 ** 7), kind=int,
                                doc="CG iterations before giving up")
    max_cells: int = param(20_000_000, lo=0, hi=10 ** 11, hi_open=False, kind=int, budget=True,
                           doc="budget: refuse a grid of more cells (about 180 B of memory each: 2e7 ~ 3.6 GB)")
    cap_compliance: float = param("auto", "m/N", **closed(0.0, 1e3), auto=True,
                                  doc="compliance of each cap in series with the half-space under its "
                                      "own force; 0: rigid heights; 'auto': h / (pi b^2 E'), b = p/2, "
                                      "E' the FE's substrate modulus (dem_ref.influence.cap_compliance)")
    apex_cells: int = param(32, **closed(0, 1024), kind=int,
                            doc="pointwise friction: cells per Hertz radius of the fine patch each bump "
                                "near P_crit is re-solved on (bem/apex.py); 0: the grid's own cells only")
    fe_max_nodes: float = param(20_000, **closed(0.0, 1e10),
                                doc="[continuum] method = 'auto': frictionless normal loading of a "
                                    "patterned scene goes to the BEM when the FE mesh is estimated "
                                    "above this many nodes (docs/bem.md)")
