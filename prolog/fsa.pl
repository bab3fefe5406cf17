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

The tables are not written here: they are constructed from the
primitives' nondeterministic description by subset construction and
minimisation (fsa_construct.pl, which also defines what each variant
does) and materialised as facts when this file is loaded (see
term_expansion/2 below), so a lookup is a first-argument-indexed fact.

@see docs/skill-language.md for the tables written out.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(fsa_construct, [target_table/3, target_outputs/3]).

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

%!  term_expansion(+Term, -Facts) is semidet.
%
%   Expand the markers `transition_table` and `output_table` (of this
%   module only) into the facts of transition_row/6 and output_row/4,
%   constructed by fsa_construct:target_table/3 and
%   fsa_construct:target_outputs/3 for every variant and primitive, in
%   the order of fsa_variant/1, primitive/3, fsa_state/1 and fsa_input/1.

term_expansion(transition_table, Facts) :-
    findall(transition_row(V, Prim, S0, I, S, O),
            ( fsa_variant(V),
              primitive(Prim, _, Target),
              target_table(V, Target, Rows),
              fsa_state(S0),
              fsa_input(I),
              memberchk(row(S0, I, S, O), Rows)
            ),
            Facts).
term_expansion(output_table, Facts) :-
    findall(output_row(V, Prim, S, O),
            ( fsa_variant(V),
              primitive(Prim, _, Target),
              target_outputs(V, Target, Outputs),
              fsa_state(S),
              memberchk(S-O, Outputs)
            ),
            Facts).

%!  transition_row(?Variant, ?Prim, ?State0, ?Input, ?State, ?Output) is nondet.
%
%   The facts of fsa_transition/6, made at load time by term_expansion/2.

transition_table.

%!  output_row(?Variant, ?Prim, ?State, ?Output) is nondet.
%
%   The facts of fsa_output/4, made at load time by term_expansion/2.

output_table.

%!  fsa_transition(?Variant, ?Prim, ?State0, ?Input, ?State, ?Output) is nondet.
%
%   The transition table of primitive Prim in Variant: in State0, on
%   Input, the automaton moves to State and outputs Output. Total and
%   deterministic in (Variant, Prim, State0, Input), and det when those
%   four are bound (a lookup of the facts transition_row/6, cut: the
%   facts' index alone would leave a choicepoint); enumerates all rows
%   when called unbound, in the order variant, primitive, state, input.

fsa_transition(Variant, Prim, State0, Input, State, Output) :-
    (   nonvar(Variant),
        nonvar(Prim),
        nonvar(State0),
        nonvar(Input)
    ->  transition_row(Variant, Prim, State0, Input, State, Output),
        !
    ;   transition_row(Variant, Prim, State0, Input, State, Output)
    ).

%!  fsa_output(?Variant, ?Prim, ?State, ?Output) is nondet.
%
%   Output is what Prim outputs when it enters (or stays in) State. The
%   same in every variant (Variant is accepted for symmetry). Det when
%   Variant, Prim and State are bound.

fsa_output(Variant, Prim, State, Output) :-
    (   nonvar(Variant),
        nonvar(Prim),
        nonvar(State)
    ->  output_row(Variant, Prim, State, Output),
        !
    ;   output_row(Variant, Prim, State, Output)
    ).
