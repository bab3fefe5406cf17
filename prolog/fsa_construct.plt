:- encoding(utf8).
:- use_module(fsa_construct).
:- use_module(fsa).
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(readutil)).

/*  Tests of fsa_construct.pl: textbook subset construction and
    minimisation, and the construction of the primitives' tables from
    their nondeterministic description, checked against fsa.pl and
    against the tables as specified (written out below, independently
    of both modules).
*/

                 /*******************************
                 *           FIXTURES           *
                 *******************************/

%!  ends_ab_nfa(-NFA) is det.
%
%   The classical NFA over {a,b} for the strings ending in "ab"
%   (Hopcroft-Ullman): q0 loops, guesses the final "a" into q1.

ends_ab_nfa(nfa([a, b], [q0], [q0-[], q1-[], q2-[accept]],
                [ move(q0, a, q0, none),
                  move(q0, b, q0, none),
                  move(q0, a, q1, none),
                  move(q1, b, q2, none)
                ])).

%!  abb_nfa(-NFA) is det.
%
%   Thompson's epsilon-NFA for (a|b)*abb, the example of Aho, Sethi
%   and Ullman, "Compilers": states 0..10, 10 accepting.

abb_nfa(nfa([a, b], [0], States, Moves)) :-
    findall(S-L, (between(0, 10, S), (S =:= 10 -> L = [accept] ; L = [])),
            States),
    Moves = [ eps(0, 1), eps(0, 7), eps(1, 2), eps(1, 4), eps(3, 6),
              eps(5, 6), eps(6, 1), eps(6, 7),
              move(2, a, 3, none), move(7, a, 8, none),
              move(4, b, 5, none), move(8, b, 9, none),
              move(9, b, 10, none)
            ].

%!  mod6_dfa(-DFA) is det.
%
%   A Mealy counter mod 6 whose output says whether the count is a
%   multiple of 3: states I and I+3 are equivalent, so its minimum has
%   three states.

mod6_dfa(dfa([inc, keep], 0, States, Trans)) :-
    findall(I-[], between(0, 5, I), States),
    findall(T,
            ( between(0, 5, I),
              (   J is (I + 1) mod 6, T = t(I, inc, J, O), mult3(J, O)
              ;   T = t(I, keep, I, O), mult3(I, O)
              )
            ),
            Trans).

%!  mult3(+N, -Output) is det.

mult3(N, O) :-
    (   N mod 3 =:= 0
    ->  O = yes
    ;   O = no
    ).

%!  words(+Alphabet, +MaxLen, -Word) is nondet.
%
%   Word is a list over Alphabet of length 0..MaxLen.

words(Alphabet, MaxLen, Word) :-
    between(0, MaxLen, N),
    length(Word, N),
    maplist(letter_of(Alphabet), Word).

%!  letter_of(+Alphabet, ?X) is nondet.
%
%   X is a letter of Alphabet. (Not a yall lambda: compiled, as when
%   this file is loaded after library(yall), `[X]>>member(X, Alphabet)`
%   would copy Alphabet and enumerate endless lists.)

letter_of(Alphabet, X) :-
    member(X, Alphabet).

%!  accepts(+DFA, +Word) is semidet.

accepts(DFA, Word) :-
    dfa_run(DFA, Word, _, State),
    DFA = dfa(_, _, States, _),
    memberchk(State-Label, States),
    memberchk(accept, Label).

%!  spec_next(?Variant, ?State0, ?Input, ?State) is nondet.
%
%   The transition function as specified in the task (MODEL.md section
%   2), written out independently of fsa.pl.

spec_next(_, msl, more, m).
spec_next(_, msl, suit, s).
spec_next(_, msl, less, l).
spec_next(legacy_direct, Q, I, S) :-
    member(Q, [m, s, l]),
    member(I-S, [more-m, suit-s, less-l]).
spec_next(V, m, more, m) :-
    V \== legacy_direct.
spec_next(V, m, suit, msl) :-
    V \== legacy_direct.
spec_next(V, m, less, msl) :-
    V \== legacy_direct.
spec_next(new, s, more, msl).
spec_next(new, s, suit, s).
spec_next(new, s, less, msl).
spec_next(legacy, s, more, m).
spec_next(legacy, s, suit, s).
spec_next(legacy, s, less, l).
spec_next(V, l, more, msl) :-
    V \== legacy_direct.
spec_next(V, l, suit, msl) :-
    V \== legacy_direct.
spec_next(V, l, less, l) :-
    V \== legacy_direct.

%!  spec_output(?Target, ?Entered, ?Output) is nondet.
%
%   The specified output on entering (or keeping) a state.

