/*  Tests of repl.pl, the predicates of the crs REPL.

    The Python backend (module crs_repl_backend, foreign predicates in
    crs_py/repl.py) is faked here by Prolog clauses: these tests check the
    REPL's own logic (input checks, options, answer terms, errors) against
    the real skill language. tests/test_repl.py runs the real backend
    through a pseudo-terminal.
*/

:- use_module(library(plunit)).
:- use_module(repl).

:- dynamic crs_repl_backend:called/1.
:- dynamic crs_repl_backend:param/2.

crs_repl_backend:param(seed, 0).
crs_repl_backend:param(clearance_mm, 0.2).
crs_repl_backend:param(fixture_rpy_deg, [0.0, 0.0, 0.0]).

crs_repl_backend:run(Text, Variant, Seed, Overrides, World, Limit, Out) :-
    assertz(crs_repl_backend:called(run(Text, Variant, Seed, Overrides,
                                        World, Limit))),
    (   Overrides = [[nonsense, V]|_]
    ->  Out = [error, unknown_key, nonsense, V, "unknown parameter"]
    ;   Overrides = [[clearance_mm, V]|_], V < 0
    ->  Out = [error, bad_value, clearance_mm, V, "must be > 0"]
    ;   Out = [ok, Text, new, true, success, 1.364, 2.07, 0.0138,
               [["approach_to(d2)", "[d2-[l,s]]", 0.0, 0.712],
                ["touch_to(d2)", "failed(d2,touch_to(d2),[l,l])", 0.712, 1.36],
                ["approach_to(d1)*keep_to_leave(d2)", "", 1.36, 2.0],
                ["touch_to(d1)", "timeout", 2.0, 3.0]]]
    ).

crs_repl_backend:scenario_values(Pairs) :-
    findall([K, V], crs_repl_backend:param(K, V), Pairs).

crs_repl_backend:set_scenario(K, V, Status) :-
    (   \+ crs_repl_backend:param(K, _)
    ->  Status = [unknown_key, "unknown parameter"]
    ;   number(V), V < 0
    ->  Status = [bad_value, "must be >= 0"]
    ;   retractall(crs_repl_backend:param(K, _)),
        assertz(crs_repl_backend:param(K, V)),
        Status = [ok]
    ).

crs_repl_backend:world_state([[sim_time_s, 0.0], [inserted, false]]).

:- begin_tests(repl).

last_call(C) :-
    findall(C0, crs_repl_backend:called(C0), Cs),
    last(Cs, C).

test(run_builds_the_result_dict) :-
    run(touch(d2), R),
    R.success == true,
    R.reason == success,
    R.task == touch(d2),
    R.fsa == new,
    R.sim_time_s =:= 1.364,
    R.steps = [S1, S2, S3, S4],
    assertion(S1 == step(approach_to(d2), [d2-[l,s]], 0.0, 0.712)),
    assertion(S2 == step(touch_to(d2), failed(d2, touch_to(d2), [l,l]),
                         0.712, 1.36)),
    assertion(S3 == step(approach_to(d1)*keep_to_leave(d2), [], 1.36, 2.0)),
    assertion(S4 == step(touch_to(d1), timeout, 2.0, 3.0)).

test(defaults_go_to_the_backend) :-
    run(peg_in_hole, _),
    last_call(C),
    assertion(C == run("peg_in_hole", default, none, [], fresh, none)).

test(bare_name_gets_default_directions) :-
    run(touch, R),
    last_call(run(Text, _, _, _, _, _)),
    assertion(Text == "touch(d2)"),
    assertion(R.task == touch(d2)).

test(options_are_passed_in_order) :-
    run(touch(d2), _, [fsa(legacy), seed(3), set(clearance_mm, 0.3),
                       set(fixture_rpy_deg, [0, 30, 0]), time_limit(5)]),
    last_call(C),
    assertion(C == run("touch(d2)", legacy, 3,
                       [[clearance_mm, 0.3], [fixture_rpy_deg, [0, 30, 0]]],
                       fresh, 5)).

test(unknown_skill, [error(existence_error(skill, wiggle(d2)))]) :-
    run(wiggle(d2), _).

test(unknown_bare_skill, [error(existence_error(skill, wiggle))]) :-
    run(wiggle, _).

test(unbound_task, [error(instantiation_error)]) :-
    run(_, _).

test(non_ground_task, [error(instantiation_error)]) :-
    run(touch(_), _).

test(bad_option, [error(domain_error(run_option, speed(3)))]) :-
    run(touch(d2), _, [speed(3)]).

test(bad_fsa, [error(domain_error(run_option, fsa(old)))]) :-
    run(touch(d2), _, [fsa(old)]).

test(bad_seed, [error(domain_error(run_option, seed(-1)))]) :-
    run(touch(d2), _, [seed(-1)]).

test(options_not_a_list, [error(type_error(list, fsa(new)))]) :-
    run(touch(d2), _, fsa(new)).

test(continue_with_seed,
     [error(domain_error(run_options, [world(continue), seed(1)]))]) :-
    run(touch(d2), _, [world(continue), seed(1)]).

test(continue) :-
    run(touch(d2), _, [world(continue)]),
    last_call(run(_, _, _, _, World, _)),
    assertion(World == continue).

