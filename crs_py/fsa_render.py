"""Graphviz pictures and text summaries of automata (``crs fsa show|stats``).

The input is the decoded JSON of ``crs_fsa_json/3`` (see
:meth:`crs_py.session.Session.fsa`): ``states`` (count), ``state_list``,
``transitions`` (list of {from, input, to, output}), ``initial``,
``success``, ``fail`` and descriptive fields. States, inputs and outputs may
be atoms (``"msl"``) or nested lists (``["l", "m"]`` for ``[F,P]``); both
are drawn as Prolog-style text.

The picture follows the paper's Fig. 3(b), 5 and 6: states are circles
named by their state, edges are labelled ``input/output``, initial states
are marked by an arrow from a start point and a blue fill, success states
are double green circles, fail states red, and a legend explains the marks.
Edges between the same two states are merged into one edge carrying all
their labels. For a big automaton (over :data:`BIG_STATES` states, e.g. the
100-state product of fit with 8100 transitions) the labels would swamp the
picture: self-loops are left out and merged edges carry only a count; a
product across directions is drawn as boxes, one per state of its first
direction, holding the product states, with one edge per pair of boxes (the
transitions inside a box, where only the other directions move, are
counted in the legend instead of drawn).
"""

from __future__ import annotations

import shutil
import subprocess
from collections import defaultdict
from typing import Any, Mapping, Sequence

from crs_py.errors import CrsError, ParameterError

BIG_STATES = 20
"""Above this many states, edges are collapsed (see the module docstring)."""

FORMATS = ("dot", "png", "svg")

_INITIAL_FILL = "#cfe2ff"
_SUCCESS_FILL = "#c7efcf"
_FAIL_FILL = "#f8c9c9"
_BOTH_FILL = "#fff0b3"


