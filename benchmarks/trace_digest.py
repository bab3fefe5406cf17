"""Seeded traces of the built-in task, to compare two versions of the code byte for byte.

A refactoring that claims to change no behaviour (docs/architecture.md) is
checked by running ``crs run peg_in_hole --out DIR`` for each fixture
orientation, automaton variant and seed, and comparing the ``trace.jsonl``
files. This script writes them under ``--dir`` (one folder per run), prints a
SHA-256 digest a run, and with ``--compare OTHER`` says for each run whether
its trace is byte-identical to the one under ``OTHER`` and, where it is not,
the first line that differs.

A change that may move the last bits of the floats (plain-float maths in
place of numpy, issue 12) is checked with a tolerance instead: for each run
whose trace differs, the comparison gives whether success and reason (the
``summary.json`` ``reason`` kind and text) are the same, whether the sequence
of processes (the trace's ``process`` field, repeats collapsed) is the same,
the largest ``|delta p_TTool_T|`` over the ticks both traces have (matched by
``t_s``) and at the last tick, in mm, the difference of simulated time (s)
and of the peak force (N, measured and true). A run *passes* when success and
reason are the same and the end poses are within ``--tol-mm`` (default
0.05 mm).

Usage::

    .venv/bin/python benchmarks/trace_digest.py --dir out/traces-after [--seeds 0,3]
        [--compare out/traces-before] [--tol-mm 0.05] [--json]

Exit status 0 when every compared trace is identical or passes the tolerance
(or nothing was compared), 1 when one fails, 2 for bad input.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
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


def _ticks(trace: Path) -> list[dict[str, Any]]:
    """The tick records of a trace (the lines with a ``t_s``)."""
    out: list[dict[str, Any]] = []
    with trace.open() as f:
        for line in f:
            rec = json.loads(line)
            if "t_s" in rec:
                out.append(rec)
    return out


def _processes(ticks: list[dict[str, Any]]) -> list[str]:
    """The trace's sequence of processes, repeats collapsed."""
    seq: list[str] = []
    for rec in ticks:
        name = str(rec.get("process"))
        if not seq or seq[-1] != name:
            seq.append(name)
    return seq


def _dist_mm(a: list[float], b: list[float]) -> float:
    """|a - b| of two positions in m, in mm."""
    return 1e3 * math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def tolerance_compare(before: Path, after: Path, tol_mm: float) -> dict[str, Any]:
    """Compare two run folders (``trace.jsonl`` and ``summary.json``) within a tolerance.

    Args:
        before: The reference run's folder.
        after: The run to check.
        tol_mm: Largest end-pose difference that passes, mm.

    Returns:
        ``same_success``, ``same_reason``, ``same_processes``,
        ``max_dp_mm`` (over the ticks matched by ``t_s``), ``matched_ticks``,
        ``end_dp_mm``, ``d_sim_time_s``, ``d_peak_force_n``,
        ``d_peak_true_force_n`` and ``passes``.
    """
    sa = json.loads((before / "summary.json").read_text())
    sb = json.loads((after / "summary.json").read_text())
    ta, tb = _ticks(before / "trace.jsonl"), _ticks(after / "trace.jsonl")
    by_t = {rec["t_s"]: rec["p_TTool_T"] for rec in ta}
    deltas = [_dist_mm(by_t[rec["t_s"]], rec["p_TTool_T"]) for rec in tb if rec["t_s"] in by_t]
    ra, rb = sa.get("reason") or {}, sb.get("reason") or {}
    end = _dist_mm(ta[-1]["p_TTool_T"], tb[-1]["p_TTool_T"]) if ta and tb else math.inf
    out: dict[str, Any] = {
        "same_success": sa.get("success") == sb.get("success"),
        "same_reason": (ra.get("kind"), ra.get("text")) == (rb.get("kind"), rb.get("text")),
        "same_processes": _processes(ta) == _processes(tb),
        "matched_ticks": len(deltas),
        "ticks": [len(ta), len(tb)],
        "max_dp_mm": round(max(deltas), 6) if deltas else None,
        "end_dp_mm": round(end, 6),
        "d_sim_time_s": round(float(sb.get("sim_time_s", 0.0)) - float(sa.get("sim_time_s", 0.0)), 6),
        "d_peak_force_n": round(float(sb.get("peak_force_n", 0.0)) - float(sa.get("peak_force_n", 0.0)), 6),
        "d_peak_true_force_n": round(float(sb.get("peak_true_force_n", 0.0))
                                     - float(sa.get("peak_true_force_n", 0.0)), 6),
    }
    out["passes"] = bool(out["same_success"] and out["same_reason"] and end <= tol_mm)
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the matrix, print digests, compare; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dir", type=Path, required=True, help="folder for the runs")
    parser.add_argument("--seeds", default="0,3", help="comma-separated seeds (default 0,3)")
    parser.add_argument("--compare", type=Path, help="folder of an earlier run of this script")
    parser.add_argument("--tol-mm", type=float, default=0.05,
                        help="end-pose tolerance of a differing run, mm (default 0.05)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.tol_mm) and args.tol_mm >= 0.0):
        print(f"trace_digest: --tol-mm must be finite and >= 0, got {args.tol_mm}", file=sys.stderr)
        return 2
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
                                if (args.compare / name / "summary.json").exists() and (out / "summary.json").exists():
                                    row["tolerance"] = tolerance_compare(args.compare / name, out, args.tol_mm)
                                else:
                                    row["tolerance"] = {"passes": False, "error": "no summary.json"}
                rows.append(row)
                if not args.json:
                    same = {True: "identical", False: "DIFFERS", None: "-"}[row.get("same")]
                    print(f"{name:22s} exit {row['exit']}  {row.get('sha256', 'no trace')[:16]}  {same}")
                    if "difference" in row:
                        print(f"    {row['difference']}")
                    tol = row.get("tolerance")
                    if tol is not None:
                        print("    " + ("passes" if tol["passes"] else "FAILS") + f" (tol {args.tol_mm} mm): "
                              + ", ".join(f"{k} {v}" for k, v in tol.items() if k != "passes"))
    differs = any(r.get("same") is False for r in rows)
    fails = any(r.get("same") is False and not r.get("tolerance", {}).get("passes") for r in rows)
    if args.json:
        print(json.dumps({"runs": rows, "identical": not differs, "within_tolerance": not fails,
                          "tol_mm": args.tol_mm}))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
