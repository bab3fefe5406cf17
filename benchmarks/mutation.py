"""Mutation check: do the tests catch small, real bugs in the Prolog and Python sources?

Each mutation in :data:`MUTATIONS` is one meaningful bug (a flipped transition, a
boundary off by one, a check dropped...) written as a source snippet and its
replacement. For each, the script copies the repository to a scratch directory
(never touching the checkout), applies the mutation to the copy, runs the tests
that should catch it there (``pytest -x`` on a narrow selection, with a time-out)
and records whether they failed (*caught*) or passed (*survived*). It prints a
table and the mutation score, caught / applicable.

A mutation is located by its snippet, not by a line number: when the snippet is
no longer in the file (the code was rewritten) or is there more than once, the
mutation is reported *not applicable* and left out of the score; update its
snippet. Before the mutants, each distinct test selection is run once on the
unmutated copy: a selection that fails there makes its mutants *baseline
failed*, not caught.

Usage::

    .venv/bin/python benchmarks/mutation.py [--only ID[,ID...]] [--timeout S]
        [--no-baseline] [--json] [--list]

or ``make mutate``. Exit status 0 when every applicable mutation was caught,
1 when one survived (or its baseline failed), 2 for bad input. It takes
several minutes (one pytest process per mutant); it is not part of
``make test``. docs/testing.md says when to run it and why each known survivor
survives.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: What the scratch copy holds (everything the tests read).
COPIED = ("crs_py", "sim", "prolog", "tests", "benchmarks", "examples", "docs",
          "README.md", "pyproject.toml", "Makefile")
IGNORED = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", ".pytest_cache",
                                 ".mypy_cache", "*.egg-info", "out", "*.qlf")


@dataclass(frozen=True)
class Mutation:
    """One bug: replace ``snippet`` (exactly once in ``path``) by ``replacement``.

    Attributes:
        id: Short name, unique.
        area: The part of the system (fsa, product, executor, ...).
        path: File, relative to the repository root.
        snippet: Source text that must occur exactly once.
        replacement: What it becomes.
        tests: pytest arguments (node ids, ``-k``) of the tests that should catch it.
        what: One line: the bug, in words.
    """

    id: str
    area: str
    path: str
    snippet: str
    replacement: str
    tests: tuple[str, ...]
    what: str


PLUNIT = "tests/test_plunit.py"


def _plunit(*names: str) -> tuple[str, ...]:
    return (PLUNIT, "-k", " or ".join(names))


#: The curated mutations. The first five are the ones a first probe found
#: surviving the suite (issue 15); the next six the ones it found caught.
#: tests/test_mutation.py checks that every snippet is in the code exactly once.
MUTATIONS: tuple[Mutation, ...] = (
    # ---- the five survivors of the first probe
    Mutation("exec-adjust-limit", "executor", "prolog/executor.pl",
             "    (   N >= Max\n", "    (   N > Max\n",
             _plunit("executor"),
             "one adjustment more than adjust_limit/1 allows"),
    Mutation("exec-resume-first", "executor", "prolog/executor.pl",
             "    (   nth1(K, Stages, stage(_, Dirs)),\n"
             "        stage_accepts_known(Dirs, States)\n"
             "    ->  K1 = K\n",
             "    (   nth1(1, Stages, stage(_, Dirs)),\n"
             "        stage_accepts_known(Dirs, States), K > 0\n"
             "    ->  K1 = 1\n",
             _plunit("executor"),
             "after an adjustment, resume at the first stage that accepts, not the interrupted one"),
    Mutation("sched-belief-only", "scheduler", "crs_py/scheduler.py",
             "success = reason == \"success\" and (inserted or not inserts)",
             "success = reason == \"success\"",
             ("tests/test_crs_run.py", "-k", "believed"),
             "success of an insert task no longer checks the ground truth"),
    Mutation("cli-fsa-ignored", "cli", "crs_py/cli/run_cmd.py",
             "variant=args.variant, config=config,", "variant=\"new\", config=config,",
             ("tests/test_crs_run.py", "-k", "legacy"),
             "crs run --fsa is ignored (always the new automaton)"),
    Mutation("exp-legacy-seeds", "experiment", "crs_py/experiment.py",
             '[f"seed={self.seed}"]',
             '[f"seed={self.seed + (self.arm.variant not in (None, \'new\'))}"]',
             ("tests/test_experiment_run.py", "-k", "same_draws"),
             "a legacy arm's trial runs on other seeds (draws) than the new arm's"),
    # ---- the six the first probe found caught
    Mutation("fsa-flip-new-s", "fsa", "prolog/fsa_construct.pl",
             "doubts(new, Q) :-\n    quality(Q).", "doubts(new, Q) :-\n    quality(Q),\n    Q \\== s.",
             _plunit("fsa"),
             "new automaton: from s on more/less jumps to m/l (flipped transitions)"),
    Mutation("exec-ignore-fail-set", "executor", "prolog/executor.pl",
             "    ;   memberchk(S, Fail)\n    ).\n\n%!  dir_failed",
             "    ;   memberchk(S, Fail), fail\n    ).\n\n%!  dir_failed",
             _plunit("executor"),
             "a stage does not end when a direction reaches its fail set"),
    Mutation("exec-switch-any", "executor", "prolog/executor.pl",
             "( S == [msl,msl] ; memberchk(S, Initial) ) )).",
             "( S == [msl,msl] ; memberchk(S, Initial) ; true ) )).",
             _plunit("executor"),
             "mode switch ignores the next stage's initial set"),
    Mutation("sensor-force-sign", "sensor", "crs_py/sensor.py",
             "self._wrench_T([a - b for a, b in zip(raw, self._bias)], rows_B, rows_T)",
             "self._wrench_T([b - a for a, b in zip(raw, self._bias)], rows_B, rows_T)",
             ("tests/test_sensor.py",),
             "the measured wrench has its sign inverted"),
    Mutation("sensor-more-less", "sensor", "crs_py/sensor.py",
             "    if value > hi:\n        return \"more\"\n    if value < lo:\n        return \"less\"",
             "    if value > hi:\n        return \"less\"\n    if value < lo:\n        return \"more\"",
             ("tests/test_sensor.py",),
             "quantisation swaps more and less"),
    Mutation("product-no-collapse", "product", "prolog/product.pl",
             "        ( F1 == msl ; P1 == msl )\n", "        ( F1 == msl , P1 == msl )\n",
             _plunit("product"),
             "new product stops collapsing a pair with one msl to [msl,msl]"),
    # ---- more of our own
    Mutation("fsa-msl-swap", "fsa", "prolog/fsa_construct.pl",
             "reads(m, more).\nreads(s, suit).\nreads(l, less).",
             "reads(m, less).\nreads(s, suit).\nreads(l, more).",
             _plunit("fsa"),
             "from msl, more and less lead to the wrong known state"),
    Mutation("fsa-l-suit-stays", "fsa", "prolog/fsa_construct.pl",
             "rank(l, 1).", "rank(l, 2).",
             _plunit("fsa"),
             "l ranks as s: a _to_s primitive holds where the quantity is too little"),
    Mutation("fsa-output-to-s", "fsa", "prolog/fsa_construct.pl",
             "order_output(>, down).\norder_output(=, hold).\norder_output(<, up).",
             "order_output(>, up).\norder_output(=, hold).\norder_output(<, down).",
             _plunit("fsa"),
             "a _to_s primitive drives the wrong way"),
    Mutation("product-output-swap", "product", "prolog/product.pl",
             "    fsa_output(Variant, ForcePrim, F, FO),\n    fsa_output(Variant, PosPrim, P, PO).",
             "    fsa_output(Variant, ForcePrim, P, FO),\n    fsa_output(Variant, PosPrim, F, PO).",
             _plunit("product", "executor"),
             "a control skill's outputs are taken at the other component's state"),
    Mutation("product-diagonal-inputs", "product", "prolog/product.pl",
             "findall(in(F,P), ( fsa_input(F), fsa_input(P) ), DirInputs)",
             "findall(in(F,F), fsa_input(F), DirInputs)",
             _plunit("product"),
             "reachability explores only equal force/position inputs"),
    Mutation("exec-goal-last-alt", "executor", "prolog/executor.pl",
             "goal_holds(Goal, States) :-\n    member(Alt, Goal),",
             "goal_holds(Goal, States) :-\n    last(Goal, Alt),",
             _plunit("executor"),
             "a skill goal checks only its last alternative"),
    Mutation("exec-no-hold", "executor", "prolog/executor.pl",
             "            Commands = [AdjCmd|Held]",
             "            Held = _, Commands = [AdjCmd]",
             _plunit("executor"),
             "during an adjustment the other directions get no hold command"),
    Mutation("exec-adjust-one-dir", "executor", "prolog/executor.pl",
             "    ->  (   Dirs = [_, _|_]\n", "    ->  (   Dirs = [_|_]\n",
             _plunit("executor"),
             "a one-direction stage that fails is adjusted instead of failing (touched short)"),
    Mutation("exec-adjuster-order", "executor", "prolog/executor.pl",
             "    adjustment_skills(Names),\n    member(Name/1, Names),",
             "    adjustment_skills(Names0),\n    reverse(Names0, Names),\n    member(Name/1, Names),",
             _plunit("executor"),
             "adjustment skills tried in the wrong order (touch_to before approach_to)"),
    Mutation("kb-bottom-band", "knowledge base", "prolog/knowledge_base.pl",
             "    Lo is -(D + B),\n    Hi is -(D - B).",
             "    Lo is -(D + B),\n    Hi is -(D - 2 * B).",
             _plunit("knowledge_base"),
             "the hole-bottom range is lopsided (twice the band above the bottom)"),
    Mutation("kb-band-default", "knowledge base", "prolog/knowledge_base.pl",
             "param_default(bottom_band_mm,      0.5,", "param_default(bottom_band_mm,      1.5,",
             _plunit("knowledge_base"),
             "the default bottom band is three times too wide"),
    Mutation("sensor-dropout-limit", "sensor", "crs_py/sensor.py",
             "if self._dropouts > self._max_dropouts:", "if self._dropouts > self._max_dropouts + 1:",
             ("tests/test_sensor.py", "tests/test_scripted.py", "-k", "dropout"),
             "the sensor tolerates one dropout more than max_dropout_ticks"),
    Mutation("robot-no-backoff", "robot", "crs_py/robot.py",
             "self.p_cmd_T = self.p_cmd_T + n * back", "self.p_cmd_T = self.p_cmd_T - n * back",
             ("tests/test_robot.py", "-k", "spike"),
             "a force-limit stop moves on into the contact instead of backing off"),
    Mutation("robot-no-contact-cap", "robot", "crs_py/robot.py",
             "        if into <= self.contact_speed:\n            return v_T\n",
             "        if into <= 10 * self.contact_speed:\n            return v_T\n",
             ("tests/test_robot.py", "-k", "caps"),
             "in contact the speed into the obstacle is capped ten times too high"),
    Mutation("robot-force-up", "robot", "crs_py/robot.py",
             "            return -min(max(self.admittance * (mid - force_n), slowest), fastest)",
             "            return min(max(self.admittance * (mid - force_n), slowest), fastest)",
             ("tests/test_robot.py", "-k", "force_mode"),
             "force mode up moves away from the obstacle"),
    Mutation("sched-time-limit", "scheduler", "crs_py/scheduler.py",
             "if t_s - proc.t_start_s > proc.limit_s:",
             "if t_s - proc.t_start_s > 2 * proc.limit_s:",
             ("tests/test_crs_run.py", "-k", "time_limit"),
             "process time limits are enforced at twice their value"),
    Mutation("sched-limit-by-functor", "scheduler", "crs_py/scheduler.py",
             "for key in (name, functor):", "for key in (name,):",
             ("tests/test_crs_run.py", "-k", "process_time_limit"),
             "a time limit given for a control skill's name (touch_to) is ignored"),
    Mutation("cli-exit-status", "cli", "crs_py/cli/run_cmd.py",
             "return 0 if result.success else 1", "return 0",
             ("tests/test_crs_run.py", "-k", "dropout"),
             "crs run exits 0 when the task failed"),
    Mutation("kb-butting-no-friction", "knowledge base", "prolog/knowledge_base.pl",
             "    Lo is max(Lo0, Mu*PHi + M),", "    Lo is max(Lo0, Mu*M),",
             _plunit("knowledge_base"),
             "the butting force is no longer lifted above sliding friction"),
    Mutation("sched-move-on-dropout", "scheduler", "crs_py/scheduler.py",
             "hold = not reading.valid or status != \"running\"",
             "hold = status != \"running\"",
             ("tests/test_crs_run.py", "-k", "dropout"),
             "on a sensor dropout tick the robot keeps moving instead of holding"),
    Mutation("sched-peak-force", "scheduler", "crs_py/scheduler.py",
             "if magnitude > self.peak_force_n:", "if magnitude > 0.0:",
             ("tests/test_crs_run.py", "-k", "demo"),
             "the reported peak force is the last reading, not the largest"),
    Mutation("exp-wilson", "experiment", "crs_py/experiment.py",
             'method="wilson"', 'method="exact"',
             ("tests/test_experiment_run.py", "-k", "wilson"),
             "the success-rate interval is Clopper-Pearson's, not the documented Wilson"),
    Mutation("exp-jobs-unpaired", "experiment", "crs_py/experiment.py",
             "Job(arm, point, seed, spec.overrides, spec.time_limit_s)",
             "Job(arm, point, seed + spec.arms.index(arm), spec.overrides, spec.time_limit_s)",
             ("tests/test_experiment_run.py", "-k", "paired_and_seed_major"),
             "each arm's trials get a shifted range of seeds (no longer paired)"),
    Mutation("exp-discordant-pairs", "experiment", "crs_py/experiment.py",
             'only_b = sum(1 for s in seeds if not by_arm[a][s]["success"] and by_arm[b][s]["success"])',
             'only_b = sum(1 for s in seeds if not by_arm[a][s]["success"] '
             'and not by_arm[b][s]["success"])',
             ("tests/test_experiment_run.py", "-k", "summarise"),
             "McNemar's discordant count only_b counts the pairs both arms failed"),
    Mutation("exp-resume-reruns", "experiment", "crs_py/experiment.py",
             "todo = [j for j in jobs if j.key not in records]", "todo = list(jobs)",
             ("tests/test_experiment_run.py", "-k", "resumes"),
             "a rerun repeats the trials already in results.jsonl"),
    Mutation("exp-bench-fixture-points", "experiment", "benchmarks/experiment.py",
             'points = tuple(",".join(f"{v:g}" for v in FIXTURES[f]) for f in fixtures)',
             'points = tuple(",".join(f"{v:g}" for v in FIXTURES["upright"]) for f in fixtures)',
             ("tests/test_experiment.py", "-k", "spec_pairs"),
             "benchmarks/experiment.py: every fixture asked for runs upright"),
)


@dataclass
class Outcome:
    """What one mutation did."""

    mutation: Mutation
    result: str  # caught | survived | timeout | not applicable | baseline failed
    seconds: float = 0.0
    detail: str = ""
    caught_by: list[str] = field(default_factory=list)


def make_copy(root: Path) -> Path:
    """Copy the repository's sources to ``root/repo``; the copy imports itself first."""
    copy = root / "repo"
    copy.mkdir()
    for name in COPIED:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, copy / name, ignore=IGNORED, symlinks=True)
        elif src.exists():
            shutil.copy2(src, copy / name)
    # The checkout's editable install maps the package data crs_py.prolog to
    # prolog/; in the copy a link does it, found before the install's mapping.
    (copy / "crs_py" / "prolog").symlink_to(Path("..") / "prolog")
    return copy


