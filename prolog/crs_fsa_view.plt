:- use_module(crs_fsa_view).
:- use_module(skill_base).
:- use_module(library(http/json)).

:- begin_tests(crs_fsa_view).

json(Atom, Dict) :- atom_json_dict(Atom, Dict, []).

test(fsa_counts, [forall(member(Name-V-N, ['approach_to'-new-10, 'approach_to'-legacy-16,
                                           'approach_to(d1)'-new-10, 'fit(d1,d2)'-new-100,
                                           'position_to_s'-new-4, touch-new-10]))]) :-
    crs_fsa_json(Name, V, J),
    json(J, D),
    assertion(D.states == N),
    length(D.state_list, N).

test(fsa_control_skill_fields) :-
    crs_fsa_json(approach_to, new, J),
    json(J, D),
    assertion(D.kind == "control_skill"),
    assertion(D.name == "approach_to(d2)"),
    assertion(D.mode == "position"),
    assertion(D.initial == [["l","m"], ["l","l"]]),
    assertion(memberchk(["msl","msl"], D.state_list)),
    length(D.transitions, T),
    assertion(T =:= 90),
    D.transitions = [T1|_],
    assertion(T1.from == ["msl","msl"]),
    assertion(is_list(T1.input)).

test(fsa_fit_product) :-
    crs_fsa_json('fit(d1,d2)', new, J),
    json(J, D),
    assertion(D.kind == "product"),
    assertion(D.stages == ["approach_to(d1)*keep_to_leave(d2)", "touch_to(d1)*keep_to_leave(d2)"]),
    assertion(D.directions == ["d1", "d2"]),
    length(D.initial, NI),
    assertion(NI =:= 6),
    assertion(memberchk([["l","m"],["s","s"]], D.initial)).

test(stage_graph_peg_in_hole) :-
    crs_stage_graph_json(peg_in_hole, new, J),
    json(J, D),
    maplist(get_dict(name), D.skills, Names),
    assertion(Names == ["touch(d2)", "fit(d1,d2)", "insert(d2)"]),
    D.skills = [Touch, Fit, _],
    maplist(get_dict(label), Touch.stages, TouchStages),
    assertion(TouchStages == ["approach_to(d2)", "touch_to(d2)"]),
    Touch.stages = [_, TouchTo],
    TouchTo.directions = [TD],
    assertion(TD.initial == [["l","s"], ["m","s"]]),
    assertion(TD.adjusters == []),
    Fit.stages = [FitStage|_],
    assertion(FitStage.states =:= 100),
    FitStage.directions = [_, D2],
    assertion(D2.dir == "d2"),
    D2.adjusters = [Adj],
    assertion(Adj.control_skill == "approach_to(d2)"),
    assertion(Adj.initial == [["l","m"]]),
    Fit.goal = [[G|_]|_],
    assertion(is_list(G.states)),
    G.states = [GS|_],
    assertion(is_list(GS)).

test(stage_graph_unknown, [error(existence_error(skill, frobnicate))]) :-
    crs_stage_graph_json(frobnicate, new, _).

test(state_json, [forall(member(S-J, [msl-"msl", [l,m]-["l","m"],
                                      [[l,m],[s,s]]-[["l","m"],["s","s"]]]))]) :-
    crs_fsa_view:state_json(S, J0),
    assertion(J0 == J).

test(fsa_primitive_table) :-
    crs_fsa_json(position_to_s, new, J),
    json(J, D),
    assertion(D.kind == "primitive"),
    assertion(memberchk(_{from:"m", input:"suit", to:"msl", output:"hold"}, D.transitions)).

test(fsa_bad_variant, [error(domain_error(fsa_variant, newest))]) :-
    crs_fsa_json(approach_to, newest, _).

test(fsa_unknown, [error(existence_error(skill, frobnicate))]) :-
    crs_fsa_json(frobnicate, new, _).

:- end_tests(crs_fsa_view).
