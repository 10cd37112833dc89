"""silostudy: DEM study of granular discharge from a silo with a rotating bottom."""
__version__ = "0.1.0"