spec_output(s, m, down).
spec_output(s, s, hold).
spec_output(s, l, up).
spec_output(m, m, hold).
spec_output(m, s, up).
spec_output(m, l, up).
spec_output(l, m, down).
spec_output(l, s, down).
spec_output(l, l, hold).
spec_output(check, Q, hold) :-
    member(Q, [m, s, l]).
spec_output(T, msl, hold) :-
    member(T, [s, m, l, check]).

%!  spec_rows(+Variant, +Prim, -Rows) is det.

spec_rows(Variant, Prim, Rows) :-
    atomic_list_concat([_Quantity|Parts], '_', Prim),
    (   Parts = [check]
    ->  Target = check
    ;   Parts = [to, Target]
    ),
    findall(row(S0, I, S, O),
            ( spec_next(Variant, S0, I, S),
              spec_output(Target, S, O)
            ),
            Rows0),
    sort(Rows0, Rows).

%!  prims(-Prims) is det.

prims([ position_to_s, position_to_m, position_to_l, position_check,
        force_to_s, force_to_m, force_to_l, force_check ]).

%!  doc_text(-Text) is det.
%
%   The text of docs/automata.md, found from this module's file.

doc_text(Text) :-
    module_property(fsa_construct, file(File)),
    file_directory_name(File, Dir),
    directory_file_path(Dir, '../docs/automata.md', Doc),
    read_file_to_string(Doc, Text, [encoding(utf8)]).

                 /*******************************
                 *      SUBSET CONSTRUCTION     *
                 *******************************/

:- begin_tests(determinise).

test(ends_ab_subsets) :-
    ends_ab_nfa(NFA),
    determinise(NFA, DFA),
    DFA = dfa(_, Start, States, _),
    assertion(Start == [q0]),
    pairs_keys(States, Subsets),
    msort(Subsets, Sorted),
    assertion(Sorted == [[q0], [q0, q1], [q0, q2]]),
    assertion(memberchk([q0, q2]-[accept], States)),
    dfa_state_count(DFA, 3).

test(ends_ab_language) :-
    ends_ab_nfa(NFA),
    determinise(NFA, DFA),
    forall(words([a, b], 7, W),
           (   append(_, [a, b], W)
           ->  assertion(accepts(DFA, W))
           ;   assertion(\+ accepts(DFA, W))
           )).

test(ends_ab_already_minimal) :-
    ends_ab_nfa(NFA),
    determinise(NFA, DFA),
    minimise(DFA, Min),
    dfa_state_count(Min, 3).

test(abb_epsilon_subsets) :-
    abb_nfa(NFA),
    determinise(NFA, DFA),
    DFA = dfa(_, Start, States, Trans),
    A = [0, 1, 2, 4, 7],
    B = [1, 2, 3, 4, 6, 7, 8],
    C = [1, 2, 4, 5, 6, 7],
    D = [1, 2, 4, 5, 6, 7, 9],
    E = [1, 2, 4, 5, 6, 7, 10],
    assertion(Start == A),
    pairs_keys(States, Subsets),
    assertion(Subsets == [A, B, C, D, E]),
    msort(Trans, SortedTrans),
    msort([ t(A, a, B, none), t(A, b, C, none), t(B, a, B, none),
            t(B, b, D, none), t(C, a, B, none), t(C, b, C, none),
            t(D, a, B, none), t(D, b, E, none), t(E, a, B, none),
            t(E, b, C, none) ], Expected),
    assertion(SortedTrans == Expected).

test(abb_minimise_merges_a_and_c) :-
    abb_nfa(NFA),
    determinise(NFA, DFA),
    minimise(DFA, Min, Classes),
    dfa_state_count(Min, 4),
    assertion(memberchk(0-[[0, 1, 2, 4, 7], [1, 2, 4, 5, 6, 7]], Classes)),
    forall(words([a, b], 7, W),
           (   append(_, [a, b, b], W)
           ->  assertion(accepts(Min, W))
           ;   assertion(\+ accepts(Min, W))
           )).

test(partial_no_dead_state) :-
    NFA = nfa([a, b], [p], [p-[], q-[]], [move(p, a, q, x)]),
    determinise(NFA, DFA),
    assertion(DFA == dfa([a, b], [p], [[p]-[], [q]-[]],
                         [t([p], a, [q], x)])),
    assertion(\+ dfa_run(DFA, [b], _, _)).

test(output_conflict,
     [ error(domain_error(deterministic_output,
                          outputs([p], a, [x, y])))
     ]) :-
    NFA = nfa([a], [p], [p-[], q-[], r-[]],
              [move(p, a, q, x), move(p, a, r, y)]),
    determinise(NFA, _).

