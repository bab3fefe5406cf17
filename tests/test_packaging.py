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


USER_SCRIPT = '''\
"""A user's script: typed use of the installed package."""
from pathlib import Path

from crs_py import Session
from crs_py.catalog import Entry
from crs_py.outcome import Outcome
from crs_py.plot import plot_run
from crs_py.scenario import Scenario
from crs_py.trace import RunResult
from crs_sim.render import FrameRecorder, save_gif


def touch(out: Path) -> tuple[bool, str, list[str]]:
    recorder = FrameRecorder(every=25, max_frames=10, size=(64, 48))
    with Session(scenario=Scenario(seed=2)) as session:
        result: RunResult = session.run("touch(d2)", seed=3, time_limit_s=2.0, observer=recorder)
        names: list[Entry] = session.catalog()
    plot_run(result, out / "plot.png")
    save_gif(recorder.frames, out / "run.gif", 40)
    reason: Outcome = result.reason
    return result.success, reason.message, [e.name for e in names]
'''


def test_mypy_strict_passes_on_the_package() -> None:
    proc = subprocess.run([sys.executable, "-m", "mypy", "--strict", "crs_py", "sim/crs_sim"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-4000:]


def test_installed_wheel_is_typed_has_examples_and_a_user_script_passes_mypy_strict(
        tmp_path: Path) -> None:
    """pip-installs the built wheel (no deps, no index) into a fresh venv that sees the
    system's packages (numpy, mypy...) but not this checkout, then type-checks a user
    script against it with ``mypy --strict`` and copies the packaged examples out."""
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "--no-build-isolation",
         "-q", "-w", str(tmp_path / "dist")],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("crs-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"crs_py/py.typed", "crs_sim/py.typed", "crs_py/examples/ram.pl"} <= names
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages",
                    str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    proc = subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index",
                           str(wheel)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    user = tmp_path / "user_script.py"
    user.write_text(USER_SCRIPT, encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "CRS_PROLOG_DIR")}
    proc = subprocess.run([str(python), "-m", "mypy", "--strict", "--no-incremental",
                           "--cache-dir", str(tmp_path / "cache"), str(user)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stdout[-4000:]
    where = subprocess.run([str(python), "-c", "import crs_py; print(crs_py.__file__)"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=60, env=env)
    assert Path(where.stdout.strip()).is_relative_to(venv), where.stdout  # not the checkout
    proc = subprocess.run([str(venv / "bin" / "crs"), "examples", str(tmp_path / "ex")],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "ex" / "ram.pl").read_bytes() == (ROOT / "examples" / "ram.pl").read_bytes()
