:- module(plunit_strict,
          [ run_tests_strictly/0
          ]).

/** <module> Run the loaded plunit tests, strictly

plunit on its own passes three kinds of test that prove little:

  - a test file that printed errors or warnings while loading (a syntax
    error drops the clause, an import conflict the import, and the rest
    still runs and passes);
  - a test that succeeds leaving a choicepoint (it only prints a
    warning): a predicate documented `det` that is not, or a test body
    that does not pin down its answer;
  - a `forall(Generator)` test whose Generator has no solution: it runs
    no case at all and reports nothing.

run_tests_strictly/0 runs every loaded test and fails if loading printed
an error or warning, if any test failed, if a test not declared `nondet` left a choicepoint, or if a
`forall` test ran no case. Each problem is printed to `user_error` with
the file, line and test name, so tests/test_plunit.py shows it.
*/

:- use_module(library(plunit)).
:- use_module(library(lists)).

:- dynamic problem/1.

:- multifile user:message_hook/3.

%   plunit prints a warning plunit(nondet(File, Line, Name)) for a test
%   that succeeded with a choicepoint and was not declared nondet.

user:message_hook(plunit(nondet(File, Line, Name)), warning, _) :-
    assertz(problem(choicepoint(File, Line, Name))),
    fail.

%!  run_tests_strictly is semidet.
%
%   Run every loaded test (run_tests/0); succeed only if nothing printed
%   an error or warning before (while loading), all passed, none left an
%   undeclared choicepoint and every `forall` test ran at least one case.

run_tests_strictly :-
    retractall(problem(_)),
    statistics(errors, LoadErrors),
    statistics(warnings, LoadWarnings),
    (   LoadErrors + LoadWarnings > 0
    ->  assertz(problem(load_messages(LoadErrors, LoadWarnings)))
    ;   true
    ),
    (   run_tests
    ->  Passed = true
    ;   Passed = false
    ),
    forall(empty_forall(Unit, Name, Line),
           assertz(problem(empty_forall(Unit, Name, Line)))),
    findall(P, problem(P), Problems),
    maplist(report, Problems),
    Passed == true,
    Problems == [].

%!  empty_forall(-Unit, -Name, -Line) is nondet.
%
%   Test Name of Unit (at Line) has a `forall` option but no case of it
%   was run (plunit records every case run, passed or failed, under
%   `@(Name, Bindings)`). A test or unit that is blocked, or whose
%   `condition/1` fails, is skipped by plunit on purpose and not flagged.

empty_forall(Unit, Name, Line) :-
    current_test(Unit, Name, Line, _, Options),
    memberchk(forall(_), Options),
    current_test_unit(Unit, UnitOptions),
    meant_to_run(Unit, UnitOptions),
    meant_to_run(Unit, Options),
    \+ ran_case(Unit, Name).

%!  meant_to_run(+Unit, +Options) is semidet.
%
%   The unit or test options Options neither block it nor have a
%   `condition(Goal)` that fails (plunit then skips it on purpose).

meant_to_run(Unit, Options) :-
    \+ memberchk(blocked(_), Options),
    forall(member(condition(Goal), Options),
           ( plunit:unit_module(Unit, Module),
             catch(Module:Goal, _, fail) )).

%!  ran_case(+Unit, +Name) is semidet.
%
%   Some case @(Name, _) of a forall test ran.

ran_case(Unit, Name) :-
    (   catch(plunit:passed(Unit, @(Name, _), _, _, _), _, fail)
    ->  true
    ;   catch(plunit:failed(Unit, @(Name, _), _, _), _, fail)
    ).

%!  report(+Problem) is det.
%
%   Print Problem on user_error, one line, with file and line.

report(load_messages(Errors, Warnings)) :-
    format(user_error, 'STRICT FAILED: ~w errors and ~w warnings while loading the module and its tests (see above)~n',
           [Errors, Warnings]).
report(choicepoint(File, Line, Name)) :-
    format(user_error, 'STRICT FAILED: ~w:~w: test ~w succeeded with a choicepoint (declare it nondet or make it det)~n',
           [File, Line, Name]).
report(empty_forall(Unit, Name, Line)) :-
    format(user_error, 'STRICT FAILED: unit ~w, line ~w: forall test ~w ran no case (its generator has no solution)~n',
           [Unit, Line, Name]).
