:- use_module(executor).
:- use_module(skill_lang).
:- use_module(skill_base).
:- use_module(knowledge_base).

% Test-only skills, stored by term expansion like a user's file.
guard_to(D) :=> position_check(D) * force_check(D).
control_skill(guard_to(_), force, [[s,s],[l,s]], [[s,l]], [[m,s]]).
guarded(D1, D2) :=> approach_to(D1) * guard_to(D2).
% Two stages whose initial sets overlap in D1 ([m,s] is in both), so that
% resuming after an adjustment has two stages to choose from.
near_to(D) :=> position_to_s(D) * force_check(D).
control_skill(near_to(_), position, [[l,m],[m,s]], [[l,s]], [[l,l]]).
overlap(D1, D2) :=> near_to(D1) * keep_to_leave(D2) >> touch_to(D1) * keep_to_leave(D2).
skill_goal(overlap(D1, D2), [[D1-success(touch_to(D1)), D2-initial(keep_to_leave(D2))]]).
% A control skill whose initial set lies inside approach_to's; one test
% declares it a third adjustment skill (after approach_to and touch_to).
lift_to(D) :=> position_to_s(D) * force_to_l(D).
control_skill(lift_to(_), position, [[l,m]], [[l,s]], [[s,m]]).

declare_lift_to :-
    assertz(skill_lang:adjust_decl(lift_to(_), 'executor.plt', 0)).
undeclare_lift_to :-
    retractall(skill_lang:adjust_decl(lift_to(_), _, _)).

%   run(+Task, +Variant, +Script, -Result, -Events): dry run, returning
%   the result and every event (without tick numbers) in order.

run(Task, Variant, Script, Result, Events) :-
    dry_run(Task, Variant, Script, Trace),
    last(Trace, result(Result)),
    findall(E, ( member(X, Trace),
                 ( X = start(_, _, _, Evs) ; X = tick(_, _, _, _, _, Evs) ),
                 member(ev(_, E), Evs) ),
            Events).

rep(N, X, L) :- length(L, N), maplist(=(X), L).

% touch(d2): approach from above, slow down into the band, then contact.
touch_ok([ [d2-in(less,more)], [d2-in(less,more)], [d2-in(less,suit)], [d2-in(less,suit)],
           [d2-in(suit,suit)], [d2-in(suit,suit)] ]).

% fit(d1,d2) with a D2 lift-off in the middle (adjusted by approach_to(d2)).
fit_adjust([ [d1-in(less,more), d2-in(suit,suit)],
             [d1-in(less,more), d2-in(less,more)],
             [d1-in(less,more), d2-in(less,more)],      % d2 [l,m]: keep_to_leave fails
             [d1-in(less,more), d2-in(less,suit)],      % adjusting d2 alone
             [d1-in(less,more), d2-in(less,suit)],      % d2 [l,s]: approach_to succeeds
             [d1-in(less,suit), d2-in(suit,suit)],
             [d1-in(less,suit), d2-in(suit,suit)],      % d1 [l,s]: switch to touch_to(d1)
             [d1-in(suit,suit), d2-in(suit,suit)],
             [d1-in(suit,suit), d2-in(suit,suit)] ]).   % d1 [s,s]: chamfers butting

:- begin_tests(executor, [setup(kb_reset)]).

test(touch_succeeds) :-
    touch_ok(S),
    run(touch(d2), new, S, R, E),
    assertion(R == success),
    assertion(memberchk(switch(approach_to(d2), touch_to(d2), [d2-[l,s]]), E)),
    assertion(memberchk(success(touch(d2)), E)).

test(touch_commands_modes) :-
    touch_ok(S),
    dry_run(touch(d2), new, S, Trace),
    Trace = [start(_, _, _, _), tick(1, _, stage(approach_to(d2)), [d2-[l,m]],
                                     [d2-cmd(position, down, range(PLo, PHi, FLo, FHi))], [])|_],
    assertion(PLo < PHi), assertion(FLo < FHi),
    memberchk(tick(4, _, _, [d2-[l,s]], [d2-cmd(force, up, _)], _), Trace).

test(touched_short_fails) :-
    run(touch(d2), new, [[d2-in(less,more)], [d2-in(suit,more)], [d2-in(suit,more)]], R, _),
    assertion(R == fail(skill_failed(touch(d2), failed(d2, approach_to(d2), [s,m])))).

