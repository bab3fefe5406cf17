:- module(fsa,
          [ fsa_transition/6,
            primitive/3,
            fsa_output/4,
            fsa_variant/1,
            fsa_state/1,
            fsa_input/1,
            fsa_output_symbol/1,
            check_variant/1,
            check_primitive/1
          ]).

/** <module> Control primitives as Mealy automata

A control primitive watches one quantity (position or force) in one
task-frame direction. Its sensor input is qualitative (`more`, `suit`,
`less`), its state the believed state of the quantity (`m` too much, `s`
suitable, `l` too little, `msl` not known, the start state), and its
output an action on the quantity (`up` raise it, `down` lower it, `hold`).

Two variants are kept, selectable per run:

  - `new`: the paper's automaton (Fig. 3(b), reconstructed). Every change
    of a known state goes through `msl` once and every state accepts every
    input.
  - `legacy`: the earlier automaton [21], as the paper's text describes
    it (also called `legacy_s_jumps` by the Python side). Identical except
    that from `s` it jumps directly to `m` (on `more`) or `l` (on `less`);
    `m` and `l` still go through `msl`.
  - `legacy_direct`: the other reading of [21]: every known state jumps
    straight to the state the reading names (one reading decides), never
    through `msl` once a state is known.

All variants are total.

The output of a primitive depends only on the state it enters (so the
output "at" a state is well defined, see fsa_output/4):

  | target | enters m | enters s | enters l | enters msl |
  |--------|----------|----------|----------|------------|
  | s      | down     | hold     | up       | hold       |
  | m      | hold     | up       | up       | hold       |
  | l      | down     | down     | hold     | hold       |
  | check  | hold     | hold     | hold     | hold       |

@see docs/skill-language.md for the tables written out.
*/

:- use_module(library(error)).
:- use_module(library(lists)).

%!  primitive(?Prim, ?Quantity, ?Target) is nondet.
%
%   Prim is one of the eight control primitives; Quantity is `position`
%   or `force`, Target is `s`, `m`, `l` (a `_to_X` primitive leads the
%   state to X) or `check` (observe only).

primitive(position_to_s, position, s).
primitive(position_to_m, position, m).
primitive(position_to_l, position, l).
primitive(position_check, position, check).
primitive(force_to_s, force, s).
primitive(force_to_m, force, m).
primitive(force_to_l, force, l).
primitive(force_check, force, check).

%!  fsa_variant(?Variant) is nondet.
%
%   Variant is `new` (every change through msl), `legacy` (direct jumps
%   out of `s` only) or `legacy_direct` (direct jumps out of every known
%   state).

fsa_variant(new).
fsa_variant(legacy).
fsa_variant(legacy_direct).

%!  fsa_state(?State) is nondet.
%
%   State is a primitive's state: `msl`, `m`, `s` or `l`.

fsa_state(msl).
fsa_state(m).
fsa_state(s).
fsa_state(l).

%!  fsa_input(?Input) is nondet.
%
%   Input is a qualitative sensor value: `more`, `suit` or `less`.

fsa_input(more).
fsa_input(suit).
fsa_input(less).

%!  fsa_output_symbol(?Output) is nondet.
%
%   Output is an action: `up`, `down` or `hold`.

fsa_output_symbol(up).
fsa_output_symbol(down).
fsa_output_symbol(hold).

%!  check_variant(@Variant) is det.
%
%   Throw an instantiation or `domain_error(fsa_variant, Variant)` unless
%   Variant is one of fsa_variant/1.

check_variant(Variant) :-
    must_be(atom, Variant),
    (   fsa_variant(Variant)
    ->  true
    ;   domain_error(fsa_variant, Variant)
    ).

%!  check_primitive(@Prim) is det.
%
%   Throw `existence_error(primitive, Prim)` unless Prim is a primitive.

check_primitive(Prim) :-
    must_be(atom, Prim),
    (   primitive(Prim, _, _)
    ->  true
    ;   existence_error(primitive, Prim)
    ).

%!  fsa_transition(?Variant, ?Prim, ?State0, ?Input, ?State, ?Output) is nondet.
%
%   The transition table of primitive Prim in Variant: in State0, on
%   Input, the automaton moves to State and outputs Output. Total and
%   deterministic in (Variant, Prim, State0, Input); enumerates all 192
%   rows when called unbound.

fsa_transition(Variant, Prim, State0, Input, State, Output) :-
    fsa_variant(Variant),
    primitive(Prim, _, Target),
    fsa_state(State0),
    fsa_input(Input),
    next_state(Variant, State0, Input, State),
    target_output(Target, State, Output).

%!  next_state(+Variant, +State0, +Input, -State) is det.
%
%   The transition function shared by all primitives of a variant.

next_state(Variant, State0, Input, State) :-
    row(Variant, State0, More, Suit, Less),
    pick(Input, More, Suit, Less, State).

%!  row(+Variant, +State0, -More, -Suit, -Less) is det.
%
%   The next states from State0 on input more, suit and less (the
%   clauses cut, so both Variant and State0 must be bound).

row(_, msl, m, s, l) :- !.
row(legacy_direct, _, m, s, l) :- !.
row(_, m, m, msl, msl) :- !.
row(new, s, msl, s, msl) :- !.
row(legacy, s, m, s, l) :- !.
row(_, l, msl, msl, l).

%!  pick(+Input, +More, +Suit, +Less, -State) is det.
%
%   Select the next state of a row by input.

pick(more, S, _, _, S).
pick(suit, _, S, _, S).
pick(less, _, _, S, S).

%!  fsa_output(?Variant, ?Prim, ?State, ?Output) is nondet.
%
%   Output is what Prim outputs when it enters (or stays in) State. The
%   same in both variants (Variant is accepted for symmetry).

fsa_output(Variant, Prim, State, Output) :-
    fsa_variant(Variant),
    primitive(Prim, _, Target),
    fsa_state(State),
    target_output(Target, State, Output).

%!  target_output(+Target, +State, -Output) is det.
%
%   Output of a primitive with Target on entering State (the table in
%   the module header).

target_output(Target, State, Output) :-
    out_row(Target, M, S, L, Msl),
    pick_state(State, M, S, L, Msl, Output).

%!  out_row(?Target, ?OutM, ?OutS, ?OutL, ?OutMsl) is nondet.
%
%   Outputs of a primitive with Target on entering m, s, l and msl.

out_row(s, down, hold, up, hold).
out_row(m, hold, up, up, hold).
out_row(l, down, down, hold, hold).
out_row(check, hold, hold, hold, hold).

%!  pick_state(+State, +M, +S, +L, +Msl, -X) is det.
%
%   Select the entry of a row by state.

pick_state(m, X, _, _, _, X).
pick_state(s, _, X, _, _, X).
pick_state(l, _, _, X, _, X).
pick_state(msl, _, _, _, X, X).
