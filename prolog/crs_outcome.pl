:- module(crs_outcome,
          [ crs_outcome_fields/2,
            outcome_fields/2,
            outcome_text/3
          ]).

/** <module> Why a run or a step ended, as fields for the Python bridge

The executor ends a skill with a reason term, e.g.
`skill_failed(touch(d2), failed(d2, approach_to(d2), [s,m]))`, and a stage
with its Final, the states it ended in, e.g. `[d2-[l,s]]`. Python shows
them (crs_py/outcome.py) from the flat list of atoms outcome_fields/2
makes, so it never reads the term's text:

    [Form, Kind, Skill, Process, Functor, Direction, Detail, F, P | States]

  - Form: how the outcome is worded: `failed`, `adjust_failed`,
    `no_switch`, `no_stage_after_adjust`, `adjust_limit`, `timeout`,
    `error`, `states` (a list of `Dir-[F,P]`), `state` (one `[F,P]`),
    `word` (an atom) or `other` (any other term);
  - Kind: what happened; the Form, but the name of an atom or of any
    other term, and for `skill_failed(Skill, Why)` the Kind of Why;
  - Skill: the text of the skill that failed ('' for none);
  - Process: the text of the control skill, stage or process concerned;
  - Functor: the name of Process (how it fails is worded by it);
  - Direction: the direction concerned;
  - Detail: a text the wording shows as it is (the state when it is not
    a pair `[F,P]`, the count of adjust_limit/1, the arguments of
    error/N, the term itself for Form `other` and `word`, with `_` as a
    space in a plain word);
  - F, P: the state `[F,P]` of Direction ('' '' for none);
  - States: `Dir, F, P` for each direction's state, in the term's order.

Every field is an atom, '' for none. outcome_text/3 writes such a term for
the bridge with its variables named `_` (and `_A`, `_B`... for a variable
that occurs more than once), so no variable numbers reach Python.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(crs_text, [text_term/2, term_text/2]).

%!  crs_outcome_fields(+Text, -Fields) is det.
%
%   Fields (outcome_fields/2) of the reason or Final term whose text is
%   Text (read with the operators of the skill language, crs_text).
%
%   @error instantiation_error if Text is unbound
%   @error syntax_error(_) if Text is not a term

crs_outcome_fields(Text, Fields) :-
    must_be(text, Text),
    text_term(Text, Term),
    outcome_fields(Term, Fields).

%!  outcome_fields(+Term, -Fields) is det.
%
%   Fields is the flat list of atoms of the reason or Final Term
%   described in the module header. The texts in Fields name Term's
%   variables as outcome_text/3 does.

outcome_fields(Term, Fields) :-
    copy_term(Term, Copy),
    name_variables(Copy),
    named_fields(Copy, Fields).

%!  named_fields(+Term, -Fields) is det.
%
%   outcome_fields/2 of Term whose variables are named (name_variables/1).

named_fields(Term, Fields) :-
    (   compound(Term),
        Term = skill_failed(Skill, Why)
    ->  named_fields(Why, [Form, Kind, _|Rest]),
        text_atom(Skill, SkillA),
        Fields = [Form, Kind, SkillA|Rest]
    ;   shape_fields(Term, Form, Kind, Process, Direction, Detail, State, States),
        (   Process == ''
        ->  Functor = ''
        ;   callable(Process)
        ->  functor(Process, Functor, _)
        ;   text_atom(Process, Functor)
        ),
        maplist(text_atom, [Process, Direction], [ProcessA, DirectionA]),
        (   State = [F, P]
        ->  true
        ;   F = '', P = ''
        ),
        foldl(state_triple, States, Triples, []),
        Fields = [Form, Kind, '', ProcessA, Functor, DirectionA, Detail, F, P|Triples]
    ).

%!  shape_fields(+Term, -Form, -Kind, -Process, -Direction, -Detail,
%!               -State, -States) is det.
%
%   The parts of Term by its shape (see the module header): Process and
%   Direction are terms ('' for none), Detail an atom, State a pair
%   `[F,P]` of atoms or '' and States a list of `Dir-[F,P]`.

shape_fields(Term, Form, Kind, Process, Direction, Detail, State, States) :-
    (   compound(Term),
        Term =.. [Name, D, CS, S],
        memberchk(Name, [failed, adjust_failed])
    ->  Form = Name, Kind = Name, Process = CS, Direction = D,
        text_atom(S, Detail),
        (   pair_state(S)
        ->  State = S, States = [D-S]
        ;   State = '', States = []
        )
    ;   compound(Term),
        Term = no_switch(Stage, Final)
    ->  Form = no_switch, Kind = no_switch, Process = Stage, Direction = '',
        text_atom(Final, Detail), State = '',
        (   dir_states(Final, States)
        ->  true
        ;   States = []
        )
    ;   compound(Term),
        Term = no_stage_after_adjust(D, S)
    ->  Form = no_stage_after_adjust, Kind = Form, Process = '', Direction = D,
        text_atom(S, Detail), States = [],
        (   pair_state(S)
        ->  State = S
        ;   State = ''
        )
    ;   compound(Term),
        Term = adjust_limit(N)
    ->  Form = adjust_limit, Kind = Form, Process = '', Direction = '',
        text_atom(N, Detail), State = '', States = []
    ;   compound(Term),
        Term = timeout(P)
    ->  Form = timeout, Kind = timeout, Process = P, Direction = '',
        Detail = '', State = '', States = []
    ;   compound(Term),
        compound_name_arguments(Term, error, Args),
        Args \== []
    ->  Form = error, Kind = error, Process = '', Direction = '',
        maplist(text_atom, Args, ArgTexts),
        atomic_list_concat(ArgTexts, ',', Detail),
        State = '', States = []
    ;   dir_states(Term, States)
    ->  Form = states, Kind = states, Process = '', Detail = '',
        (   States = [D-S]
        ->  Direction = D, State = S
        ;   Direction = '', State = ''
        )
    ;   pair_state(Term)
    ->  Form = state, Kind = state, Process = '', Direction = '', Detail = '',
        State = Term, States = []
    ;   Process = '', Direction = '', State = '', States = [],
        text_atom(Term, Text),
        (   atom(Term)
        ->  Form = word, Kind = Term, plain_words(Term, Detail)
        ;   Form = other, Detail = Text,
            (   compound(Term)
            ->  compound_name_arity(Term, Kind, _)
            ;   Kind = Text
            )
        )
    ).

%!  pair_state(@State) is semidet.
%
%   State is a pair `[F,P]` of primitive state names (atoms of the
%   letters a-z, e.g. `[l,s]`).

pair_state(State) :-
    nonvar(State),
    State = [F, P],
    letters_atom(F),
    letters_atom(P).

%!  letters_atom(@X) is semidet.
%
%   X is a non-empty atom of the letters a-z.

letters_atom(X) :-
    atom(X),
    X \== '',
    atom_codes(X, Cs),
    forall(member(C, Cs), between(0'a, 0'z, C)).

%!  dir_states(@Term, -States) is semidet.
%
%   Term is a non-empty list of `Dir-[F,P]` (or a single `Dir-[F,P]`),
%   Dir a direction name `d1`, `d2`...; States is that list.

dir_states(Term, States) :-
    nonvar(Term),
    (   Term = _-_
    ->  States = [Term]
    ;   is_list(Term),
        Term \== [],
        States = Term
    ),
    maplist(dir_state, States).

%!  dir_state(@DirState) is semidet.
%
%   DirState is `Dir-[F,P]` with Dir a direction name (`d` and digits)
%   and `[F,P]` a pair state (pair_state/1).

dir_state(DirState) :-
    nonvar(DirState),
    DirState = D-S,
    atom(D),
    atom_codes(D, [0'd|Ds]),
    Ds \== [],
    forall(member(C, Ds), between(0'0, 0'9, C)),
    pair_state(S).

%!  state_triple(+DirState, -Fields, ?Tail) is det.
%
%   The fields `Dir, F, P` of `Dir-[F,P]`, a difference list ending in
%   Tail.

state_triple(D-[F, P], [D, F, P|T], T).

%!  plain_words(+Atom, -Words) is det.
%
%   Words is Atom with `_` as a space when Atom is a plain word (the
%   letters a-z and `_`, e.g. `not_inserted`), else Atom itself.

plain_words(Atom, Words) :-
    atom_codes(Atom, Cs),
    (   Cs \== [],
        forall(member(C, Cs), ( between(0'a, 0'z, C) ; C =:= 0'_ ))
    ->  atomic_list_concat(Parts, '_', Atom),
        atomic_list_concat(Parts, ' ', Words)
    ;   Words = Atom
    ).

%!  text_atom(+Term, -Atom) is det.
%
%   Atom is the text of Term (term_text/2), '' for ''.

text_atom(Term, Atom) :-
    (   Term == ''
    ->  Atom = ''
    ;   term_text(Term, S),
        atom_string(Atom, S)
    ).

%!  outcome_text(+Term, +Options, -Atom) is det.
%
%   Atom is Term written by write_term/2 with Options and
%   `numbervars(true)`, its variables named `_` and a variable that
%   occurs more than once `_A`, `_B`... (`_A1` after `_Z`), in the order
%   they first occur. Term is not changed.

outcome_text(Term, Options, Atom) :-
    must_be(list, Options),
    copy_term(Term, Copy),
    name_variables(Copy),
    with_output_to(atom(Atom), write_term(Copy, [numbervars(true)|Options])).

%!  name_variables(!Term) is det.
%
%   Bind the variables of Term to `'$VAR'(Name)` (outcome_text/3).

name_variables(Term) :-
    term_variables(Term, Vars),
    term_singletons(Term, Singles),
    name_variables(Vars, Singles, 0).

%!  name_variables(+Vars, +Singletons, +I) is det.
%
%   Bind each variable of Vars to `'$VAR'(Name)`: `_` for one of
%   Singletons, else the I-th repeated name (`_A` for I = 0).

name_variables([], _, _).
name_variables([V|Vs], Singles, I) :-
    (   member(S, Singles),
        S == V
    ->  V = '$VAR'('_'),
        name_variables(Vs, Singles, I)
    ;   Letter is 0'A + I mod 26,
        K is I // 26,
        (   K =:= 0
        ->  atom_codes(Name, [0'_, Letter])
        ;   format(atom(Name), '_~c~d', [Letter, K])
        ),
        V = '$VAR'(Name),
        I1 is I + 1,
        name_variables(Vs, Singles, I1)
    ).