test(touch_missed_fails) :-
    run(touch(d2), new,
        [[d2-in(less,suit)], [d2-in(less,less)], [d2-in(less,less)]], R, E),
    assertion(memberchk(switch(approach_to(d2), touch_to(d2), _), E)),
    assertion(R == fail(skill_failed(touch(d2), failed(d2, touch_to(d2), [l,l])))).

test(touch_goal_direct) :-
    run(touch(d2), new, [[d2-in(suit,suit)]], R, E),
    assertion(R == success),
    assertion(\+ memberchk(switch(_, _, _), E)).

test(script_exhausted) :-
    run(touch(d2), new, [[d2-in(less,more)]], R, _),
    assertion(R == fail(script_exhausted)).

test(missing_direction, [error(existence_error(input, d1), _)]) :-
    run(fit(d1, d2), new, [[d2-in(suit,suit)]], _, _).

test(bad_value, [error(domain_error(qualitative_value, in(lots, suit)), _)]) :-
    run(touch(d2), new, [[d2-in(lots,suit)]], _, _).

test(bad_variant, [error(domain_error(fsa_variant, old))]) :-
    run(touch(d2), old, [], _, _).

test(unknown_task, [error(existence_error(skill, juggle))]) :-
    run(juggle, new, [], _, _).

test(fit_adjusts_and_resumes) :-
    fit_adjust(S),
    run(fit(d1, d2), new, S, R, E),
    assertion(R == success),
    assertion(nextto(adjust(d2, approach_to(d2), [l,m]), adjusted(d2, approach_to(d2), [l,s]), E)),
    assertion(memberchk(resume(approach_to(d1)*keep_to_leave(d2)), E)),
    assertion(memberchk(switch(approach_to(d1)*keep_to_leave(d2),
                               touch_to(d1)*keep_to_leave(d2), _), E)).

test(first_declared_adjustment_skill_wins,
     [setup(declare_lift_to), cleanup(undeclare_lift_to)]) :-
    % d2 at [l,m] is in the initial of approach_to and of lift_to (declared
    % after it): approach_to, the first that accepts, adjusts it.
    adjustment_skills(Names),
    assertion(Names == [approach_to/1, touch_to/1, lift_to/1]),
    fit_adjust(S),
    run(fit(d1, d2), new, S, _, E),
    include([X]>>(X = adjust(_, _, _)), E, Adjusts),
    assertion(Adjusts == [adjust(d2, approach_to(d2), [l,m])]).

test(fit_adjust_holds_other_direction) :-
    fit_adjust(S),
    dry_run(fit(d1, d2), new, S, Trace),
    memberchk(tick(4, _, adjust(d2, approach_to(d2)), [d2-_], Cmds, _), Trace),
    assertion(Cmds = [d2-cmd(position, _, _), d1-cmd(position, hold, _)]).

test(fit_accidental_entry) :-
    run(fit(d1, d2), new,
        [ [d1-in(less,more), d2-in(suit,suit)],
          [d1-in(less,more), d2-in(suit,less)],
          [d1-in(less,more), d2-in(suit,less)] ], R, _),
    assertion(R == success).

test(fit_d2_unadjustable_fails) :-
    run(fit(d1, d2), new,
        [ [d1-in(less,more), d2-in(suit,suit)],
          [d1-in(less,more), d2-in(suit,more)],
          [d1-in(less,more), d2-in(suit,more)] ], R, _),
    assertion(R == fail(skill_failed(fit(d1,d2), failed(d2, keep_to_leave(d2), [s,m])))).

test(fit_adjustment_fails) :-
    run(fit(d1, d2), new,
        [ [d1-in(less,more), d2-in(suit,suit)],
          [d1-in(less,more), d2-in(less,more)],
          [d1-in(less,more), d2-in(less,more)],
          [d1-in(less,more), d2-in(suit,more)],
          [d1-in(less,more), d2-in(suit,more)] ], R, _),
    assertion(R == fail(skill_failed(fit(d1,d2), adjust_failed(d2, approach_to(d2), [s,m])))).

