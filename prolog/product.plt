:- use_module(product).
:- use_module(fsa).

:- begin_tests(product).

approach(prims(position_to_s, force_check)).
keep(prims(position_check, force_to_s)).

test(approach_new_10) :-
    approach(A),
    product_state_count(new, [A], N),
    assertion(N == 10).

test(approach_legacy_16) :-
    approach(A),
    product_state_count(legacy, [A], N),
    assertion(N == 16).

test(approach_legacy_direct_10_no_mixed) :-
    % One reading decides: both components leave msl on the first tick
    % and never return, so only the 9 known pairs and the start remain.
    approach(A),
    product_automaton(legacy_direct, [A], States, _),
    length(States, N),
    assertion(N == 10),
    forall(member([[F,P]], States),
           assertion(( F == msl, P == msl ; F \== msl, P \== msl ))).

test(new_has_no_mixed_msl) :-
    approach(A),
    product_automaton(new, [A], States, _),
    length(States, N),
    assertion(N == 10),                 % the forall below has cases
    forall(member([[F,P]], States),
           assertion(( F == msl, P == msl ; F \== msl, P \== msl ))).

test(legacy_reaches_mixed) :-
    approach(A),
    product_automaton(legacy, [A], States, _),
    assertion(memberchk([[msl,s]], States)).

test(fit_new_100) :-
    approach(A), keep(K),
    product_state_count(new, [A, K], N),
    assertion(N == 100).

test(fit_legacy_256) :-
    approach(A), keep(K),
    product_state_count(legacy, [A, K], N),
    assertion(N == 256).

test(collapse_outputs_hold) :-
    cs_step(new, position_to_s, force_check, [l,m], in(suit,more), S, O),
    assertion(S == [msl,msl]),
    assertion(O == out(hold,hold)).

test(approach_moves_down) :-
    cs_step(new, position_to_s, force_check, [l,m], in(less,more), S, O),
    assertion(S == [l,m]),
    assertion(O == out(hold,down)).

test(legacy_no_collapse) :-
    cs_step(legacy, position_to_s, force_check, [l,m], in(suit,more), S, _),
    assertion(S == [msl,m]).

test(transitions_total) :-
    approach(A),
    product_automaton(new, [A], States, Ts),
    length(States, N), length(Ts, T),
    assertion(T =:= N*9).

test(bad_variant, [error(domain_error(fsa_variant, x))]) :-
    approach(A),
    product_automaton(x, [A], _, _).

:- end_tests(product).
