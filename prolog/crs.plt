:- use_module(crs).
:- use_module(library(http/json)).

json(Atom, Dict) :- atom_json_dict(Atom, Dict, []).

:- begin_tests(crs, [cleanup(kb_reset)]).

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


                 /*******************************
                 *     REAL-TIME EXECUTION API  *
                 *******************************/

%   sections(+Reply, -Head, -Sections): the list reply of crs_exec_step/3
%   split into its head [Tick, Status, Reason] and Tag-Items sections.

sections([Tick, St, Reason|Rest], [Tick, St, Reason], Sections) :-
    phrase(sections(Sections), Rest).

sections([Tag-Items|Ss]) --> section_(Tag, Items), !, sections(Ss).
sections([]) --> [].

section_(w, [Sk, Ph|Dirs]) --> [w, Sk, Ph, _, _, _, N], { length(Dirs, N) }, Dirs.
section_(s, Items) --> [s, N], { M is 2*N, length(Items, M) }, Items.
section_(c, Items) --> [c, N], { M is 7*N, length(Items, M) }, Items.
section_(o, Items) --> [o, N], { M is 2*N, length(Items, M) }, Items.
section_(e, Evs) --> [e, N], { length(Evs, N) }, events_(Evs).

events_([ev(Kind, Subject, Final, Text)|Evs]) -->
    [Kind, Subject, Final, Text], events_(Evs).
events_([]) --> [].

section(Tag, Sections, Items) :-
    memberchk(Tag-Items, Sections).

test(input_code_roundtrip) :-
    crs_input_code([d1, d2, d3], [less, suit, more], [more, less, suit], Code),
    assertion(Code =:= 3 + (1+9+3) << 5 + (1+18+6+1) << 10),
    crs_input_code(Ds, Fs, Ps, Code),
    assertion(Ds-Fs-Ps == [d1,d2,d3]-[less,suit,more]-[more,less,suit]),
    crs_input_code([], [], [], Zero),
    assertion(Zero == 0).

test(input_code_bad_value, [error(domain_error(qualitative_value, lots))]) :-
    crs_input_code([d1], [lots], [suit], _).

test(input_code_bad_direction, [error(domain_error(direction, d4))]) :-
    crs_input_code([d4], [suit], [suit], _).

test(input_code_bad_code, [error(domain_error(input_code, 28))]) :-
    crs_input_code(_, _, _, 28).

test(exec_view_sections) :-
    crs_exec_open(peg_in_hole, new, Id),
    crs_exec_view(Id, V),
    crs_exec_close(Id),
    sections(V, Head, Ss),
    assertion(Head == [0, running, '']),
    assertion(section(w, Ss, ['touch(d2)', 'approach_to(d2)', d2])),
    once(append(_, [w, _, _, Kind, ADir, ACS|_], V)),
    assertion(Kind-ADir-ACS == stage-''-''),
    assertion(section(s, Ss, [d2, 0])),                 % [msl,msl]
    section(c, Ss, [d2, position, hold, PLo, _, _, _]),
    assertion(float(PLo)),
    section(e, Ss, Evs),
    assertion(Evs == [ev(skill_start, touch, '', 'skill_start(touch(d2))'),
                      ev(stage_start, approach_to, '', 'stage_start(approach_to(d2))')]).

test(exec_step_reply_only_what_changed) :-
    crs_exec_open('touch(d2)', new, Id),
    crs_input_code([d2], [less], [more], C),
    crs_exec_step(Id, C, R1),
    assertion(R1 == [1, running, '', s, 1, d2, 13, o, 1, d2, down]),  % [l,m]
    crs_exec_step(Id, C, R2),
    assertion(R2 == 2),
    crs_input_code([d2], [less], [suit], C2),
    crs_exec_step(Id, C2, R3),
    assertion(R3 == [3, running, '', s, 1, d2, 0, o, 1, d2, hold]),   % [msl,msl]
    crs_exec_step(Id, C2, R4),
    sections(R4, _, S4),
    assertion(section(w, S4, ['touch(d2)', 'touch_to(d2)', d2])),
    assertion(section(c, S4, [d2, force, _, _, _, _, _])),
    section(e, S4, [ev(Kind, Subject, Final, Text)|_]),
    assertion(Kind-Subject-Final == switch-approach_to-'[d2-[l,s]]'),
    assertion(Text == 'switch(approach_to(d2),touch_to(d2),[d2-[l,s]])'),
    crs_input_code([d2], [suit], [suit], C3),
    crs_exec_step(Id, C3, _),
    crs_exec_step(Id, C3, R6),
    sections(R6, H6, S6),
    assertion(H6 == [6, success, '']),
    assertion(S6 = [w-[none, none], s-[], c-[], e-[_|_]]),
    crs_exec_step(Id, C3, R7),
    assertion(R7 == [6, success, '']),                % finished: not quiet
    crs_exec_close(Id),
    crs_exec_close(Id).

