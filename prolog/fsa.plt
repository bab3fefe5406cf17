:- use_module(fsa).

:- begin_tests(fsa).

test(table_size) :-
    aggregate_all(count, fsa_transition(_, _, _, _, _, _), N),
    assertion(N =:= 3*8*4*3).

test(deterministic, [forall((fsa_variant(V), primitive(P,_,_), fsa_state(S0), fsa_input(I)))]) :-
    findall(S-O, fsa_transition(V, P, S0, I, S, O), L),
    assertion(L = [_]).

test(new_position_to_s, [forall(member(S0-I-S-O,
        [ msl-more-m-down, msl-suit-s-hold, msl-less-l-up,
          m-more-m-down, m-suit-msl-hold, m-less-msl-hold,
          s-more-msl-hold, s-suit-s-hold, s-less-msl-hold,
          l-more-msl-hold, l-suit-msl-hold, l-less-l-up ]))]) :-
    fsa_transition(new, position_to_s, S0, I, S1, O1),
    assertion(S1-O1 == S-O).

test(new_changes_go_through_msl,
     [forall((primitive(P,_,_), fsa_transition(new, P, S0, _, S, _),
              S0 \== msl, S \== S0))]) :-
    assertion(S == msl).

test(legacy_direct_jumps_from_every_known_state) :-
    fsa_transition(legacy_direct, position_to_s, m, suit, s, hold),
    fsa_transition(legacy_direct, position_to_s, l, more, m, down),
    fsa_transition(legacy_direct, position_to_s, s, less, l, up),
    fsa_transition(legacy_direct, force_to_m, msl, suit, s, up),
    \+ fsa_transition(legacy_direct, _, m, _, msl, _),
    \+ fsa_transition(legacy_direct, _, s, _, msl, _),
    \+ fsa_transition(legacy_direct, _, l, _, msl, _).

test(legacy_jumps_from_s) :-
    fsa_transition(legacy, position_to_s, s, more, m, down),
    fsa_transition(legacy, position_to_s, s, less, l, up),
    fsa_transition(legacy, force_to_s, m, suit, msl, hold).

test(to_m_outputs) :-
    fsa_transition(new, position_to_m, msl, suit, s, up),
    fsa_transition(new, position_to_m, msl, more, m, hold),
    fsa_transition(new, position_to_m, l, less, l, up),
    fsa_transition(new, position_to_m, s, more, msl, hold).

test(to_l_outputs) :-
    fsa_transition(new, force_to_l, msl, suit, s, down),
    fsa_transition(new, force_to_l, m, more, m, down),
    fsa_transition(new, force_to_l, l, less, l, hold).

test(check_always_holds, [forall(fsa_transition(_, position_check, _, _, _, O))]) :-
    assertion(O == hold).

test(bad_variant, [error(domain_error(fsa_variant, old))]) :-
    check_variant(old).

test(unknown_primitive, [error(existence_error(primitive, push))]) :-
    check_primitive(push).

:- end_tests(fsa).
