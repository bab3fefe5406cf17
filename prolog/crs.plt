:- use_module(crs).
:- use_module(library(http/json)).

json(Atom, Dict) :- atom_json_dict(Atom, Dict, []).

:- begin_tests(crs, [cleanup(kb_reset)]).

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
    assertion(D.initial == ["[l,m]", "[l,l]"]),
    assertion(memberchk("[msl,msl]", D.state_list)),
    length(D.transitions, T),
    assertion(T =:= 90),
    D.transitions = [T1|_],
    assertion(T1.from == "[msl,msl]").

test(fsa_fit_product) :-
    crs_fsa_json('fit(d1,d2)', new, J),
    json(J, D),
    assertion(D.kind == "product"),
    assertion(D.stages == ["approach_to(d1)*keep_to_leave(d2)", "touch_to(d1)*keep_to_leave(d2)"]),
    assertion(D.directions == ["d1", "d2"]),
    length(D.initial, NI),
    assertion(NI =:= 6),
    assertion(memberchk("[[l,m],[s,s]]", D.initial)).

test(fsa_primitive_table) :-
    crs_fsa_json(position_to_s, new, J),
    json(J, D),
    assertion(D.kind == "primitive"),
    assertion(memberchk(_{from:"m", input:"suit", to:"msl", output:"hold"}, D.transitions)).

test(fsa_bad_variant, [error(domain_error(fsa_variant, newest))]) :-
    crs_fsa_json(approach_to, newest, _).

test(fsa_unknown, [error(existence_error(skill, frobnicate))]) :-
    crs_fsa_json(frobnicate, new, _).

test(reduce_json_file_line) :-
    crs_reduce_json(peg_in_hole, J),
    json(J, D),
    assertion(D.kind == "task"),
    assertion(sub_string(D.file, _, _, 0, "skill_base.pl")),
    assertion(integer(D.line)),
    [C] = D.children,
    assertion(C.kind == "concatenation"),
    length(C.children, 3).

test(reduce_syntax_error, [error(syntax_error(_), _)]) :-
    crs_reduce_json('touch(d2', _).

test(dry_run_json_prolog_script) :-
    crs_dry_run_json('touch(d2)', new,
                     '[[d2-in(less,more)],[d2-in(less,suit)],[d2-in(less,suit)],[d2-in(suit,suit)],[d2-in(suit,suit)]]',
                     J),
    json(J, D),
    assertion(D.success == true),
    assertion(D.result == "success"),
    D.ticks = [T0|_],
    assertion(T0.tick == 0).

test(dry_run_json_json_script) :-
    crs_dry_run_json(touch, new, '[{"d2":["suit","more"]},{"d2":["suit","more"]}]', J),
    json(J, D),
    assertion(D.success == false),
    assertion(sub_string(D.result, _, _, _, "approach_to(d2)")).

test(dry_run_missing_direction, [error(existence_error(input, d1), _)]) :-
    crs_dry_run_json(fit, new, '[{"d2":["suit","suit"]}]', _).

test(exec_handle_roundtrip) :-
    crs_exec_start(peg_in_hole, new, Id),
    crs_exec_info_json(Id, J0),
    json(J0, D0),
    assertion(D0.status == "running"),
    assertion(D0.active == ["d2"]),
    crs_exec_tick_json(Id, '{"d2":["less","more"]}', J1),
    json(J1, D1),
    assertion(D1.tick == 1),
    assertion(D1.commands.d2.output == "down"),
    crs_exec_tick(Id, [d2], [suit], [suit], J2),
    json(J2, D2),
    assertion(D2.tick == 2),
    crs_exec_stop(Id),
    catch(crs_exec_info_json(Id, _), error(existence_error(execution, Id), _), true).

test(kb_json_and_override) :-
    kb_reset,
    crs_kb_json(J0),
    json(J0, D0),
    assertion(D0.params.clearance_mm =:= 0.2),
    kb_set_param(clearance_mm, 0.3),
    crs_kb_json(J1),
    json(J1, D1),
    kb_reset,
    member(E, D1.functional_elements), E.name == "hole", !,
    assertion(abs(E.attributes.side_mm - 10.3) < 1e-9).

test(override_reaches_exec_ranges) :-
    kb_reset,
    kb_set_param(contact_force_n, [2, 7]),
    exec_start(touch(d2), new, E),
    exec_commands(E, [d2-cmd(_, _, range(_, _, FLo, FHi))]),
    kb_reset,
    assertion(FLo-FHi == 2.0-7.0).

:- end_tests(crs).
