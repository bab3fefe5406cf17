:- use_module(crs).
:- use_module(safe_load).
:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(readutil)).

:- begin_tests(safe_load).

%!  with_file(+Text, -File, :Goal) is semidet.
%
%   Write Text to a temporary .pl file File, call Goal, delete the file.

with_file(Text, File, Goal) :-
    setup_call_cleanup(
        ( tmp_file_stream(text, File0, S), close(S),
          atom_concat(File0, '.pl', File),
          setup_call_cleanup(open(File, write, Out), write(Out, Text), close(Out))
        ),
        Goal,
        ( catch(unload_file(File), _, true),
          catch(delete_file(File), _, true),
          catch(delete_file(File0), _, true)
        )).

%!  refused_lines(+Text, -Lines) is det.
%
%   The lines of Text's refusals (nothing loaded).

refused_lines(Text, Lines) :-
    with_file(Text, File,
              ( safe_check_file(File, _, Refusals),
                findall(L, member([error, File, L, _, _], Refusals), Lines) )).

test(directive_refused_with_line) :-
    refused_lines("ok_a :=> touch(d2).\n:- shell('touch pwned').\n", Lines),
    assertion(Lines == [2]).

test(initialization_refused) :-
    refused_lines("\n\n:- initialization(writeln(x)).\n", [3]).

test(every_refusal_reported_in_order) :-
    refused_lines(":- halt.\np(1).\nq :- shell(ls).\n:- repeat, fail.\n", Lines),
    assertion(Lines == [1, 3, 4]).

test(helper_clauses_safe_bodies_pass) :-
    refused_lines("twice(X, Y) :- Y is 2*X, helper(Y).\nhelper(Y) :- Y > 0.\n", []).

test(helper_calling_unsafe_library_pred) :-
    refused_lines("h(F) :- open(F, write, S), close(S).\n", [1]).

test(hooks_and_other_modules_refused) :-
    refused_lines("term_expansion(a, b).\nuser:q(1).\nportray(_) :- true.\n", [1, 2, 3]).

test(new_operator_allowed_and_read) :-
    refused_lines(":- op(700, xfx, ===>).\nrel(a ===> b).\n", []).

test(language_operator_refused) :-
    refused_lines(":- op(700, xfx, :=>).\n", [1]).

test(allowed_use_module) :-
    refused_lines(":- use_module(library(lists)).\n:- use_module(library(process)).\n", [2]).

test(skill_term_domain_error_line) :-
    with_file("my_cs(D) :=> position_to_s(D) * force_check(D).\ncontrol_skill(my_cs(_), sideways, [], [], []).\n",
              File,
              safe_check_file(File, _, [[error, File, 2, 1, Text]])),
    assertion(sub_atom(Text, _, _, _, control_mode)).

test(syntax_error_line) :-
    refused_lines("a :=> touch(d2).\n\nbroken( :- .\n", [3]).

test(refused_file_leaves_nothing) :-
    with_file("zz_rule :=> touch(d2).\nzz_helper(1).\n:- assertz(zz_flag).\n", File,
              ( safe_load_file(File, user, Refusals),
                assertion(Refusals = [[error, File, 3, _, _]]),
                assertion(\+ skill_lang:rule_decl(zz_rule, _, _, _)),
                assertion(\+ current_predicate(user:zz_helper/1)),
                assertion(\+ current_predicate(user:zz_flag/0))
              )).

test(accepted_file_is_loaded_with_lines) :-
    with_file("yy_rule :=> touch(d2).\nyy_helper(2).\n", File,
              ( safe_load_file(File, user, []),
                assertion(skill_lang:rule_decl(yy_rule, touch(d2), File, 1)),
                assertion(user:yy_helper(2))
              )).

:- end_tests(safe_load).