def label(value: Any) -> str:
    """Prolog-style text of a state, input or output: ``[l,m]``, ``msl``."""
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(label(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ",".join(f"{k}:{label(v)}" for k, v in value.items()) + "}"
    return str(value)


def _states(fsa: Mapping[str, Any]) -> list[str]:
    listed = fsa.get("state_list")
    names: list[str] = []
    if isinstance(listed, list):
        names = [label(s) for s in listed]
    for tr in _transitions(fsa):
        for key in ("from", "to"):
            name = label(tr[key])
            if name not in names:
                names.append(name)
    return names


def _transitions(fsa: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    raw = fsa.get("transitions", [])
    if not isinstance(raw, list):
        raise CrsError("automaton JSON: 'transitions' is not a list")
    for tr in raw:
        if not isinstance(tr, Mapping) or not {"from", "input", "to", "output"} <= set(tr):
            raise CrsError(f"automaton JSON: malformed transition {tr!r}")
    return raw


def _set(fsa: Mapping[str, Any], key: str) -> list[str]:
    """The labels of a state set (``initial``, ``success``, ``fail``)."""
    raw = fsa.get(key, [])
    if isinstance(raw, str):
        return [raw]
    if isinstance(raw, list):
        return [label(s) for s in raw]
    return []


def stats(fsa: Mapping[str, Any]) -> dict[str, Any]:
    """The numbers and sets ``crs fsa stats`` prints.

    Returns:
        ``name``, ``variant``, ``kind``, ``mode``, ``states`` (count),
        ``transitions`` (count), ``inputs`` (distinct count), ``initial``,
        ``success``, ``fail`` (lists of state labels), ``state_list``.
    """
    transitions = _transitions(fsa)
    states = fsa.get("states")
    state_names = _states(fsa)
    extra = {k: fsa[k] for k in ("process", "directions", "stages") if k in fsa}
    return {
        "name": fsa.get("name"),
        **extra,
        "variant": fsa.get("variant"),
        "kind": fsa.get("kind"),
        "mode": fsa.get("mode"),
        "states": states if isinstance(states, int) else len(state_names),
        "transitions": len(transitions),
        "inputs": len({label(t["input"]) for t in transitions}),
        "initial": _set(fsa, "initial"),
        "success": _set(fsa, "success"),
        "fail": _set(fsa, "fail"),
        "state_list": state_names,
    }


def stats_text(fsa: Mapping[str, Any]) -> str:
    """A readable summary of :func:`stats`."""
    s = stats(fsa)
    head = f"{s['name']} ({s['variant']})"
    if s["kind"]:
        head += f": {s['kind']}"
    mode = s["mode"]
    if isinstance(mode, Mapping):
        head += ", mode " + ", ".join(f"{d} {m}" for d, m in mode.items())
    elif mode:
        head += f", mode {mode}"
    if s.get("process") and s["process"] != s["name"]:
        head = f"{s['process']}: {head}"
    lines = [
        head,
        f"  states:      {s['states']}",
        f"  transitions: {s['transitions']} ({s['inputs']} inputs)",
        f"  initial:     {' '.join(s['initial']) or '-'}",
        f"  success:     {' '.join(s['success']) or '-'}",
        f"  fail:        {' '.join(s['fail']) or '-'}",
    ]
    if s.get("stages"):
        lines.append(f"  stages:      {' >> '.join(map(str, s['stages']))}")
    if len(s["state_list"]) <= BIG_STATES:
        lines.append(f"  state list:  {' '.join(s['state_list'])}")
    return "\n".join(lines) + "\n"


def _q(text: str) -> str:
    """A dot string literal; newlines in text become dot line breaks."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def to_dot(fsa: Mapping[str, Any], collapse: bool | None = None) -> str:
    """The automaton as Graphviz dot text.

    Args:
        fsa: The decoded JSON of ``crs_fsa_json/3``.
        collapse: Collapse edges (count labels, no self-loops, clusters);
            default: when the automaton has more than :data:`BIG_STATES`
            states.
    """
    states = _states(fsa)
    transitions = _transitions(fsa)
    initial = set(_set(fsa, "initial"))
    success = set(_set(fsa, "success"))
    fail = set(_set(fsa, "fail"))
    big = len(states) > BIG_STATES if collapse is None else collapse
    ids = {name: f"q{i}" for i, name in enumerate(states)}

    title = f"{fsa.get('name', '?')} ({fsa.get('variant', '?')})"
    if fsa.get("process") and fsa["process"] != fsa.get("name"):
        title = f"{fsa['process']}: {title}"
    mode = fsa.get("mode")
    if isinstance(mode, Mapping):
        title += "  mode: " + ", ".join(f"{d} {m}" for d, m in mode.items())
    elif mode:
        title += f"  mode: {mode}"
    title += f"  {len(states)} states, {len(transitions)} transitions"
    groups = _clusters(fsa, states) if big else {}
    directions = fsa.get("directions")
    dirs = [str(d) for d in directions] if isinstance(directions, list) else []
    out = [
        "digraph fsa {",
        f"  graph [rankdir={'TB' if groups else 'LR'}, fontname=Helvetica, "
        f"label={_q(title)}, labelloc=t"
        + (", nodesep=0.15, ranksep=0.5" if big else "") + "];",
        "  node [shape=circle, fontname=Helvetica, style=filled, fillcolor=white"
        + (", fontsize=10, width=0.5" if big else "") + "];",
        "  edge [fontname=Helvetica, fontsize=" + ("9" if big else "10") + "];",
    ]

    def node(name: str, shown: str | None = None) -> str:
        attrs = [f"label={_q(shown if shown is not None else name)}"]
        if name in success and name in fail:
            attrs.append(f"fillcolor={_q(_BOTH_FILL)}")
        elif name in success:
            attrs += ["shape=doublecircle", f"fillcolor={_q(_SUCCESS_FILL)}"]
        elif name in fail:
            attrs += [f"fillcolor={_q(_FAIL_FILL)}", "color=red"]
        elif name in initial:
            attrs.append(f"fillcolor={_q(_INITIAL_FILL)}")
        if name in initial:
            attrs.append("penwidth=2")
        return f"{ids[name]} [{', '.join(attrs)}];"

    if groups:
        # One box per state of the first direction, its members in one row
        # labelled by the other directions' states; boxes stacked in order.
        first = dirs[0] if dirs else "first direction"
        for i, (key, members) in enumerate(groups.items()):
            out.append(f"  subgraph cluster_{i} {{")
            out.append(f"    label={_q(f'{first} = {key}')}; style=rounded; color=gray;")
            out.append("    rank=same;")
            out += [f"    {node(m, _rest(m))}" for m in members]
            out.append("  }")
        anchors = [members[0] for members in groups.values()]
        out += [f"  {ids[a]} -> {ids[b]} [style=invis];" for a, b in zip(anchors, anchors[1:])]
    else:
        out += [f"  {node(name)}" for name in states]

    if initial:
        out.append("  start [shape=point, width=0.12, fillcolor=black, label=\"\"];")
        out += [f"  start -> {ids[s]};" for s in states if s in initial]

    merged: dict[tuple[str, str], list[str]] = defaultdict(list)
    for tr in transitions:
        merged[(label(tr["from"]), label(tr["to"]))].append(
            f"{label(tr['input'])}/{label(tr['output'])}"
        )
    loops = 0
    inside = 0
    cluster_of = {m: key for key, members in groups.items() for m in members}
    between: dict[tuple[str, str], int] = defaultdict(int)
    for (src, dst), labels in merged.items():
        if big and src == dst:
            loops += len(labels)
        elif groups:
            if cluster_of[src] == cluster_of[dst]:
                inside += len(labels)
            else:
                between[(cluster_of[src], cluster_of[dst])] += len(labels)
        elif big:
            text = f"×{len(labels)}" if len(labels) > 1 else labels[0]
            out.append(f"  {ids[src]} -> {ids[dst]} [label={_q(text)}];")
        else:
            out.append(f"  {ids[src]} -> {ids[dst]} [label={_q(_edge_text(labels))}];")
    if groups:
        # One edge per pair of clusters, drawn box to box (compound edges).
        names = list(groups)
        out.insert(1, "  compound=true;")
        for (a, b), count in between.items():
            src, dst = groups[a][0], groups[b][0]
            out.append(
                f"  {ids[src]} -> {ids[dst]} [ltail=cluster_{names.index(a)}, "
                f"lhead=cluster_{names.index(b)}, constraint=false, "
                f"label={_q(f'×{count}')}];"
            )

    legend = [
        "<TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"4\">",
        "<TR><TD COLSPAN=\"2\"><B>legend</B></TD></TR>",
        f"<TR><TD BGCOLOR=\"{_INITIAL_FILL}\">bold, arrow from ●</TD><TD>initial</TD></TR>",
        f"<TR><TD BGCOLOR=\"{_SUCCESS_FILL}\">double circle</TD><TD>success</TD></TR>",
        f"<TR><TD BGCOLOR=\"{_FAIL_FILL}\">red</TD><TD>fail</TD></TR>",
        "<TR><TD>edge label</TD><TD>input/output</TD></TR>",
    ]
    if big:
        legend.append(
            "<TR><TD>×k</TD><TD>k merged transitions</TD></TR>"
            f"<TR><TD>self-loops</TD><TD>{loops} not drawn</TD></TR>"
        )
    if groups:
        others = ", ".join(dirs[1:]) if len(dirs) > 1 else "other directions"
        legend.append(
            f"<TR><TD>box</TD><TD>{first} state; circles: {others}</TD></TR>"
            f"<TR><TD>inside a box</TD><TD>{inside} transitions not drawn</TD></TR>"
        )
    legend.append("</TABLE>")
    out.append(f"  legend [shape=plaintext, style=\"\", label=<{''.join(legend)}>];")
    out.append("}")
    return "\n".join(out) + "\n"


def _edge_text(labels: Sequence[str]) -> str:
    """Labels ``input/output`` of one edge, inputs grouped by their output."""
    by_output: dict[str, list[str]] = defaultdict(list)
    for text in labels:
        inp, _, outp = text.rpartition("/")
        by_output[outp].append(inp)
    lines = []
    for outp, inputs in by_output.items():
        rows = [" ".join(inputs[i : i + 3]) for i in range(0, len(inputs), 3)]
        lines.append("\n".join(rows) + f" /{outp}")
    return "\n".join(lines)


def _rest(state: str) -> str:
    """A product state without its first pair: ``[[l,m],[s,s]]`` -> ``[s,s]``."""
    rest = state[state.index("]") + 1 : -1].lstrip(",")
    return rest if rest.count("[") > 1 else rest or state


def _clusters(fsa: Mapping[str, Any], states: Sequence[str]) -> dict[str, list[str]]:
    """Group product states by the first direction's state.

    States of a product across directions are lists of per-direction
    ``[F,P]`` pairs, ``[[l,m],[s,s]]`` (as lists or as that text); the key of
    a group is the first pair. Other automata are not grouped.
    """
    groups: dict[str, list[str]] = defaultdict(list)
    for state in states:
        if not state.startswith("[[") or "]" not in state:
            return {}
        groups[state[1 : state.index("]") + 1]].append(state)
    return dict(groups) if len(groups) > 1 else {}


def render(dot_text: str, fmt: str) -> bytes:
    """Render dot text with Graphviz.

    Args:
        dot_text: Graphviz source.
        fmt: ``"dot"`` (the text itself), ``"png"`` or ``"svg"``.

    Raises:
        ParameterError: Unknown format.
        CrsError: ``dot`` is missing or fails.
    """
    if fmt not in FORMATS:
        raise ParameterError("format", f"{fmt!r} is not one of {', '.join(FORMATS)}")
    if fmt == "dot":
        return dot_text.encode()
    exe = shutil.which("dot")
    if exe is None:
        raise CrsError("Graphviz 'dot' is not on PATH (Debian: apt-get install graphviz)")
    proc = subprocess.run(
        [exe, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, timeout=60,
        check=False,
    )
    if proc.returncode != 0:
        raise CrsError(f"dot -T{fmt} failed: {proc.stderr.decode(errors='replace').strip()}")
    return proc.stdout
