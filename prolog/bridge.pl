:- module(crs_bridge,
          [ consult_checked/6,
            call_limited/6,
            once_text/3,
            error_message/2,
            claim/1,
            release/1,
            abolish_foreign/3,
            toplevel/1
          ]).

/** <module> The Python bridge's own predicates

Loaded once per process by crs_py/prolog_engine.py (the only Python module
that imports pyswip) before anything else: checked consults that collect
every error and warning with its file:line:column (consult_checked/6),
calls under a time limit and Ctrl-C (call_limited/6), the message text of
an exception (error_message/2) and its flat description for Python
(error_parts/2), the one-engine-per-process marker (claim/1, release/1),
the halt hook that keeps an embedded Prolog from ending the process, and
the interactive toplevel (toplevel/1).
*/

:- autoload(library(time), [alarm/4, remove_alarm/1]).
:- use_module(library(error)).
:- use_module(library(lists)).

%!  collecting(?File) is semidet.
%
%   consult_checked/6 is loading File: message_hook/3 collects.
%!  collected(?Kind, ?File, ?Line, ?Column, ?Text) is nondet.
%
%   A message collected while loading (consult_checked/6).
%!  engine_open(?Token) is semidet.
%
%   The Python engine of Token is open (claim/1).

:- dynamic collecting/1, collected/5, engine_open/1.

%!  consult_checked(+File, +Module, +If, +Mode, +Limit, -Messages) is det.
%
%   Load File into Module (If is the if/1 option of load_files/2: `true`
%   or `not_loaded`), collecting every error and warning message printed
%   meanwhile as [Kind, File, Line, Column, Text] lists. Mode `trusted`
%   consults File as SWI-Prolog does; `safe` reads it as data first
%   (safe_load:safe_load_file/3) and loads it only when nothing in it is
%   refused; `library` is a file of the package, loaded once with its
%   quick-load files (load/4). The load stops with an error message after Limit seconds
%   (0: no limit) or on Ctrl-C, naming the file and line it was at. An
%   exception thrown by the load itself is collected as an error.
consult_checked(File, Module, If, Mode, Limit, Messages) :-
    must_be(atom, File),
    must_be(atom, Module),
    must_be(oneof([true, not_loaded]), If),
    must_be(oneof([safe, trusted, library]), Mode),
    must_be(number, Limit),
    retractall(collected(_, _, _, _, _)),
    setup_call_cleanup(
        asserta(collecting(File), Ref),
        catch(guarded(Limit, load(Mode, File, Module, If)), E,
              record_message(error, E, File)),
        erase(Ref)),
    findall([K, F, L, C, T],
            ( retract(collected(K, F, L, C, T0)),
              strip_location(T0, T)
            ),
            Messages).

%!  strip_location(+Text0, -Text) is det.
%
%   Text0 without a leading `File:Line:Column: ` (File without white
%   space, Line and Column digits), which Prolog's own text of a syntax
%   error starts with: the message's fields already say where (Column
%   1-based there, 0-based in the text).

strip_location(Text0, Text) :-
    (   once(sub_string(Text0, B, 2, After, ": ")),
        sub_string(Text0, 0, B, _, Prefix),
        \+ sub_string(Prefix, _, _, _, " "),
        split_string(Prefix, ":", "", Parts),
        append([File|_], [Line, Column], Parts),
        File \== "",
        digits(Line),
        digits(Column)
    ->  sub_string(Text0, _, After, 0, Text)
    ;   Text = Text0
    ).

%!  digits(+Text) is semidet.
%
%   Text is one or more decimal digits.

digits(Text) :-
    string_codes(Text, Codes),
    Codes \== [],
    forall(member(Code, Codes), code_type(Code, digit)).

