"""Graphviz pictures and text summaries of automata (``crs fsa show|stats``).

The dot text is built with the ``graphviz`` package (quoting and escaping
are its job); :func:`render` runs Graphviz's ``dot`` on it with a timeout.

The input is the decoded JSON of ``crs_fsa_json/3`` (see
:meth:`crs_py.session.Session.fsa`): ``states`` (count), ``state_list``,
``transitions`` (list of {from, input, to, output}), ``initial``,
``success``, ``fail`` and descriptive fields. States, inputs and outputs are
structured: atoms (``"msl"``) or nested lists (``["l", "m"]`` for ``[F,P]``,
``[["l", "m"], ["s", "s"]]`` for a product state); they are drawn as
Prolog-style text (:func:`label`) and grouped by their structure, never by
parsing that text.

The picture follows the paper's Fig. 3(b), 5 and 6: states are circles
named by their state (``[Force, Position]`` for a control skill), edges are
labelled ``input/output``, the start state (``msl``, ``[msl,msl]``) gets an
arrow from a start point, the initial set a bold blue fill, success states
are double green circles, fail states red, and a legend explains the marks
that apply. A skill or task is drawn as its stage graph instead
(:func:`stage_graph_dot`): one box per stage, with switch, goal, adjust
and fail edges between them.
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
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from crs_py.errors import CrsError, ParameterError

if TYPE_CHECKING:
    import graphviz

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


def _state_values(fsa: Mapping[str, Any]) -> dict[str, Any]:
    """Every state, listed or met in a transition, in order: its label -> its value."""
    values: dict[str, Any] = {}
    listed = fsa.get("state_list")
    if isinstance(listed, list):
        for s in listed:
            values.setdefault(label(s), s)
    for tr in _transitions(fsa):
        for key in ("from", "to"):
            values.setdefault(label(tr[key]), tr[key])
    return values


def _states(fsa: Mapping[str, Any]) -> list[str]:
    """The labels of every state (see :func:`_state_values`)."""
    return list(_state_values(fsa))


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


def _t(text: str) -> str:
    """Text for a Graphviz attribute: backslashes doubled, newlines as dot's ``\\n``.

    The ``graphviz`` package quotes the value and escapes its quotes; the
    text is never taken for an HTML label.
    """
    import graphviz  # here, not at the top: 20 ms that only the diagrams need

    escaped: str = graphviz.nohtml(text.replace("\\", "\\\\").replace("\n", "\\n"))
    return escaped


def _html(rows: Sequence[str]) -> str:
    """An HTML-like Graphviz label: the table made of ``rows``."""
    return "<" + "".join(rows) + ">"


def to_dot(fsa: Mapping[str, Any], collapse: bool | None = None) -> str:
    """The automaton as Graphviz dot text (built with the ``graphviz`` package).

    Args:
        fsa: The decoded JSON of ``crs_fsa_json/3``.
        collapse: Collapse edges (count labels, no self-loops, clusters);
            default: when the automaton has more than :data:`BIG_STATES`
            states.
    """
    values = _state_values(fsa)
    states = list(values)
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
    groups = _clusters(values) if big else {}
    directions = fsa.get("directions")
    dirs = [str(d) for d in directions] if isinstance(directions, list) else []
    graph_attr = {"rankdir": "TB" if groups else "LR", "fontname": "Helvetica",
                  "label": _t(title), "labelloc": "t"}
    node_attr = {"shape": "circle", "fontname": "Helvetica", "style": "filled",
                 "fillcolor": "white"}
    if big:
        graph_attr |= {"nodesep": "0.15", "ranksep": "0.5"}
        node_attr |= {"fontsize": "10", "width": "0.5"}
    import graphviz

    g = graphviz.Digraph("fsa", graph_attr=graph_attr, node_attr=node_attr,
                         edge_attr={"fontname": "Helvetica", "fontsize": "9" if big else "10"})

    def node(into: graphviz.Digraph, name: str, shown: str | None = None) -> None:
        attrs: dict[str, str] = {}
        if name in success and name in fail:
            attrs["fillcolor"] = _BOTH_FILL
        elif name in success:
            attrs |= {"shape": "doublecircle", "fillcolor": _SUCCESS_FILL}
        elif name in fail:
            attrs |= {"fillcolor": _FAIL_FILL, "color": "red"}
        elif name in initial:
            attrs["fillcolor"] = _INITIAL_FILL
        if name in initial:
            attrs["penwidth"] = "2"
        into.node(ids[name], label=_t(shown if shown is not None else name), **attrs)

    if groups:
        # One box per state of the first direction, its members in one row
        # labelled by the other directions' states; boxes stacked in order.
        g.attr(compound="true")
        first = dirs[0] if dirs else "first direction"
        for i, (key, members) in enumerate(groups.items()):
            with g.subgraph(name=f"cluster_{i}") as box:
                box.attr(label=_t(f"{first} = {key}"), style="rounded", color="gray")
                box.attr(rank="same")
                for m in members:
                    node(box, m, _rest(values[m]))
        anchors = [members[0] for members in groups.values()]
        for a, b in zip(anchors, anchors[1:]):
            g.edge(ids[a], ids[b], style="invis")
    else:
        for name in states:
            node(g, name)

    start = _start_state(values)
    if start is not None:
        g.node("start", label="", shape="point", width="0.12", fillcolor="black")
        g.edge("start", ids[start], label="start", penwidth="2")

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
            g.edge(ids[src], ids[dst], label=_t(text))
        else:
            g.edge(ids[src], ids[dst], label=_t(_edge_text(labels)))
    if groups:
        # One edge per pair of clusters, drawn box to box (compound edges).
        names = list(groups)
        for (a, b), count in between.items():
            g.edge(ids[groups[a][0]], ids[groups[b][0]], label=_t(f"×{count}"),
                   ltail=f"cluster_{names.index(a)}", lhead=f"cluster_{names.index(b)}",
                   constraint="false")

    pairs = any(isinstance(v, (list, tuple)) for v in values.values())
    legend = [
        "<TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"4\">",
        "<TR><TD COLSPAN=\"2\"><B>legend</B></TD></TR>",
    ]
    if pairs:
        legend.append("<TR><TD>[F,P]</TD><TD>state: [Force, Position]"
                      + (" per direction" if dirs and len(dirs) > 1 else "")
                      + ",<BR/>each more (m), suit (s) or less (l)</TD></TR>")
    if start is not None:
        legend.append(f"<TR><TD>arrow from ●</TD><TD>start state {start}<BR/>(not yet known)</TD></TR>")
    if initial:
        legend.append(f"<TR><TD BGCOLOR=\"{_INITIAL_FILL}\">bold</TD>"
                      "<TD>initial set (entered from the previous stage)</TD></TR>")
    if success:
        legend.append(f"<TR><TD BGCOLOR=\"{_SUCCESS_FILL}\">double circle</TD><TD>success</TD></TR>")
    if fail:
        legend.append(f"<TR><TD BGCOLOR=\"{_FAIL_FILL}\">red</TD><TD>fail</TD></TR>")
    if success & fail:
        legend.append(f"<TR><TD BGCOLOR=\"{_BOTH_FILL}\">yellow</TD><TD>success and fail</TD></TR>")
    legend.append("<TR><TD>edge label</TD><TD>input/output</TD></TR>")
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
    g.node("legend", label=_html(legend), shape="plaintext", style="")
    source: str = g.source
    return source


def _leaves(value: Any) -> list[Any]:
    """The atoms of a state, input or output, in order (``[[l,m],[s,s]]`` -> l, m, s, s)."""
    if isinstance(value, (list, tuple)):
        return [leaf for v in value for leaf in _leaves(v)]
    return [value]


def _start_state(values: Mapping[str, Any]) -> str | None:
    """The label of the start state: ``msl``, ``[msl,msl]`` or its product."""
    for name, value in values.items():
        leaves = _leaves(value)
        if leaves and all(leaf == "msl" for leaf in leaves):
            return name
    return None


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


def _rest(state: Any) -> str:
    """A product state without its first pair: ``[[l,m],[s,s]]`` -> ``[s,s]``.

    More pairs are shown comma-separated (``[s,s],[m,m]``).
    """
    rest = list(state[1:])
    return ",".join(label(r) for r in rest) or label(state)


def _is_product_state(value: Any) -> bool:
    """A state of a product across directions: a non-empty list of lists."""
    return (isinstance(value, (list, tuple)) and len(value) > 0
            and all(isinstance(v, (list, tuple)) for v in value))


def _clusters(values: Mapping[str, Any]) -> dict[str, list[str]]:
    """Group product states (label -> value) by the first direction's state.

    States of a product across directions are lists of per-direction
    ``[F,P]`` pairs, ``[["l", "m"], ["s", "s"]]``; the key of a group is the
    label of the first pair. Other automata are not grouped.
    """
    groups: dict[str, list[str]] = defaultdict(list)
    for name, value in values.items():
        if not _is_product_state(value):
            return {}
        groups[label(value[0])].append(name)
    return dict(groups) if len(groups) > 1 else {}


def format_of(path: "str | None", fmt: str | None) -> str:
    """The output format: ``fmt`` if given, else ``path``'s extension, else ``dot``.

    Raises:
        ParameterError: the extension is not one of :data:`FORMATS`.
    """
    if fmt is not None:
        return fmt
    if path is None:
        return "dot"
    ext = str(path).rpartition(".")[2].lower() if "." in str(path) else ""
    if ext == "gv":
        return "dot"
    if ext not in FORMATS:
        raise ParameterError("--output", f"{path}: cannot tell the format from the extension "
                             f"{'.' + ext if ext else '(none)'}; give --format "
                             f"{'|'.join(FORMATS)} or name the file .dot, .png or .svg")
    return ext


DOT_TIMEOUT_S = 20.0
"""How long ``dot`` may lay out a picture before :func:`render` gives up, s."""


def render(dot_text: str, fmt: str, timeout_s: float = DOT_TIMEOUT_S) -> bytes:
    """Render dot text with Graphviz.

    Args:
        dot_text: Graphviz source.
        fmt: ``"dot"`` (the text itself), ``"png"`` or ``"svg"``.
        timeout_s: Wall time ``dot`` may take, s.

    Raises:
        ParameterError: Unknown format.
        CrsError: ``dot`` is missing, fails or takes longer than ``timeout_s``.
    """
    if fmt not in FORMATS:
        raise ParameterError("format", f"{fmt!r} is not one of {', '.join(FORMATS)}")
    if fmt == "dot":
        return dot_text.encode()
    exe = shutil.which("dot")
    if exe is None:
        raise CrsError("Graphviz 'dot' is not on PATH (Debian: apt-get install graphviz)")
    try:
        proc = subprocess.run(
            [exe, f"-T{fmt}"], input=dot_text.encode(), capture_output=True,
            timeout=timeout_s, check=False,
        )
    except subprocess.TimeoutExpired:
        raise CrsError(f"Graphviz gave up: dot -T{fmt} did not finish in {timeout_s:g} s "
                       "(the picture is too big; try --collapse yes, the stage graph "
                       "without --full, or --format dot for the text)") from None
    if proc.returncode != 0:
        raise CrsError(f"dot -T{fmt} failed: {proc.stderr.decode(errors='replace').strip()}")
    return proc.stdout


# ------------------------------------------------------------ stage graphs

_SWITCH_COLOR = "#1f5fbf"
_ADJUST_COLOR = "#c77700"
_GOAL_COLOR = "#1b7f3b"
_FAIL_COLOR = "#c0392b"

#: The state every direction of a skill starts in (not yet known).
START_STATE = "[msl,msl]"


def graph_stages(graph: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    """Every stage of a stage graph as ``(skill name, stage)``, in run order."""
    return [(str(skill["name"]), stage)
            for skill in graph.get("skills", []) for stage in skill.get("stages", [])]


def _dir_sets(stage: Mapping[str, Any], key: str) -> str:
    """``d1 ∈ [l,s] [m,s]`` lines: the set ``key`` of each direction of a stage."""
    return "\n".join(f"{d['dir']} ∈ {_labels(d[key])}" for d in stage["directions"] if d[key])


def _goal_text(goal: Sequence[Sequence[Mapping[str, Any]]]) -> str:
    """A skill's goal: alternatives on their own lines, ``or`` between them."""
    alts = [", ".join(f"{i['dir']} ∈ {_labels(i['states'])}" for i in alt) for alt in goal]
    return "\nor ".join(alts)


