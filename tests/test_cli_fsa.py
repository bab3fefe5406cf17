"""``crs fsa stats|show`` through real processes, and the dot renderer.

The command tests run the installed ``crs`` script in child processes
against the real skill language. The renderer tests at the end feed
hand-written automata to ``crs_py.fsa_render`` to test its layout logic.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path
from typing import Any

import pytest

from crs_py import fsa_render
from crs_py.errors import ParameterError
from tests.helpers import crs


def stats(*args: str) -> dict[str, Any]:
    proc = crs("fsa", "stats", *args, "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert isinstance(out, dict)
    return out


# ------------------------------------------------------------ done-when


def test_approach_to_has_10_states_new_and_16_legacy() -> None:
    new = stats("approach_to")
    assert str(new["name"]).startswith("approach_to") and new["variant"] == "new"
    assert new["states"] == 10
    legacy = stats("approach_to", "--variant", "legacy")
    assert legacy["variant"] == "legacy" and legacy["states"] == 16


def test_fit_product_has_100_states() -> None:
    assert stats("fit(d1,d2)", "--full")["states"] == 100
    whole = stats("fit(d1,d2)")  # the skill as a whole: its two 100-state stages
    assert whole["kind"] == "skill" and whole["stages"] == 2
    assert [r["states"] for r in whole["stage_list"]] == [100, 100]


def test_primitive_and_text_output() -> None:
    prim = stats("position_to_s")
    assert prim["states"] == 4
    assert prim["transitions"] == 12
    proc = crs("fsa", "stats", "approach_to")
    assert proc.returncode == 0, proc.stderr
    assert re.search(r"states:\s+10\b", proc.stdout)
    assert "initial:" in proc.stdout and "fail:" in proc.stdout


def test_unknown_name_exits_2_naming_it() -> None:
    proc = crs("fsa", "stats", "fly_to(d1)", "--json")
    assert proc.returncode == 2
    assert "fly_to(d1)" in proc.stderr
    # --json: stdout holds only the error object (the one-object contract)
    error = json.loads(proc.stdout)
    assert error["exit"] == 2 and error["error"]["type"] == "UnknownSkillError"
    assert "fly_to(d1)" in error["error"]["message"]


def test_syntax_error_in_skill_file_exits_2_with_file_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad_skills.pl"
    bad.write_text("my_touch(D) :=> approach_to(D) >> touch_to(D).\n"
                   "my_fit(D1, D2) :=> approach_to(D1) * .\n")
    for args in (["fsa", "stats", "approach_to", str(bad)],
                 ["fsa", "show", "approach_to", str(bad)],
                 ["fsa", "stats", "approach_to", "--json", str(bad)]):
        proc = crs(*args)
        assert proc.returncode == 2, (args, proc.stdout, proc.stderr)
        assert f"{bad.resolve()}:2:" in proc.stderr
        if "--json" in args:
            assert json.loads(proc.stdout)["exit"] == 2
        else:
            assert proc.stdout == ""


def test_user_skill_file_is_consulted(tmp_path: Path) -> None:
    mine = tmp_path / "mine.pl"
    mine.write_text("my_touch(D) :=> approach_to(D) >> touch_to(D).\n")
    proc = crs("fsa", "stats", "approach_to", "--json", str(mine))
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["states"] == 10


# ----------------------------------------------------------------- show


def test_show_dot_to_stdout_marks_sets() -> None:
    proc = crs("fsa", "show", "approach_to", "--format", "dot")
    assert proc.returncode == 0, proc.stderr
    dot = proc.stdout
    assert dot.startswith("digraph")
    assert '"[l,m]"' in dot  # states named [F,P]
    assert "doublecircle" in dot  # success states
    assert "start ->" in dot  # initial marker
    assert "legend" in dot
    # the dot text is valid: Graphviz accepts it
    check = subprocess.run(["dot", "-Tsvg"], input=dot, capture_output=True, text=True,
                           timeout=60)
    assert check.returncode == 0, check.stderr


def test_show_png_and_svg_files(tmp_path: Path) -> None:
    png = tmp_path / "a.png"
    proc = crs("fsa", "show", "approach_to", "--format", "png", "-o", str(png))
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = tmp_path / "fit.svg"
    proc = crs("fsa", "show", "fit(d1,d2)", "--full", "--format", "svg", "-o", str(svg))
    assert proc.returncode == 0, proc.stderr
    text = svg.read_text()
    assert "<svg" in text
    assert "not drawn" in text  # the big product was collapsed


def test_show_unwritable_output_exits_2(tmp_path: Path) -> None:
    proc = crs("fsa", "show", "approach_to", "-o", str(tmp_path / "no" / "dir" / "x.dot"))
    assert proc.returncode == 2
    assert "cannot write" in proc.stderr


# ------------------------------------------------------- renderer (logic)

SMALL: dict[str, Any] = {
    "name": "position_to_s", "variant": "new", "kind": "primitive", "states": 4,
    "state_list": ["msl", "m", "s", "l"],
    "transitions": [
        {"from": "msl", "input": "more", "to": "m", "output": "down"},
        {"from": "msl", "input": "suit", "to": "s", "output": "hold"},
        {"from": "msl", "input": "less", "to": "l", "output": "up"},
        {"from": "m", "input": "suit", "to": "msl", "output": "hold"},
        {"from": "m", "input": "less", "to": "msl", "output": "hold"},
        {"from": "m", "input": "more", "to": "m", "output": "down"},
    ],
    "initial": ["msl"], "success": ["s"], "fail": ["l"],
}


def test_stats_counts_and_sets() -> None:
    s = fsa_render.stats(SMALL)
    assert s["states"] == 4 and s["transitions"] == 6 and s["inputs"] == 3
    assert s["initial"] == ["msl"] and s["success"] == ["s"] and s["fail"] == ["l"]


def test_small_dot_merges_parallel_edges_with_all_labels() -> None:
    dot = fsa_render.to_dot(SMALL)
    edges = [ln for ln in dot.splitlines() if "->" in ln and "start" not in ln]
    assert len(edges) == 5  # m->msl carries two labels on one edge
    merged = [ln for ln in edges if 'label="suit less /hold"' in ln]
    assert len(merged) == 1  # inputs grouped by their common output
    assert "more /down" in dot


def test_dot_text_escapes_quotes_backslashes_and_html_lookalikes() -> None:
    odd = dict(SMALL, name='odd "name" \\ <b>x</b>',
               state_list=["<msl>", "m", "s", "l"], initial=["<msl>"])
    odd["transitions"] = [dict(t, **{k: "<msl>" for k in ("from", "to") if t[k] == "msl"})
                          for t in SMALL["transitions"]]
    dot = fsa_render.to_dot(odd)
    check = subprocess.run(["dot", "-Tcanon"], input=dot, capture_output=True, text=True,
                           timeout=60)
    assert check.returncode == 0, check.stderr
    assert r'odd \"name\" \\ <b>x</b>' in check.stdout  # the title, quoted as text
    assert 'label="<msl>"' in check.stdout  # a state label, not an HTML label
    assert "label=<<TABLE" in check.stdout  # the legend is HTML


def product_automaton(n: int) -> dict[str, Any]:
    pairs = [[f, p] for f in "lsm" for p in "lsm"] + [["msl", "msl"]]
    states = [[a, b] for a in pairs[:n] for b in pairs[:n]]
    transitions = [
        {"from": s, "input": [[i, "suit"], ["suit", "suit"]], "to": s, "output": "hold"}
        for s in states for i in ("less", "suit")
    ] + [
        {"from": s, "input": [["more", "suit"], ["suit", "suit"]], "to": states[0],
         "output": "hold"} for s in states[1:]
    ]
    return {"name": "fit(d1,d2)", "variant": "new", "states": len(states),
            "state_list": states, "transitions": transitions,
            "initial": [states[0]], "success": [states[-1]], "fail": []}


def test_big_product_is_collapsed_and_clustered() -> None:
    fsa = product_automaton(10)
    assert fsa["states"] == 100
    dot = fsa_render.to_dot(fsa)
    assert dot.count("subgraph cluster_") == 10
    assert "200 not drawn" in dot  # the self-loops
    edges = [ln for ln in dot.splitlines()
             if "->" in ln and "start" not in ln and "invis" not in ln]
    # 99 moves to states[0]: 9 in its own box, 90 from the 9 other boxes
    assert "9 transitions not drawn" in dot
    assert len(edges) == 9 and all("lhead=cluster_0" in ln for ln in edges)
    assert all('label="×10"' in ln for ln in edges)
    small = fsa_render.to_dot(product_automaton(2))  # 4 states: not collapsed
    assert "subgraph" not in small and "not drawn" not in small


def test_real_fit_picture_stays_small() -> None:
    proc = crs("fsa", "show", "fit(d1,d2)")
    assert proc.returncode == 0, proc.stderr
    edges = [ln for ln in proc.stdout.splitlines() if "->" in ln]
    assert 0 < len(edges) < 60


def test_render_formats() -> None:
    dot = fsa_render.to_dot(SMALL)
    assert fsa_render.render(dot, "dot") == dot.encode()
    assert fsa_render.render(dot, "svg").lstrip().startswith(b"<?xml")
    with pytest.raises(ParameterError, match="format") as err:
        fsa_render.render(dot, "gif")
    assert err.value.key == "format" and "'gif'" in str(err.value)


# ------------------------------------------- issue 13: whole-skill diagrams


def test_stats_of_a_task_reports_the_whole_task() -> None:
    s = stats("peg_in_hole")
    assert s["kind"] == "task" and s["name"] == "peg_in_hole"
    assert s["skills"] == ["touch(d2)", "fit(d1,d2)", "insert(d2)"]
    assert s["stages"] == 5 and s["largest_stage_states"] == 100
    assert [r["stage"] for r in s["stage_list"]][:2] == ["approach_to(d2)", "touch_to(d2)"]
    text = crs("fsa", "stats", "peg_in_hole").stdout
    assert text.startswith("peg_in_hole (new): task of 3 skills, 5 stages")
    assert "[msl,msl]" in text and "push_to(d2)" in text


def test_show_task_draws_the_stage_graph() -> None:
    proc = crs("fsa", "show", "peg_in_hole")
    assert proc.returncode == 0, proc.stderr
    dot = proc.stdout
    assert dot.count("subgraph cluster_") == 3  # one box per skill
    assert "100 states, 8100 transitions" in dot  # a stage with its product size
    # the switch of touch(d2) is labelled with touch_to's initial set (the landmarks)
    assert re.search(r'-> s0_1 \[[^]]*label="switch\\nd2 ∈ \[l,s\] \[m,s\]"', dot)
    assert "adjust: approach_to(d2)" in dot and "resume" in dot  # fit's adjustment
    assert "fail\\nd2 ∈ [l,l]" in dot  # touch_to fails (touched short) at [l,l]
    assert "start\\n[msl,msl]" in dot and "[Force, Position]" in dot
    check = subprocess.run(["dot", "-Tsvg"], input=dot, capture_output=True, text=True,
                           timeout=60)
    assert check.returncode == 0, check.stderr


def test_format_follows_output_extension(tmp_path: Path) -> None:
    png = tmp_path / "peg.png"
    proc = crs("fsa", "show", "peg_in_hole", "-o", str(png))
    assert proc.returncode == 0, proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = crs("fsa", "show", "approach_to", "-o", str(tmp_path / "a.jpeg"))
    assert bad.returncode == 2 and "--format" in bad.stderr and "Traceback" not in bad.stderr


def test_full_product_times_out_cleanly(tmp_path: Path) -> None:
    proc = crs("fsa", "show", "fit(d1,d2)", "--full", "--collapse", "no",
               "--timeout", "0.3", "-o", str(tmp_path / "fit.png"))
    assert proc.returncode == 1
    assert "Graphviz gave up" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "fit.png").exists()


def test_legends_mark_start_and_list_only_applying_sets() -> None:
    prim = crs("fsa", "show", "position_to_s").stdout
    legend = prim[prim.index("legend ["):]
    assert "start state msl" in legend
    assert "success" not in legend and "fail" not in legend and "initial" not in legend
    cs = crs("fsa", "show", "approach_to").stdout
    assert re.search(r'start -> q\d+ \[label="?start"?[ \]]', cs)
    start_id = re.search(r'start -> (q\d+)', cs)
    assert start_id and f'{start_id.group(1)} [label="[msl,msl]"' in cs
    assert "[Force, Position]" in cs and "initial set" in cs