test(phase_parts) :-
    crs:phase_parts(adjust(d2, approach_to(d2)), K, D, CS),
    assertion(K-D-CS == adjust-d2-'approach_to(d2)'),
    crs:phase_parts(stage(touch_to(d2)), K2, D2, CS2),
    assertion(K2-D2-CS2 == stage-''-''),
    crs:phase_parts(none, K3, _, _),
    assertion(K3 == none).

test(state_codes) :-
    forall(( member(F, [msl, m, s, l]), member(P, [msl, m, s, l]) ),
           ( crs:state_code([F, P], C),
             crs:prim_state_code(F, FC),
             crs:prim_state_code(P, PC),
             assertion(C =:= 4*FC + PC) )),
    crs:state_code(none, T),
    assertion(T == none).

test(exec_step_state_equals_exec_tick,
     [forall(( member(Task, [peg_in_hole, 'fit(d1,d2)']),
               member(V, [new, legacy]),
               between(1, 20, Seed) ))]) :-
    % The quiet tick and the in-place update of the stored state give
    % what exec_tick/5 gives, term for term, on sticky random inputs.
    % A second execution is driven as the Python handle drives it: a
    % tick with the code of the last integer reply is not sent but
    % counted, and handed over with the next call (crs_exec_step/5) or,
    % now and then and at the end, alone (crs_exec_skip/3). Its replies
    % are those of the first execution and its stored state is
    % exec_tick/5's after every call.
    crs_exec_open(Task, V, Id),
    crs_exec_open(Task, V, Id2),
    crs_parse_process(Task, T),
    exec_start(T, V, E0),
    setrand(rand(Seed, 11, 13)),
    numlist(1, 300, Ticks),
    nb_setval(crs_test_held, []),
    nb_setval(crs_test_skip, q(-1, 0)),
    foldl(step_both(Id, Id2), Ticks, E0, E),
    nb_getval(crs_test_skip, q(QC, Skipped)),
    crs_exec_skip(Id2, QC, Skipped),
    crs:rt_exec(Id2, Stored2),
    assertion(Stored2 =@= E),
    crs_exec_close(Id),
    crs_exec_close(Id2).

step_both(Id, Id2, _, E0, E) :-
    exec_active(E0, Active),
    pairs_keys(Active, Ds),
    maplist(held_in, Ds, Inputs),
    maplist([D-in(F, P), D, F, P]>>true, Inputs, Ds, Fs, Ps),
    exec_tick(E0, Inputs, E, _, _),
    crs_input_code(Ds, Fs, Ps, Code),
    crs_exec_step(Id, Code, Reply),
    crs:rt_exec(Id, Stored),
    assertion(Stored =@= E),
    nb_getval(crs_test_skip, q(QC, Skipped)),
    (   Code =:= QC
    ->  assertion(integer(Reply)),                  % the skipped tick is quiet
        Skipped1 is Skipped + 1,
        (   random(X), X < 0.05
        ->  crs_exec_skip(Id2, QC, Skipped1),
            crs:rt_exec(Id2, Stored2),
            assertion(Stored2 =@= E),
            nb_setval(crs_test_skip, q(QC, 0))
        ;   nb_setval(crs_test_skip, q(QC, Skipped1))
        )
    ;   crs_exec_step(Id2, QC, Skipped, Code, Reply2),
        assertion(Reply2 == Reply),
        crs:rt_exec(Id2, Stored2),
        assertion(Stored2 =@= E),
        (   integer(Reply2)
        ->  nb_setval(crs_test_skip, q(Code, 0))
        ;   nb_setval(crs_test_skip, q(-1, 0))
        )
    ).

