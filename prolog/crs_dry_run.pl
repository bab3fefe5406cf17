:- module(crs_dry_run,
          [ crs_dry_run_json/4
          ]).

/** <module> The dry run as JSON text for the Python bridge

crs_dry_run_json/4 runs executor:dry_run/4 on a script of qualitative
inputs, given as Prolog text or JSON, and returns its trace as JSON text
(`crs check` replays findings with it).
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(executor, [dry_run/4]).
:- use_module(crs_text).

%!  crs_dry_run_json(+TaskText, +Variant, +ScriptText, -Json) is det.
%
%   Dry run of TaskText (see dry_run/4). ScriptText is either Prolog text
%   of the script (`[[d2-in(less,more)], ...]`) or JSON: a list of ticks,
%   each an object `{"d2": ["less", "more"]}` ([ForceIn, PosIn]). Json has
%   task, variant, ticks (tick 0 is the start), result and success.

crs_dry_run_json(TaskText, Variant, ScriptText, Json) :-
    crs_parse_process(TaskText, Task),
    parse_script(ScriptText, Script),
    dry_run(Task, Variant, Script, Trace),
    maplist(trace_json, Trace, Items0),
    once(append(Items, [result(Result)], Items0)),
    term_text(Result, RT),
    (   Result == success -> Ok = true ; Ok = false ),
    term_text(Task, TT),
    json_text(_{task: TT, variant: Variant, ticks: Items, result: RT, success: Ok}, Json).

%!  trace_json(+Item, -Json) is det.
%
%   The JSON dict of one dry_run/4 trace item (tick_json/7); the start is
%   tick 0 with no states, and `result(R)` is passed on as it is.

trace_json(start(Skill, Phase, Cmds, Evs), D) :-
    tick_json(0, Skill, Phase, [], Cmds, Evs, D).
trace_json(tick(N, Skill, Phase, States, Cmds, Evs), D) :-
    tick_json(N, Skill, Phase, States, Cmds, Evs, D).
trace_json(result(R), result(R)).

%!  tick_json(+N, +Skill, +Phase, +States, +Cmds, +Evs, -Dict) is det.
%
%   Dict `{tick, skill, phase, states, commands, events}` of tick N of a
%   dry run, every term as text.

tick_json(N, Skill, Phase, States, Cmds, Evs, _{tick: N, skill: ST, phase: PT,
                                               states: SD, commands: CD, events: ED}) :-
    term_text(Skill, ST),
    phase_text(Phase, PT),
    states_dict(States, SD),
    commands_dict(Cmds, CD),
    maplist(event_text, Evs, ED).

%!  parse_script(+Text, -Script) is det.
%
%   The dry-run script of Text: JSON when Text parses as JSON
%   (json_script/2), else Prolog text of a list of ticks.
%
%   @error syntax_error(...) for bad Prolog text
%   @error type_error(list, Script), domain_error(script_tick, X),
%          domain_error(script_input, X) for a bad script

parse_script(Text, Script) :-
    text_to_string(Text, S),
    (   catch(json_text_term(S, JSON), _, fail)
    ->  json_script(JSON, Script)
    ;   text_term(S, Script),
        must_be(list, Script)
    ).

%!  json_script(+JSON, -Script) is det.
%
%   The script of a parsed JSON list of tick objects (json_tick/2).
%
%   @error type_error(list, JSON)

json_script(JSON, Script) :-
    must_be(list, JSON),
    maplist(json_tick, JSON, Script).
