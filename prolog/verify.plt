:- use_module(verify).
:- use_module(executor).
:- use_module(skill_lang).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(http/json)).
:- use_module(library(assoc)).
:- use_module(library(ordsets)).
:- use_module(library(pairs)).

%   vt_findings(+Variant, +Model, -Pairs): Process-Property of every finding
%   on the built-in skill base, sorted.

vt_findings(V, M, Pairs) :-
    vt_verified(V, M, Fs),
    findall(P-Pr, member(finding(P, _, Pr, _, _, _, _), Fs), Pairs0),
    msort(Pairs0, Pairs).

%   vt_verified(+Variant, +Model, -Findings): verify/3 on the built-in base,
%   computed once per variant and model.

:- table vt_verified/3.

vt_verified(V, M, Fs) :-
    verify([variant(V), model(M)], Fs, _).

%   vt_joint_classes(+V, +Entries, +Starts, -Classes): the classes of Final
%   of the stage by brute force over the product of the directions'
%   nodes (the check that verify_stage/5 does compositionally).

vt_joint_classes(V, Entries, Starts, Classes) :-
    Ctx = ctx(V, robot, true),
    findall(T, vt_joint_start(Starts, T), T0),
    vt_joint_bfs(T0, Ctx, Entries, T0, Reached),
    findall(C, ( member(T, Reached), vt_joint_class(Entries, T, C) ), Cs),
    sort(Cs, Classes).

vt_joint_start(Starts, T) :-
    maplist(vt_pick, Starts, T).

vt_pick(D-Ns, D-N) :-
    member(N, Ns).

vt_joint_ended(Entries, T) :-
    member(D-N, T), N = n(A, _, _), memberchk(D-Cs, Entries), verify:ended(D-Cs, A), !.

vt_in(List, X) :-
    memberchk(X, List).

vt_joint_bfs([], _, _, Seen, Seen).
vt_joint_bfs([T|Q], Ctx, Entries, Seen0, Seen) :-
    (   vt_joint_ended(Entries, T)
    ->  New = []
    ;   findall(T1, maplist(vt_joint_step(Ctx, Entries), T, T1), Ts),
        sort(Ts, Ts1),
        exclude(vt_in(Seen0), Ts1, New)
    ),
    append(Seen0, New, Seen1),
    append(Q, New, Q1),
    vt_joint_bfs(Q1, Ctx, Entries, Seen1, Seen).

vt_joint_step(Ctx, Entries, D-N, D-N1) :-
    memberchk(D-Cs, Entries),
    verify:dir_edge(Ctx, D-Cs, N, _, N1, _).

vt_joint_class(Entries, T, C) :-
    vt_joint_ended(Entries, T),
    (   forall(member(D-n(A, _, _), T), ( memberchk(D-cs(_, _, _, _, S, _), Entries), memberchk(A, S) ))
    ->  C = goal
    ;   member(D-n(A, _, _), T), memberchk(D-cs(_, _, _, _, _, F), Entries), memberchk(A, F)
    ->  C = fail
    ;   C = hole
    ).