def _labels(states: Sequence[Any]) -> str:
    """The labels of a set of states, space-separated: ``[l,s] [m,s]``."""
    return " ".join(label(s) for s in states)


def _unadjusted_fail(direction: Mapping[str, Any]) -> list[str]:
    """Labels of the fail states of a direction that no adjuster takes (first adjuster wins)."""
    taken: set[str] = set()
    for adj in direction.get("adjusters", []):
        taken |= {label(s) for s in adj["initial"]}
    return [label(s) for s in direction["fail"] if label(s) not in taken]


def stage_stats(graph: Mapping[str, Any]) -> dict[str, Any]:
    """The numbers ``crs fsa stats`` prints for a skill or task as a whole.

    Returns:
        ``name``, ``variant``, ``kind`` (``skill`` or ``task``), ``skills``
        (names), ``stages`` (count), ``largest_stage_states`` and per stage
        (``stage_list``) its ``skill``, ``stage`` label, ``states``,
        ``transitions``, ``directions`` and ``mode`` (per direction).
    """
    stages = graph_stages(graph)
    skills = [str(s["name"]) for s in graph.get("skills", [])]
    rows = [{"skill": skill, "stage": st["label"], "states": st["states"],
             "transitions": st["transitions"],
             "directions": [d["dir"] for d in st["directions"]],
             "mode": {d["dir"]: d["mode"] for d in st["directions"]}}
            for skill, st in stages]
    return {
        "name": graph.get("name"),
        "variant": graph.get("variant"),
        "kind": "skill" if len(skills) == 1 else "task",
        "skills": skills,
        "stages": len(rows),
        "largest_stage_states": max((r["states"] for r in rows), default=0),
        "start_state": START_STATE,
        "state_format": "[Force,Position] per direction",
        "stage_list": rows,
    }


