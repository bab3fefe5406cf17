"""Scenario parameters of one peg-in-hole run, with their defaults in one place.

Every parameter has a default here and nowhere else: :data:`PARAMETERS` is
the one table (kind, unit, valid range, check, meaning, default); the
:class:`Scenario` fields, the knowledge base's defaults (the generated
``prolog/scenario_params.pl``, :func:`prolog_table`) and the CLI's ``--set``
help are made from it. Units are in the names
where they are not SI (``_mm``, ``_deg``); forces are in newtons, rates in hertz.
Frames: ``pos_error_mm`` is given along the task frame T (x = d1, the direction
from the hole toward the approach landmark; z = d2, the hole axis, out of the
hole), ``fixture_rpy_deg`` is the fixture's roll, pitch, yaw in the world W,
``approach_side`` the side of the hole, in T, that the shaft comes from
(``+x``, ``-x``, ``+y`` or ``-y``; the sliding direction is d1 for an x side,
d3 for a y side).

Parsing from ``--set key=value`` and from scenario files, and validation with
errors that name the key, live here too (see :func:`Scenario.from_overrides`
and :func:`Scenario.from_file`). Every way of building a :class:`Scenario`
(including the plain constructor and ``dataclasses.replace``) validates it, so
a scenario object that exists is a valid one.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from crs_py.errors import InputError, ParameterError

#: The force guard stops before its predicted force passes this fraction of
#: ``force_limit_n`` (see :mod:`crs_py.safety`).
STOP_FRACTION = 0.8
#: The guard's noise band, in standard deviations of ``noise_n`` per axis.
NOISE_Z = 3.0


@dataclass(frozen=True)
class ParamSpec:
    """What one scenario parameter is: its kind, unit, valid range and meaning.

    Attributes:
        kind: ``"float"``, ``"int"``, ``"vec3"`` (three floats) or
            ``"side"`` (one of :data:`APPROACH_SIDES`).
        unit: Unit of the value as written (``"mm"``, ``"N"``, ``"Hz"``, ``"1"``...).
        valid: Human-readable valid range, as the error messages and docs say it.
        check: Predicate on one (float) component; False means out of range.
        help: One-line meaning.
        default: The default value: the only place it is written (the
            :class:`Scenario` fields and the knowledge base's defaults,
            ``prolog/scenario_params.pl``, are made from it).
        kb: The knowledge base takes this parameter too (a part dimension,
            the friction, the approach side): the runtime hands the
            scenario's value to Prolog (:func:`crs_py.kb.apply_scenario`).
    """

    kind: str
    unit: str
    valid: str
    check: Callable[[float], bool]
    help: str
    default: Any = None
    kb: bool = False


#: The values of ``approach_side``: a side of the hole along T's x or y axis.
APPROACH_SIDES: tuple[str, ...] = ("+x", "-x", "+y", "-y")


def _positive(v: float) -> bool:
    return v > 0.0


def _non_negative(v: float) -> bool:
    return v >= 0.0


def _unit_interval(v: float) -> bool:
    return 0.0 <= v <= 1.0


def _any_finite(v: float) -> bool:
    return True


#: Every parameter's specification, in the dataclass's field order.
PARAMETERS: dict[str, ParamSpec] = {
    "clearance_mm": ParamSpec(
        "float", "mm", "> 0 and < peg_diameter_mm", _positive,
        "diametral clearance between shaft and hole",
        default=0.2, kb=True),
    "peg_diameter_mm": ParamSpec(
        "float", "mm", "> 0", _positive,
        "shaft diameter (side length for a square shaft)",
        default=10.0, kb=True),
    "chamfer_mm": ParamSpec(
        "float", "mm", ">= 0 and < peg_diameter_mm / 2", _non_negative,
        "chamfer width at the hole's mouth",
        default=1.0, kb=True),
    "hole_depth_mm": ParamSpec(
        "float", "mm", "> 0", _positive,
        "depth of the hole",
        default=15.0, kb=True),
    "pos_error_mm": ParamSpec(
        "vec3", "mm", "each >= 0", _non_negative,
        "half-widths (x, y, z in T) of the uniform error of part a's pose",
        default=(2.0, 0.5, 0.0), kb=True),
    "noise_n": ParamSpec(
        "float", "N", ">= 0", _non_negative,
        "standard deviation of the Gaussian force noise",
        default=0.2),
    "spike_rate": ParamSpec(
        "float", "1 (per tick)", "in [0, 1]", _unit_interval,
        "probability per control tick of a force spike",
        default=0.0),
    "dropout_rate": ParamSpec(
        "float", "1 (per tick)", "in [0, 1]", _unit_interval,
        "probability per control tick that the F/T sensor gives no reading",
        default=0.0),
    "pose_noise_mm": ParamSpec(
        "float", "mm", ">= 0", _non_negative,
        "standard deviation of the tool-pose reading noise",
        default=0.01),
    "fixture_rpy_deg": ParamSpec(
        "vec3", "deg", "each finite", _any_finite,
        "fixture orientation in W (roll, pitch, yaw)",
        default=(0.0, 0.0, 0.0)),
    "approach_side": ParamSpec(
        "side", "1", "one of +x, -x, +y, -y", _any_finite,
        "side of the hole (in T) the shaft approaches from",
        default="+x", kb=True),
    "friction": ParamSpec(
        "float", "1", ">= 0", _non_negative,
        "lateral friction coefficient of the contacts",
        default=0.3, kb=True),
    "force_limit_n": ParamSpec(
        "float", "N", "> 0", _positive,
        "hard limit on the true contact force; the force guard stops before it",
        default=40.0),
    "control_hz": ParamSpec(
        "float", "Hz", "> 0", _positive,
        "control rate",
        default=250.0),
    "physics_hz": ParamSpec(
        "float", "Hz", "> 0, an integer multiple of control_hz", _positive,
        "physics step rate",
        default=1000.0),
    "seed": ParamSpec(
        "int", "1", "integer in [0, 2**32 - 1]",
        lambda v: 0 <= v <= 2**32 - 1,
        "seed of every random draw of the run",
        default=0),
}


#: The knowledge base's type (``param_ok/3`` in ``prolog/knowledge_base.pl``) of
#: each ``(kind, check)`` a knowledge-base parameter may have.
_KB_TYPES: dict[tuple[str, Callable[[float], bool]], str] = {
    ("float", _positive): "positive",
    ("float", _non_negative): "nonneg",
    ("vec3", _non_negative): "triple",
    ("side", _any_finite): "side",
}

#: The Prolog file made from :data:`PARAMETERS` (``make prolog-params``).
PROLOG_TABLE = "scenario_params.pl"


def _prolog_value(value: Any) -> str:
    """A default as Prolog text (tuples become lists, strings quoted atoms)."""
    if isinstance(value, tuple):
        return "[" + ", ".join(_prolog_value(v) for v in value) + "]"
    if isinstance(value, str):
        return "'" + value.replace("\\", "\\\\").replace("'", "\\'") + "'"
    return repr(float(value))


def prolog_table() -> str:
    """The text of ``prolog/scenario_params.pl``: the knowledge base's defaults of
    the parameters it shares with the scenario, made from :data:`PARAMETERS`.

    The file is generated (``make prolog-params``) and committed, so a plain
    ``swipl`` session (no Python runtime) finds the same defaults; the test
    suite fails when it differs from this text.

    Raises:
        ValueError: A knowledge-base parameter whose kind and check have no
            knowledge-base type.
    """
    lines = [
        "% Generated from crs_py/scenario.py (PARAMETERS) by `make prolog-params`.",
        "% Do not edit: change the table there and regenerate.",
        "",
        ":- module(scenario_params,",
        "          [ scenario_param/3",
        "          ]).",
        "",
        "%!  scenario_param(?Key, ?Default, ?Type) is nondet.",
        "%",
        "%   The scenario's default of each parameter the knowledge base shares",
        "%   with it, and its knowledge-base type (see knowledge_base:param_ok/3).",
        "",
    ]
    for key, spec in PARAMETERS.items():
        if not spec.kb:
            continue
        kb_type = _KB_TYPES.get((spec.kind, spec.check))
        if kb_type is None:
            raise ValueError(f"parameter {key}: no knowledge-base type for kind {spec.kind!r}")
        lines.append(f"scenario_param({key}, {_prolog_value(spec.default)}, {kb_type}).")
    return "\n".join(lines) + "\n"


def set_help(prefix: str = "set a scenario parameter (tuples as a,b,c); repeatable") -> str:
    """The ``--set KEY=VALUE`` help of every command, its keys from :data:`PARAMETERS`."""
    return f"{prefix}; KEY one of {', '.join(PARAMETERS)} (see docs/scenarios.md)"


def _suggest(key: str) -> str:
    """The 'did you mean' tail of an unknown-key message ('' when nothing is close)."""
    close = difflib.get_close_matches(key, list(PARAMETERS), n=1, cutoff=0.5)
    return f"; did you mean {close[0]}?" if close else ""


def _unknown_key_error(key: str) -> ParameterError:
    return ParameterError(
        key, f"unknown parameter{_suggest(key)} (known: {', '.join(PARAMETERS)})")


def _as_float(key: str, value: Any) -> float:
    """One finite float from a number or a numeric string; ParameterError otherwise."""
    if isinstance(value, bool):
        raise ParameterError(key, f"expected a number, got boolean {value!r}")
    if isinstance(value, (int, float)):
        out = float(value)
    elif isinstance(value, str):
        try:
            out = float(value.strip())
        except ValueError:
            raise ParameterError(key, f"expected a number, got {value!r}") from None
    else:
        raise ParameterError(
            key, f"expected a number, got {type(value).__name__} {value!r}")
    if not math.isfinite(out):
        raise ParameterError(key, f"must be finite, got {value!r}")
    return out


def _as_int(key: str, value: Any) -> int:
    """One integer from an int, an integral float or a numeric string."""
    if isinstance(value, bool):
        raise ParameterError(key, f"expected an integer, got boolean {value!r}")
    if isinstance(value, int):
        return value
    if isinstance(value, str):
        text = value.strip()
        try:
            return int(text, 0)
        except ValueError:
            raise ParameterError(key, f"expected an integer, got {value!r}") from None
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)
    raise ParameterError(key, f"expected an integer, got {value!r}")


def _as_vec3(key: str, value: Any) -> tuple[float, float, float]:
    """Three floats from a sequence or a ``"a,b,c"`` string (brackets allowed)."""
    if isinstance(value, str):
        text = value.strip()
        if text[:1] in "([" and text[-1:] in ")]":
            text = text[1:-1]
        items: list[Any] = [s for s in text.split(",")]
    elif isinstance(value, (list, tuple)):
        items = list(value)
    else:
        raise ParameterError(
            key, f"expected three numbers 'x,y,z', got {type(value).__name__} {value!r}")
    if len(items) != 3:
        raise ParameterError(
            key, f"expected three numbers 'x,y,z', got {len(items)}: {value!r}")
    x, y, z = (_as_float(key, item) for item in items)
    return (x, y, z)


def _as_side(key: str, value: Any) -> str:
    """An approach side (``+x``, ``-x``, ``+y``, ``-y``; ``x`` alone means ``+x``)."""
    if not isinstance(value, str):
        raise ParameterError(
            key, f"expected one of {', '.join(APPROACH_SIDES)}, got {type(value).__name__} {value!r}")
    text = value.strip().lower()
    if text in ("x", "y"):
        text = "+" + text
    if text not in APPROACH_SIDES:
        raise ParameterError(key, f"expected one of {', '.join(APPROACH_SIDES)}, got {value!r}")
    return text


def _coerce(key: str, value: Any) -> Any:
    """The value converted to the parameter's kind, or ParameterError."""
    spec = PARAMETERS.get(key)
    if spec is None:
        raise _unknown_key_error(key)
    if spec.kind == "side":
        return _as_side(key, value)
    if spec.kind == "float":
        return _as_float(key, value)
    if spec.kind == "int":
        return _as_int(key, value)
    return _as_vec3(key, value)


