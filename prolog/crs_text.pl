:- module(crs_text,
          [ op(1200, xfx, :=>),
            op(550, xfy, >>),
            crs_parse_process/2,
            text_term/2,
            default_dirs/2,
            term_text/2,
            state_text/2,
            json_text/2,
            json_text_term/2,
            to_atom/2,
            phase_text/2,
            states_dict/2,
            commands_dict/2,
            event_text/2,
            json_tick/2
          ]).

/** <module> Text in and out of the Python-facing API of crs

Process texts the bridge hands in are read with the operators of the skill
language (`:=>`, `>>`); a bare skill name gets default directions: a
one-argument skill `d2`, a two-argument one `d1, d2` (so 'fit' is
fit(d1,d2)). Terms going out are written quoted with the same operators,
and dicts as JSON text on one line. Every other module of the API (crs.pl
and the views crs_fsa_view, crs_skill_view, crs_dry_run) reads and writes
text only through this module.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- autoload(library(http/json), [atom_json_term/3]).
:- use_module(fsa, [primitive/3]).
:- use_module(skill_lang, [skill_rule/4]).

%!  crs_parse_process(+Text, -Process) is det.
%
%   Parse Text (atom or string) into a process term, adding default
%   directions to a bare skill name.
%
%   @error syntax_error(...) for bad text
%   @error existence_error(skill, Name) for an unknown bare name

crs_parse_process(Text, Process) :-
    text_term(Text, Term),
    must_be(callable, Term),
    default_dirs(Term, Process).

%!  text_term(+Text, -Term) is det.
%
%   Read Text (atom or string) as one term with the operators of the
%   skill language.
%
%   @error instantiation_error if Text is unbound
%   @error syntax_error(...) for bad text

text_term(Text, Term) :-
    (   var(Text)
    ->  instantiation_error(Text)
    ;   text_to_string(Text, S),
        term_string(Term, S, [module(crs_text), variable_names(_)])
    ).

%!  default_dirs(+Term, -Process) is det.
%
%   Process is Term, unless Term is an atom naming neither a primitive nor
%   a rule of arity 0: then the skill of that name with default
%   directions, `d2` if a rule of arity 1 exists, else `d1, d2` for
%   arity 2, else `d1, d2, d3` for arity 3.
%
%   @error existence_error(skill, Term) if no such rule exists

default_dirs(Term, Process) :-
    (   atom(Term),
        \+ primitive(Term, _, _),
        \+ skill_rule(Term, _, _, _)
    ->  (   skill_rule(H, _, _, _), functor(H, Term, 1)
        ->  Process =.. [Term, d2]
        ;   skill_rule(H, _, _, _), functor(H, Term, 2)
        ->  Process =.. [Term, d1, d2]
        ;   skill_rule(H, _, _, _), functor(H, Term, 3)
        ->  Process =.. [Term, d1, d2, d3]
        ;   existence_error(skill, Term)
        )
    ;   Process = Term
    ).

%!  term_text(+Term, -Text) is det.
%
%   Text (a string) is Term written quoted with the operators of the
%   skill language and `'$VAR'(N)` terms as variable names.

term_text(Term, Text) :-
    with_output_to(string(Text),
                   write_term(Term, [quoted(true), numbervars(true), module(crs_text)])).

%!  state_text(+State, -Text) is det.
%
%   Text (a string) is State written unquoted, e.g. `[l,m]`.

state_text(State, Text) :-
    format(string(Text), '~w', [State]).

%!  json_text_term(+String, -JSON) is det.
%
%   Parse the JSON text String into classic json/1 terms
%   (atom_json_term/3).
%
%   @error syntax_error(json(...)) for bad JSON

json_text_term(S, JSON) :-
    atom_string(A, S),
    atom_json_term(A, JSON, []).

%!  json_text(+Term, -Json) is det.
%
%   Json (an atom) is Term written as JSON on one line, with no spaces:
%   a dict is an object (keys in the standard order of terms), a list an
%   array, `true`, `false` and `null` are literals, any other atom and a
%   string are strings, a number is a number: the JSON json_write_dict/3
%   writes (without its spaces), by a writer of its own, because
%   library(http/json) takes 0.05-0.1 s to load, longer than everything
%   else `crs run` asks Prolog to load (json_text_term/2 still autoloads
%   it, to read JSON).
%
%   @error type_error(json_term, X) for a compound that is no dict or list
%   @error domain_error(json_number, X) for an infinite or NaN float

json_text(Term, Json) :-
    with_output_to(atom(Json), json_write(Term)).

%!  json_write(+Term) is det.
%
%   Write Term as JSON to current output (json_text/2).

json_write(Var) :-
    var(Var),
    !,
    instantiation_error(Var).
json_write(Dict) :-
    is_dict(Dict),
    !,
    dict_pairs(Dict, _, Pairs),
    put_char('{'),
    json_members(Pairs),
    put_char('}').
json_write(List) :-
    is_list(List),
    !,
    put_char('['),
    json_elements(List),
    put_char(']').
json_write(Literal) :-
    json_literal(Literal),
    !,
    write(Literal).
json_write(Int) :-
    integer(Int),
    !,
    write(Int).
json_write(Float) :-
    float(Float),
    !,
    (   float_class(Float, Class),
        memberchk(Class, [nan, infinite])
    ->  domain_error(json_number, Float)
    ;   write(Float)
    ).
json_write(Text) :-
    (   atom(Text)
    ;   string(Text)
    ),
    !,
    json_string(Text).
json_write(Term) :-
    type_error(json_term, Term).

%!  json_literal(?Atom) is nondet.
%
%   Atom is written as itself in JSON.

json_literal(true).
json_literal(false).
json_literal(null).

%!  json_members(+Pairs) is det.
%
%   The Key-Value pairs of an object, comma separated.

json_members([]).
json_members([K-V|Pairs]) :-
    json_string(K),
    put_char(':'),
    json_write(V),
    (   Pairs == []
    ->  true
    ;   put_char(','),
        json_members(Pairs)
    ).

%!  json_elements(+List) is det.
%
%   The elements of an array, comma separated.

json_elements([]).
json_elements([X|Xs]) :-
    json_write(X),
    (   Xs == []
    ->  true
    ;   put_char(','),
        json_elements(Xs)
    ).

%!  json_string(+Text) is det.
%
%   Text (atom, string or number) as a JSON string, escaped.

json_string(Text) :-
    atom_codes(Text, Codes),
    put_char('"'),
    maplist(json_char, Codes),
    put_char('"').

%!  json_char(+Code) is det.
%
%   One character of a JSON string: `"` and `\` escaped, a control
%   character as `\b \f \n \r \t` or `\u00XX`.

json_char(0'") :- !, write('\\"').
json_char(0'\\) :- !, write('\\\\').
json_char(0'\n) :- !, write('\\n').
json_char(0'\r) :- !, write('\\r').
json_char(0'\t) :- !, write('\\t').
json_char(0'\b) :- !, write('\\b').
json_char(0'\f) :- !, write('\\f').
json_char(C) :-
    C < 0x20,
    !,
    format('\\u~|~`0t~16r~4+', [C]).
json_char(C) :-
    put_code(C).

%!  to_atom(+Text, -Atom) is det.
%
%   Atom is Text if Text is an atom, else the atom of the string Text.

to_atom(X, A) :-
    (   atom(X) -> A = X ; atom_string(A, X) ).

                 /*******************************
                 *    EXECUTOR TERMS AS JSON    *
                 *******************************/

