"""The ``[continuum]`` scene section: the FE model's numerical choices (docs/model.md section 4).

Values in SI or dimensionless; the scene reader validates a TOML file against these
fields. docs/continuum.md explains the defaults (measured studies).
"""
from dataclasses import dataclass

from dem_ref.params import closed, param


@dataclass(frozen=True)
class Continuum:
    method: str = param("auto", choices=("auto", "fe", "bem"), kind=str,
                        doc="continuum solver: 'fe' (dolfinx, friction, elastic caps), 'bem' "
                            "(FFT boundary elements, frictionless normal contact on a half-space), "
                            "'auto': the one the scene needs (docs/continuum.md)")
    slider_x: float = param(0.0, "m", **closed(-1e-2, 1e-2),
                            doc="x of the slider's axis over the lattice at the start: 0 over the "
                                "bump at the origin, p/2 between two bumps")
    element_order: int = param(2, lo=1, hi=2, lo_open=False, hi_open=False, kind=int,
                               doc="polynomial order of the displacement (1 or 2)")
    modulus: str = param("composite", choices=("composite", "substrate"), kind=str,
                         doc="'composite': substrate E' with E'/(1-nu^2) = E_eff (rigid slider "
                             "standing for an elastic one); 'substrate': the material's own E")
    penalty: float = param(100.0, lo=0, hi=1e8, hi_open=False,
                           doc="kappa0 of the penalty kappa = kappa0 E' / h_local")
    penalty_continuation: int = param(0, lo=0, hi=6, lo_open=False, hi_open=False, kind=int,
                                      doc="extra solves per step with kappa0 / 10^k, k = n..1")
    control: str = param("force", choices=("force", "indentation"), kind=str,
                         doc="normal control: [load] normal_load, or the indentation below")
    indentation: float = param(0.0, "m", **closed(0.0, 1e-2),
                               doc="slider approach for control = 'indentation'")
    load_tolerance: float = param(1e-4, lo=0, hi=0.1,
                                  doc="relative tolerance of F_N under control = 'force'")
    sliding: str = param("auto", choices=("auto", "yes", "no"), kind=str,
                         doc="after the normal load, slide the slider along x: 'auto' the scene's own "
                             "coupling (beta = 0: the COF from the normal field; the FE slides a rigid "
                             "slider, the BEM any other beta), 'yes' a rigid slider on the block; "
                             "docs/continuum.md, docs/bem.md")
    mu_pressure: str = param("projected", choices=("projected", "quadrature"), kind=str,
                             doc="pressure of the pointwise mu(p): L2 projection of kappa <g>_+ "
                                 "onto P1 surface nodes (lagged, fixed point per increment), or "
                                 "kappa <g>_+ at the quadrature points")
    smoothing: float = param(0.02, lo=0, lo_open=False, hi=1,
                             doc="width of the pointwise mu(p) step, relative to p_crit (0: the sharp "
                                 "step; the FE's Newton needs a width)")
    slip_regularisation: float = param(1e-3, lo=0, hi=1,
                                       doc="eps of the regularised Coulomb law, relative to the "
                                           "normal approach")
    normal_start: str = param("hertz", choices=("hertz", "zero"), kind=str,
                              doc="first normal solve (force control): from the displacement of the "
                                  "half-space reduction's Hertz pressures (or the slider's on a flat "
                                  "block), or from u = 0 ramped in load_steps increments")
    normal_line_search: str = param("cp", choices=("cp", "bt"), kind=str,
                                    doc="line search of the frictionless normal solves: 'cp' (the "
                                        "energy's minimum along the Newton step) or 'bt' "
                                        "(backtracking on the residual norm); sliding keeps 'bt'")
    load_steps: int = param(1, **closed(1, 10_000), kind=int,
                            doc="initial number of normal load increments")
    slide_steps: int = param(6, **closed(1, 10_000), kind=int,
                             doc="initial number of sliding increments")
    slide_distance: float = param(0.0, "m", **closed(0.0, 1e-2),
                                  doc="slider travel along x; 0: 3 Cattaneo-Mindlin slip distances")
    max_step_cuts: int = param(8, **closed(0, 30), kind=int,
                               doc="halvings of a failed increment before giving up")
    snes_rtol: float = param(1e-9, lo=0, hi=1, doc="Newton: relative residual tolerance")
    snes_atol: float = param(1e-10, lo=0, hi=1,
                             doc="Newton: absolute residual tolerance, relative to F_N")
    snes_max_it: int = param(40, **closed(1, 10_000), kind=int, doc="Newton iterations per solve")
    jacobian: str = param("block", choices=("block", "full"), kind=str,
                          doc="Newton Jacobian: the block's linear stiffness assembled once per mesh "
                              "plus the contact terms per iteration, or the whole form each iteration")
    linear_solver: str = param("gamg", choices=("gamg", "hypre", "lu"), kind=str,
                               doc="GMRES + GAMG with rigid-body near-nullspace, GMRES + hypre "
                                   "BoomerAMG, or direct LU")
    pc_reuse: str = param("adaptive", choices=("solve", "adaptive"), kind=str,
                          doc="multigrid hierarchy: rebuilt at each Newton solve's first iteration, or "
                              "kept across solves and rebuilt when a Krylov solve on it does not "
                              "converge in 1.5x its iterations after the last build + 5")
    ksp_forcing: str = param("fixed", choices=("fixed", "eisenstat_walker"), kind=str,
                             doc="Krylov tolerance: ksp_rtol, or tied to the Newton residual's decrease")
    ksp_rtol: float = param(1e-4, lo=0, hi=1, doc="relative tolerance of the Krylov solver "
                                                   "(inexact Newton: the SNES tolerances set the answer)")
    per_bump_iterations: int = param(20, **closed(1, 10_000), kind=int,
                                     doc="fixed-point iterations of a lagged mu (per-bump rule, "
                                         "projected pressure) per increment")
