:- module(product,
          [ cs_step/7,
            cs_output/5,
            stage_step/6,
            reachable/5,
            product_automaton/4,
            product_state_count/3,
            primitive_automaton/4
          ]).

/** <module> Products of control primitives

Two kinds of product (MODEL.md section 3 and 4):

  - Within one direction (a control skill): a position primitive and a
    force primitive in the same direction. States are written
    `[Force, Position]` as in the paper, inputs `in(ForceIn, PosIn)`,
    outputs `out(ForceOut, PosOut)`.
    In the `new` variant the product moves to `[msl,msl]` (and outputs
    `hold, hold`) whenever either component's next state is `msl`, so its
    reachable states are the nine known pairs plus `[msl,msl]` (10). In
    the `legacy` variant it is the plain independent product (16).
  - Across directions (a stage): the plain product of the per-direction
    control-skill automata; a state is a list of `[F,P]` pairs, one per
    direction in the order given.

Reachability counts start from the all-`msl` state and use every input.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(assoc)).
:- use_module(fsa).

%!  cs_step(+Variant, +PosPrim, +ForcePrim, +State0, +Input, -State, -Output) is det.
%
%   One step of the control-skill product in one direction. State0 and
%   State are `[F,P]`, Input is `in(ForceIn, PosIn)`, Output is
%   `out(ForceOut, PosOut)`.

cs_step(Variant, PosPrim, ForcePrim, [F0,P0], in(FI,PI), State, Output) :-
    fsa_transition(Variant, ForcePrim, F0, FI, F1, FO1),
    fsa_transition(Variant, PosPrim, P0, PI, P1, PO1),
    (   Variant == new,
        ( F1 == msl ; P1 == msl )
    ->  State = [msl,msl],
        Output = out(hold, hold)
    ;   State = [F1,P1],
        Output = out(FO1, PO1)
    ).

%!  cs_output(+Variant, +PosPrim, +ForcePrim, +State, -Output) is det.
%
%   The output `out(ForceOut, PosOut)` of the control-skill product at
%   State `[F,P]` (outputs depend only on the state entered).

cs_output(Variant, PosPrim, ForcePrim, [F,P], out(FO, PO)) :-
    fsa_output(Variant, ForcePrim, F, FO),
    fsa_output(Variant, PosPrim, P, PO).

%!  stage_step(+Variant, +Prims, +States0, +Inputs, -States, -Outputs) is det.
%
%   One step of the product across directions. Prims is a list of
%   `prims(PosPrim, ForcePrim)`, one per direction; States0, Inputs,
%   States and Outputs are lists in the same order.

stage_step(_, [], [], [], [], []).
stage_step(Variant, [prims(Pos, Force)|Prims], [S0|States0], [I|Inputs],
           [S|States], [O|Outputs]) :-
    cs_step(Variant, Pos, Force, S0, I, S, O),
    stage_step(Variant, Prims, States0, Inputs, States, Outputs).

%!  reachable(:Step, +Inputs, +Start, -States, -Transitions) is det.
%
%   Breadth-first closure of call(Step, S0, I, S, O) from Start over every
%   input in Inputs. States lists the reachable states in discovery order;
%   Transitions lists `t(S0, I, S, O)` for every reachable S0 and input.

:- meta_predicate reachable(5, +, +, -, -).

reachable(Step, Inputs, Start, States, Transitions) :-
    list_to_assoc([Start-true], Seen0),
    bfs([Start], Step, Inputs, Seen0, States, Transitions).

%!  bfs(+Queue, :Step, +Inputs, +Seen0, -States, -Transitions) is det.
%
%   Breadth-first search for reachable/5: States are the states of Queue
%   and those found after them, in order; Transitions `t(S0, I, S, O)` of
%   each state taken from Queue for every input. Seen0 is an assoc of the
%   states already queued.

bfs([], _, _, _, [], []).
bfs([S0|Queue0], Step, Inputs, Seen0, [S0|States], Transitions) :-
    findall(t(S0, I, S, O), ( member(I, Inputs), call(Step, S0, I, S, O) ), Ts),
    foldl(enqueue, Ts, Seen0-New, Seen-[]),
    append(Queue0, New, Queue),
    append(Ts, Transitions1, Transitions),
    bfs(Queue, Step, Inputs, Seen, States, Transitions1).

%!  enqueue(+Transition, +Acc0, -Acc) is det.
%
%   Queue the target S of Transition `t(S0, I, S, O)` unless seen: the
%   accumulator `Seen-New` pairs the assoc of seen states with the open
%   tail of the difference list of new states.

enqueue(t(_, _, S, _), Seen0-New0, Seen-New) :-
    (   get_assoc(S, Seen0, _)
    ->  Seen = Seen0,
        New0 = New
    ;   put_assoc(S, Seen0, true, Seen),
        New0 = [S|New]
    ).

%!  product_automaton(+Variant, +Prims, -States, -Transitions) is det.
%
%   The reachable part of the product across the directions of Prims (a
%   list of `prims(PosPrim, ForcePrim)`), from all `[msl,msl]`. A state
%   is a list of `[F,P]`, an input a list of `in(F,P)`, an output a list
%   of `out(F,P)`.

product_automaton(Variant, Prims, States, Transitions) :-
    check_variant(Variant),
    must_be(list, Prims),
    length(Prims, N),
    length(Start, N),
    maplist(=([msl,msl]), Start),
    findall(in(F,P), ( fsa_input(F), fsa_input(P) ), DirInputs),
    length(Tuple, N),
    findall(Tuple, maplist(member_of(DirInputs), Tuple), Inputs),
    reachable(stage_step(Variant, Prims), Inputs, Start, States, Transitions).

%!  member_of(+List, ?X) is nondet.
%
%   member/2 with the arguments swapped, for maplist/2.

member_of(List, X) :-
    member(X, List).

%!  product_state_count(+Variant, +Prims, -Count) is det.
%
%   Count is the number of reachable states of product_automaton/4.

product_state_count(Variant, Prims, Count) :-
    product_automaton(Variant, Prims, States, _),
    length(States, Count).

%!  primitive_automaton(+Variant, +Prim, -States, -Transitions) is det.
%
%   The full table of one primitive: States `[msl,m,s,l]`, Transitions
%   `t(S0, I, S, O)` as fsa_transition/6.

primitive_automaton(Variant, Prim, States, Transitions) :-
    check_variant(Variant),
    check_primitive(Prim),
    findall(S, fsa_state(S), States),
    findall(t(S0, I, S, O), fsa_transition(Variant, Prim, S0, I, S, O), Transitions).
