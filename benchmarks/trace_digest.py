"""Seeded traces of the built-in task, to compare two versions of the code byte for byte.

A refactoring that claims to change no behaviour (docs/architecture.md) is
checked by running ``crs run peg_in_hole --out DIR`` for each fixture
orientation, automaton variant and seed, and comparing the ``trace.jsonl``
files. This script writes them under ``--dir`` (one folder per run), prints a
SHA-256 digest a run, and with ``--compare OTHER`` says for each run whether
its trace is byte-identical to the one under ``OTHER`` and, where it is not,
the first line that differs.

Usage::

    .venv/bin/python benchmarks/trace_digest.py --dir /tmp/after [--seeds 0,3]
        [--compare /tmp/before] [--json]

Exit status 0 when every compared trace is identical (or nothing was
compared), 1 when one differs, 2 for bad input.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
FIXTURES = {"upright": "0,0,0", "tilted": "0,30,0", "wall": "0,90,0"}
VARIANTS = ("new", "legacy")


def _crs() -> list[str]:
    venv = REPO / ".venv" / "bin" / "crs"
    return [str(venv)] if venv.exists() else [sys.executable, "-m", "crs_py.cli"]


def _first_difference(a: Path, b: Path) -> str:
    with a.open() as fa, b.open() as fb:
        for number, (la, lb) in enumerate(zip(fa, fb), start=1):
            if la != lb:
                return f"line {number}: {la.strip()[:160]} != {lb.strip()[:160]}"
    return "one trace is a prefix of the other"


def main(argv: list[str] | None = None) -> int:
    """Run the matrix, print digests, compare; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dir", type=Path, required=True, help="folder for the runs")
    parser.add_argument("--seeds", default="0,3", help="comma-separated seeds (default 0,3)")
    parser.add_argument("--compare", type=Path, help="folder of an earlier run of this script")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    try:
        seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    except ValueError:
        print(f"trace_digest: --seeds must be integers, got {args.seeds!r}", file=sys.stderr)
        return 2
    rows: list[dict[str, Any]] = []
    for fixture, rpy in FIXTURES.items():
        for variant in VARIANTS:
            for seed in seeds:
                name = f"{fixture}-{variant}-{seed}"
                out = args.dir / name
                cmd = _crs() + ["run", "peg_in_hole", "--seed", str(seed), "--variant", variant,
                                "--set", f"fixture_rpy_deg={rpy}", "--out", str(out),
                                "--force", "-q", "--json"]
                proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
                trace = out / "trace.jsonl"
                row: dict[str, Any] = {"run": name, "exit": proc.returncode}
                if trace.exists():
                    row["sha256"] = hashlib.sha256(trace.read_bytes()).hexdigest()
                    if args.compare is not None:
                        other = args.compare / name / "trace.jsonl"
                        if not other.exists():
                            row["same"] = None
                        else:
                            row["same"] = other.read_bytes() == trace.read_bytes()
                            if not row["same"]:
                                row["difference"] = _first_difference(other, trace)
                rows.append(row)
                if not args.json:
                    same = {True: "identical", False: "DIFFERS", None: "-"}[row.get("same")]
                    print(f"{name:22s} exit {row['exit']}  {row.get('sha256', 'no trace')[:16]}  {same}")
                    if "difference" in row:
                        print(f"    {row['difference']}")
    differs = any(r.get("same") is False for r in rows)
    if args.json:
        print(json.dumps({"runs": rows, "identical": not differs}))
    return 1 if differs else 0


if __name__ == "__main__":
    sys.exit(main())
