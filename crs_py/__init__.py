"""crs: robot assembly skills as Prolog rules (CRS), run on a simulated arm.

The runtime package. ``crs_py.prolog_engine`` is the only module that imports
pyswip; everything else talks to Prolog through it.
"""

from crs_py.errors import CrsError

__all__ = ["CrsError"]
__version__ = "0.1.0"
