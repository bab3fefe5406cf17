:- module(fsa_construct,
          [ determinise/2,              % +NFA, -DFA
            minimise/2,                 % +DFA, -MinDFA
            minimise/3,                 % +DFA, -MinDFA, -Classes
            dfa_state_count/2,          % +DFA, -N
            dfa_run/4,                  % +DFA, +Inputs, -Outputs, -State
            primitive_nfa/3,            % +Variant, +Prim, -NFA
            primitive_dfa/3,            % +Variant, +Prim, -MinDFA
            construct_table/3,          % +Variant, +Prim, -Rows
            target_table/3,             % +Variant, +Target, -Rows
            target_outputs/3,           % +Variant, +Target, -Outputs
            table_markdown/3,           % +Variant, +Prim, -Markdown
            nfa_markdown/3              % +Variant, +Prim, -Markdown
          ]).
:- encoding(utf8).
:- use_module(library(apply)).
:- use_module(library(assoc)).
:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(ordsets)).
:- use_module(library(pairs)).

/** <module> Subset construction and minimisation of Mealy automata

The paper (section 3.1) describes a control primitive as a
nondeterministic automaton -- "receiving an input in a state and giving
an output, the next state is not uniquely determined" -- and makes it
deterministic by subset construction and state minimisation
(Hopcroft-Ullman). This module carries both algorithms, general over
any finite Mealy automaton, and the hand-written nondeterministic
description of each primitive from which they construct the tables of
module `fsa`: fsa.pl loads this module and materialises fsa_transition/6
and fsa_output/4 as facts at load time from target_table/3 and
target_outputs/3, so the variants (doubts/2 below) are defined here and
nowhere else.

The description depends only on a primitive's target (s, m, l or
check) and the variant; the Prim-level predicates (primitive_nfa/3,
construct_table/3, ...) look the target up in fsa:primitive/3. To keep
the two modules free of a load-order cycle, this module does not import
`fsa`: it calls it module-qualified and loads it at the end of this
file, once everything here is defined.

Terms
-----

A nondeterministic Mealy automaton (NFA) is

    nfa(Inputs, Starts, States, Moves)

  - Inputs: list of input symbols (the alphabet, in a fixed order).
  - Starts: list of start states (their epsilon closure is the DFA start).
  - States: list of `State-Label`, every state once; Label is a list of
    atoms, the state's labelling (see below).
  - Moves: list of `move(State0, Input, State, Output)` (on Input in
    State0, output Output and go to State; several moves may leave
    State0 on the same Input) and `eps(State0, State)` (an epsilon move:
    State0 may silently be State).

A deterministic Mealy automaton (DFA) is

    dfa(Inputs, Start, States, Transitions)

with States a list of `State-Label` and Transitions a list of
`t(State0, Input, State, Output)`, at most one per State0 and Input. A
missing transition is undefined (the DFA is partial); no dead state is
added.

Outputs
-------

Subset construction is over inputs; outputs ride on the edges. From a
subset D on input I, every move of every member of D must give the same
output, otherwise determinise/2 throws
`domain_error(deterministic_output, outputs(D, I, Outputs))`: the
description is then not a Mealy machine in the sense of the paper (the
output must not depend on which hypothesis is true).

Labels
------

Each NFA state carries a label, a set of atoms. The label of a subset is
the union of its members' labels. For an acceptor the label `[accept]`
on final states gives exactly the classical acceptance of a subset; for
a control primitive the label is the set of qualities (m, s, l) the
quantity may have, so the subset that admits all three is named `msl`,
literally as in the paper. Minimisation starts from the partition by
label, so it never merges states the upper levels tell apart; it merges
states with equal label and equal outputs for every input sequence.
*/

                 /*******************************
                 *       SUBSET CONSTRUCTION    *
                 *******************************/

%!  determinise(+NFA, -DFA) is det.
%
%   DFA is the subset construction of NFA: its states are the epsilon
%   closed sets of NFA states (ordsets) reachable from the closure of
%   the start states, numbered in no way (the sets are the states); a
%   state's label is the union of its members' labels. States are listed
%   in breadth-first discovery order with inputs taken in the order of
%   the alphabet; transitions in the same order. Only non-empty subsets
%   are states: an input no member can read has no transition.
%
%   @error type_error(nfa, NFA) if NFA is not an nfa/4 term; see
%          check_nfa/1 for the other errors.
%   @error domain_error(deterministic_output, outputs(D, I, Os)) if the
%          moves of subset D on input I disagree on the output.

determinise(NFA, DFA) :-
    check_nfa(NFA),
    NFA = nfa(Inputs, Starts, States, Moves),
    nfa_maps(Moves, MoveMap, EpsMap),
    list_to_assoc(States, LabelMap),
    eps_closure(Starts, EpsMap, Start),
    list_to_assoc([Start-true], Seen0),
    explore([Start], Inputs, MoveMap, EpsMap, Seen0, _Seen,
            [Start], OrderRev, [], TransRev),
    reverse(OrderRev, Order),
    reverse(TransRev, Trans),
    maplist(subset_label(LabelMap), Order, Labelled),
    DFA = dfa(Inputs, Start, Labelled, Trans).

