"""Helpers shared by the test modules: the ``crs`` command as a real process, fixtures.

Not a test module (pytest collects ``test_*.py`` only); import it as
``from tests.helpers import crs``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: The repository root (the working directory of every ``crs`` child process).
REPO = Path(__file__).resolve().parents[1]
#: The installed ``crs`` script of the running interpreter's environment.
CRS = Path(sys.executable).with_name("crs")
#: Fixture orientations (roll, pitch, yaw in W, degrees) the end-to-end runs sweep.
FIXTURES: dict[str, tuple[float, float, float]] = {
    "upright": (0.0, 0.0, 0.0),
    "tilted": (0.0, 30.0, 0.0),
    "wall": (0.0, 90.0, 0.0),
}


def crs(*args: str, cwd: Path = REPO, timeout: float = 120.0,
        unset: Sequence[str] = ()) -> subprocess.CompletedProcess[str]:
    """Run the installed ``crs`` with ``args`` as a real process; capture text output.

    The child reads the packaged skill language (``CRS_PROLOG_DIR`` unset),
    gets no stdin (nothing can wait for input) and unbuffered output.

    Args:
        args: The command line after ``crs``.
        cwd: Working directory of the child.
        timeout: Bound on the child's wall time, s (``subprocess.TimeoutExpired`` past it).
        unset: More environment variables to remove (e.g. ``DISPLAY``).
    """
    env = {k: v for k, v in os.environ.items() if k not in ("CRS_PROLOG_DIR", *unset)}
    env["PYTHONUNBUFFERED"] = "1"
    return subprocess.run([str(CRS), *args], capture_output=True, text=True, timeout=timeout,
                          cwd=cwd, env=env, stdin=subprocess.DEVNULL)


def one_json(stdout: str) -> dict[str, Any]:
    """The one JSON object that is the whole of ``stdout`` (the ``--json`` contract).

    Anything else on stdout (a second object, a progress line, a banner) fails
    the caller's test: a program that reads ``--json`` output reads it all.

    Raises:
        AssertionError: ``stdout`` is not exactly one JSON object (and blanks).
    """
    text = stdout.strip()
    try:
        decoded, end = json.JSONDecoder().raw_decode(text)
    except json.JSONDecodeError as exc:
        raise AssertionError(f"stdout does not start with a JSON object ({exc}):\n{stdout[:400]}") from None
    if end != len(text):
        raise AssertionError(f"stdout holds more than one JSON object; after it:\n{text[end:end + 400]}")
    if not isinstance(decoded, dict):
        raise AssertionError(f"stdout is JSON but not an object: {type(decoded).__name__}")
    return decoded


def load_script(path: Path, name: str) -> Any:
    """Import a script that is not part of a package (a benchmark) as a module.

    Args:
        path: The script's file.
        name: The module name to register it under (its dataclasses look their
            module up in ``sys.modules``).

    Returns:
        The executed module.
    """
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
