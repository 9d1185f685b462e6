"""The continuum cross-check (MODEL.md section 4): dolfinx frictional penalty contact."""
