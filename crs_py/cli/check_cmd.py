"""``crs check [FILES...]``: prove properties of a skill base before the robot moves.

Checks every primitive, control skill, product, skill and task of FILES (or,
with none, of the built-in skill base) against a qualitative model of the
physics (``docs/verification.md``): completeness, landmark sanity,
reachability, traps and concatenation contracts. Each finding names the
skill, the rule's file:line, the property and the shortest counterexample, a
dry-run script that ``dry_run/4`` replays. Exit status 0 when everything
holds, 1 with findings, 2 for bad input. ``--json`` prints one JSON object
with the list of findings.

A ``control_skill/5`` whose mode or sets name something that does not exist
is refused by the loader; ``crs check`` reports it as a ``landmarks`` finding
at its line and checks the rest of the file without that term.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path
from typing import Any

from crs_py.cli._intermixed import make_intermixed
from crs_py.cli._variant import add_variant_option
from crs_py.cli.jsonout import emit
from crs_py.errors import CrsError, InputError, SkillFileError
from crs_py.session import VARIANTS, Session

MODELS = ("robot", "ideal")
"""The models of the physics the checker knows (``docs/verification.md``)."""


def add_parser(sub: "argparse._SubParsersAction[Any]") -> None:
    """Register ``crs check``."""
    parser = sub.add_parser(
        "check", help="prove properties of a skill base before the robot moves",
        description="Check skills for completeness, landmarks, reachability, traps and "
                    "concatenation contracts under a qualitative model of the physics.",
    )
    make_intermixed(parser)
    parser.add_argument("files", metavar="FILES", nargs="*", type=Path,
                        help="skill files to check (default: the built-in skill base)")
    add_variant_option(parser, "automaton variant to check with (default new; all: every one)",
                       choices=(*VARIANTS, "all"), fsa_alias=False)
    parser.add_argument("--model", choices=MODELS, default="robot",
                        help="model of the physics (default robot: the Robot's contract)")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object with the findings")
    parser.add_argument("--trust", action="store_true",
                        help="consult FILES as SWI-Prolog does, running their directives "
                        "(only for your own code; default: safe loading, see docs/security.md)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``crs check``: print the findings; exit 0 if none, 1 with findings, 2 bad input."""
    variants = list(VARIANTS) if args.variant == "all" else [args.variant]
    try:
        findings, checked = check_files(list(args.files), variants, args.model, args.trust)
    except CrsError as exc:
        if not args.json:
            raise
        code = 2 if isinstance(exc, InputError) else 1
        error: dict[str, Any] = {"type": type(exc).__name__, "message": str(exc)}
        if isinstance(exc, SkillFileError):
            error.update(file=exc.file, line=exc.line)
        emit(args, {"error": error, "exit": code})
        return code
    status = 1 if findings else 0
    if args.json:
        emit(args, {
            "ok": not findings, "variants": variants, "model": args.model,
            "checked": checked, "findings": findings, "exit": status,
        })
    else:
        print(format_findings(findings, os.getcwd()), end="")
        verdict = "all properties hold" if not findings else f"{len(findings)} finding(s)"
        print(f"crs check: {verdict} ({checked} processes; variant "
              f"{', '.join(variants)}; model {args.model})")
    return status


def check_files(
    files: list[Path], variants: list[str], model: str, trusted: bool = False
) -> tuple[list[dict[str, Any]], int]:
    """Load ``files`` into a Session and check them with every variant.

    ``trusted`` consults them as trusted code (their directives run); by
    default they are loaded safely, as ``crs run`` does.

    Returns:
        The findings (each with ``variant`` added) and the number of
        processes checked per variant.

    Raises:
        SkillFileError: A file is missing or has an error that is not a
            refused ``control_skill/5`` term.
    """
    findings: list[dict[str, Any]] = []
    checked = 0
    with tempfile.TemporaryDirectory(prefix="crs-check-") as tmp, \
            Session(trusted=trusted) as session:
        renamed: dict[str, str] = {}
        lint: list[dict[str, Any]] = []
        exclude: list[str] = []
        for index, path in enumerate(files):
            try:
                session.consult(path)
            except SkillFileError as exc:
                problems = session.lint_landmarks(path) if Path(path).is_file() else []
                if not problems:
                    raise
                copy = Path(tmp) / str(index) / Path(path).name
                copy.parent.mkdir()
                copy.write_text(_blanked(Path(path).read_text(), problems))
                try:
                    session.consult(copy)
                except SkillFileError:
                    raise exc from None
                original = str(Path(path).resolve())
                renamed[str(copy.resolve())] = original
                for problem in problems:
                    exclude.append(f"{problem['name']}/{problem['arity']}")
                    lint.append({
                        "process": problem["head"], "skill": problem["head"],
                        "property": "landmarks", "file": original, "line": problem["line"],
                        "counterexample": [], "script": "[]", "loop_from": None,
                        "message": problem["message"],
                    })
        for variant in variants:
            report = session.check(variant, model, exclude)
            checked = int(report.get("checked", 0))
            for finding in lint + list(report.get("findings", [])):
                item = dict(finding, variant=variant)
                item["file"] = renamed.get(str(item.get("file")), item.get("file"))
                findings.append(item)
    return findings, checked


def _blanked(text: str, problems: list[dict[str, Any]]) -> str:
    """``text`` with each problem's term (and its full stop) blanked, lines kept."""
    chars = list(text)
    for problem in problems:
        start, end = int(problem["start"]), int(problem["end"])
        stop = text.find(".", end)
        end = len(text) if stop < 0 else stop + 1
        for i in range(start, min(end, len(chars))):
            if chars[i] != "\n":
                chars[i] = " "
    return "".join(chars)


def _shown(file: str, base: str | None) -> str:
    if base:
        try:
            rel = os.path.relpath(file, base)
            if not rel.startswith(".."):
                return rel
        except ValueError:
            pass
    return file


def format_script(ticks: list[dict[str, list[str]]], loop_from: int | None) -> str:
    """A counterexample as text: ``1 d2=less/more | 2 d2=less/suit ...``.

    Each tick gives, per direction, the force and the position reading.
    """
    parts = []
    for n, tick in enumerate(ticks, start=1):
        dirs = " ".join(f"{d}={v[0]}/{v[1]}" for d, v in sorted(tick.items()))
        mark = "loop: " if loop_from is not None and n == loop_from else ""
        parts.append(f"{mark}{n} {dirs}")
    return " | ".join(parts) if parts else "(none: the state at the start shows it)"


def format_findings(findings: list[dict[str, Any]], base: str | None = None) -> str:
    """The findings as text, two lines each: where and what, then the counterexample."""
    lines = []
    for f in findings:
        where = f"{_shown(str(f.get('file')), base)}:{f.get('line')}"
        lines.append(f"{where}: {f.get('skill')}: {f.get('property')} "
                     f"[{f.get('variant')}]: {f.get('message')}")
        lines.append("    counterexample (force/position per tick): "
                     + format_script(f.get("counterexample") or [], f.get("loop_from")))
        lines.append(f"    replay: dry_run({f.get('process')}, {f.get('variant')}, "
                     f"{f.get('script')}, Trace)")
    return "\n".join(lines) + ("\n" if lines else "")