test(run_unknown_override,
     [error(existence_error(scenario_parameter, nonsense), _)]) :-
    run(touch(d2), _, [set(nonsense, 1)]).

test(run_bad_override,
     [error(domain_error(scenario_value(clearance_mm), -1), _)]) :-
    run(touch(d2), _, [set(clearance_mm, -1)]).

test(scenario_lookup) :-
    scenario(clearance_mm, V),
    assertion(V =:= 0.2).

test(scenario_enumerates, [true(Ks == [seed, clearance_mm, fixture_rpy_deg])]) :-
    findall(K, scenario(K, _), Ks).

test(scenario_unknown,
     [error(existence_error(scenario_parameter, nonsense), _)]) :-
    scenario(nonsense, _).

test(set_scenario) :-
    set_scenario(fixture_rpy_deg, [0, 30, 0]),
    scenario(fixture_rpy_deg, V),
    assertion(V == [0, 30, 0]).

test(set_scenario_unknown,
     [error(existence_error(scenario_parameter, nonsense), _)]) :-
    set_scenario(nonsense, 1).

test(set_scenario_bad_value,
     [error(domain_error(scenario_value(clearance_mm), -2),
            context(set_scenario/2, "must be >= 0"))]) :-
    set_scenario(clearance_mm, -2).

test(set_scenario_key_type, [error(type_error(atom, 3))]) :-
    set_scenario(3, 1).

test(world_state_is_a_dict) :-
    world_state(W),
    is_dict(W, world),
    assertion(W.inserted == false).

test(python_exception_message) :-
    message_text(error(python_exception(1, 'SafetyStop', 'force_limit: 41 N'), _),
                 Text),
    assertion(sub_string(Text, _, _, _, "Python SafetyStop: force_limit: 41 N")).

test(help_prints) :-
    with_output_to(string(S), crs_help),
    assertion(sub_string(S, _, _, _, "run(+Task, -Result)")).

test(skills_lists_every_kind_with_file_and_line) :-
    with_output_to(string(S), skills),
    split_string(S, "\n", "", Lines0),
    exclude(==(""), Lines0, Lines),
    Lines = [First|_],
    assertion(sub_string(First, 0, _, _, "task")),
    assertion(sub_string(First, _, _, _, "peg_in_hole")),
    assertion(sub_string(First, _, _, _, "skill_base.pl:")),
    include([L]>>sub_string(L, 0, _, _, "primitive"), Lines, Prims),
    length(Prims, 8).

test(unknown_skill_did_you_mean) :-
    catch(run(peg_in_hol, _), error(existence_error(skill, S), context(_, Msg)), true),
    assertion(S == peg_in_hol),
    assertion(Msg == "did you mean peg_in_hole?").

test(unknown_skill_lists_known) :-
    catch(run(zzz_nothing, _), error(existence_error(skill, _), context(_, Msg)), true),
    assertion(sub_string(Msg, 0, _, _, "known: ")),
    assertion(sub_string(Msg, _, _, _, "peg_in_hole")).

test(skill_listing_of_a_name) :-
    with_output_to(string(Out), skill_listing(touch)),
    assertion(sub_string(Out, _, _, _, "skill_base.pl:56\ntouch(A) :=>\n    approach_to(A)>>touch_to(A).")),
    assertion(sub_string(Out, _, _, _, "skill_target(touch(A), A, work, contact).")).

test(skill_listing_of_a_control_skill) :-
    with_output_to(string(Out), skill_listing(approach_to/1)),
    assertion(sub_string(Out, _, _, _, "control_skill(approach_to(A), position,")),
    assertion(sub_string(Out, _, _, _, "adjustment_skill(approach_to(A)).")).

test(skill_listing_primitive) :-
    with_output_to(string(Out), skill_listing(position_to_s)),
    assertion(sub_string(Out, _, _, _, "built-in primitive")).

test(skill_listing_unknown, [error(existence_error(skill, tuoch))]) :-
    skill_listing(tuoch).

test(print_reduction_tree) :-
    with_output_to(string(Out), print_reduction(touch(d2))),
    split_string(Out, "\n", "", [L1, L2, L3|_]),
    assertion(sub_string(L1, 0, _, _, "touch(d2)  [skill]  ")),
    assertion(L2 == "└─ approach_to(d2)>>touch_to(d2)  [concatenation]"),
    assertion(sub_string(L3, 0, _, _, "   ├─ approach_to(d2)  [control_skill]  ")).

test(listing_query_is_expanded) :-
    crs_repl:repl_query((X = 1, listing(touch)), Q),
    assertion(Q == (X = 1, crs_repl:repl_listing(touch))),
    crs_repl:repl_query(help(reduce), H),
    assertion(H == crs_repl:repl_help(reduce)),
    crs_repl:repl_query(help(reduce/2), H2),
    assertion(H2 == help(reduce/2)).

test(listing_unknown_warns) :-
    with_output_to(string(_), crs_repl:repl_listing(no_such_thing_here)).

test(answers_are_not_cut) :-
    current_prolog_flag(answer_write_options, Options),
    assertion(memberchk(max_depth(0), Options)).

:- end_tests(repl).

message_text(Term, Text) :-
    '$messages':translate_message(Term, Lines, []),
    with_output_to(string(Text),
                   print_message_lines(current_output, '', Lines)).
