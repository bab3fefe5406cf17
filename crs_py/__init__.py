"""crs: robot assembly skills as Prolog rules (CRS), run on a simulated arm.

The runtime package. ``crs_py.prolog_engine`` is the only module that imports
pyswip; everything else talks to Prolog through it. :class:`Session` is the
Python API (see ``docs/python.md``)::

    from crs_py import Session

    with Session() as session:
        result = session.run("touch(d2)")

``Session`` is imported on first use (PEP 562), so importing another module
of the package (``crs_py.scenario``, ``crs_py.frames``...) does not start the
Prolog engine.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from crs_py.errors import CrsError

if TYPE_CHECKING:
    from crs_py.session import Session

__all__ = ["CrsError", "Session"]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    """Import :class:`crs_py.session.Session` when it is first asked for."""
    if name == "Session":
        from crs_py.session import Session

        return Session
    raise AttributeError(f"module 'crs_py' has no attribute {name!r}")
