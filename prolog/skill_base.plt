:- use_module(skill_base).
:- use_module(skill_lang).

known(S) :- member(F, [m,s,l]), member(P, [m,s,l]), S = [F,P].

:- begin_tests(skill_base).

test(sets_disjoint, [forall(member(CS, [approach_to(d1), touch_to(d1), keep_to_leave(d1), push_to(d1)]))]) :-
    control_skill_def(CS, _, I, S, F, _),
    assertion((I \== [], S \== [], F \== [])),  % the foralls below have cases
    forall(member(X, I), assertion(\+ memberchk(X, S))),
    forall(member(X, I), assertion(\+ memberchk(X, F))),
    forall(member(X, S), assertion(\+ memberchk(X, F))).

test(approach_sets_cover_known_states) :-
    control_skill_def(approach_to(d2), position, I, S, F, prims(position_to_s, force_check)),
    append([I, S, F], All),
    forall(known(X), assertion(memberchk(X, All))).

test(paper_sets) :-
    control_skill_def(approach_to(d2), position, I, S, F, _),
    assertion(subset([[l,m]], I)),
    assertion(S == [[l,s],[s,s],[m,s]]),
    assertion(subset([[s,m],[m,m]], F)),
    control_skill_def(touch_to(d2), force, TI, TS, TF, prims(position_check, force_to_s)),
    assertion(TI-TS == [[l,s],[m,s]]-[[s,s]]),
    assertion(subset([[l,l]], TF)).

% touch_to's fail set beyond the paper's [l,l] (docs/verification.md): contact
% past the landmark ([_,l]) or pushed back above it ([_,m]) ends the stage.
test(touch_to_fails_off_the_landmark) :-
    control_skill_def(touch_to(d2), force, _, _, TF, _),
    assertion(TF == [[l,l],[s,l],[m,l],[s,m],[m,m]]).

test(keep_to_leave_product_order) :-
    control_skill_def(keep_to_leave(d2), force, _, _, _, Prims),
    assertion(Prims == prims(position_check, force_to_s)).

test(adjusters_in_order) :-
    adjustment_skills(L),
    assertion(L == [approach_to/1, touch_to/1]).

test(task_reduces_to_three_skills) :-
    process_plan(peg_in_hole, task(peg_in_hole, Skills)),
    findall(N, member(skill(N, _, _), Skills), Names),
    assertion(Names == [touch(d2), fit(d1, d2), insert(d2)]).

test(targets_declared) :-
    assertion(skill_target_def(fit(d1, d2), d1, hole_edge, butting)),
    assertion(skill_target_def(insert(d2), d2, hole_bottom, seating)).

:- end_tests(skill_base).