test(fit_touch_to_d1_missed_adjusts) :-
    % d1 misses ([l,l]) in the second stage: approach_to(d1) adjusts it
    % (it is in approach_to's initial), d1 comes back to [l,s] and the
    % skill resumes at touch_to(d1) x keep_to_leave(d2).
    run(fit(d1, d2), new,
        [ [d1-in(less,suit), d2-in(suit,suit)],
          [d1-in(less,less), d2-in(suit,suit)],
          [d1-in(less,less), d2-in(suit,suit)],
          [d1-in(less,suit), d2-in(suit,suit)],
          [d1-in(less,suit), d2-in(suit,suit)],
          [d1-in(suit,suit), d2-in(suit,suit)],
          [d1-in(suit,suit), d2-in(suit,suit)] ], R, E),
    assertion(memberchk(adjust(d1, approach_to(d1), [l,l]), E)),
    assertion(memberchk(resume(touch_to(d1)*keep_to_leave(d2)), E)),
    assertion(R == success).

test(adjust_by_touch_to_is_general) :-
    run(guarded(d1, d2), new,
        [ [d1-in(less,more), d2-in(suit,suit)],
          [d1-in(less,more), d2-in(more,suit)],
          [d1-in(less,more), d2-in(more,suit)],      % d2 [m,s] fails guard_to
          [d1-in(less,more), d2-in(suit,suit)],
          [d1-in(less,more), d2-in(suit,suit)],      % touch_to(d2) brings it to [s,s]
          [d1-in(less,suit), d2-in(suit,less)],
          [d1-in(less,suit), d2-in(suit,less)] ], R, E),    % default goal: both succeed
    assertion(memberchk(adjust(d2, touch_to(d2), [m,s]), E)),
    assertion(memberchk(resume(approach_to(d1)*guard_to(d2)), E)),
    assertion(R == success).

test(insert_succeeds) :-
    run(insert(d2), new,
        [ [d2-in(less,more)], [d2-in(less,more)], [d2-in(suit,suit)], [d2-in(suit,suit)] ], R, _),
    assertion(R == success).

test(insert_overshoot_fails) :-
    run(insert(d2), new,
        [ [d2-in(less,more)], [d2-in(less,less)], [d2-in(less,less)] ], R, _),
    assertion(R == fail(skill_failed(insert(d2), failed(d2, push_to(d2), [l,l])))).

peg_script(S) :-
    touch_ok(T),
    fit_adjust(F),
    I = [ [d2-in(less,more)], [d2-in(less,more)], [d2-in(suit,suit)], [d2-in(suit,suit)] ],
    append([T, F, I], S).

test(peg_in_hole_succeeds) :-
    peg_script(S),
    run(peg_in_hole, new, S, R, E),
    assertion(R == success),
    include([X]>>(X = success(_)), E, Succ),
    assertion(Succ == [success(touch(d2)), success(fit(d1,d2)), success(insert(d2))]).

test(peg_in_hole_fit_failure_fails_task) :-
    touch_ok(T),
    append(T, [ [d1-in(less,more), d2-in(suit,suit)],
                [d1-in(suit,more), d2-in(suit,suit)],
                [d1-in(suit,more), d2-in(suit,suit)] ], S),
    run(peg_in_hole, new, S, R, _),
    assertion(R == fail(skill_failed(fit(d1,d2), failed(d1, approach_to(d1), [s,m])))).

test(peg_in_hole_ranges_change_per_skill) :-
    peg_script(S),
    dry_run(peg_in_hole, new, S, Trace),
    findall(Sk-R, ( member(tick(_, Sk, _, _, Cmds, _), Trace), member(d2-cmd(_, _, R), Cmds) ), Pairs),
    memberchk(touch(d2)-range(_, _, 1.0, 5.0), Pairs),
    memberchk(fit(d1,d2)-range(_, _, 2.0, 6.0), Pairs).

test(legacy_passes_mixed_states) :-
    S = [ [d2-in(less,more)], [d2-in(less,suit)], [d2-in(less,suit)],
          [d2-in(suit,suit)], [d2-in(suit,suit)] ],
    dry_run(touch(d2), legacy, S, Trace),
    assertion(last(Trace, result(success))),
    assertion(memberchk(tick(2, _, _, [d2-[l,msl]], _, _), Trace)),
    assertion(memberchk(tick(4, _, _, [d2-[msl,s]], _, _), Trace)).

test(legacy_mixed_state_runs_on) :-
    dry_run(touch(d2), legacy, [[d2-in(less,more)], [d2-in(suit,more)]], Trace),
    memberchk(tick(2, _, _, [d2-[msl,m]], _, _), Trace).

test(exec_tick_after_done) :-
    exec_start(touch(d2), new, E0),
    exec_tick(E0, [d2-in(suit,suit)], E1, _, St1),
    assertion(St1 == done(success)),
    exec_tick(E1, [d2-in(suit,suit)], E2, C2, St2),
    assertion(E2 == E1), assertion(C2 == []), assertion(St2 == St1).

%   One lift-off of d2 in fit(d1,d2): keep_to_leave(d2) fails at [l,m],
%   approach_to(d2) brings it back to [l,s], the stage resumes.
lift_off([ [d1-in(less,more), d2-in(less,more)], [d1-in(less,more), d2-in(less,more)],
           [d1-in(less,more), d2-in(less,suit)], [d1-in(less,more), d2-in(less,suit)] ]).

%   fit(d1,d2) with N lift-offs of d2, then d1 butts and the skill ends.
fit_lift_offs(N, Script) :-
    lift_off(Cycle),
    rep(N, Cycle, Cycles),
    append(Cycles, Flat),
    End = [ [d1-in(less,suit), d2-in(suit,suit)], [d1-in(less,suit), d2-in(suit,suit)],
            [d1-in(suit,suit), d2-in(suit,suit)], [d1-in(suit,suit), d2-in(suit,suit)] ],
    append([[[d1-in(less,more), d2-in(suit,suit)]], Flat, End], Script).

adjust_count(Events, N) :-
    aggregate_all(count, member(adjust(_, _, _), Events), N).

test(adjust_limit_reached_still_succeeds) :-
    % Exactly Max adjustments are allowed: the skill still succeeds.
    adjust_limit(Max),
    fit_lift_offs(Max, S),
    run(fit(d1, d2), new, S, R, E),
    adjust_count(E, N),
    assertion(N == Max),
    assertion(R == success).

test(adjust_limit_one_more_fails) :-
    % The (Max+1)-th lift-off is not adjusted: the skill fails at once.
    adjust_limit(Max),
    Max1 is Max + 1,
    fit_lift_offs(Max1, S),
    run(fit(d1, d2), new, S, R, E),
    adjust_count(E, N),
    assertion(N == Max),
    assertion(R == fail(skill_failed(fit(d1,d2), adjust_limit(Max)))).

test(adjust_limit_is_small) :-
    % The limit the two tests above sit on is a real bound, not 0.
    adjust_limit(Max),
    assertion((integer(Max), Max >= 1, Max =< 32)).

test(resume_at_the_interrupted_stage) :-
    % D1 is at [m,s], in the initial of both stages, when the adjustment of
    % d2 in the second stage ends: the skill resumes at the second stage
    % (the interrupted one), not at the first that would accept.
    run(overlap(d1, d2), new,
        [ [d1-in(less,more), d2-in(suit,suit)],     % d1 [l,m]
          [d1-in(less,suit), d2-in(suit,suit)],
          [d1-in(less,suit), d2-in(suit,suit)],     % d1 [l,s]: switch to stage 2
          [d1-in(more,suit), d2-in(suit,suit)],
          [d1-in(more,suit), d2-in(suit,suit)],     % d1 [m,s]
          [d1-in(more,suit), d2-in(less,more)],
          [d1-in(more,suit), d2-in(less,more)],     % d2 [l,m]: keep_to_leave fails
          [d1-in(more,suit), d2-in(less,suit)],
          [d1-in(more,suit), d2-in(less,suit)],     % d2 [l,s]: adjusted, resume
          [d1-in(suit,suit), d2-in(less,suit)],
          [d1-in(suit,suit), d2-in(less,suit)] ],   % d1 [s,s]: goal
        R, E),
    assertion(memberchk(switch(near_to(d1)*keep_to_leave(d2), touch_to(d1)*keep_to_leave(d2),
                               [d1-[l,s], d2-[s,s]]), E)),
    assertion(memberchk(adjusted(d2, approach_to(d2), [l,s]), E)),
    include([X]>>(X = resume(_)), E, Resumes),
    assertion(Resumes == [resume(touch_to(d1)*keep_to_leave(d2))]),
    assertion(R == success).

:- end_tests(executor).
