:- use_module(bridge).

%   temp_file_with(+Text, -File) is det: a new file holding Text.

temp_file_with(Text, File) :-
    tmp_file_stream(text, File, Out),
    write(Out, Text),
    close(Out).

%   tmp_module(-Dir, -File) is det.
%
%   A fresh directory holding the module file File (bridge_plt_lib.pl).

tmp_module(Dir, File) :-
    tmp_file(bridge_plt, Dir),
    make_directory(Dir),
    directory_file_path(Dir, 'bridge_plt_lib.pl', File),
    setup_call_cleanup(
        open(File, write, Out),
        format(Out, ":- module(bridge_plt_lib, [answer/1]).~nanswer(42).~n", []),
        close(Out)).

:- begin_tests(bridge).

test(once_text_binds_named_variables) :-
    once_text("X is 1+2, Y = f(X)", Names, Values),
    assertion(Names == ['X', 'Y']),
    assertion(Values == [3, f(3)]).

test(once_text_fails, [fail]) :-
    once_text("1 =:= 2", _, _).

test(claim_once_per_process) :-
    claim(token_a),
    assertion(\+ claim(token_b)),
    release(token_a),
    claim(token_b),
    release(token_b).

test(call_limited_gives_the_outputs) :-
    call_limited(0, lists, append, [[a], [b]], 1, Outs),
    assertion(Outs == [[a, b]]).

test(call_limited_stops_an_endless_goal) :-
    catch(call_limited(0.2, system, once, [(repeat, fail)], 0, _), E, true),
    assertion(subsumes_term(stop(time_limit(_), _, _), E)).

test(call_limited_checks_its_arguments,
     [throws(error(type_error(number, soon), _))]) :-
    call_limited(soon, lists, append, [[a], [b]], 1, _).

test(error_message_is_prologs_text) :-
    error_message(error(type_error(integer, abc), _), Text),
    assertion(string(Text)),
    assertion(sub_string(Text, _, _, _, "integer")).

test(consult_checked_collects_warnings_with_lines,
     [cleanup(delete_file(File))]) :-
    temp_file_with("ok(1).\nsingle(X) :- true.\n", File),
    consult_checked(File, bridge_plt_user, true, trusted, 5, Msgs),
    assertion(Msgs = [[warning, File, 2, _, _]]),
    assertion(bridge_plt_user:ok(1)).

test(consult_checked_collects_syntax_errors,
     [cleanup(delete_file(File))]) :-
    temp_file_with("ok(2).\nbad( :- .\n", File),
    consult_checked(File, bridge_plt_other, true, trusted, 5, Msgs),
    assertion(Msgs = [[error, File, 2, 9, _]]),
    Msgs = [[_, _, _, _, Text]],
    assertion(sub_string(Text, 0, _, _, "Syntax error")).

test(strip_location_only_a_location) :-
    crs_bridge:strip_location("/tmp/a b:2:8: x", T1),
    assertion(T1 == "/tmp/a b:2:8: x"),
    crs_bridge:strip_location("/tmp/ab:2:8: Syntax error: end", T2),
    assertion(T2 == "Syntax error: end"),
    crs_bridge:strip_location("Refused: x", T3),
    assertion(T3 == "Refused: x").

test(consult_checked_checks_the_mode,
     [throws(error(type_error(oneof([safe, trusted, library]), careless), _))]) :-
    consult_checked('x.pl', user, true, careless, 5, _).

test(library_mode_writes_and_uses_the_quick_load_file,
     [ setup(tmp_module(Dir, File)),
       cleanup(delete_directory_and_contents(Dir))
     ]) :-
    consult_checked(File, user, not_loaded, library, 5, Msgs),
    assertion(Msgs == []),
    assertion(bridge_plt_lib:answer(42)),
    directory_file_path(Dir, 'bridge_plt_lib.qlf', Qlf),
    assertion(exists_file(Qlf)),
    current_prolog_flag(qcompile, Flag),
    assertion(Flag == false).

:- end_tests(bridge).