def stage_stats_text(graph: Mapping[str, Any]) -> str:
    """A readable summary of :func:`stage_stats`: one line per stage."""
    s = stage_stats(graph)
    of = f" of {len(s['skills'])} skills" if s["kind"] == "task" else ""
    lines = [f"{s['name']} ({s['variant']}): {s['kind']}{of}, {s['stages']} stages; "
             f"every skill starts at {START_STATE} ([Force,Position])"]
    width = max(len(r["stage"]) for r in s["stage_list"]) if s["stage_list"] else 0
    skill = None
    for r in s["stage_list"]:
        if r["skill"] != skill:
            skill = r["skill"]
            lines.append(f"  {skill}")
        mode = ", ".join(f"{d} {m}" for d, m in r["mode"].items())
        lines.append(f"    {r['stage']:<{width}}  {r['states']:>4} states "
                     f"{r['transitions']:>5} transitions  ({mode})")
    return "\n".join(lines) + "\n"


def stage_graph_dot(graph: Mapping[str, Any]) -> str:
    """The stage graph of a skill or task as Graphviz dot text (built with ``graphviz``).

    Each skill is a box holding its stages (a control skill, or a product
    across directions), each labelled with its automaton's size and mode.
    Edges: *switch* to the next stage (labelled with that stage's initial
    set, the landmarks where the mode switches), *goal* to the skill's
    success, *adjust* to an adjustment control skill run in one direction
    alone and back, *fail* to the skill's failure (labelled with the fail
    states no adjustment takes). The legend explains the marks and that
    states are ``[Force, Position]``.

    Args:
        graph: The decoded JSON of ``crs_stage_graph_json/3``.
    """
    skills = list(graph.get("skills", []))
    title = (f"{graph.get('name', '?')} ({graph.get('variant', '?')}): "
             f"{len(skills)} skill{'s' if len(skills) != 1 else ''}, "
             f"{len(graph_stages(graph))} stages")
    import graphviz

    g = graphviz.Digraph(
        "stages",
        graph_attr={"rankdir": "LR", "fontname": "Helvetica", "label": _t(title), "labelloc": "t",
                    "nodesep": "0.35", "ranksep": "0.6", "newrank": "true"},
        node_attr={"fontname": "Helvetica", "fontsize": "11"},
        edge_attr={"fontname": "Helvetica", "fontsize": "9"},
    )
    g.node("start", label=_t("start\n" + START_STATE), shape="circle", width="0.9",
           fixedsize="true", style="filled", fillcolor=_INITIAL_FILL)
    prev_done: str | None = None
    for i, skill in enumerate(skills):
        stages = list(skill["stages"])
        sid = f"s{i}"
        with g.subgraph(name=f"cluster_{sid}") as box:
            box.attr(label=_t("skill " + str(skill["name"])), style="rounded", color="gray40")
            for k, st in enumerate(stages):
                mode = ", ".join(f"{d['dir']} {d['mode']}" for d in st["directions"])
                size = f"{st['states']} states, {st['transitions']} transitions"
                box.node(f"{sid}_{k}", label=_t(f"{st['label']}\n{mode}\n{size}"),
                         shape="box", style="rounded,filled", fillcolor="white")
                for d in st["directions"]:
                    for j, adj in enumerate(d.get("adjusters", [])):
                        box.node(f"{sid}_{k}_a{d['dir']}{j}",
                                 label=_t("adjust: " + adj["control_skill"]),
                                 shape="box", style="rounded,dashed", color=_ADJUST_COLOR)
            box.node(f"{sid}_ok", label=_t(f"{skill['name']} succeeds\n{_goal_text(skill['goal'])}"),
                     shape="box", style="rounded,filled,bold", fillcolor=_SUCCESS_FILL)
            box.node(f"{sid}_fail", label=_t(str(skill["name"]) + " fails"),
                     shape="octagon", style="filled", fillcolor=_FAIL_FILL)
        entry = "start" if prev_done is None else prev_done
        text = f"{START_STATE} in every direction" if prev_done is None else f"next skill\nfrom {START_STATE}"
        g.edge(entry, f"{sid}_0", label=_t(text))
        for k, st in enumerate(stages):
            node = f"{sid}_{k}"
            if k + 1 < len(stages):
                g.edge(node, f"{sid}_{k + 1}", label=_t("switch\n" + _dir_sets(stages[k + 1], "initial")),
                       color=_SWITCH_COLOR, fontcolor=_SWITCH_COLOR, penwidth="2")
            g.edge(node, f"{sid}_ok", label="goal", color=_GOAL_COLOR, fontcolor=_GOAL_COLOR)
            fails = [f"{d['dir']} ∈ {' '.join(_unadjusted_fail(d))}"
                     for d in st["directions"] if _unadjusted_fail(d)]
            if fails:
                g.edge(node, f"{sid}_fail", label=_t("fail\n" + "\n".join(fails)),
                       color=_FAIL_COLOR, fontcolor=_FAIL_COLOR, style="dashed")
            for d in st["directions"]:
                for j, adj in enumerate(d.get("adjusters", [])):
                    a = f"{node}_a{d['dir']}{j}"
                    g.edge(node, a, label=_t(f"adjust\n{d['dir']} ∈ {_labels(adj['initial'])}"),
                           color=_ADJUST_COLOR, fontcolor=_ADJUST_COLOR, style="dashed")
                    g.edge(a, node, label=_t(f"resume\n{d['dir']} ∈ {_labels(adj['success'])}"),
                           color=_ADJUST_COLOR, fontcolor=_ADJUST_COLOR, style="dashed",
                           constraint="false")
        prev_done = f"{sid}_ok"
    if prev_done is not None:
        g.node("done", label=_t(str(graph.get("name", "")) + "\ndone"),
               shape="doublecircle", style="filled", fillcolor=_SUCCESS_FILL)
        g.edge(prev_done, "done")
    legend = [
        "<TABLE BORDER=\"0\" CELLBORDER=\"1\" CELLSPACING=\"0\" CELLPADDING=\"4\">",
        "<TR><TD COLSPAN=\"2\"><B>legend</B></TD></TR>",
        "<TR><TD>[F,P]</TD><TD>state of one direction: [Force, Position],<BR/>"
        "each more (m), suit (s) or less (l)</TD></TR>",
        f"<TR><TD BGCOLOR=\"{_INITIAL_FILL}\">start {START_STATE}</TD>"
        "<TD>every skill starts with each direction not yet known</TD></TR>",
        "<TR><TD>box</TD><TD>stage: a control skill or a product across directions,<BR/>"
        "with its automaton's size and mode</TD></TR>",
        f"<TR><TD><FONT COLOR=\"{_SWITCH_COLOR}\">switch</FONT></TD>"
        "<TD>Final in the next stage's initial set: mode switch</TD></TR>",
        f"<TR><TD><FONT COLOR=\"{_GOAL_COLOR}\">goal</FONT></TD>"
        "<TD>Final in the skill's goal: the skill succeeds</TD></TR>",
    ]
    if any(d.get("adjusters") for _, st in graph_stages(graph) for d in st["directions"]):
        legend.append(f"<TR><TD><FONT COLOR=\"{_ADJUST_COLOR}\">adjust / resume</FONT></TD>"
                      "<TD>a failed direction runs that control skill alone,<BR/>"
                      "then the stage resumes</TD></TR>")
    legend.append(f"<TR><TD><FONT COLOR=\"{_FAIL_COLOR}\">fail</FONT></TD>"
                  "<TD>Final in a fail set no adjustment takes</TD></TR>")
    legend.append("</TABLE>")
    g.node("legend", label=_html(legend), shape="plaintext")
    source: str = g.source
    return source