%!  load(+Mode, +File, +Module, +If) is det.
%
%   Load File the way Mode says (consult_checked/6). A user file (If
%   `true`) is loaded from a stream opened on it: SWI-Prolog 9.0 loads a
%   file by name with signals blocked (sig_atomic/1), so neither the time
%   limit nor Ctrl-C could stop a looping directive.
%
%   A `library` file (and every file of ours it loads) is loaded by its
%   name without the `.pl`, with the flag `qcompile` at `auto`: SWI-Prolog
%   then loads File.qlf (compiled clauses, about twice as fast as the
%   source) when it is newer than File.pl and made by a compatible
%   version, and otherwise compiles the source and writes File.qlf beside
%   it, atomically, when that folder is writable. SWI-Prolog's own library
%   is never written (the flag leaves its home directory alone).
load(trusted, File, Module, If) :-
    (   If == true
    ->  setup_call_cleanup(
            open(File, read, In),
            load_files(Module:File, [stream(In), if(true)]),
            close(In))
    ;   load_files(Module:File, [if(If)])
    ).
load(library, File, Module, _If) :-
    (   file_name_extension(Base, pl, File)
    ->  true
    ;   Base = File
    ),
    current_prolog_flag(qcompile, Old),
    setup_call_cleanup(
        set_prolog_flag(qcompile, auto),
        load_files(Module:Base, [if(not_loaded)]),
        set_prolog_flag(qcompile, Old)).
load(safe, File, Module, _If) :-
    safe_load:safe_load_file(File, Module, Refusals),
    forall(member([K, F, L, C, T], Refusals),
           assertz(collected(K, F, L, C, T))).

%!  guarded(+Limit, :Goal) is det.
%
%   Run Goal with SIGINT (Ctrl-C) and, when Limit > 0, an alarm after
%   Limit seconds raising stop(Why, File, Line) where it interrupts
%   Goal: not an error(_, _) term, so the loader does not take it for a
%   failing directive and go on with the rest of the file.
guarded(Limit, Goal) :-
    setup_call_cleanup(
        on_signal(int, Old, crs_bridge:interrupted),
        (   Limit > 0
        ->  setup_call_cleanup(
                alarm(Limit, crs_bridge:stop(time_limit(Limit)), Id, [remove(false)]),
                Goal,
                remove_alarm(Id))
        ;   Goal
        ),
        on_signal(int, _, Old)).

%!  interrupted(+Signal) is det.
%
%   SIGINT handler while loading or in call_limited/6: stop.
interrupted(_Signal) :-
    stop(interrupted).

%!  stop(+Why) is det.
%
%   Throw stop(Why, File, Line) with the load position, if any.
stop(Why) :-
    (   source_location(F, L)
    ->  true
    ;   F = '', L = 0
    ),
    throw(stop(Why, F, L)).

%!  record_message(+Kind, +Term, +File) is det.
%
%   Collect Term (an exception of the load of File) as a message of Kind.
record_message(Kind, Term, File) :-
    message_location(Term, File, F, L, C),
    message_text(Term, Text),
    assertz(collected(Kind, F, L, C, Text)).

:- multifile user:message_hook/3.
:- dynamic user:message_hook/3.

%!  user:message_hook(+Term, +Kind, +Lines) is semidet.
%
%   While consult_checked/6 loads a file, collect every error and warning
%   message with its location; fails otherwise, so Prolog prints as usual.
%   A message about a quick-load file (`qlf(_)`, for instance one that is
%   out of date in a folder we cannot write, so the source is compiled
%   instead) is dropped: the load itself is unaffected.
user:message_hook(qlf(_), _, _) :-
    collecting(_),
    !.
user:message_hook(Term, Kind, Lines) :-
    collecting(File),
    memberchk(Kind, [error, warning]),
    message_location(Term, File, F, L, C),
    with_output_to(string(Text0),
                   print_message_lines(current_output, '', Lines)),
    split_string(Text0, "", "\n ", [Text]),
    assertz(collected(Kind, F, L, C, Text)).

%!  message_location(+Term, +Default, -File, -Line, -Column) is det.
%
%   The location a message term points at (Column 1-based, Line and Column
%   0 when unknown), else the current load position, else Default. Only a
%   bound context of the right shape counts: an error such as a domain
%   error of a skill-language term has an unbound context, and then the
%   load position is the one.
message_location(error(_, Ctx), _, F, L, C) :-
    nonvar(Ctx),
    Ctx = file(F, L, LinePos, _),
    atom(F), integer(L), integer(LinePos),
    !,
    C is LinePos + 1.
