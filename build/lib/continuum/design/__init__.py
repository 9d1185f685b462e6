"""Design maps, inverse design and their continuum check (docs/design.md)."""
