"""Scene files: one validated TOML description drives the DEM, the mesher and the FE solver.

    [pattern] [material] [tethers] [slider] [coating] [load] [dem] [mesh] [continuum] [bem]
    [sweep] [design]

Every section is a dataclass (dem_ref.params, meshes.params, continuum.fe.params,
continuum.bem.params) whose fields carry their SI unit and allowed range (schema.py); this
package only reads TOML (load.py), converts units (units.py) and checks. Any problem raises
SceneError with one line naming the key, the value given and what is allowed. Sweeps:
``[sweep]`` maps dotted scalar keys
(``"coating.p_crit" = ["2 GPa", "4 GPa"]``) to lists or ranges
(``{from = "3 um", to = "10 um", count = 40, spacing = "log"}``); their cartesian product
is run, the load list inside each combination.
"""
from .design import design_section
from .load import default, from_dict, load, tomllib
from .schema import SECTIONS, Scene, SceneError
from .sweep import sweep_values

__all__ = ["SECTIONS", "Scene", "SceneError", "default", "design_section", "from_dict", "load",
           "sweep_values", "tomllib"]