%   vt_joint_trap(+V, +Entries, +Starts): by brute force over the product
%   of two directions, some fair loop of non-ended joint states without
%   disturbances is reachable (Emerson-Lei fixpoint: keep the states
%   that have a calm successor kept and reach, for every direction, a
%   kept state where that direction's motion is not owed or is made).

vt_joint_trap(V, Entries, Starts) :-
    Ctx = ctx(V, robot, true),
    findall(T, vt_joint_start(Starts, T), T0),
    vt_joint_bfs(T0, Ctx, Entries, T0, Reached),
    exclude(vt_joint_ended(Entries), Reached, Live0),
    list_to_ord_set(Live0, Live),
    findall(X-(Y-Ks), ( member(X, Live), vt_joint_edge(Ctx, Entries, X, Y, Ks),
                        \+ memberchk(perturb, Ks), ord_memberchk(Y, Live) ), Pairs),
    msort(Pairs, Sorted),
    group_pairs_by_key(Sorted, Grouped),
    list_to_assoc(Grouped, Succ),
    length(Entries, N),
    findall(I-(Free-Prog),
            ( between(1, N, I),
              findall(X, ( member(X, Live), vt_owes_nothing(Ctx, Entries, I, X) ), Free0),
              list_to_ord_set(Free0, Free),
              findall(X-Y, ( member(X-(Y-Ks), Pairs), nth1(I, Ks, progress) ), Prog) ),
            Fulfil),
    vt_fixpoint(Fulfil, Succ, Live, Z),
    Z \== [].

vt_joint_edge(Ctx, Entries, X, Y, Ks) :-
    maplist(vt_joint_step_kind(Ctx, Entries), X, Y, Ks).

vt_joint_step_kind(Ctx, Entries, D-N, D-N1, K) :-
    memberchk(D-Cs, Entries),
    verify:dir_edge(Ctx, D-Cs, N, _, N1, K).

%   owes_nothing: at X direction I owes no motion.
vt_owes_nothing(Ctx, Entries, I, X) :-
    nth1(I, X, D-Node),
    memberchk(D-Cs, Entries),
    \+ verify:justice_enabled(Ctx, D-Cs, Node).

vt_fixpoint(Fulfil, Succ, Z0, Z) :-
    include(vt_kept(Fulfil, Succ, Z0), Z0, Z1),
    (   Z1 == Z0
    ->  Z = Z0
    ;   vt_fixpoint(Fulfil, Succ, Z1, Z)
    ).

%   kept: X has a successor in Z and reaches in Z, for every direction,
%   a state that owes nothing or a progress edge inside Z.
vt_kept(Fulfil, Succ, Z, X) :-
    vt_succ_in(Succ, Z, X, [_|_]),
    vt_reach_in(Succ, Z, [X], [X], R),
    forall(member(_-(Free-Prog), Fulfil),
           (   ord_intersection(R, Free, [_|_])
           ->  true
           ;   member(A-B, Prog), ord_memberchk(A, R), ord_memberchk(B, Z)
           ->  true
           )).

vt_succ_in(Succ, Z, X, Ys) :-
    (   get_assoc(X, Succ, Outs)
    ->  findall(Y, ( member(Y-_, Outs), ord_memberchk(Y, Z) ), Ys0), sort(Ys0, Ys)
    ;   Ys = []
    ).

vt_reach_in(_, _, [], Seen, Seen).
vt_reach_in(Succ, Z, [X|Q], Seen0, Seen) :-
    vt_succ_in(Succ, Z, X, Ys0),
    ord_subtract(Ys0, Seen0, Ys),
    ord_union(Seen0, Ys, Seen1),
    append(Q, Ys, Q1),
    vt_reach_in(Succ, Z, Q1, Seen1, Seen).

%   vt_replays(+Variant, +Finding): the dry run of the finding's process on
%   its counterexample shows the property.

vt_replays(V, finding(P, _, Prop, _, Script, LoopFrom, _)) :-
    dry_run(P, V, Script, Trace),
    last(Trace, result(R)),
    vt_replay_shows(Prop, R, Trace, LoopFrom).

vt_replay_shows(concatenation, fail(skill_failed(_, no_switch(_, _))), _, _).
vt_replay_shows(trap, fail(script_exhausted), Trace, LoopFrom) :-
    nth1(LoopFrom, Trace, tick(_, Sk, Ph, S, _, _)),   % item 1 is the start
    append(_, [tick(_, Sk, Ph, S, _, _), result(_)], Trace).
vt_replay_shows(reachability, fail(script_exhausted), _, _).

%   The tests run when verify.pl is the file swipl was started on (as
%   tests/test_plunit.py does for each .plt), not again each time another
%   module's tests load this file with load_test_files/1.

vt_own_run :-
    current_prolog_flag(os_argv, Argv),
    member(A, Argv),
    atom(A),
    sub_atom(A, _, _, 0, 'verify.pl'),
    !.

:- begin_tests(verify, [condition(vt_own_run)]).

test(contract_is_total_and_deterministic,
     [forall(( verify_model(M), member(Mode, [position, force]),
               member(O, [up, down, hold]), member(F, [less, suit, more]) ))]) :-
    findall(Mo, robot_motion(M, Mode, O, F, Mo), Ms),
    assertion(length(Ms, 1)).

% The contract of crs_py/robot.py (docs/skill-language.md): force-mode up
% and down go beyond_range_n past the range edge and stay there; hold keeps
% the side of the range reached (a servo, no motion of its own).
test(contract_force_mode_keeps_the_side_reached) :-
    once(robot_motion(robot, force, up, suit, neg)),
    once(robot_motion(robot, force, up, more, servo)),
    once(robot_motion(robot, force, down, suit, pos)),
    once(robot_motion(robot, force, down, less, servo)),
    forall(member(F, [less, suit, more]),
           once(robot_motion(robot, force, hold, F, servo))),
    once(robot_motion(ideal, force, up, more, neg)),
    once(robot_motion(ideal, force, down, less, pos)).

% The built-in skill base, pinned (docs/verification.md explains each):
% the new automaton passes; the legacy one has one hole, through a mixed
% msl state; legacy_direct (no msl once a state is known) passes.
test(builtin_new_robot) :-
    vt_findings(new, robot, Pairs),
    assertion(Pairs == []).

test(builtin_legacy_robot) :-
    vt_findings(legacy, robot, Pairs),
    assertion(Pairs == [fit(d1,d2)-concatenation]).

test(builtin_legacy_direct_robot) :-
    vt_findings(legacy_direct, robot, Pairs),
    assertion(Pairs == []).

test(builtin_models_agree, [forall(member(V, [new, legacy]))]) :-
    vt_findings(V, robot, Robot),
    vt_findings(V, ideal, Ideal),
    assertion(Robot == Ideal).

% A force-mode control skill whose success needs the position to leave its
% range while the force primitive only holds: nothing drives the position.
test(held_force_does_not_drive_the_position) :-
    tmp_file_stream(text, File, Out),
    format(Out, "leave(D) :=> keep_to_leave(D).~n", []),
    close(Out),
    setup_call_cleanup(
        consult(File),
        verify([files([File])], Fs, _),
        ( unload_file(File), delete_file(File) )),
    findall(S-P-Script, member(finding(_, S, P, _, Script, _, _), Fs), Found),
    assertion(Found = [leave(d2)-trap-[[d2-in(suit,suit)], [d2-in(suit,suit)]]]).

% The old contract's findings (the first Robot: force hold servoed a force
% outside the range back to the middle) were push_to(d2)-reachability and a
% touch(d2) trap; the old sets had a jam at push_to [s,m]. Pinned gone:
test(insert_jam_is_a_declared_failure) :-
    control_skill_def(push_to(d2), force, _, _, Fail, prims(position_check, force_to_m)),
    assertion(memberchk([m,m], Fail)),
    verify([variant(new)], Fs, _),
    assertion(\+ member(finding(_, insert(d2), _, _, _, _, _), Fs)),
    assertion(\+ member(finding(_, push_to(d2), _, _, _, _, _), Fs)).