%!  phase_text(+Phase, -Text) is det.
%
%   Text of a phase: the label L of `stage(L)`, else the phase term
%   itself (`adjust(Dir, CS)`, `none`).

phase_text(stage(L), T) :- !, term_text(L, T).
phase_text(P, T) :- term_text(P, T).

%!  states_dict(+States, -Dict) is det.
%
%   Dict from direction to state text of the `Dir-[F,P]` list States.

states_dict(States, Dict) :-
    findall(D-T, ( member(D-S, States), state_text(S, T) ), Pairs),
    dict_pairs(Dict, _, Pairs).

%!  commands_dict(+Cmds, -Dict) is det.
%
%   Dict from direction to `{mode, output, range: [PLo,PHi,FLo,FHi]}`
%   (m, N) of the commands `Dir-cmd(Mode, Output, range(...))`.

commands_dict(Cmds, Dict) :-
    findall(D-_{mode: M, output: O, range: [PLo, PHi, FLo, FHi]},
            member(D-cmd(M, O, range(PLo, PHi, FLo, FHi)), Cmds),
            Pairs),
    dict_pairs(Dict, _, Pairs).

%!  event_text(+Event, -Text) is det.
%
%   Text of the event E of `ev(Tick, E)`.

event_text(ev(_, E), T) :-
    term_text(E, T).

%!  json_tick(+JSON, -Tick) is det.
%
%   The inputs `[Dir-in(ForceIn, PosIn)]` of a parsed JSON object
%   `{"d2": ["less", "more"]}`.
%
%   @error domain_error(script_tick, X) if JSON is not an object
%   @error domain_error(script_input, X) for a bad member

json_tick(json(Pairs), Tick) :-
    !,
    maplist(json_input, Pairs, Tick).
json_tick(X, _) :-
    domain_error(script_tick, X).

%!  json_input(+Member, -Input) is det.
%
%   The input `Dir-in(ForceIn, PosIn)` of one parsed JSON object member
%   `Dir=[ForceIn, PosIn]`, every value as an atom.
%
%   @error domain_error(script_input, X) for any other member

json_input(D0=[F0, P0], D-in(F, P)) :-
    !,
    maplist(to_atom, [D0, F0, P0], [D, F, P]).
json_input(X, _) :-
    domain_error(script_input, X).