%!  nfa_maps(+Moves, -MoveMap, -EpsMap) is det.
%
%   MoveMap maps `State0-Input` to the list of `State-Output` pairs of
%   the moves leaving State0 on Input; EpsMap maps State0 to the ordset
%   of its epsilon successors.

nfa_maps(Moves, MoveMap, EpsMap) :-
    partition(is_eps, Moves, Eps, Labelled),
    findall((S0-I)-(S-O), member(move(S0, I, S, O), Labelled), MovePairs),
    group_to_assoc(MovePairs, MoveMap),
    findall(S0-S, member(eps(S0, S), Eps), EpsPairs),
    group_to_assoc(EpsPairs, EpsMap0),
    map_assoc(list_to_ord_set, EpsMap0, EpsMap).

%!  is_eps(+Move) is semidet.
%
%   True if Move is an epsilon move.

is_eps(eps(_, _)).

%!  group_to_assoc(+Pairs, -Assoc) is det.
%
%   Assoc maps each key of Pairs to the list of its values, in order.

group_to_assoc(Pairs, Assoc) :-
    msort(Pairs, Sorted),
    group_pairs_by_key(Sorted, Grouped),
    list_to_assoc(Grouped, Assoc).

%!  eps_closure(+States, +EpsMap, -Closure) is det.
%
%   Closure is the ordset of all states reachable from States by zero or
%   more epsilon moves.

eps_closure(States, EpsMap, Closure) :-
    list_to_ord_set(States, Set),
    closure_(Set, EpsMap, Set, Closure).

%!  closure_(+Todo, +EpsMap, +Closure0, -Closure) is det.
%
%   Worklist step of eps_closure/3: Closure0 is the set found so far,
%   Todo the members whose epsilon successors are not yet added.

closure_([], _, Closure, Closure).
closure_([S|Todo0], EpsMap, Closure0, Closure) :-
    (   get_assoc(S, EpsMap, Next)
    ->  ord_subtract(Next, Closure0, New),
        ord_union(Closure0, New, Closure1),
        append(New, Todo0, Todo)
    ;   Closure1 = Closure0,
        Todo = Todo0
    ),
    closure_(Todo, EpsMap, Closure1, Closure).

%!  explore(+Queue, +Inputs, +MoveMap, +EpsMap, +Seen0, -Seen,
%!          +Order0, -Order, +Trans0, -Trans) is det.
%
%   Breadth-first subset construction. Queue holds discovered subsets
%   whose transitions are not yet built; Seen0/Seen the set of
%   discovered subsets; Order0/Order the discovered subsets, newest
%   first; Trans0/Trans the transitions, newest first.

explore([], _, _, _, Seen, Seen, Order, Order, Trans, Trans).
explore([D|Queue0], Inputs, MoveMap, EpsMap, Seen0, Seen,
        Order0, Order, Trans0, Trans) :-
    subset_steps(Inputs, D, MoveMap, EpsMap, Seen0, Seen1,
                 [], NewRev, Trans0, Trans1),
    reverse(NewRev, New),
    append(Queue0, New, Queue),
    append(NewRev, Order0, Order1),
    explore(Queue, Inputs, MoveMap, EpsMap, Seen1, Seen,
            Order1, Order, Trans1, Trans).

%!  subset_steps(+Inputs, +D, +MoveMap, +EpsMap, +Seen0, -Seen,
%!               +New0, -New, +Trans0, -Trans) is det.
%
%   Build the transitions of subset D on each of Inputs, adding the
%   subsets not seen before to New0/New (newest first).

subset_steps([], _, _, _, Seen, Seen, New, New, Trans, Trans).
subset_steps([I|Is], D, MoveMap, EpsMap, Seen0, Seen,
             New0, New, Trans0, Trans) :-
    (   subset_move(D, I, MoveMap, EpsMap, D1, Output)
    ->  Trans1 = [t(D, I, D1, Output)|Trans0],
        (   get_assoc(D1, Seen0, _)
        ->  Seen1 = Seen0,
            New1 = New0
        ;   put_assoc(D1, Seen0, true, Seen1),
            New1 = [D1|New0]
        )
    ;   Seen1 = Seen0,
        New1 = New0,
        Trans1 = Trans0
    ),
    subset_steps(Is, D, MoveMap, EpsMap, Seen1, Seen, New1, New,
                 Trans1, Trans).

%!  subset_move(+D, +Input, +MoveMap, +EpsMap, -D1, -Output) is semidet.
%
%   D1 is the epsilon closure of the states the members of D move to on
%   Input, and Output their common output. Fails if no member of D
%   reads Input.
%
%   @error domain_error(deterministic_output, outputs(D, Input, Os))
%          if the moves disagree on the output.