test(legacy_hole_is_a_mixed_msl_state) :-
    verify([variant(legacy)], Fs, _),
    forall(member(finding(_, _, concatenation, _, Script, _, _), Fs),
           ( dry_run(fit(d1, d2), legacy, Script, Trace),
             last(Trace, result(fail(skill_failed(_, no_switch(_, Final))))),
             assertion(( member(_-[A, B], Final), ( A == msl, B \== msl ; B == msl, A \== msl ) )) )).

test(new_hole_has_no_mixed_state) :-
    verify([variant(new)], Fs, _),
    forall(member(finding(_, _, concatenation, _, Script, _, _), Fs),
           ( dry_run(fit(d1, d2), new, Script, Trace),
             last(Trace, result(fail(skill_failed(_, no_switch(_, Final))))),
             assertion(\+ ( member(_-[A, B], Final), A \== B, ( A == msl ; B == msl ) )) )).

test(counterexamples_replay, [forall(( member(V, [new, legacy]), member(M, [robot, ideal]) ))]) :-
    verify([variant(V), model(M)], Fs, _),
    forall(( member(F, Fs), F = finding(_, _, Prop, _, _, _, _),
             memberchk(Prop, [concatenation, trap, reachability]) ),
           assertion(vt_replays(V, F))).

test(findings_name_file_and_line) :-
    verify([], Fs, _),
    forall(member(finding(_, _, _, File:Line, _, _, _), Fs),
           ( assertion(atom(File)), assertion(integer(Line)), assertion(Line > 0) )).