def child_env(copy: Path) -> dict[str, str]:
    """The environment of a pytest run in the copy: the copy's packages first."""
    env = {k: v for k, v in os.environ.items() if k != "CRS_PROLOG_DIR"}
    env["PYTHONPATH"] = os.pathsep.join([str(copy), str(copy / "sim")])
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["PYTHONUNBUFFERED"] = "1"
    return env


def check_copy(copy: Path) -> None:
    """Fail loudly if the copy would import the checkout instead of itself."""
    probe = ("import crs_py, crs_sim; from crs_py.session import library_dir;"
             "print(crs_py.__file__); print(crs_sim.__file__); print(library_dir())")
    out = subprocess.run([sys.executable, "-c", probe], cwd=copy, env=child_env(copy),
                         capture_output=True, text=True, timeout=60)
    lines = out.stdout.split()
    if out.returncode != 0 or len(lines) != 3 or not all(ln.startswith(str(copy)) for ln in lines):
        raise SystemExit(f"mutation: the copy does not import itself:\n{out.stdout}{out.stderr}")


def run_tests(copy: Path, tests: Sequence[str], timeout_s: float) -> tuple[str, float, str]:
    """Run ``pytest -x`` on ``tests`` in the copy: (passed|failed|timeout|error, seconds, tail)."""
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
           *tests]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=copy, env=child_env(copy), capture_output=True, text=True,
                              timeout=timeout_s, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return "timeout", time.perf_counter() - t0, ""
    seconds = time.perf_counter() - t0
    tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-12:])
    if proc.returncode == 0:
        return "passed", seconds, tail
    if proc.returncode in (1, 2):  # tests failed / collection or import error
        return "failed", seconds, tail
    return "error", seconds, tail


