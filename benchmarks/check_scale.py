"""Scale of ``crs check``: a product across n directions, checked compositionally.

A stage that runs one control skill in each of n directions has 10^n product
states (new automaton). ``crs check`` never builds that product: it checks each
direction under the model and combines the directions' results (a trap needs a
fair loop in every direction; a Final state is classified by a small summary
of each direction's state, combined by dynamic programming). This script times
that check for n = 1..6 and, for comparison, the construction of the reachable
product automaton alone (no physics) for the n where it is feasible.

Usage::

    .venv/bin/python benchmarks/check_scale.py [--max-n 6] [--mono-max-n 3] [--json]

Prints one line per (control skill, variant, n): the CPU time of the check in
Prolog (s), the wall time of the call (s), whether a trap was found and the
classes of Final state found. Exit status 0; 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

from crs_py.session import VARIANTS, Session

SKILLS = ("approach_to", "touch_to", "keep_to_leave")
"""Built-in one-direction control skills whose n-fold products are checked."""


def measure(session: Session, skill: str, n: int, variant: str) -> dict[str, Any]:
    """Check the n-fold product of ``skill`` once; its result with wall time, s."""
    start = time.perf_counter()
    result = session.call("verify", "verify_product_json", [skill, n, variant, "robot"], 1)
    wall = time.perf_counter() - start
    if result is None:
        raise RuntimeError(f"verify_product_json failed for {skill} n={n}")
    row: dict[str, Any] = json.loads(str(result[0]))
    row.update(skill=skill, variant=variant, wall_s=wall)
    return row


def monolithic(session: Session, n: int, variant: str) -> dict[str, Any]:
    """Build the reachable product of n approach_to automata (no physics); states and wall time."""
    prims = ",".join(["prims(position_to_s, force_check)"] * n)
    start = time.perf_counter()
    found = session.once(f"product:product_state_count({variant}, [{prims}], Count)")
    wall = time.perf_counter() - start
    return {"n": n, "variant": variant, "states": (found or {}).get("Count"), "wall_s": wall}


def main(argv: Sequence[str] | None = None) -> int:
    """Print the timings; exit 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-n", type=int, default=6, help="largest n checked (default 6)")
    parser.add_argument("--mono-max-n", type=int, default=3,
                        help="largest n for the monolithic product (default 3)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if not 1 <= args.max_n <= 12 or not 0 <= args.mono_max_n <= 4:
        print("check_scale: error: --max-n must be 1..12 and --mono-max-n 0..4", file=sys.stderr)
        return 2
    with Session() as session:
        rows = [measure(session, skill, n, variant)
                for skill in SKILLS for variant in VARIANTS
                for n in range(1, args.max_n + 1)]
        mono = [monolithic(session, n, "new") for n in range(1, args.mono_max_n + 1)]
    if args.json:
        print(json.dumps({"compositional": rows, "monolithic": mono}, indent=2))
        return 0
    print("compositional check of one stage, a product across n directions (model robot)")
    print(f"{'control skill':<15}{'variant':<8}{'n':>3}{'states':>10}{'cpu s':>10}{'wall s':>10}"
          f"  trap   Finals found")
    for r in rows:
        print(f"{r['skill']:<15}{r['variant']:<8}{r['n']:>3}{10 ** r['n']:>10}"
              f"{r['seconds']:>10.4f}{r['wall_s']:>10.4f}  {str(r['trap']).lower():<6} "
              f"{', '.join(r['ends'])}")
    worst = max(r["wall_s"] for r in rows if r["n"] == args.max_n)
    print(f"slowest check at n={args.max_n}: {worst:.4f} s wall")
    if mono:
        print("monolithic: building the reachable product of n approach_to automata alone")
        for m in mono:
            print(f"  n={m['n']}: {m['states']} states in {m['wall_s']:.3f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