subset_move(D, Input, MoveMap, EpsMap, D1, Output) :-
    findall(S-O,
            ( member(S0, D),
              get_assoc(S0-Input, MoveMap, Targets),
              member(S-O, Targets)
            ),
            Pairs),
    Pairs \== [],
    pairs_keys_values(Pairs, Targets, Outputs0),
    sort(Outputs0, Outputs),
    (   Outputs = [Output]
    ->  true
    ;   domain_error(deterministic_output, outputs(D, Input, Outputs))
    ),
    eps_closure(Targets, EpsMap, D1).

%!  subset_label(+LabelMap, +D, -Pair) is det.
%
%   Pair is `D-Label` with Label the union of the labels of D's members.

subset_label(LabelMap, D, D-Label) :-
    foldl(union_label(LabelMap), D, [], Label).

%!  union_label(+LabelMap, +State, +Label0, -Label) is det.
%
%   Label is Label0 joined with the label of State.

union_label(LabelMap, State, Label0, Label) :-
    get_assoc(State, LabelMap, L),
    list_to_ord_set(L, Set),
    ord_union(Label0, Set, Label).

%!  check_nfa(@NFA) is det.
%
%   Throw an error unless NFA is a well-formed nfa/4 term.
%
%   @error type_error(nfa, NFA) if it is no nfa/4 term.
%   @error domain_error(unique_states, S) if S is declared twice.
%   @error existence_error(state, S) if a start or move names an
%          undeclared state S.
%   @error existence_error(input, I) if a move reads an input not in
%          the alphabet.
%   @error domain_error(nfa_move, M) if M is neither move/4 nor eps/2.

check_nfa(NFA) :-
    (   nonvar(NFA),
        NFA = nfa(Inputs, Starts, States, Moves)
    ->  true
    ;   type_error(nfa, NFA)
    ),
    must_be(list, Inputs),
    must_be(list, Starts),
    must_be(list, States),
    must_be(list, Moves),
    must_be(ground, Inputs),
    maplist(check_labelled_state, States),
    check_unique_states(States, StateSet),
    maplist(check_known_state(StateSet), Starts),
    list_to_ord_set(Inputs, InputSet),
    maplist(check_nfa_move(StateSet, InputSet), Moves).

%!  check_labelled_state(@Pair) is det.
%
%   Throw unless Pair is `State-Label` with a ground State and a list
%   of atoms as Label.

check_labelled_state(Pair) :-
    (   nonvar(Pair),
        Pair = State-Label
    ->  must_be(ground, State),
        must_be(list(atom), Label)
    ;   type_error(labelled_state, Pair)
    ).

%!  check_unique_states(+States, -StateSet) is det.
%
%   StateSet is the ordset of the states of the `State-Label` list
%   States; throw `domain_error(unique_states, S)` if S is listed twice.

check_unique_states(States, StateSet) :-
    pairs_keys(States, Keys),
    msort(Keys, Sorted),
    (   append(_, [S, S|_], Sorted)
    ->  domain_error(unique_states, S)
    ;   StateSet = Sorted
    ).

%!  check_known_state(+StateSet, @State) is det.
%
%   Throw `existence_error(state, State)` unless State is in StateSet.

check_known_state(StateSet, State) :-
    (   ground(State),
        ord_memberchk(State, StateSet)
    ->  true
    ;   existence_error(state, State)
    ).

%!  check_nfa_move(+StateSet, +InputSet, @Move) is det.
%
%   Throw unless Move is a move/4 or eps/2 term over declared states and
%   inputs, with a ground output.

check_nfa_move(StateSet, InputSet, Move) :-
    (   nonvar(Move),
        Move = move(S0, I, S, O)
    ->  check_known_state(StateSet, S0),
        check_known_state(StateSet, S),
        check_known_input(InputSet, I),
        must_be(ground, O)
    ;   nonvar(Move),
        Move = eps(S0, S)
    ->  check_known_state(StateSet, S0),
        check_known_state(StateSet, S)
    ;   domain_error(nfa_move, Move)
    ).

%!  check_known_input(+InputSet, @Input) is det.
%
%   Throw `existence_error(input, Input)` unless Input is in InputSet.

check_known_input(InputSet, Input) :-
    (   ground(Input),
        ord_memberchk(Input, InputSet)
    ->  true
    ;   existence_error(input, Input)
    ).

                 /*******************************
                 *          MINIMISATION        *
                 *******************************/

%!  minimise(+DFA, -MinDFA) is det.
%
%   As minimise/3, without the classes.

minimise(DFA, MinDFA) :-
    minimise(DFA, MinDFA, _).

