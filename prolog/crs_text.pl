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
:- autoload(library(http/json), [atom_json_term/3, json_write_dict/3]).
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
%   Json (an atom) is Term (dicts, lists, atoms, numbers) written as JSON
%   on one line.

json_text(Term, Json) :-
    with_output_to(atom(Json), json_write_dict(current_output, Term, [width(0)])).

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