message_location(error(_, Ctx), Default, F, L, C) :-
    nonvar(Ctx),
    Ctx = stream(S, L, LinePos, _),
    integer(L), integer(LinePos),
    !,
    C is LinePos + 1,
    (   catch(stream_property(S, file_name(F)), _, fail)
    ->  true
    ;   F = Default
    ).
message_location(stop(_, F0, L0), Default, F, L, 0) :-
    !,
    (   F0 == ''
    ->  F = Default, L = 0
    ;   F = F0, L = L0
    ).
message_location(_, Default, F, L, C) :-
    (   source_location(F0, L0)
    ->  F = F0, L = L0,
        (   prolog_load_context(term_position, Pos),
            stream_position_data(line_position, Pos, LP)
        ->  C is LP + 1
        ;   C = 0
        )
    ;   F = Default, L = 0, C = 0
    ).

:- multifile prolog:message//1.

%!  prolog:message(+Term)// is semidet.
%
%   The text of stop/3 (consult_checked/6, call_limited/6) and of a
%   refused halt.
prolog:message(stop(time_limit(S), _, _)) -->
    [ 'stopped after ~w s: still running (an endless loop?); nothing of it is kept'-[S] ].
prolog:message(stop(interrupted, _, _)) -->
    [ 'interrupted (Ctrl-C); nothing of it is kept' ].
prolog:message(crs_halt_refused) -->
    [ 'halt/0,1 refused: Prolog code run by crs cannot end the process' ].

%!  call_limited(+Limit, +Module, +Name, +Args, +NOut, -Outs) is semidet.
%
%   Call Module:Name(Args..., Outs...) once (Outs a list of NOut values)
%   under guarded/2: a goal still running after Limit seconds (0: no
%   limit), or interrupted by Ctrl-C, throws stop(Why, File, Line).
call_limited(Limit, Module, Name, Args, NOut, Outs) :-
    must_be(number, Limit),
    must_be(list, Args),
    must_be(nonneg, NOut),
    length(Outs, NOut),
    append(Args, Outs, All),
    Goal =.. [Name|All],
    guarded(Limit, once(Module:Goal)).

%!  halt_hook is det.
%
%   at_halt/1 hook: while a query of the Python bridge is running (not
%   the interactive toplevel), cancel the halt. Python
%   (halt_requested/0, a foreign predicate of the open engine) notes it
%   and ends the query with an error; while a file is being loaded the
%   halt is also collected as an error at its file and line.
halt_hook :-
    (   catch(crs_bridge:halt_requested, _, fail)
    ->  (   collecting(File)
        ->  record_message(error, crs_halt_refused, File)
        ;   true
        ),
        cancel_halt(crs_halt_refused)
    ;   true
    ).

:- at_halt(crs_bridge:halt_hook).

%!  message_text(+Term, -Text) is det.
%
%   Prolog's own message text for Term, or its writeq/1 text.
message_text(Term, Text) :-
    (   catch('$messages':translate_message(Term, Lines, []), _, fail)
    ->  with_output_to(string(Text0),
                       print_message_lines(current_output, '', Lines)),
        split_string(Text0, "", "\n ", [Text])
    ;   format(string(Text), "~q", [Term])
    ).

%!  error_message(+Error, -Text) is det.
%
%   The message text of an exception term, for the Python side.
error_message(Error, Text) :-
    message_text(Error, Text).

%!  once_text(+GoalText, -Names, -Values) is semidet.
%
%   Parse GoalText, call it once in module user and return the names of
%   its variables and their values.
once_text(GoalText, Names, Values) :-
    term_string(Goal, GoalText, [variable_names(Bindings)]),
    once(user:Goal),
    pairs_keys_values_eq(Bindings, Names, Values).