def failed_tests(tail: str) -> list[str]:
    """The ``FAILED node`` lines of pytest's summary."""
    return [ln.split()[1] for ln in tail.splitlines() if ln.startswith("FAILED ") and len(ln.split()) > 1]


def run_all(mutations: Sequence[Mutation], timeout_s: float, baseline: bool,
            echo: bool = True) -> list[Outcome]:
    """Apply each mutation to a fresh state of one scratch copy and run its tests."""
    outcomes: list[Outcome] = []
    with tempfile.TemporaryDirectory(prefix="crs-mutation-") as tmp:
        copy = make_copy(Path(tmp))
        check_copy(copy)
        baseline_ok: dict[tuple[str, ...], bool] = {}
        for m in mutations:
            target = copy / m.path
            original = target.read_text(encoding="utf-8") if target.exists() else ""
            count = original.count(m.snippet)
            if count != 1:
                why = "snippet not found" if count == 0 else f"snippet found {count} times"
                outcomes.append(Outcome(m, "not applicable", detail=why))
                _echo(echo, outcomes[-1])
                continue
            if baseline and m.tests not in baseline_ok:
                status, _, tail = run_tests(copy, m.tests, timeout_s)
                baseline_ok[m.tests] = status == "passed"
                if status != "passed" and echo:
                    print(f"  baseline of {' '.join(m.tests)} {status}:\n{tail}", file=sys.stderr)
            if baseline and not baseline_ok[m.tests]:
                outcomes.append(Outcome(m, "baseline failed", detail="the unmutated tests fail"))
                _echo(echo, outcomes[-1])
                continue
            target.write_text(original.replace(m.snippet, m.replacement), encoding="utf-8")
            try:
                status, seconds, tail = run_tests(copy, m.tests, timeout_s)
            finally:
                target.write_text(original, encoding="utf-8")
            result = {"failed": "caught", "passed": "survived", "timeout": "timeout"}.get(status, "error")
            outcomes.append(Outcome(m, result, seconds, tail if result == "error" else "",
                                    failed_tests(tail)))
            _echo(echo, outcomes[-1])
    return outcomes