test(outputs_agree_is_fine) :-
    NFA = nfa([a], [p], [p-[], q-[], r-[]],
              [move(p, a, q, x), move(p, a, r, x)]),
    determinise(NFA, DFA),
    assertion(DFA = dfa(_, _, _, [t([p], a, [q, r], x)])).

test(not_an_nfa, [error(type_error(nfa, foo))]) :-
    determinise(foo, _).

test(unknown_state, [error(existence_error(state, zz))]) :-
    determinise(nfa([a], [p], [p-[]], [move(p, a, zz, x)]), _).

test(unknown_start, [error(existence_error(state, zz))]) :-
    determinise(nfa([a], [zz], [p-[]], []), _).

test(unknown_input, [error(existence_error(input, c))]) :-
    determinise(nfa([a], [p], [p-[]], [move(p, c, p, x)]), _).

test(duplicate_state, [error(domain_error(unique_states, p))]) :-
    determinise(nfa([a], [p], [p-[], p-[x]], []), _).

test(bad_move, [error(domain_error(nfa_move, go(p)))]) :-
    determinise(nfa([a], [p], [p-[]], [go(p)]), _).

:- end_tests(determinise).

                 /*******************************
                 *          MINIMISATION        *
                 *******************************/

:- begin_tests(minimise).

test(mod6_to_mod3) :-
    mod6_dfa(DFA),
    minimise(DFA, Min, Classes),
    dfa_state_count(Min, 3),
    pairs_values(Classes, Members0),
    msort(Members0, Members),
    assertion(Members == [[0, 3], [1, 4], [2, 5]]),
    forall(words([inc, keep], 6, W),
           ( dfa_run(DFA, W, O1, _),
             dfa_run(Min, W, O2, _),
             assertion(O1 == O2)
           )).

test(canonical_numbering) :-
    mod6_dfa(DFA),
    minimise(DFA, Min),
    assertion(Min == dfa([inc, keep], 0, [0-[], 1-[], 2-[]],
                         [ t(0, inc, 1, no), t(0, keep, 0, yes),
                           t(1, inc, 2, no), t(1, keep, 1, no),
                           t(2, inc, 0, yes), t(2, keep, 2, no)
                         ])).

test(unreachable_dropped) :-
    DFA = dfa([a], s0, [s0-[], s1-[], dead-[]],
              [t(s0, a, s1, x), t(s1, a, s0, y), t(dead, a, dead, z)]),
    minimise(DFA, Min, Classes),
    dfa_state_count(Min, 2),
    assertion(Classes == [0-[s0], 1-[s1]]).

test(labels_separate_states) :-
    DFA = dfa([a], p, [p-[x], q-[y]], [t(p, a, q, o), t(q, a, p, o)]),
    minimise(DFA, Min),
    dfa_state_count(Min, 2),
    DFA2 = dfa([a], p, [p-[], q-[]], [t(p, a, q, o), t(q, a, p, o)]),
    minimise(DFA2, Min2),
    dfa_state_count(Min2, 1).

test(undefined_transition_distinguishes) :-
    DFA = dfa([a, b], p, [p-[], q-[], r-[]],
              [t(p, a, q, o), t(q, a, r, o), t(r, a, r, o), t(r, b, r, o)]),
    minimise(DFA, Min),
    dfa_state_count(Min, 3).

test(check_primitive_needs_labels) :-
    % The check primitive outputs hold everywhere: as a plain Mealy
    % machine it is one state; the labels keep m, s, l and msl apart.
    primitive_nfa(new, position_check, NFA),
    determinise(NFA, DFA),
    minimise(DFA, Min),
    dfa_state_count(Min, 4),
    DFA = dfa(Is, S, States, Ts),
    findall(St-[], member(St-_, States), Unlabelled),
    minimise(dfa(Is, S, Unlabelled, Ts), Min1),
    dfa_state_count(Min1, 1).

test(not_deterministic,
     [error(domain_error(deterministic_transition, p-a))]) :-
    minimise(dfa([a], p, [p-[]], [t(p, a, p, x), t(p, a, p, y)]), _).

test(not_a_dfa, [error(type_error(dfa, nfa(a)))]) :-
    minimise(nfa(a), _).

test(bad_transition, [error(domain_error(dfa_transition, go))]) :-
    dfa_state_count(dfa([a], p, [p-[]], [go]), _).

:- end_tests(minimise).

                 /*******************************
                 *           PRIMITIVES         *
                 *******************************/

:- begin_tests(primitives).

%   fsa.pl's tables are made from construct_table/3's at load time: this
%   checks that materialising them (order, naming) keeps every row.