%!  pairs_keys_values_eq(+Bindings, -Names, -Values) is det.
%
%   Split a list of Name=Value bindings into its names and its values.
pairs_keys_values_eq([], [], []).
pairs_keys_values_eq([N=V|T], [N|Ns], [V|Vs]) :-
    pairs_keys_values_eq(T, Ns, Vs).

%!  claim(+Token) is semidet.
%
%   Mark the engine open for Token; fails if another token holds it.
claim(Token) :-
    with_mutex(crs_bridge,
               (   \+ engine_open(_),
                   assertz(engine_open(Token))
               )).

%!  release(+Token) is det.
%
%   Mark the engine of Token closed.
release(Token) :-
    retractall(engine_open(Token)).

%!  abolish_foreign(+Module, +Name, +Arity) is det.
%
%   Remove the foreign predicate Module:Name/Arity.
abolish_foreign(Module, Name, Arity) :-
    abolish(Module:Name/Arity).

:- multifile user:prolog_trace_interception/4.
:- dynamic user:prolog_trace_interception/4.
%!  user:prolog_trace_interception(+Port, +Frame, +Choice, -Action) is det.
%
%   Never let the tracer prompt: continue at every port.
user:prolog_trace_interception(_Port, _Frame, _Choice, continue).

%!  toplevel(+LineEditing) is det.
%
%   Run SWI-Prolog's own toplevel (prolog/0) on the process's terminal
%   until it reads end of file. While it runs, user_input is the stream
%   of file descriptor 0 (the bridge keeps an empty stream there
%   otherwise), errors are reported as swipl reports them (flags
%   report_error and debug_on_error true: an uncaught error prints its
%   message and a backtrace), the tracer may prompt, and with
%   LineEditing `true` and a terminal on stdin, library(editline) wraps
%   the input and the per-directory history is enabled. Everything is
%   restored when the toplevel returns.
%
%   @error existence_error(stream, stdin) when there is no stdin stream
toplevel(Edit) :-
    must_be(boolean, Edit),
    stream_property(Quiet, alias(user_input)),
    (   stream_property(In, file_no(0))
    ->  true
    ;   existence_error(stream, stdin)
    ),
    setup_call_cleanup(
        enter_toplevel(In, Edit, Saved),
        prolog,
        leave_toplevel(Quiet, Saved)).

%!  enter_toplevel(+In, +LineEditing, -Saved) is det.
%
%   Make In user_input and set the toplevel's prompt, flags, tracer and
%   line editing, keeping what they were in Saved for leave_toplevel/2.
enter_toplevel(In, Edit, saved(Prompt, Report, Debug, Hook)) :-
    set_stream(In, alias(user_input)),
    prompt(Prompt, '|: '),
    current_prolog_flag(report_error, Report),
    set_prolog_flag(report_error, true),
    current_prolog_flag(debug_on_error, Debug),
    set_prolog_flag(debug_on_error, true),
    (   retract((user:prolog_trace_interception(_, _, _, continue) :- true))
    ->  Hook = true
    ;   Hook = false
    ),
    (   Edit == true,
        stream_property(In, tty(true))
    ->  catch(line_editing, E, print_message(warning, E))
    ;   true
    ).

%!  line_editing is det.
%
%   Wrap user_input with library(editline) and enable the query history.
line_editing :-
    use_module(library(editline)),
    editline:el_wrap,
    use_module(library(prolog_history)),
    prolog_history:prolog_history(enable).

%!  leave_toplevel(+Quiet, +Saved) is det.
%
%   Restore what enter_toplevel/3 changed; Quiet becomes user_input again.
leave_toplevel(Quiet, saved(Prompt, Report, Debug, Hook)) :-
    set_stream(Quiet, alias(user_input)),
    prompt(_, Prompt),
    set_prolog_flag(report_error, Report),
    set_prolog_flag(debug_on_error, Debug),
    notrace,
    nodebug,
    (   Hook == true
    ->  asserta(user:prolog_trace_interception(_, _, _, continue))
    ;   true
    ).