test(six_directions_without_the_product) :-
    verify_product_json(approach_to, 6, new, robot, Json),
    atom_json_dict(Json, D, []),
    assertion(D.n == 6),
    assertion(D.trap == false),
    assertion(memberchk("goal", D.ends)),
    verify_product_json(keep_to_leave, 6, new, robot, Json2),
    atom_json_dict(Json2, D2, []),
    assertion(D2.trap == true).

test(product_trap_needs_every_direction) :-
    % keep_to_leave alone can stand still; beside approach_to it cannot,
    % since approach_to always ends (its motion is eventually followed).
    control_skill_def(approach_to(d1), M1, I1, S1, F1, P1),
    control_skill_def(keep_to_leave(d2), M2, I2, S2, F2, P2),
    E1 = d1-cs(approach_to(d1), P1, M1, I1, S1, F1),
    E2 = d2-cs(keep_to_leave(d2), P2, M2, I2, S2, F2),
    verify_stage(new, robot, [E2], [d2-[n([msl,msl], suit, suit)]], stage(T2, _)),
    assertion(T2 \== none),
    verify_stage(new, robot, [E1, E2],
                 [d1-[n([msl,msl], less, more)], d2-[n([msl,msl], suit, suit)]],
                 stage(T12, _)),
    assertion(T12 == none).

test(compositional_equals_brute_force,
     [forall(( member(V, [new, legacy]),
               member(CS1-CS2, [approach_to-keep_to_leave, touch_to-keep_to_leave,
                                approach_to-approach_to, touch_to-push_to,
                                keep_to_leave-push_to, touch_to-touch_to]) ))]) :-
    H1 =.. [CS1, d1], H2 =.. [CS2, d2],
    control_skill_def(H1, M1, I1, S1, F1, P1),
    control_skill_def(H2, M2, I2, S2, F2, P2),
    Entries = [d1-cs(H1, P1, M1, I1, S1, F1), d2-cs(H2, P2, M2, I2, S2, F2)],
    findall(D-Ns, ( member(D-cs(_, _, _, I, _, _), Entries),
                    findall(n([msl,msl], FV, PV),
                            ( member([FS, PS], I), verify:reading(FS, FV), verify:reading(PS, PV) ), Ns) ),
            Starts),
    verify_stage(V, robot, Entries, Starts, stage(_, Ends)),
    findall(C, member(end(_, C, _, _), Ends), Cs0),
    sort(Cs0, Cs),
    vt_joint_classes(V, Entries, Starts, Brute),
    assertion(Cs == Brute),
    verify_stage(V, robot, Entries, Starts, stage(Trap, _)),
    (   vt_joint_trap(V, Entries, Starts)
    ->  assertion(Trap \== none)
    ;   assertion(Trap == none)
    ).

test(adjustment_that_no_stage_takes_back) :-
    tmp_file_stream(text, File, Out),
    format(Out, "hold_to(D) :=> force_to_s(D) * position_check(D).~n", []),
    format(Out, "control_skill(hold_to(_), force, [[s,l]], [[m,m]], [[l,m]]).~n", []),
    format(Out, "slide(D1, D2) :=> approach_to(D1) * hold_to(D2).~n", []),
    close(Out),
    setup_call_cleanup(
        consult(File),
        verify([files([File])], Fs, _),
        ( unload_file(File), delete_file(File) )),
    findall(S-L, member(finding(_, S, adjustment, _:L, _, _, _), Fs), Adj),
    assertion(Adj = [slide(d1, d2)-3|_]).

test(bad_model, [error(domain_error(verify_model, wobbly))]) :-
    verify([model(wobbly)], _, _).

test(bad_variant, [error(domain_error(fsa_variant, old))]) :-
    verify([variant(old)], _, _).

test(lint_finds_states_that_do_not_exist) :-
    tmp_file_stream(text, File, Out),
    format(Out, "a(D) :=> position_to_s(D) * force_check(D).~n", []),
    format(Out, "control_skill(a(_), position, [[l,m]],~n    [[s,x]], [[m,m]]).~n", []),
    format(Out, "control_skill(b(_), sideways, [[l,m]], [[s,s]], [[m,m]]).~n", []),
    close(Out),
    landmark_lint(File, Ps),
    delete_file(File),
    assertion(length(Ps, 2)),
    assertion(Ps = [problem(a(_), 2, _, _, _), problem(b(_), 4, _, _, _)]).

:- end_tests(verify).