def _echo(echo: bool, o: Outcome) -> None:
    if echo:
        print(f"  {o.mutation.id:26s} {o.result:15s} {o.seconds:6.1f} s", file=sys.stderr, flush=True)


def score(outcomes: Sequence[Outcome]) -> tuple[int, int]:
    """(caught, applicable): a time-out counts as caught, not applicable is left out."""
    applicable = [o for o in outcomes if o.result != "not applicable"]
    caught = [o for o in applicable if o.result in ("caught", "timeout")]
    return len(caught), len(applicable)


def format_table(outcomes: Sequence[Outcome]) -> str:
    """The table of outcomes and the score."""
    lines = [f"{'mutation':26s} {'area':15s} {'result':15s} {'time':>7s}  bug",
             "-" * 110]
    for o in outcomes:
        m = o.mutation
        lines.append(f"{m.id:26s} {m.area:15s} {o.result:15s} {o.seconds:6.1f}s  {m.what}")
        if o.detail:
            lines.append(f"{'':26s} {o.detail}")
    caught, applicable = score(outcomes)
    na = sum(o.result == "not applicable" for o in outcomes)
    pct = 100.0 * caught / applicable if applicable else 0.0
    lines.append("-" * 110)
    lines.append(f"mutation score: {caught}/{applicable} caught = {pct:.1f}%"
                 f" ({na} not applicable)")
    return "\n".join(lines)


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("--only", default="", help="comma-separated mutation ids")
    parser.add_argument("--timeout", type=float, default=300.0, metavar="S",
                        help="time-out of one pytest run, s (default 300)")
    parser.add_argument("--no-baseline", action="store_true",
                        help="skip running each test selection on the unmutated copy first")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    args = parser.parse_args(argv)
    known = {m.id: m for m in MUTATIONS}
    if len(known) != len(MUTATIONS):
        print("mutation: error: duplicate mutation ids", file=sys.stderr)
        return 2
    wanted = [i for i in args.only.split(",") if i]
    unknown = [i for i in wanted if i not in known]
    if unknown:
        print(f"mutation: error: --only: unknown {unknown} (see --list)", file=sys.stderr)
        return 2
    if not args.timeout > 0:
        print(f"mutation: error: --timeout must be > 0, got {args.timeout}", file=sys.stderr)
        return 2
    chosen = [known[i] for i in wanted] if wanted else list(MUTATIONS)
    # A SIGTERM (kill PID) ends the run like Ctrl-C: the scratch copy is removed.
    signal.signal(signal.SIGTERM, _terminate)
    if args.list:
        for m in chosen:
            print(f"{m.id:26s} {m.area:15s} {m.path:28s} {m.what}")
        return 0
    outcomes = run_all(chosen, args.timeout, baseline=not args.no_baseline, echo=not args.json)
    caught, applicable = score(outcomes)
    if args.json:
        print(json.dumps({
            "caught": caught, "applicable": applicable,
            "score": round(caught / applicable, 4) if applicable else None,
            "mutations": [{"id": o.mutation.id, "area": o.mutation.area, "path": o.mutation.path,
                           "result": o.result, "seconds": round(o.seconds, 2),
                           "caught_by": o.caught_by, "what": o.mutation.what, "detail": o.detail}
                          for o in outcomes]}))
    else:
        print(format_table(outcomes))
    bad = [o for o in outcomes if o.result in ("survived", "baseline failed", "error")]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
