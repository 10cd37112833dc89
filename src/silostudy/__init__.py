"""silostudy: DEM study of granular discharge from a silo with a rotating bottom.

    import silostudy
    tree = silostudy.open_study("results/default")     # the tables and runs as an xarray.DataTree
"""
__version__ = "0.1.0"


def open_study(path):
    """The study's tables and runs as one xarray.DataTree (silostudy.study.open_study)."""
    from .study import open_study as _open
    return _open(path)


def study_status(path, config=None):
    """Done, running, failed and missing runs of a study (silostudy.study.study_status)."""
    from .study import study_status as _status
    return _status(path, config)
