:- module(safe_load,
          [ safe_load_file/3,
            safe_check_file/3,
            safe_consult/1,
            allowed_library/1
          ]).

/** <module> Safe loading of skill files: read as data before anything runs

A skill file written by someone else is read term by term, as data,
before any of it runs or is stored. Only when every term passes is the
file loaded (from the very text that was checked), so a refused file
leaves nothing behind: no directive has run and no rule or clause is
stored.

What passes:

  - the skill-language terms of skill_lang (`Head :=> Body`,
    control_skill/5, skill_goal/2, skill_target/4, adjustment_skill/1,
    time_limit/2), validated exactly as the loader validates them;
  - helper clauses and facts (also DCG rules) for predicates of the
    loading module whose bodies library(sandbox) accepts (safe_goal/1:
    no I/O to files, no OS, no assert into other modules, no foreign
    code), unless they define a hook, a built-in, an imported or
    multifile predicate, or a predicate of another module;
  - the directives directive_problem/3 lets through: use_module/1,2 of the skill
    language's own modules or of allowed_library/1, op/3 declaring new
    operators only, and discontiguous/1.

Everything else (any other directive, `initialization/1,2`, `?- Goal`,
module-qualified heads, hooks such as term_expansion/2 or portray/1) is
refused with the file and line. See docs/security.md.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(sandbox)).
:- use_module(library(readutil)).
:- use_module(library(pairs)).
:- use_module(skill_lang).

%!  safe_consult(+File) is semidet.
%
%   Load File into module `user` the safe way (safe_load_file/3). When
%   something is refused, print each refusal as an error message with
%   its file and line, then a summary, and fail: nothing of File is
%   loaded then.

safe_consult(Spec) :-
    must_be(nonvar, Spec),
    absolute_file_name(Spec, File,
                       [file_type(prolog), access(read), file_errors(error)]),
    safe_load_file(File, user, Refusals),
    (   Refusals == []
    ->  true
    ;   forall(member([_, F, L, C, Text], Refusals),
               print_message(error, format("~w:~w:~w: ~w", [F, L, C, Text]))),
        length(Refusals, N),
        print_message(error,
                      format("safe_consult/1: ~d term(s) of ~w refused, nothing of it loaded (see docs/security.md)",
                             [N, File])),
        fail
    ).

%!  safe_load_file(+File, +Module, -Refusals) is det.
%
%   Check File (safe_check_file/3) and, if nothing is refused, load the
%   checked text into Module as File. Refusals is a list of
%   `[error, File, Line, Column, Text]`; when it is not empty nothing of
%   File has run or been stored. Errors of the load itself are printed
%   as SWI-Prolog prints them (with file and line).

safe_load_file(File, Module, Refusals) :-
    must_be(atom, File),
    must_be(atom, Module),
    safe_check_file(File, Text, Refusals),
    (   Refusals == []
    ->  setup_call_cleanup(
            open_string(Text, In),
            load_files(Module:File, [stream(In), if(true)]),
            close(In))
    ;   true
    ).

%!  safe_check_file(+File, -Text, -Refusals) is det.
%
%   Read File into the string Text and check every term of it, running
%   nothing. Refusals as in safe_load_file/3, in file order.

safe_check_file(File, Text, Refusals) :-
    must_be(atom, File),
    (   catch(read_file_to_string(File, Text, [encoding(utf8)]), E, true)
    ->  true
    ;   E = error(existence_error(source_sink, File), _)
    ),
    (   nonvar(E)
    ->  Text = "",
        message_to_codes_text(E, Msg),
        Refusals = [[error, File, 0, 0, Msg]]
    ;   in_temporary_module(Scratch, true,
                            check_text(Scratch, File, Text, Refusals))
    ).

%!  check_text(+Scratch, +File, +Text, -Refusals) is det.
%
%   Read Text term by term (operators of `user` plus those the file
%   declares, kept in the temporary module Scratch) and check each term;
%   then check the bodies of its helper clauses with library(sandbox),
%   the clauses held in Scratch so that calls between them resolve.

check_text(Scratch, File, Text, Refusals) :-
    setup_call_cleanup(
        open_string(Text, In),
        read_items(In, Scratch, File, Items),
        close(In)),
    include(is_refusal, Items, Refused0),
    include(is_clause, Items, Clauses),
    maplist(store_scratch(Scratch), Clauses),
    foldl(check_body(Scratch, File), Clauses, Refused1, []),
    append(Refused0, Refused1, Refused2),
    maplist(refusal_row(File), Refused2, Rows0),
    sort(0, @=<, Rows0, Rows),
    pairs_values(Rows, Refusals).

%!  is_refusal(+Item) is semidet.
%
%   Item is a refusal `refused(Line, Column, Text)`.

is_refusal(refused(_, _, _)).

%!  is_clause(+Item) is semidet.
%
%   Item is a helper clause `clause(Line, Column, Head, Body)`.

is_clause(clause(_, _, _, _)).

%!  refusal_row(+File, +Refusal, -Row) is det.
%
%   Row is `Line-[error, File, Line, Column, Text]` (for sorting).

refusal_row(File, refused(L, C, T), (L-C)-[error, File, L, C, T]).

%!  read_items(+In, +Scratch, +File, -Items) is det.
%
%   Read every term of In and classify it (check_term/6).

read_items(In, Scratch, File, Items) :-
    catch(read_term(In, Term, [ module(Scratch),
                                term_position(Pos),
                                syntax_errors(error)
                              ]),
          E, true),
    (   nonvar(E)
    ->  syntax_location(E, In, L, C),
        (   E = error(Formal, _)
        ->  message_to_codes_text(error(Formal, _), Msg)
        ;   message_to_codes_text(E, Msg)
        ),
        Items = [refused(L, C, Msg)|Rest],
        (   at_end_of_stream(In)
        ->  Rest = []
        ;   read_items(In, Scratch, File, Rest)
        )
    ;   Term == end_of_file
    ->  Items = []
    ;   stream_position_data(line_count, Pos, L),
        stream_position_data(line_position, Pos, LP),
        C is LP + 1,
        check_term(Term, Scratch, File, L, C, Item),
        Items = [Item|Rest],
        read_items(In, Scratch, File, Rest)
    ).

%!  syntax_location(+Error, +In, -Line, -Column) is det.
%
%   The line and column (1-based) a read error points at.

syntax_location(error(_, Ctx), In, L, C) :-
    !,
    (   nonvar(Ctx),
        Ctx = stream(_, L0, LP, _),
        integer(L0), integer(LP)
    ->  L = L0, C is LP + 1
    ;   nonvar(Ctx),
        Ctx = file(_, L0, LP, _),
        integer(L0), integer(LP)
    ->  L = L0, C is LP + 1
    ;   line_count(In, L), C = 0
    ).
syntax_location(_, In, L, 0) :-
    line_count(In, L).

%!  check_term(+Term, +Scratch, +File, +Line, +Col, -Item) is det.
%
%   Classify one term: `skill(L, C)` (a valid skill-language term),
%   `directive(L, C)` (an allowed directive, applied to Scratch when it
%   declares operators), `clause(L, C, Head, Body)` (a helper clause to
%   check) or `refused(L, C, Text)`.

check_term(Term, Scratch, File, L, C, Item) :-
    (   var(Term)
    ->  Item = refused(L, C, 'a variable is not a clause')
    ;   Term = (:- Directive)
    ->  check_directive(Directive, Scratch, File, L, C, Item)
    ;   Term = (?- Directive)
    ->  refused_text('query', (?- Directive), Text),
        Item = refused(L, C, Text)
    ;   skill_lang:skill_term(Term)
    ->  (   catch(skill_lang:expand_skill_term(Term, File, L, _), E, true)
        ->  (   var(E)
            ->  Item = skill(L, C)
            ;   message_to_codes_text(E, Msg),
                Item = refused(L, C, Msg)
            )
        ;   format(atom(Msg), 'not a valid skill-language term: ~q', [Term]),
            Item = refused(L, C, Msg)
        )
    ;   Term = (_ --> _)
    ->  (   catch(dcg_translate_rule(Term, Clause), _, fail)
        ->  check_clause(Clause, L, C, Item)
        ;   Item = refused(L, C, 'malformed grammar rule')
        )
    ;   check_clause(Term, L, C, Item)
    ).

%!  check_clause(+Clause, +Line, +Col, -Item) is det.
%
%   A helper clause: its head must be one the file may define
%   (head_problem/2 finds no problem); its body is checked later
%   (check_body/5).

check_clause(Clause, L, C, Item) :-
    (   Clause = (Head :- Body)
    ->  true
    ;   Head = Clause, Body = true
    ),
    (   head_problem(Head, Why)
    ->  format(atom(Msg), 'refused clause for ~w: a skill file may define its own helper predicates only', [Why]),
        Item = refused(L, C, Msg)
    ;   var(Body)
    ->  Item = refused(L, C, 'refused clause: its body is a variable (a call of a goal not known when the file is read)')
    ;   Item = clause(L, C, Head, Body)
    ).

%!  head_problem(@Head, -Why) is semidet.
%
%   A skill file may not add a clause with Head to module `user`, for
%   the reason Why; fails when it may.

head_problem(Head, Why) :-
    (   var(Head)
    ->  Why = 'a variable head'
    ;   Head = M:H
    ->  format(atom(Why), 'another module (~q)', [M:H])
    ;   \+ callable(Head)
    ->  format(atom(Why), 'the non-callable head ~q', [Head])
    ;   forbidden_head(Head, Why)
    ).

%!  forbidden_head(+Head, -Why) is semidet.
%
%   Head is a predicate a skill file may not define or assert: a
%   skill-language term with a body, a hook, a control construct or
%   built-in, a predicate imported into `user` or multifile there.

forbidden_head(Head, Why) :-
    functor(Head, Name, Arity),
    (   skill_lang:skill_term(Head)
    ->  format(atom(Why), 'the skill-language term ~w/~w (it takes no body)', [Name, Arity])
    ;   hook(Name/Arity)
    ->  format(atom(Why), 'the hook ~w/~w', [Name, Arity])
    ;   predicate_property(system:Head, defined)
    ->  format(atom(Why), 'the built-in ~w/~w', [Name, Arity])
    ;   predicate_property(user:Head, imported_from(M))
    ->  format(atom(Why), '~w/~w of module ~w', [Name, Arity, M])
    ;   predicate_property(user:Head, multifile)
    ->  format(atom(Why), 'the multifile (hook) predicate ~w/~w', [Name, Arity])
    ;   sub_atom(Name, 0, _, _, $)
    ->  format(atom(Why), 'the system-reserved ~w/~w', [Name, Arity])
    ).

%!  hook(?NameArity) is nondet.
%
%   Predicates of module `user` that SWI-Prolog or a library calls on
%   its own (while loading, printing, on errors): a skill file defining
%   one would run code nobody called.

hook(term_expansion/2).
hook(term_expansion/4).
hook(goal_expansion/2).
hook(goal_expansion/4).
hook(portray/1).
hook(message_hook/3).
hook(message_property/2).
hook(exception/3).
hook(prolog_load_file/2).
hook(file_search_path/2).
hook(library_directory/1).
hook(prolog_file_type/2).
hook(expand_query/4).
hook(expand_answer/2).
hook(prolog_trace_interception/4).
hook(prolog_exception_hook/4).
hook(prolog_event_hook/1).
hook(prolog_list_goal/1).
hook(prolog_predicate_name/2).
hook(prolog_clause_name/2).
hook(prolog_uncaught_exception_hook/4).
hook(resource/2).
hook(resource/3).
hook(portray_clause_hook/3).

%!  check_directive(+Directive, +Scratch, +File, +Line, +Col, -Item) is det.
%
%   An allowed directive (directive_problem/3 finds none) becomes
%   `directive(L, C)` (an operator declaration is applied to Scratch, so
%   the rest of the file reads with it); any other is refused.

check_directive(D, Scratch, File, L, C, Item) :-
    (   catch(directive_problem(D, File, Why), _, Why = '')
    ->  (   Why == ''
        ->  refused_text(directive, (:- D), Text)
        ;   format(atom(Text), 'refused directive ~q: ~w', [(:- D), Why])
        ),
        Item = refused(L, C, Text)
    ;   (   D = op(P, T, N)
        ->  op(P, T, Scratch:N)
        ;   true
        ),
        Item = directive(L, C)
    ).

%!  refused_text(+What, +Term, -Text) is det.
%
%   The message of a refused directive or query Term.

refused_text(What, Term, Text) :-
    format(atom(Text),
           'refused ~w ~q: a skill file runs no directives except use_module of the skill language or of library(~w), op/3 of new operators and discontiguous/1 (load your own code trusted to run it)',
           [What, Term, 'lists|apply|pairs|error']).

%!  directive_problem(+Directive, +File, -Why) is semidet.
%
%   Directive is not one a skill file may hold; Why is '' (the general
%   refusal) or the particular reason. Fails for an allowed directive.

directive_problem(D, _File, '') :-
    var(D),
    !.
directive_problem(use_module(Spec), File, Why) :-
    !,
    module_problem(Spec, File, Why).
directive_problem(use_module(Spec, Imports), File, Why) :-
    !,
    (   is_list(Imports)
    ->  module_problem(Spec, File, Why)
    ;   Why = ''
    ).
directive_problem(op(P, T, Names), _File, Why) :-
    !,
    (   integer(P), P >= 0, P =< 1200,
        atom(T),
        memberchk(T, [xfx, xfy, yfx, fy, fx, xf, yf]),
        (   is_list(Names) -> Ns = Names ; Ns = [Names] ),
        maplist(atom, Ns)
    ->  member(Name, Ns),
        current_op(_, _, user:Name),
        format(atom(Why), '~q is an operator already: a skill file may declare new operators only', [Name])
    ;   Why = 'malformed op/3'
    ).
directive_problem(discontiguous(PIs), _File, Why) :-
    !,
    comma_list(PIs, List0),
    flatten(List0, List),
    (   List \== [],
        maplist(own_indicator, List)
    ->  fail
    ;   Why = 'only Name/Arity of the file\'s own helper predicates'
    ).
directive_problem(_, _, '').

%!  own_indicator(@PI) is semidet.
%
%   PI is `Name/Arity` of a predicate the file may define.

own_indicator(PI) :-
    nonvar(PI),
    PI = Name/Arity,
    atom(Name), integer(Arity), Arity >= 0,
    functor(Head, Name, Arity),
    \+ head_problem(Head, _).

%!  module_problem(+Spec, +File, -Why) is semidet.
%
%   Spec is neither library(L) with allowed_library(L) nor a module of
%   the skill language already loaded from this library's directory;
%   Why says so. Fails when Spec is allowed.

module_problem(Spec, File, Why) :-
    (   Spec = library(L),
        atom(L),
        allowed_library(L)
    ->  fail
    ;   file_directory_name(File, Dir),
        absolute_file_name(Spec, Path,
                           [ file_type(prolog), access(read),
                             relative_to(Dir), file_errors(fail)
                           ]),
        source_file(Path),
        module_property(safe_load, file(Own)),
        file_directory_name(Own, LibDir),
        file_directory_name(Path, LibDir)
    ->  fail
    ;   format(atom(Why), '~q is not a module of the skill language nor one of library(lists|apply|pairs|error)', [Spec])
    ).

%!  allowed_library(?Name) is nondet.
%
%   The SWI-Prolog libraries a skill file may use_module (pure list and
%   error utilities; they run no code of the file).

allowed_library(lists).
allowed_library(apply).
allowed_library(pairs).
allowed_library(error).

%!  store_scratch(+Scratch, +Clause) is det.
%
%   Add the helper clause to the temporary module Scratch (nothing runs).

store_scratch(Scratch, clause(_, _, Head, Body)) :-
    assertz(Scratch:(Head :- Body)).

%!  check_body(+Scratch, +File, +Clause, -Refused, ?Tail) is det.
%
%   Add `refused(L, C, Text)` to the difference list Refused-Tail unless
%   the body of Clause is safe by library(sandbox), evaluated in Scratch
%   (so calls to the file's other helpers are followed), and asserts
%   nothing forbidden_head/2 names.

check_body(Scratch, _File, clause(L, C, Head, Body), Refused, Tail) :-
    (   Body == true
    ->  Refused = Tail
    ;   forbidden_assert(Body, What)
    ->  format(atom(Msg), 'refused clause for ~q: its body asserts or retracts ~w', [Head, What]),
        Refused = [refused(L, C, Msg)|Tail]
    ;   catch(safe_goal(Scratch:Body), E, true)
    ->  (   var(E)
        ->  Refused = Tail
        ;   sandbox_text(E, Head, Scratch, Msg),
            Refused = [refused(L, C, Msg)|Tail]
        )
    ;   format(atom(Msg), 'refused clause for ~q: library(sandbox) cannot show its body safe', [Head]),
        Refused = [refused(L, C, Msg)|Tail]
    ).

%!  forbidden_assert(@Body, -What) is semidet.
%
%   Body asserts or retracts a clause of a predicate the file may not
%   define (a hook such as term_expansion/2, a skill-language term).

forbidden_assert(Body, What) :-
    sub_term(G, Body),
    compound(G),
    G =.. [Op, Arg|_],
    memberchk(Op, [assert, asserta, assertz, retract, retractall]),
    nonvar(Arg),
    (   Arg = (H :- _) -> true ; H = Arg ),
    nonvar(H),
    (   H = _:_
    ->  What = H
    ;   callable(H),
        forbidden_head(H, What)
    ),
    !.

%!  sandbox_text(+Error, +Head, +Scratch, -Text) is det.
%
%   The message of a sandbox refusal of the clause for Head.

sandbox_text(error(Formal, _), Head, Scratch, Text) :-
    !,
    strip_module_names(Head, Scratch, H),
    (   Formal = permission_error(call, sandboxed, G)
    ->  strip_module_names(G, Scratch, G1),
        functor(G1, N, A),
        format(atom(Text), 'refused clause for ~q: it calls ~q (~w/~w is not safe by library(sandbox): no files, no OS, no assert into other modules, no foreign code)',
               [H, G1, N, A])
    ;   Formal = existence_error(procedure, P)
    ->  strip_module_names(P, Scratch, P1),
        format(atom(Text), 'refused clause for ~q: it calls ~q, which is not defined (library(sandbox) cannot check it)', [H, P1])
    ;   Formal = instantiation_error
    ->  format(atom(Text), 'refused clause for ~q: it calls a goal not known when the file is read (library(sandbox) cannot check it)', [H])
    ;   message_to_codes_text(error(Formal, _), M0),
        format(atom(Text), 'refused clause for ~q: ~w', [H, M0])
    ).
sandbox_text(E, Head, _Scratch, Text) :-
    format(atom(Text), 'refused clause for ~q: ~q', [Head, E]).

%!  strip_module_names(+Term, +Scratch, -Plain) is det.
%
%   Plain is Term without a `Scratch:`, `user:` or `system:` qualifier.

strip_module_names(T, Scratch, P) :-
    (   nonvar(T), T = M:T1, memberchk(M, [Scratch, user, system, '$syspreds'])
    ->  strip_module_names(T1, Scratch, P)
    ;   P = T
    ).

%!  message_to_codes_text(+Error, -Text) is det.
%
%   Prolog's own message text of Error (one line), without a location
%   prefix.

message_to_codes_text(E, Text) :-
    (   catch('$messages':translate_message(E, Lines, []), _, fail)
    ->  with_output_to(string(Text0),
                       print_message_lines(current_output, '', Lines))
    ;   format(string(Text0), '~q', [E])
    ),
    split_string(Text0, "\n", " \t", Parts0),
    exclude(==(""), Parts0, Parts),
    atomic_list_concat(Parts, ' ', Text).