test(equals_fsa_tables, [forall((member(V, [new, legacy, legacy_direct]),
                                 prims(Ps), member(P, Ps)))]) :-
    construct_table(V, P, Rows0),
    msort(Rows0, Rows),
    findall(row(S0, I, S, O), fsa:fsa_transition(V, P, S0, I, S, O),
            Fsa0),
    msort(Fsa0, Fsa),
    assertion(Rows == Fsa),
    length(Rows, 12).

test(equals_specified_tables, [forall((member(V, [new, legacy, legacy_direct]),
                                       prims(Ps), member(P, Ps)))]) :-
    construct_table(V, P, Rows0),
    msort(Rows0, Rows),
    spec_rows(V, P, Spec),
    assertion(Rows == Spec).

test(start_is_msl, [forall(member(V, [new, legacy, legacy_direct]))]) :-
    primitive_dfa(V, position_to_s, dfa(_, Start, States, _)),
    memberchk(Start-Label, States),
    assertion(msort(Label, [l, m, s])).

test(row_order) :-
    construct_table(new, position_to_s, Rows),
    Rows = [First|_],
    assertion(First == row(msl, more, m, down)),
    last(Rows, Last),
    assertion(Last == row(l, less, l, up)).

test(description_is_nondeterministic, [forall(member(V, [new, legacy]))]) :-
    primitive_nfa(V, force_to_s, nfa(_, _, _, Moves)),
    findall(S, member(move(belief(m), suit, S, _), Moves), Dests),
    assertion(Dests == [maybe(m), maybe(s), maybe(l)]),
    assertion(memberchk(eps(unknown, maybe(s)), Moves)).

test(minimise_merges_start_and_doubt,
     [forall((member(V, [new, legacy]), prims(Ps), member(P, Ps)))]) :-
    primitive_nfa(V, P, NFA),
    determinise(NFA, DFA),
    dfa_state_count(DFA, 5),
    minimise(DFA, Min, Classes),
    dfa_state_count(Min, 4),
    assertion(Classes ==
              [ 0-[ [unknown, maybe(l), maybe(m), maybe(s)],
                    [maybe(l), maybe(m), maybe(s)]
                  ],
                1-[[belief(m)]],
                2-[[belief(s)]],
                3-[[belief(l)]]
              ]).

test(legacy_differs_only_from_s, [forall(member(P, [position_to_s]))]) :-
    construct_table(new, P, New),
    construct_table(legacy, P, Legacy),
    subtract(New, Legacy, OnlyNew),
    assertion(OnlyNew == [row(s, more, msl, hold), row(s, less, msl, hold)]).

test(force_equals_position,
     [forall(member(G, [to_s, to_m, to_l, check]))]) :-
    atom_concat(position_, G, PP),
    atom_concat(force_, G, FP),
    forall(member(V, [new, legacy]),
           ( construct_table(V, PP, R1),
             construct_table(V, FP, R2),
             assertion(R1 == R2)
           )).

test(naive_belief_subsets_fail,
     [ error(domain_error(deterministic_output,
                          outputs(_, more, [down, hold])))
     ]) :-
    % Without the maybe(Q) hypotheses (a contradicted belief goes to all
    % three beliefs), the start {m,s,l} reading `more` mixes the output
    % of belief(m) (down) with that of a lost belief (hold).
    primitive_nfa(new, position_to_s, nfa(Is, _, _, Moves0)),
    findall(M,
            ( member(M0, Moves0),
              M0 = move(belief(Q), R, S0, O),
              (   S0 = maybe(Q1)
              ->  S = belief(Q1)
              ;   S = S0
              ),
              M = move(belief(Q), R, S, O)
            ),
            Moves),
    States = [belief(m)-[m], belief(s)-[s], belief(l)-[l]],
    determinise(nfa(Is, [belief(m), belief(s), belief(l)], States, Moves), _).

test(bad_variant, [error(domain_error(fsa_variant, newer))]) :-
    construct_table(newer, position_to_s, _).

test(bad_primitive, [error(existence_error(primitive, position_to_x))]) :-
    construct_table(new, position_to_x, _).

test(unbound_variant, [error(instantiation_error)]) :-
    construct_table(_, position_to_s, _).

:- end_tests(primitives).

                 /*******************************
                 *             DOCS             *
                 *******************************/

:- begin_tests(docs).

test(tables_in_docs, [forall((member(V, [new, legacy]),
                              member(P, [position_to_s, position_to_m,
                                         position_to_l, position_check])))]) :-
    doc_text(Doc),
    table_markdown(V, P, Md),
    assertion(sub_string(Doc, _, _, _, Md)).

test(nfa_in_docs, [forall(member(V, [new, legacy]))]) :-
    doc_text(Doc),
    nfa_markdown(V, position_to_s, Md),
    assertion(sub_string(Doc, _, _, _, Md)).

:- end_tests(docs).
