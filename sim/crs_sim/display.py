"""Whether a PyBullet GUI window can open (without importing PyBullet).

The world checks it before connecting in GUI mode, and the command-line tools
check it first to exit with a clear message before anything starts.
"""

from __future__ import annotations

import os
import sys


def display_available() -> bool:
    """Whether a GUI window can open: on Linux, DISPLAY or WAYLAND_DISPLAY is set.

    Without one, PyBullet's GUI would end the whole process.
    """
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