held_in(D, D-In) :-
    nb_getval(crs_test_held, Held0),
    (   memberchk(D-In0, Held0),
        random(X), X > 0.25
    ->  In = In0
    ;   random_member(F, [less, suit, suit, more]),
        random_member(P, [less, suit, suit, more]),
        In = in(F, P),
        ( selectchk(D-_, Held0, Held1) -> true ; Held1 = Held0 ),
        nb_setval(crs_test_held, [D-In|Held1])
    ).

test(exec_skip_checks_the_tick_is_quiet) :-
    crs_exec_open('touch(d2)', new, Id),
    crs_input_code([d2], [less], [more], C),
    crs_exec_skip(Id, C, 0),                             % nothing to do
    catch(crs_exec_skip(Id, C, 3), E1, true),            % [msl,msl] is never quiet
    assertion(E1 = error(domain_error(quiet_input_code, C), _)),
    crs_exec_step(Id, C, R1),
    assertion(is_list(R1)),
    crs_exec_step(Id, C, 2),                             % [l,m] stays on C
    crs_exec_skip(Id, C, 5),
    crs_exec_step(Id, C, R8),
    assertion(R8 == 8),
    crs_input_code([d2], [less], [suit], C2),
    crs_exec_step(Id, C, 4, C2, R13),
    assertion(R13 = [13, running, ''|_]),
    catch(crs_exec_skip(Id, C, -1), E2, true),
    assertion(E2 = error(type_error(nonneg, -1), _)),
    crs_exec_close(Id).

test(exec_step_missing_direction, [error(existence_error(input, d2), _)]) :-
    crs_exec_open(peg_in_hole, new, Id),
    setup_call_cleanup(true, crs_exec_step(Id, 0, _), crs_exec_close(Id)).

test(exec_step_unknown_id, [error(existence_error(execution, 123456))]) :-
    crs_exec_step(123456, 0, _).

test(exec_step_bad_code, [error(domain_error(input_code, -1))]) :-
    crs_exec_open('touch(d2)', new, Id),
    setup_call_cleanup(true, crs_exec_step(Id, -1, _), crs_exec_close(Id)).

test(exec_open_bad_variant, [error(domain_error(fsa_variant, newer))]) :-
    crs_exec_open(peg_in_hole, newer, _).

test(time_limit_declared_in_a_user_file,
     [ setup(write_limits_file(File)),
       cleanup(( unload_file(File), delete_file(File) ))
     ]) :-
    load_files(user:File, []),
    assertion(crs_time_limit('touch_to(d2)', 0.2)),
    % a product takes the smallest limit declared for one of its parts
    assertion(crs_time_limit('touch_to(d1)*keep_to_leave(d2)', 0.2)),
    assertion(crs_time_limit('fit(d1,d2)', 12)),
    assertion(\+ crs_time_limit('approach_to(d2)', _)),
    crs_process_limit('touch_to(d1)*keep_to_leave(d2)', Name, S1),
    assertion(Name-S1 == touch_to-0.2),
    crs_process_limit('approach_to(d2)', Name2, S2),
    assertion(Name2-S2 == approach_to-none).

test(task_force_ranges_are_flat_rows) :-
    kb_reset,
    crs_task_force_ranges(peg_in_hole, Rows),
    assertion(Rows \== []),
    forall(member(Row, Rows),
           ( Row = [S, D, Lo, Hi],
             assertion(atom(S)), assertion(atom(D)), assertion(Lo < Hi) )),
    assertion(memberchk(['touch(d2)', d2, _, _], Rows)).

test(task_force_ranges_unknown_task, [error(existence_error(skill, nosuch))]) :-
    crs_task_force_ranges(nosuch, _).

test(time_limit_must_be_positive,
     [ error(domain_error(positive_time_limit, 0)) ]) :-
    skill_lang:expand_skill_term(time_limit(touch_to(_), 0), f, 1, _).

:- end_tests(crs).

write_limits_file(File) :-
    tmp_file_stream(text, File, Out),
    format(Out, "time_limit(touch_to(_), 0.2).~ntime_limit(fit(_, _), 12).~n", []),
    close(Out).