@dataclass(frozen=True)
class Scenario:
    """One run's parameters (immutable; derive variants with ``dataclasses.replace``).

    Construction validates (see :meth:`validate`) and normalises the values:
    integers become floats where a float is meant, lists become tuples.

    Attributes:
        clearance_mm: Diametral clearance between shaft and hole.
        peg_diameter_mm: Shaft diameter (side length for a square shaft).
        chamfer_mm: Chamfer width at the hole's mouth.
        hole_depth_mm: Depth of the hole.
        pos_error_mm: Half-widths (x, y, z in T) of the uniform error of part a's pose.
        noise_n: Standard deviation of the Gaussian force noise, N.
        spike_rate: Probability per tick of a force spike.
        dropout_rate: Probability per tick that the F/T sensor gives no reading.
        pose_noise_mm: Standard deviation of the tool-pose reading noise.
        fixture_rpy_deg: Fixture orientation in W (roll, pitch, yaw).
        approach_side: Side of the hole, in T, the shaft approaches from.
        friction: Lateral friction coefficient of the contacts.
        force_limit_n: Hard force limit; the robot stops above it.
        control_hz: Control rate.
        physics_hz: Physics step rate (a multiple of ``control_hz``).
        seed: Seed of every random draw of the run.
    """

    clearance_mm: float = PARAMETERS["clearance_mm"].default
    peg_diameter_mm: float = PARAMETERS["peg_diameter_mm"].default
    chamfer_mm: float = PARAMETERS["chamfer_mm"].default
    hole_depth_mm: float = PARAMETERS["hole_depth_mm"].default
    pos_error_mm: tuple[float, float, float] = PARAMETERS["pos_error_mm"].default
    noise_n: float = PARAMETERS["noise_n"].default
    spike_rate: float = PARAMETERS["spike_rate"].default
    dropout_rate: float = PARAMETERS["dropout_rate"].default
    pose_noise_mm: float = PARAMETERS["pose_noise_mm"].default
    fixture_rpy_deg: tuple[float, float, float] = PARAMETERS["fixture_rpy_deg"].default
    approach_side: str = PARAMETERS["approach_side"].default
    friction: float = PARAMETERS["friction"].default
    force_limit_n: float = PARAMETERS["force_limit_n"].default
    control_hz: float = PARAMETERS["control_hz"].default
    physics_hz: float = PARAMETERS["physics_hz"].default
    seed: int = PARAMETERS["seed"].default

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _coerce(f.name, getattr(self, f.name)))
        self.validate()

    # ----------------------------------------------------------------- checks

    def validate(self) -> None:
        """Check every value's range and the relations between values.

        Raises:
            ParameterError: naming the first offending parameter and its valid range.
        """
        for key, spec in PARAMETERS.items():
            value = getattr(self, key)
            if spec.kind == "side":
                continue  # checked when coerced
            components = value if spec.kind == "vec3" else (value,)
            for component in components:
                if not spec.check(component):
                    raise ParameterError(key, f"must be {spec.valid}, got {value!r}")
        if self.clearance_mm >= self.peg_diameter_mm:
            raise ParameterError(
                "clearance_mm",
                f"must be < peg_diameter_mm ({self.peg_diameter_mm!r}), "
                f"got {self.clearance_mm!r}")
        if self.chamfer_mm >= self.peg_diameter_mm / 2.0:
            raise ParameterError(
                "chamfer_mm",
                f"must be < peg_diameter_mm / 2 ({self.peg_diameter_mm / 2.0!r}), "
                f"got {self.chamfer_mm!r}")
        ratio = self.physics_hz / self.control_hz
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise ParameterError(
                "physics_hz",
                f"must be an integer multiple of control_hz ({self.control_hz!r}), "
                f"got {self.physics_hz!r}")

        if self.dropout_rate >= 1.0:
            raise ParameterError(
                "dropout_rate", f"must be < 1 (every reading would be missing), got {self.dropout_rate!r}")
        guard_n = STOP_FRACTION * self.force_limit_n
        band_n = NOISE_Z * self.noise_n * math.sqrt(3.0)
        if band_n >= 0.5 * guard_n:
            raise ParameterError(
                "noise_n",
                f"{self.noise_n!r} N of noise hides up to {band_n:.2f} N ({NOISE_Z:g} sigma on three"
                f" axes), half or more of the force guard's {guard_n:.2f} N"
                f" ({STOP_FRACTION:g} x force_limit_n {self.force_limit_n!r} N):"
                f" lower noise_n or raise force_limit_n")

    def check_force_ranges(self, ranges: Iterable[tuple[str, float, float]]) -> None:
        """Refuse force ranges that reach the safety stop of this scenario's limit.

        The force guard stops the robot before its predicted force passes
        ``STOP_FRACTION * force_limit_n``, so a force-controlled stage whose
        range reaches that level could never be held there. Checked before the
        world is built.

        Args:
            ranges: ``(label, lo, hi)`` per force range used in force mode, N
                (the label names the skill, direction and range).

        Raises:
            ParameterError: naming ``force_limit_n`` and the first offending range.
        """
        stop_n = STOP_FRACTION * self.force_limit_n
        for label, lo, hi in ranges:
            if hi >= stop_n:
                raise ParameterError(
                    "force_limit_n",
                    f"{self.force_limit_n!r} N puts the safety stop at {stop_n:.1f} N"
                    f" ({STOP_FRACTION:g} x the limit), but the force range ({lo!r}, {hi!r}) N"
                    f" of {label} reaches it: raise force_limit_n above"
                    f" {hi / STOP_FRACTION:.1f} N or lower the range")

    @property
    def steps_per_tick(self) -> int:
        """Physics steps per control tick (``physics_hz / control_hz``)."""
        return int(round(self.physics_hz / self.control_hz))

    # ---------------------------------------------------------------- builders

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], base: Scenario | None = None,
                     source: str = "") -> Scenario:
        """A scenario from ``{key: value}``, over ``base`` (defaults when None).

        Args:
            values: Parameter names to values (numbers, strings or sequences).
            base: The scenario whose other values are kept.
            source: Where the values came from, appended to error messages.

        Raises:
            ParameterError: unknown key, bad type or out-of-range value.
        """
        base = base if base is not None else cls()
        try:
            changes = {key: _coerce(key, value) for key, value in values.items()}
            return dataclasses.replace(base, **changes)
        except ParameterError as exc:
            if source:
                raise ParameterError(exc.key, f"{_detail(exc)} (in {source})") from None
            raise

    @classmethod
    def from_overrides(cls, pairs: Iterable[str], base: Scenario | None = None) -> Scenario:
        """A scenario from ``key=value`` strings (``--set``), over ``base``.

        Tuples are written ``a,b,c`` (brackets optional). Later pairs win.

        Raises:
            ParameterError: a pair without ``=``, an unknown key, a bad value.
        """
        values: dict[str, Any] = {}
        for pair in pairs:
            key, sep, value = pair.partition("=")
            key = key.strip()
            if not sep or not key:
                raise ParameterError(
                    key or pair, f"expected key=value, got {pair!r}")
            if key not in PARAMETERS:
                raise _unknown_key_error(key)
            values[key] = value
        return cls.from_mapping(values, base)

    @classmethod
    def from_file(cls, path: str | Path, base: Scenario | None = None) -> Scenario:
        """A scenario from a TOML (or, by extension ``.json``, JSON) file.

        The file holds top-level ``key = value`` pairs (TOML arrays for the
        tuples); keys it leaves out keep ``base``'s (or the default) values.

        Raises:
            InputError: the file is missing, unreadable or not valid TOML/JSON
                (the message names the file and, where known, the line).
            ParameterError: a bad key or value (the message names the file and line).
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise InputError(f"{path}: cannot read scenario file: {exc.strerror or exc}") from None
        except UnicodeDecodeError as exc:
            raise InputError(f"{path}: scenario file is not UTF-8 text: {exc}") from None
        data: Any
        if path.suffix.lower() == ".json":
            try:
                data = json.loads(text)
            except json.JSONDecodeError as exc:
                raise InputError(
                    f"{path}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
        else:
            try:
                data = tomllib.loads(text)
            except tomllib.TOMLDecodeError as exc:
                msg = str(exc)
                m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
                where = f"{path}:{m.group(1)}:{m.group(2)}" if m else str(path)
                msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", msg)
                msg = re.sub(r"\s*\(at end of document\)", " at end of document", msg)
                raise InputError(f"{where}: invalid TOML: {msg}") from None
        if not isinstance(data, dict):
            raise InputError(f"{path}: a scenario file holds key/value pairs, "
                             f"got {type(data).__name__}")
        base = base if base is not None else cls()
        changes: dict[str, Any] = {}
        for key, value in data.items():
            try:
                changes[key] = _coerce(key, value)
            except ParameterError as exc:
                raise ParameterError(
                    key, f"{_detail(exc)} (in {_where(path, text, key)})") from None
        try:
            return dataclasses.replace(base, **changes)
        except ParameterError as exc:
            raise ParameterError(
                exc.key, f"{_detail(exc)} (in {_where(path, text, exc.key)})") from None

    # ---------------------------------------------------------------- output

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-ready dict (tuples become lists)."""
        out: dict[str, Any] = {}
        for key in PARAMETERS:
            value = getattr(self, key)
            out[key] = list(value) if isinstance(value, tuple) else value
        return out

    def to_toml(self) -> str:
        """The parameters as TOML text that :meth:`from_file` reads back."""
        lines = []
        for key, value in self.to_dict().items():
            if isinstance(value, list):
                text = "[" + ", ".join(repr(float(v)) for v in value) + "]"
            elif isinstance(value, str):
                text = json.dumps(value)
            else:
                text = repr(value)
            lines.append(f"{key} = {text}")
        return "\n".join(lines) + "\n"


def _detail(exc: ParameterError) -> str:
    """The detail part of a ParameterError's message (without 'parameter key: ')."""
    prefix = f"parameter {exc.key}: "
    msg = str(exc)
    return msg[len(prefix):] if msg.startswith(prefix) else msg


def _where(path: Path, text: str, key: str) -> str:
    """``file:line`` of the line that sets ``key`` in a TOML/JSON file (file alone if unseen)."""
    pattern = re.compile(rf'^\s*(?:"{re.escape(key)}"|{re.escape(key)})\s*[=:]')
    for number, line in enumerate(text.splitlines(), start=1):
        if pattern.match(line):
            return f"{path}:{number}"
    return str(path)
