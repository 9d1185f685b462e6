# # From a patterned surface to its F_trans and its friction curve
#
# This tutorial designs nothing new: it takes the paper's pattern (Ho et al., ACS Appl.
# Mater. Interfaces 2025), asks the question superlub exists for, up to which normal load
# does the contact stay superlubric (F_trans) and what is its friction above, and checks
# the answer against the continuum model. Run it as a script,
#
#     .venv/bin/python examples/tutorial.py                          # ~15 min on 2 cores
#     SUPERLUB_TUTORIAL=small .venv/bin/python examples/tutorial.py  # ~1 min, coarse
#
# or paste its cells into a notebook. Everything it writes goes to `out/tutorial/`.
# docs/tutorial.md is the same text with its reasons spelled out.

# +
import os

from continuum import api

SMALL = os.environ.get("SUPERLUB_TUTORIAL") == "small"
OUT = "out/tutorial"
# -

# ## 1. The design as a scene
#
# A scene is the design: the pattern, the material, the slider, the coating and the loads.
# Values carry their units; every key left out is the paper's default (docs/model.md section 1,
# docs/scenes.md). Here: a hexagonal lattice of 5 um bumps at a 3 um pitch, E = 100 GPa,
# a 5 mm slider, a coating that fails above P_crit = 2 GPa (mu 0.01 below, 0.5 above).

LOADS = ["1 mN", "2 mN", "5 mN", "10 mN", "20 mN", "50 mN", "0.1 N", "0.2 N", "0.5 N", "1 N"]
if SMALL:
    LOADS = ["1 mN", "3 mN", "10 mN", "30 mN"]
design = {
    "pattern": {"lattice": "hex", "pitch": "3 um", "bump_radius": "5 um"},
    "material": {"youngs_modulus": "100 GPa", "poisson_ratio": 0.3},
    "slider": {"radius": "5 mm"},
    "coating": {"p_crit": "2 GPa", "mu_low": 0.01, "mu_high": 0.5},
    "load": {"normal_load": LOADS},
}
scene = api.scene(design, name="tutorial")

# A wrong value fails at once with the key and the fix, e.g.
# `api.with_values(scene, {"coating.p_crit": "2 m"})` raises
# `SceneError: [coating] p_crit = '2 m': wrong dimension ([length]); allowed: a quantity in Pa ...`.

# ## 2. Which reduction, at which loads
#
# Two fast reductions answer the question in seconds; docs/validation.md measured where
# each holds against the continuum on this pattern:
#
# - the **half-space reduction** (bumps coupled through the elastic substrate) holds from
#   1 mN to 1 N: bumps in contact within 3 %, per-bump forces within 0.13 %, P_max within
#   0.16 %, F_trans within 0.5 % at P_crit = 2 GPa;
# - the **tethered reduction** (the paper's independent springs) holds from 1 to 5 mN only;
#   above, it touches too few bumps and over-states P_max (F_trans 20 % low at 2 GPa).
#
# So the design answer comes from the half-space reduction, and the tethered one is run
# beside it to see what the paper's model would have said.

halfspace = api.reduction(scene, model="halfspace", out=f"{OUT}/halfspace")
tethered = api.reduction(scene, model="tethered", out=f"{OUT}/tethered")

# ## 3. F_trans and the COF curve
#
# F_trans is the largest load at which every microcontact stays below P_crit (the
# reduction bisects it over slider positions; it is a number in N per scene variant).
# Below it the COF is mu_low; above, the share of the load on failed contacts sets it.

f_trans_halfspace = halfspace.f_trans[0].value
f_trans_tethered = tethered.f_trans[0].value
print(f"F_trans: half-space {f_trans_halfspace * 1e3:.2f} mN, tethered {f_trans_tethered * 1e3:.2f} mN")
for p in halfspace.points:
    print(f"  F_N {p.normal_load * 1e3:8.3g} mN: {p.n_contacts:5.1f} contacts, "
          f"P_max {p.pmax_max / 1e9:.3f} GPa, COF {p.cof:.4f}")

# The figures are matplotlib Figures that leave the caller's backend alone: in a notebook
# leave one as a cell's value to see it; here they are saved.

os.makedirs(OUT, exist_ok=True)
api.cof_figure(halfspace, tethered).savefig(f"{OUT}/cof.png", dpi=110)
api.pmax_figure(halfspace, tethered, p_crit=scene.coating.p_crit).savefig(f"{OUT}/pmax.png", dpi=110)

# ## 4. Check it against the continuum
#
# The continuum model (dolfinx FE: an elastic block carrying the caps, a rigid slider,
# penalty contact) is the reference the reductions are judged by. It is slow (minutes per
# normal point at P2, half an hour per sliding point), so it runs at a few low loads,
# where the FE affords it; `[continuum] sliding = "no"` keeps to frictionless normal
# loading, which is what F_trans depends on. The small run uses a coarse P1 mesh (2
# elements per microcontact radius): quick, but its per-bump forces are a few per cent off.
# The continuum solves one slider position (over a bump); a reduction's point is its mean
# over a lattice period (the slider at several positions), so its contact count is a
# mean, not an integer: `api.compare` matches the two position for position.

check_loads = ["1 mN"] if SMALL else ["1 mN", "2 mN"]
fe_scene = api.with_values(scene, {"load.normal_load": check_loads, "continuum.sliding": "no"})
if SMALL:
    fe_scene = api.with_values(fe_scene, {"continuum.element_order": 1, "mesh.apex_size": 0.5,
                                          "mesh.block_width": 20.0, "mesh.block_depth": 20.0,
                                          "mesh.far_size": 0.3, "mesh.growth": 0.5})
fe = api.continuum(fe_scene, out=f"{OUT}/fe", fields=not SMALL)
for p in fe.points:
    hs = api.reduction_point(fe_scene, p.normal_load, model="halfspace", out=f"{OUT}/halfspace-check")
    print(f"  F_N {p.normal_load * 1e3:.3g} mN: continuum {p.n_contacts:.0f} contacts, "
          f"P_max {p.pmax_max / 1e9:.4f} GPa; half-space {hs.n_contacts:.0f}, "
          f"{hs.pmax_max / 1e9:.4f} GPa ({hs.pmax_max / p.pmax_max - 1:+.2%})")

# `api.compare` does this check in full: both reductions against the continuum at every
# load, per-bump forces matched bump for bump, a single-bump study for the tether
# stiffness, and a verdict per check with its tolerance; it returns the load range where
# each reduction holds. (Left out of the small run: it adds a single-bump continuum study.)

if not SMALL:
    check = api.compare(fe_scene, out=f"{OUT}/compare")
    print(f"tethered holds over {check.holds_tethered} N, half-space over {check.holds_halfspace} N")
    for v in check.verdicts:
        print(f"  {'pass' if v['passed'] else 'FAIL'} {v['quantity']} at {v['load']} N: {v['why']}")

# ## 5. The report
#
# `api.report(OUT)` (or `superlub report out/tutorial`) reads every results.json below
# the directory and writes report.html and report.md: per study its scene, its points and
# figures; for `compare` the verdict table (each check, its tolerance and its reason).
# Read the verdicts first: a reduction that fails a check at a load is not to be trusted
# there, whatever its F_trans says. docs/report.md describes each section.

report = api.report(OUT, title="superlub tutorial")
print(f"report: {report}")
