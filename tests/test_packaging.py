"""A built distribution carries the Prolog sources and crs_sim, and runs.

Builds a real wheel with pip (no build isolation, so no network) and reads
its file list. When the venv lacks the ``wheel`` package (setuptools 65 needs
it for ``bdist_wheel``), it falls back to setuptools' ``build`` command,
which collects exactly the files ``bdist_wheel`` would pack. Then it runs
``crs fsa stats`` from the built tree alone (not the editable checkout) to
show a non-editable install finds its Prolog sources.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build_tree(tmp_path: Path) -> tuple[Path, set[str], str]:
    """Build the project; its unpacked root, file names and how it was built."""
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "--no-build-isolation",
         "-q", "-w", str(tmp_path / "dist")],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    if proc.returncode == 0:
        wheels = list((tmp_path / "dist").glob("crs-*.whl"))
        assert len(wheels) == 1
        unpacked = tmp_path / "unpacked"
        with zipfile.ZipFile(wheels[0]) as whl:
            whl.extractall(unpacked)
            return unpacked, set(whl.namelist()), "wheel"
    assert "bdist_wheel" in proc.stdout + proc.stderr, proc.stderr
    proc = subprocess.run(
        [sys.executable, "-c", "import setuptools; setuptools.setup()", "-q",
         "egg_info", "--egg-base", str(tmp_path),
         "build", "--build-base", str(tmp_path / "build")],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    lib = tmp_path / "build" / "lib"
    names = {p.relative_to(lib).as_posix() for p in lib.rglob("*") if p.is_file()}
    return lib, names, "build"


def test_distribution_contains_prolog_sources_and_sim_and_runs(tmp_path: Path) -> None:
    tree, names, how = build_tree(tmp_path)
    sources = sorted(p.name for p in (ROOT / "prolog").glob("*.pl*"))
    assert "crs.pl" in sources, "prolog/crs.pl (the library entry) is missing"
    for name in sources:
        assert f"crs_py/prolog/{name}" in names, (how, name)
    for name in sorted(p.name for p in (ROOT / "sim" / "crs_sim").glob("*.py")):
        assert f"crs_sim/{name}" in names, (how, name)
    for module in ("prolog_engine.py", "session.py", "cli/__init__.py", "cli/fsa_cmd.py"):
        assert f"crs_py/{module}" in names, (how, module)

    # Run from the built tree: PYTHONPATH comes before the editable finder.
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.pop("CRS_PROLOG_DIR", None)
    script = (
        "import json, sys, crs_py, crs_sim\n"
        "from crs_py.session import library_dir\n"
        "print(json.dumps([crs_py.__file__, crs_sim.__file__, str(library_dir())]))\n"
        "from crs_py.cli import main\n"
        "sys.exit(main(['fsa', 'stats', 'approach_to', '--json']))\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60, env=env, cwd=tmp_path, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr
    first, second = proc.stdout.splitlines()[:2]
    for path in json.loads(first):
        assert Path(path).resolve().is_relative_to(tree.resolve()), path
    assert json.loads(second)["states"] == 10
