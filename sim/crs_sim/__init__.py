"""crs_sim: the simulated world (PyBullet) and the robot library backends.

Importing the package imports PyBullet once with the C library's
"pybullet build time" banner (written straight to file descriptor 2)
swallowed, so no ``crs`` command prints it; the modules that follow find
PyBullet already imported.
"""

from __future__ import annotations

import os
import sys


def _import_pybullet_quietly() -> None:
    """Import ``pybullet`` with file descriptor 2 pointed at /dev/null meanwhile."""
    if "pybullet" in sys.modules:
        return
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real stderr (embedded, closed): import as is
        import pybullet  # noqa: F401
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 2)
        finally:
            os.close(devnull)
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)


_import_pybullet_quietly()