%!  minimise(+DFA, -MinDFA, -Classes) is det.
%
%   MinDFA is the minimal Mealy automaton equivalent to DFA, by Moore's
%   partition refinement: unreachable states are dropped; the first
%   partition groups the states by label; a partition is refined by the
%   signature of each state -- its block and, for every input in
%   alphabet order, the output and the block of the successor (or
%   `none` if the transition is undefined) -- until the number of
%   blocks stays the same. Two states end in one block iff they have the
%   same label and, for every input sequence, the same outputs and the
%   same labels along the way.
%
%   MinDFA's states are the integers 0..N-1 in breadth-first order from
%   the start (which is 0), inputs in alphabet order, so two minimal
%   automata are isomorphic iff their terms are equal up to the labels'
%   and outputs' names. Classes lists `N-Members` for every state N of
%   MinDFA: the states of DFA merged into N (in DFA's order).
%
%   @error type_error(dfa, DFA) if DFA is not a dfa/4 term; see
%          check_dfa/1 for the other errors.

minimise(DFA, MinDFA, Classes) :-
    check_dfa(DFA),
    DFA = dfa(Inputs, Start, States, Trans),
    transition_map(Trans, TransMap),
    reachable(Start, Inputs, TransMap, Reach),
    list_to_assoc(States, LabelMap),
    include(reached(Reach), States, Live),
    pairs_keys(Live, LiveStates),
    pairs_values(Live, Labels),
    number_keys(Labels, Blocks0),
    pairs_keys_values(Part0Pairs, LiveStates, Blocks0),
    list_to_assoc(Part0Pairs, Part0),
    refine(LiveStates, Inputs, TransMap, Part0, Part),
    quotient(LiveStates, Start, Inputs, TransMap, LabelMap, Part,
             MinDFA, Classes).

%!  reached(+Reach, +Pair) is semidet.
%
%   True if the state of `State-Label` Pair is in the ordset Reach.

reached(Reach, State-_) :-
    ord_memberchk(State, Reach).

%!  transition_map(+Trans, -TransMap) is det.
%
%   TransMap maps `State0-Input` to `State-Output`.

transition_map(Trans, TransMap) :-
    findall((S0-I)-(S-O), member(t(S0, I, S, O), Trans), Pairs),
    list_to_assoc(Pairs, TransMap).

%!  reachable(+Start, +Inputs, +TransMap, -Reach) is det.
%
%   Reach is the ordset of states reachable from Start.

reachable(Start, Inputs, TransMap, Reach) :-
    reachable_([Start], Inputs, TransMap, [Start], Reach).

%!  reachable_(+Todo, +Inputs, +TransMap, +Reach0, -Reach) is det.
%
%   Worklist step of reachable/4.

reachable_([], _, _, Reach, Reach).
reachable_([S|Todo0], Inputs, TransMap, Reach0, Reach) :-
    findall(S1,
            ( member(I, Inputs),
              get_assoc(S-I, TransMap, S1-_)
            ),
            Next0),
    list_to_ord_set(Next0, Next),
    ord_subtract(Next, Reach0, New),
    ord_union(Reach0, New, Reach1),
    append(Todo0, New, Todo),
    reachable_(Todo, Inputs, TransMap, Reach1, Reach).

%!  number_keys(+Keys, -Numbers) is det.
%
%   Numbers gives each element of Keys the index (from 0) of its key
%   among the distinct keys in standard order; equal keys, equal numbers.

number_keys(Keys, Numbers) :-
    sort(Keys, Distinct),
    length(Distinct, N),
    Max is N - 1,
    numlist(0, Max, Indices),
    pairs_keys_values(IndexPairs, Distinct, Indices),
    list_to_assoc(IndexPairs, Index),
    maplist(index_of(Index), Keys, Numbers).

%!  index_of(+Index, +Key, -Number) is det.
%
%   Number is the index of Key in the assoc Index.

index_of(Index, Key, Number) :-
    get_assoc(Key, Index, Number).

%!  refine(+States, +Inputs, +TransMap, +Part0, -Part) is det.
%
%   Moore refinement: Part0 maps each state to its block number; Part is
%   the coarsest stable refinement of Part0.

refine(States, Inputs, TransMap, Part0, Part) :-
    maplist(signature(Inputs, TransMap, Part0), States, Sigs),
    number_keys(Sigs, Blocks),
    pairs_keys_values(Pairs, States, Blocks),
    list_to_assoc(Pairs, Part1),
    block_count(Part0, N0),
    block_count(Part1, N1),
    (   N1 =:= N0
    ->  Part = Part1
    ;   refine(States, Inputs, TransMap, Part1, Part)
    ).

%!  signature(+Inputs, +TransMap, +Part, +State, -Sig) is det.
%
%   Sig is `sig(Block, Steps)`: the block of State and, per input, the
%   `Output-Block` of its successor or `none`.

signature(Inputs, TransMap, Part, State, sig(Block, Steps)) :-
    get_assoc(State, Part, Block),
    maplist(step_signature(TransMap, Part, State), Inputs, Steps).

%!  step_signature(+TransMap, +Part, +State, +Input, -Step) is det.
%
%   Step is `Output-Block` of State's transition on Input, or `none`.

step_signature(TransMap, Part, State, Input, Step) :-
    (   get_assoc(State-Input, TransMap, S1-Output)
    ->  get_assoc(S1, Part, Block),
        Step = Output-Block
    ;   Step = none
    ).

%!  block_count(+Part, -N) is det.
%
%   N is the number of distinct blocks of partition Part.

block_count(Part, N) :-
    assoc_to_values(Part, Blocks),
    sort(Blocks, Distinct),
    length(Distinct, N).

%!  quotient(+States, +Start, +Inputs, +TransMap, +LabelMap, +Part,
%!           -MinDFA, -Classes) is det.
%
%   MinDFA is the quotient of the automaton by Part, renumbered
%   breadth-first from the block of Start; Classes as in minimise/3.

quotient(States, Start, Inputs, TransMap, LabelMap, Part, MinDFA, Classes) :-
    get_assoc(Start, Part, StartBlock),
    findall(B-S, (member(S, States), get_assoc(S, Part, B)), BlockPairs0),
    keysort(BlockPairs0, BlockPairs),
    group_pairs_by_key(BlockPairs, Members0),
    list_to_assoc(Members0, Members),
    bfs_number([StartBlock], Inputs, TransMap, Part, Members,
               [StartBlock-0], NumberRev, 1),
    reverse(NumberRev, Numbering),
    list_to_assoc(Numbering, Number),
    findall(t(N0, I, N, O),
            ( member(B0-N0, Numbering),
              get_assoc(B0, Members, [Rep|_]),
              member(I, Inputs),
              get_assoc(Rep-I, TransMap, S1-O),
              get_assoc(S1, Part, B1),
              get_assoc(B1, Number, N)
            ),
            Trans),
    findall(N-Label,
            ( member(B-N, Numbering),
              get_assoc(B, Members, [Rep|_]),
              get_assoc(Rep, LabelMap, Label)
            ),
            Labelled),
    findall(N-Ms,
            ( member(B-N, Numbering),
              get_assoc(B, Members, Ms)
            ),
            Classes),
    MinDFA = dfa(Inputs, 0, Labelled, Trans).

%!  bfs_number(+Queue, +Inputs, +TransMap, +Part, +Members,
%!             +Number0, -Number, +Next) is det.
%
%   Number blocks breadth-first: Number0/Number is the list of
%   `Block-Index` pairs, newest first; Next the next free index.

bfs_number([], _, _, _, _, Number, Number, _).
bfs_number([B|Queue0], Inputs, TransMap, Part, Members,
           Number0, Number, Next0) :-
    get_assoc(B, Members, [Rep|_]),
    findall(B1,
            ( member(I, Inputs),
              get_assoc(Rep-I, TransMap, S1-_),
              get_assoc(S1, Part, B1)
            ),
            Succ),
    foldl(number_new, Succ, Number0-Next0-[], Number1-Next1-NewRev),
    reverse(NewRev, New),
    append(Queue0, New, Queue),
    bfs_number(Queue, Inputs, TransMap, Part, Members, Number1, Number,
               Next1).

%!  number_new(+Block, +State0, -State) is det.
%
%   State0/State is `Numbering-Next-NewRev`: give Block the index Next
%   unless it has one.

number_new(B, Number0-Next0-New0, Number-Next-New) :-
    (   memberchk(B-_, Number0)
    ->  Number = Number0,
        Next = Next0,
        New = New0
    ;   Number = [B-Next0|Number0],
        Next is Next0 + 1,
        New = [B|New0]
    ).

%!  check_dfa(@DFA) is det.
%
%   Throw an error unless DFA is a well-formed dfa/4 term.
%
%   @error type_error(dfa, DFA) if it is no dfa/4 term.
%   @error domain_error(unique_states, S) if S is declared twice.
%   @error existence_error(state, S), existence_error(input, I) for
%          undeclared states and inputs.
%   @error domain_error(dfa_transition, T) if T is no t/4 term.
%   @error domain_error(deterministic_transition, S0-I) if State0 S0
%          has two transitions on input I.

check_dfa(DFA) :-
    (   nonvar(DFA),
        DFA = dfa(Inputs, Start, States, Trans)
    ->  true
    ;   type_error(dfa, DFA)
    ),
    must_be(list, Inputs),
    must_be(ground, Inputs),
    must_be(list, States),
    must_be(list, Trans),
    maplist(check_labelled_state, States),
    check_unique_states(States, StateSet),
    check_known_state(StateSet, Start),
    list_to_ord_set(Inputs, InputSet),
    maplist(check_dfa_transition(StateSet, InputSet), Trans),
    findall(S0-I, member(t(S0, I, _, _), Trans), Keys),
    msort(Keys, Sorted),
    (   append(_, [K, K|_], Sorted)
    ->  domain_error(deterministic_transition, K)
    ;   true
    ).

%!  check_dfa_transition(+StateSet, +InputSet, @T) is det.
%
%   Throw unless T is a t/4 term over declared states and inputs.

check_dfa_transition(StateSet, InputSet, T) :-
    (   nonvar(T),
        T = t(S0, I, S, O)
    ->  check_known_state(StateSet, S0),
        check_known_state(StateSet, S),
        check_known_input(InputSet, I),
        must_be(ground, O)
    ;   domain_error(dfa_transition, T)
    ).

%!  dfa_state_count(+DFA, -N) is det.
%
%   N is the number of states of DFA.

dfa_state_count(DFA, N) :-
    check_dfa(DFA),
    DFA = dfa(_, _, States, _),
    length(States, N).

%!  dfa_run(+DFA, +Inputs, -Outputs, -State) is semidet.
%
%   Run DFA from its start on the list Inputs: Outputs are the outputs
%   of the transitions taken, State the state reached. Fails if a
%   transition is undefined.

dfa_run(DFA, Inputs, Outputs, State) :-
    check_dfa(DFA),
    must_be(list, Inputs),
    DFA = dfa(_, Start, _, Trans),
    transition_map(Trans, TransMap),
    foldl(run_step(TransMap), Inputs, Outputs, Start, State).

%!  run_step(+TransMap, +Input, -Output, +State0, -State) is semidet.
%
%   One transition of dfa_run/4.

run_step(TransMap, Input, Output, State0, State) :-
    get_assoc(State0-Input, TransMap, State-Output).

                 /*******************************
                 *   THE PRIMITIVES' DESCRIPTION *
                 *******************************/

%   The nondeterministic description of a control primitive. The
%   quantity (position or force) and its direction do not enter it: the
%   Robot process maps `up`/`down` to motion. The NFA's states:
%
%     - unknown:   nothing has been read yet (the start);
%     - maybe(Q):  the quantity may be Q (m, s or l); no reading has
%                  confirmed it; label [Q];
%     - belief(Q): the last reading confirmed Q; label [Q].
%
%   The rules, one clause each in description_move/3:
%
%     R0  unknown may silently be any maybe(Q)                (epsilon)
%     R1  maybe(Q) reading Q's value becomes belief(Q), and the robot
%         drives toward the target from Q; a maybe(Q) reading another
%         value is refuted (no move)
%     R2  belief(Q) reading Q's value stays, driving as in R1
%     R3  belief(Q) reading another value (new; legacy only for Q = m, l):
%         the belief is lost and one contradicting reading does not say
%         where the quantity is: it may be m, s or l -- destinations not
%         unique -- and the robot holds
%     R4  where the variant does not doubt Q (legacy: Q = s;
%         legacy_direct: every Q): belief(Q) reading another value trusts
%         it and goes straight to that belief, driving from there

%!  primitive_nfa(+Variant, +Prim, -NFA) is det.
%
%   NFA is the hand-written nondeterministic description of control
%   primitive Prim (see fsa:primitive/3) in Variant (one of fsa:fsa_variant/1).
%
%   @error domain_error(fsa_variant, Variant) for an unknown variant.
%   @error existence_error(primitive, Prim) for an unknown primitive.

primitive_nfa(Variant, Prim, NFA) :-
    prim_target(Variant, Prim, Target),
    target_nfa(Variant, Target, NFA).

%!  prim_target(+Variant, +Prim, -Target) is det.
%
%   Check Variant and Prim (fsa:check_variant/1, fsa:check_primitive/1)
%   and give Prim's Target (fsa:primitive/3).

prim_target(Variant, Prim, Target) :-
    fsa:check_variant(Variant),
    fsa:check_primitive(Prim),
    fsa:primitive(Prim, _Quantity, Target).

%!  target_nfa(+Variant, +Target, -NFA) is det.
%
%   NFA is the nondeterministic description of a primitive with Target
%   (s, m, l or check) in Variant; primitive_nfa/3 without the checks.

target_nfa(Variant, Target, NFA) :-
    must_be(atom, Variant),
    must_be(atom, Target),
    findall(Q, quality(Q), Qs),
    findall(maybe(Q)-[Q], member(Q, Qs), Maybes),
    findall(belief(Q)-[Q], member(Q, Qs), Beliefs),
    append([[unknown-[]], Maybes, Beliefs], States),
    findall(M, description_move(Variant, Target, M), Moves),
    findall(I, reads(_, I), Inputs),
    NFA = nfa(Inputs, [unknown], States, Moves).

%!  description_move(?Variant, +Target, -Move) is nondet.
%
%   Move is a move of the description of a primitive with Target in
%   Variant: rules R0 to R4 above.

description_move(_, _, eps(unknown, maybe(Q))) :-              % R0
    quality(Q).
description_move(_, Target, move(maybe(Q), R, belief(Q), O)) :- % R1
    reads(Q, R),
    drive(Target, Q, O).
description_move(_, Target, move(belief(Q), R, belief(Q), O)) :- % R2
    reads(Q, R),
    drive(Target, Q, O).
description_move(Variant, _, move(belief(Q), R, maybe(Q1), hold)) :- % R3
    quality(Q),
    doubts(Variant, Q),
    contradicts(Q, R),
    quality(Q1).
description_move(Variant, Target, move(belief(Q0), R, belief(Q), O)) :- % R4
    quality(Q0),
    \+ doubts(Variant, Q0),
    contradicts(Q0, R),
    reads(Q, R),
    drive(Target, Q, O).

%!  quality(?Q) is nondet.
%
%   Q is a qualitative state of the quantity, in the order m, s, l
%   (too much, suitable, too little).

quality(m).
quality(s).
quality(l).

%!  reads(?Q, ?Input) is nondet.
%
%   A quantity in state Q is read as Input.

reads(m, more).
reads(s, suit).
reads(l, less).

%!  contradicts(+Q, -Input) is nondet.
%
%   Input is a reading that disagrees with a belief of Q.

contradicts(Q, Input) :-
    reads(_, Input),
    \+ reads(Q, Input).

%!  doubts(?Variant, ?Q) is semidet.
%
%   In Variant, a contradicted belief of Q is lost (R3); otherwise the
%   contradicting reading is trusted (R4). `legacy_direct` doubts none.

doubts(new, Q) :-
    quality(Q).
doubts(legacy, m).
doubts(legacy, l).

%!  drive(+Target, +Q, -Output) is det.
%
%   Output drives a quantity in state Q toward Target: `down` if Q is
%   above it, `up` if below, `hold` at it; a `check` target always
%   holds.

drive(check, _, hold) :-
    !.
drive(Target, Q, Output) :-
    rank(Target, RT),
    rank(Q, RQ),
    compare(Order, RQ, RT),
    order_output(Order, Output).

%!  rank(?Q, ?Rank) is nondet.
%
%   Rank orders the qualities: l below s below m.

rank(l, 1).
rank(s, 2).
rank(m, 3).

%!  order_output(?Order, ?Output) is nondet.
%
%   The output for a state above (>), at (=) or below (<) the target.

order_output(>, down).
order_output(=, hold).
order_output(<, up).

%!  primitive_dfa(+Variant, +Prim, -MinDFA) is det.
%
%   MinDFA is the minimised subset construction of primitive_nfa/3.

primitive_dfa(Variant, Prim, MinDFA) :-
    prim_target(Variant, Prim, Target),
    target_dfa(Variant, Target, MinDFA).

%!  target_dfa(+Variant, +Target, -MinDFA) is det.
%
%   MinDFA is the minimised subset construction of target_nfa/3.

target_dfa(Variant, Target, MinDFA) :-
    target_nfa(Variant, Target, NFA),
    determinise(NFA, DFA),
    minimise(DFA, MinDFA).

%!  construct_table(+Variant, +Prim, -Rows) is det.
%
%   Rows is the transition table constructed for Prim in Variant from
%   its description, as `row(State0, Input, State, Output)`, states
%   named by their labels (m, s, l, msl: the qualities the quantity may
%   have), rows in the order msl, m, s, l and inputs more, suit, less.
%
%   @error domain_error(unique_state_names, Names) if two states of the
%          minimal automaton carry the same name.

construct_table(Variant, Prim, Rows) :-
    prim_target(Variant, Prim, Target),
    target_table(Variant, Target, Rows).

%!  target_table(+Variant, +Target, -Rows) is det.
%
%   construct_table/3 for a primitive with Target (s, m, l or check),
%   without checking Variant. fsa.pl makes fsa_transition/6 from it.

target_table(Variant, Target, Rows) :-
    named_dfa(Variant, Target, Inputs, _Start, Trans, NameOf),
    findall(row(N0, I, N1, O),
            ( member(N0, [msl, m, s, l]),
              member(Ix, Inputs),
              member(t(S0, Ix, S1, O), Trans),
              get_assoc(S0, NameOf, N0),
              I = Ix,
              get_assoc(S1, NameOf, N1)
            ),
            Rows).

%!  target_outputs(+Variant, +Target, -Outputs) is det.
%
%   Outputs is a list of `State-Output`, in the order msl, m, s, l: what
%   a primitive with Target outputs when it enters (or stays in) State.
%   It is the output of the transitions into State (they agree: the
%   output depends on the state entered); a state that no transition
%   enters (msl in `legacy_direct`, where msl is only the start) gives
%   the start output, start_output/1. fsa.pl makes fsa_output/4 from it.
%
%   @error domain_error(output_of_state, State-Outputs) if the
%          transitions into State disagree on the output.

target_outputs(Variant, Target, Outputs) :-
    named_dfa(Variant, Target, _Inputs, Start, Trans, NameOf),
    get_assoc(Start, NameOf, StartName),
    findall(N-O,
            ( member(N, [msl, m, s, l]),
              state_output(Trans, NameOf, StartName, N, O)
            ),
            Outputs).

%!  state_output(+Trans, +NameOf, +StartName, +Name, -Output) is semidet.
%
%   Output of entering the state named Name (see target_outputs/3);
%   fails if no state has that name.

state_output(Trans, NameOf, StartName, Name, Output) :-
    findall(O,
            ( member(t(_, _, S1, O), Trans),
              get_assoc(S1, NameOf, Name)
            ),
            Os0),
    sort(Os0, Os),
    (   Os = [Output]
    ->  true
    ;   Os = []
    ->  Name == StartName,
        start_output(Output)
    ;   domain_error(output_of_state, Name-Os)
    ).

%!  start_output(?Output) is det.
%
%   Before its first reading a primitive knows nothing of the quantity
%   and drives it nowhere: it holds.

start_output(hold).

%!  named_dfa(+Variant, +Target, -Inputs, -Start, -Trans, -NameOf) is det.
%
%   The minimal automaton of target_dfa/3 with NameOf, an assoc from
%   its states to their names (state_name/2).
%
%   @error domain_error(unique_state_names, Names) if two states of the
%          minimal automaton carry the same name.

named_dfa(Variant, Target, Inputs, Start, Trans, NameOf) :-
    target_dfa(Variant, Target, dfa(Inputs, Start, States, Trans)),
    maplist(state_name, States, NamePairs),
    pairs_values(NamePairs, Names),
    (   sort(Names, Distinct),
        length(Distinct, N),
        length(Names, N)
    ->  true
    ;   domain_error(unique_state_names, Names)
    ),
    list_to_assoc(NamePairs, NameOf).

%!  state_name(+Pair, -NamePair) is det.
%
%   NamePair is `State-Name` for the `State-Label` Pair: the qualities
%   of Label in the order m, s, l, concatenated (so [l,m,s] is `msl`).
%
%   @error domain_error(quality_label, Label) unless Label is a
%          non-empty set of qualities.

state_name(State-Label, State-Name) :-
    findall(Q, (quality(Q), memberchk(Q, Label)), Qs),
    length(Qs, N),
    length(Label, N),
    N > 0,
    !,
    atomic_list_concat(Qs, Name).
state_name(_-Label, _) :-
    domain_error(quality_label, Label).

                 /*******************************
                 *        DOCUMENTATION         *
                 *******************************/

%!  table_markdown(+Variant, +Prim, -Markdown) is det.
%
%   Markdown is construct_table/3's table as a Markdown table string,
%   one line per state, cells `State / Output`.

table_markdown(Variant, Prim, Markdown) :-
    construct_table(Variant, Prim, Rows),
    findall(Line,
            ( member(S0, [msl, m, s, l]),
              findall(Cell,
                      ( member(I, [more, suit, less]),
                        memberchk(row(S0, I, S, O), Rows),
                        format(string(Cell), "~w / ~w", [S, O])
                      ),
                      Cells),
              atomic_list_concat(Cells, ' | ', Row),
              format(string(Line), "| ~w | ~w |~n", [S0, Row])
            ),
            Lines),
    atomic_list_concat(["| from \\ input | more | suit | less |\n",
                        "|---|---|---|---|\n" | Lines], Atom),
    atom_string(Atom, Markdown).

%!  nfa_markdown(+Variant, +Prim, -Markdown) is det.
%
%   Markdown lists the moves of primitive_nfa/3 as a Markdown table,
%   moves with the same start, input and output on one line with all
%   their destinations; epsilon moves have input `ε` and output `-`.

nfa_markdown(Variant, Prim, Markdown) :-
    primitive_nfa(Variant, Prim, nfa(_, _, States, Moves)),
    pairs_keys(States, StateOrder),
    findall(Line,
            ( member(S0, StateOrder),
              member(I-O, [eps-(-), more-_, suit-_, less-_]),
              findall(O1-S,
                      ( member(M, Moves),
                        nfa_move_parts(M, S0, I, O1, S)
                      ),
                      Pairs),
              Pairs \== [],
              pairs_keys(Pairs, Os0),
              sort(Os0, Os),
              member(O, Os),
              findall(Text,
                      ( member(O-S, Pairs),
                        format(string(Text), "~q", [S])
                      ),
                      Texts),
              atomic_list_concat(Texts, ', ', Dests1),
              input_text(I, IText),
              format(string(Line), "| ~q | ~w | ~w | ~w |~n",
                     [S0, IText, O, Dests1])
            ),
            Lines),
    atomic_list_concat(["| from | input | output | to |\n",
                        "|---|---|---|---|\n" | Lines], Atom),
    atom_string(Atom, Markdown).

%!  nfa_move_parts(+Move, ?State0, ?Input, ?Output, ?State) is semidet.
%
%   Move goes from State0 on Input with Output to State; an epsilon
%   move has Input `eps` and Output `-`.

nfa_move_parts(move(S0, I, S, O), S0, I, O, S).
nfa_move_parts(eps(S0, S), S0, eps, -, S).

%!  input_text(+Input, -Text) is det.
%
%   Text shows Input in a table; epsilon as `ε`.

input_text(eps, 'ε') :-
    !.
input_text(I, I).

%   Loaded last, see the module header: fsa.pl loads this module and
%   builds its tables from it; loading fsa here (nothing imported) makes
%   the Prim-level predicates work when this file is loaded on its own.

:- use_module(fsa, []).
