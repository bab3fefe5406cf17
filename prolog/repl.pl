:- module(crs_repl,
          [ run/2,
            run/3,
            reset_world/0,
            set_scenario/2,
            scenario/2,
            world_state/1,
            safe_consult/1,
            crs_help/0,
            skills/0,
            skill_listing/1,
            print_reduction/1,
            save_history/0
          ]).

/** <module> The predicates of the crs REPL

`crs repl` runs SWI-Prolog's own toplevel with the skill language
loaded and this module imported into `user`. Its predicates drive the
simulated work cell through the Python runtime: Python registers the
foreign predicates of module `crs_repl_backend` (see `crs_py/repl.py`)
and this module checks the input, calls them with flat data and builds
the answer terms.

    ?- run(touch(d2), R).
    R = result{fsa:new, insertion_depth_mm:0.0138, peak_force_n:2.07,
               reason:success, sim_time_s:1.364,
               steps:[step(approach_to(d2), [d2-[l,s]], 0.0, 0.712),
                      step(touch_to(d2), [d2-[s,s]], 0.712, 1.36)],
               success:true, task:touch(d2)}.

The backend (all flat lists, atoms, numbers, text):

  - run(+TaskText, +Variant, +Seed, +Overrides, +World, +TimeLimit, -Out):
    Variant `default`, `new` or `legacy`; Seed an integer or `none`;
    Overrides `[[Key, Value], ...]`; World `fresh` or `continue`;
    TimeLimit seconds or `none`. Out is
    `[ok, Task, Variant, Success, Reason, SimTime, Peak, Depth, Steps]`
    (Steps `[[Process, Final, T0, T1], ...]`, texts) or
    `[error, Kind, Key, Value, Message]`, Kind `unknown_key` or
    `bad_value`.
  - scenario_values(-Pairs): `[[Key, Value], ...]`, every parameter.
  - set_scenario(+Key, +Value, -Status): `[ok]` or `[Kind, Message]`.
  - reset_world: a fresh world from the current scenario.
  - world_state(-Pairs): `[[Key, Value], ...]` of the live world.
  - halt_hook: release the simulator before the process halts.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(listing)).
:- use_module(crs).
:- use_module(skill_lang).
:- use_module(safe_load, []).

:- multifile prolog:error_message//1.

%!  prolog:error_message(+Error)// is semidet.
%
%   Message lines of `python_exception(Id, Class, Message)`, the error a
%   backend predicate raises for a Python exception: `Python Class: Message`.

prolog:error_message(python_exception(_Id, Class, Message)) -->
    (   { Message == '' ; Message == "" }
    ->  [ 'Python ~w'-[Class] ]
    ;   [ 'Python ~w: ~w'-[Class, Message] ]
    ).

:- at_halt(crs_repl:halt_cleanup).

                 /*******************************
                 *              RUN             *
                 *******************************/

%!  run(+Task, -Result) is det.
%
%   Run Task on the simulated arm in a fresh world built from the current
%   scenario, with the session's automaton variant. Same as
%   run(Task, Result, []).

run(Task, Result) :-
    run(Task, Result, []).

%!  run(+Task, -Result, +Options) is det.
%
%   Run Task (a process term: `peg_in_hole`, `touch(d2)`, a task of a
%   consulted file) and unify Result with the dict
%
%       result{task:Task, fsa:Variant, success:Bool, reason:Reason,
%              sim_time_s:S, peak_force_n:F, insertion_depth_mm:D,
%              steps:[step(Process, Final, T0, T1), ...]}
%
%   success is judged from the world's ground truth; Reason is `success`,
%   `inserted` or why it failed (`skill_failed(Skill, Why)`,
%   `timeout(Process)`, `force_limit`...); Final is the Out message of a
%   step, `[Dir-[F,P], ...]`, or why it ended. Times are the world's
%   clock in s, forces N, depth mm. A task that runs and fails is not an
%   error. Options:
%
%     - fsa(+Variant): `new` (the paper's automata) or `legacy`.
%     - seed(+N): the seed of every random draw of this run.
%     - set(+Key, +Value): a scenario parameter for this run only.
%     - world(+Mode): `fresh` (default) builds a new world; `continue`
%       runs in the live world as the previous run left it.
%     - time_limit(+Seconds): time limit of the whole task.
%
%   @error existence_error(skill, S) for an unknown skill
%   @error domain_error(run_option, O) for an unknown or bad option
%   @error existence_error(scenario_parameter, K) for set/2 of an unknown key
%   @error domain_error(scenario_value(K), V) for a bad value

run(Task, Result, Options) :-
    must_be(callable, Task),
    must_be(ground, Task),
    must_be(list, Options),
    run_options(Options, Variant, Seed, Overrides, World, Limit),
    task_text(Task, Text),
    catch(crs_repl_backend:run(Text, Variant, Seed, Overrides, World, Limit, Out),
          error(python_exception(_, 'KeyboardInterrupt', _), _),
          stopped_by_user),
    run_result(Out, Result).

%!  stopped_by_user is det.
%
%   Ctrl-C stopped a run (the backend raised KeyboardInterrupt): say so in
%   plain words and abort the query, as Ctrl-C then `a` does in swipl.

stopped_by_user :-
    format(user_error, "% run stopped by Ctrl-C (the arm holds where it was; \c
                        reset_world. for a fresh world)~n", []),
    abort.

%!  unknown_skill(+Skill, +Context) is det.
%
%   Throw `existence_error(skill, Skill)` with the known names of the
%   skill base that are close to Skill's name ("did you mean").

unknown_skill(Skill, Context) :-
    (   callable(Skill)
    ->  functor(Skill, Name, _)
    ;   Name = Skill
    ),
    known_names(Known),
    include(close_name(Name), Known, Close),
    (   Close == []
    ->  atomic_list_concat(Known, ', ', All),
        format(string(Msg), "known: ~w", [All])
    ;   atomic_list_concat(Close, ' or ', Some),
        format(string(Msg), "did you mean ~w?", [Some])
    ),
    throw(error(existence_error(skill, Skill), context(Context, Msg))).

%!  close_name(+Name, +Known) is semidet.
%
%   Known is a likely spelling of Name (dwim_match/2: one letter wrong,
%   missing, extra or swapped, or a different separator).

close_name(Name, Known) :-
    Name \== Known,
    dwim_match(Name, Known).

%!  known_names(-Names) is det.
%
%   The names of every task, skill and control skill of the skill base,
%   sorted.

known_names(Names) :-
    findall(N, ( skill_rule(H, _, _, _), functor(H, N, _) ), Names0),
    sort(Names0, Names).

%!  task_text(+Task, -Text) is det.
%
%   Text of Task with default directions, after checking that Task
%   reduces against the skill base.

task_text(Task, Text) :-
    term_string(Task, Text0),
    catch(( crs_parse_process(Text0, Process),
            reduce(Process, _) ),
          error(existence_error(skill, S), _),
          unknown_skill(S, run/3)),
    with_output_to(string(Text),
                   write_term(Process, [quoted(true), module(crs)])).

%!  run_options(+Options, -Variant, -Seed, -Overrides, -World, -Limit) is det.
%
%   The backend's arguments from run/3's Options (later options win;
%   set/2 options are kept in order).
%
%   @error domain_error(run_option, O) for an unknown or bad option
%   @error domain_error(run_options, Options) for world(continue) with
%   seed/1 or set/2

run_options(Options, Variant, Seed, Overrides, World, Limit) :-
    foldl(run_option, Options,
          opts(default, none, [], fresh, none),
          opts(Variant, Seed, Overrides0, World, Limit)),
    reverse(Overrides0, Overrides),
    (   World == continue,
        ( Seed \== none ; Overrides \== [] )
    ->  domain_error(run_options, Options)
    ;   true
    ).

%!  run_option(+Option, +Opts0, -Opts) is det.
%
%   Fold one option into the opts/5 accumulator.

run_option(Option, Opts0, Opts) :-
    (   var(Option)
    ->  instantiation_error(Option)
    ;   run_option_(Option, Opts0, Opts)
    ->  true
    ;   domain_error(run_option, Option)
    ).

%!  run_option_(+Option, +Opts0, -Opts) is semidet.
%
%   One valid option; fails for an unknown or bad one.

run_option_(fsa(V), opts(_, S, O, W, L), opts(V, S, O, W, L)) :-
    memberchk(V, [new, legacy]).
run_option_(seed(N), opts(V, _, O, W, L), opts(V, N, O, W, L)) :-
    integer(N),
    N >= 0.
run_option_(set(K, X), opts(V, S, O, W, L), opts(V, S, [[K, X]|O], W, L)) :-
    atom(K),
    ground(X).
run_option_(world(W), opts(V, S, O, _, L), opts(V, S, O, W, L)) :-
    memberchk(W, [fresh, continue]).
run_option_(time_limit(T), opts(V, S, O, W, _), opts(V, S, O, W, T)) :-
    number(T),
    T > 0.

%!  run_result(+Out, -Result) is det.
%
%   The result dict from the backend's flat answer, or the error it
%   names thrown as an ISO error term.

run_result([ok, TaskText, Variant, Success, Reason, Time, Peak, Depth, Steps],
           Result) :-
    !,
    text_value(TaskText, Task),
    text_value(Reason, ReasonTerm),
    maplist(step_term, Steps, StepTerms),
    Result = result{task: Task, fsa: Variant, success: Success,
                    reason: ReasonTerm, sim_time_s: Time,
                    peak_force_n: Peak, insertion_depth_mm: Depth,
                    steps: StepTerms}.
run_result([error, Kind, Key, Value, Message], _) :-
    !,
    input_error(Kind, Key, Message, run/3, Value).
run_result(Out, _) :-
    domain_error(backend_answer, Out).

%!  step_term(+Flat, -Step) is det.
%
%   step(Process, Final, T0, T1) from the backend's [Process, Final, T0, T1].

step_term([Process, Final, T0, T1], step(P, F, T0, T1)) :-
    text_value(Process, P),
    text_value(Final, F).

%!  text_value(+Text, -Term) is det.
%
%   Term read from Text with the operators of the skill language; the
%   empty text is `[]`, a text that does not parse stays an atom.

text_value(Text, Term) :-
    (   Text == ''
    ->  Term = []
    ;   Text == ""
    ->  Term = []
    ;   catch(term_string(Term0, Text, [module(crs)]), _, fail),
        ground(Term0)
    ->  Term = Term0
    ;   atom_string(Term, Text)
    ).

                 /*******************************
                 *      SCENARIO AND WORLD      *
                 *******************************/

%!  scenario(?Key, ?Value) is nondet.
%
%   Value is the current value of scenario parameter Key (numbers, a
%   list of three for vectors). Enumerates every parameter when Key is
%   unbound.
%
%   @error existence_error(scenario_parameter, Key) for an unknown key

scenario(Key, Value) :-
    crs_repl_backend:scenario_values(Pairs),
    (   var(Key)
    ->  member([Key, Value], Pairs)
    ;   must_be(atom, Key),
        (   memberchk([Key, Value0], Pairs)
        ->  Value = Value0
        ;   pairs_keys_list(Pairs, Keys),
            atomic_list_concat(Keys, ', ', Known),
            format(string(Msg), "known: ~w", [Known]),
            throw(error(existence_error(scenario_parameter, Key),
                        context(scenario/2, Msg)))
        )
    ).

%!  pairs_keys_list(+Pairs, -Keys) is det.
%
%   The keys of a [[Key, Value], ...] list.

pairs_keys_list(Pairs, Keys) :-
    findall(K, member([K, _], Pairs), Keys).

%!  set_scenario(+Key, +Value) is det.
%
%   Set scenario parameter Key for the runs that follow (validated by
%   `crs_py.scenario.Scenario`; units as in the key's name, e.g.
%   `set_scenario(fixture_rpy_deg, [0, 30, 0])`). The live world keeps
%   its scenario until reset_world/0 or the next fresh run.
%
%   @error existence_error(scenario_parameter, Key) for an unknown key
%   @error domain_error(scenario_value(Key), Value) for a bad value

set_scenario(Key, Value) :-
    must_be(atom, Key),
    must_be(ground, Value),
    crs_repl_backend:set_scenario(Key, Value, Status),
    (   Status = [ok]
    ->  true
    ;   Status = [Kind, Message]
    ->  input_error(Kind, Key, Message, set_scenario/2, Value)
    ;   domain_error(backend_answer, Status)
    ).

%!  input_error(+Kind, +Key, +Message, +Context, +Value) is det.
%
%   Throw the ISO error of a bad scenario key or value.

input_error(unknown_key, Key, Message, Context, _) :-
    !,
    throw(error(existence_error(scenario_parameter, Key),
                context(Context, Message))).
input_error(_, Key, Message, Context, Value) :-
    throw(error(domain_error(scenario_value(Key), Value),
                context(Context, Message))).

%!  reset_world is det.
%
%   Close the live world and build a fresh one from the current scenario
%   (the robot back at the approach point, simulated time 0).

reset_world :-
    crs_repl_backend:reset_world.

%!  world_state(-State) is det.
%
%   State of the live world (built from the current scenario if there is
%   none yet), ground truth: world{sim_time_s, tool_p_T_mm (shaft-bottom
%   centre in the real hole frame, mm), insertion_depth_mm, inserted,
%   seed}.

world_state(State) :-
    crs_repl_backend:world_state(Pairs),
    findall(K-V, member([K, V], Pairs), KVs),
    dict_pairs(State, world, KVs).

%!  halt_cleanup is det.
%
%   at_halt/1 hook: let the backend release the simulator. Does nothing
%   when no backend is registered.

halt_cleanup :-
    catch(crs_repl_backend:halt_hook, _, true).

%!  safe_consult(+File) is semidet.
%
%   Load the skill file File the safe way, as `crs run` and `crs reduce`
%   do by default: read as data first, loaded only when nothing in it is
%   refused (see docs/security.md); otherwise print each refusal with its
%   file and line and fail, nothing of File loaded. consult/1 stays
%   SWI-Prolog's: it runs the file's directives, for your own code.

safe_consult(File) :-
    safe_load:safe_consult(File).

                 /*******************************
                 *             HELP             *
                 *******************************/

%!  crs_help is det.
%
%   Print the REPL's predicates on the current output.

crs_help :-
    forall(help_line(Line), format("~w~n", [Line])).

%!  help_line(?Line) is nondet.
%
%   The lines crs_help/0 prints.

help_line('crs REPL: the skill language (module crs) with a simulated work cell.').
help_line('  run(+Task, -Result)              run Task in a fresh world').
help_line('  run(+Task, -Result, +Options)    fsa(new|legacy), seed(N), set(Key,Value),').
help_line('                                   world(fresh|continue), time_limit(S)').
help_line('  reduce(+Task, -Tree)             the reduction tree of Task').
help_line('  skills                           every task, skill, control skill, primitive').
help_line('  print_reduction(+TaskOrTree)     print it as an indented tree').
help_line('  skill_listing(+Name)             the rules and declarations of a skill, with file:line').
help_line('  help(+Name)                      the documentation of a predicate (any arity)').
help_line('  reset_world                      a fresh world, same scenario').
help_line('  scenario(?Key, ?Value)           the scenario parameters').
help_line('  set_scenario(+Key, +Value)       change one for the runs that follow').
help_line('  world_state(-State)              the live world (ground truth)').
help_line('  safe_consult(File)               load a skill file safely (someone else\'s)').
help_line('  [my_skills].  or  consult(File)  load your own file as SWI-Prolog does (runs it)').
help_line('  Ctrl-D or halt.                  leave').

%!  skills is det.
%
%   Print every task, skill, control skill and primitive of the skill
%   base (crs_catalog/1), one a line: kind, head, body and file:line
%   (as `crs list` does).

skills :-
    crs_catalog(Entries),
    forall(( member(Kind, [task, skill, control_skill, primitive, rule]),
             member(E, Entries),
             get_dict(kind, E, KindText),
             atom_string(Kind, KindText) ),
           skill_line(E)).

%!  skill_line(+Entry) is det.
%
%   Print one entry of crs_catalog/1: kind, head, body, file:line.

skill_line(E) :-
    get_dict(head, E, Head),
    get_dict(body, E, Body),
    get_dict(file, E, File),
    get_dict(line, E, Line),
    get_dict(kind, E, Kind),
    file_base_name(File, Base),
    format("~w~t~15|~w~t~33|~w~t~96|~w:~w~n", [Kind, Head, Body, Base, Line]).

                 /*******************************
                 *     LISTING AND THE TREE     *
                 *******************************/

%!  skill_listing(+Spec) is det.
%
%   Print every declaration of the skill language for Spec (a name, a
%   `Name/Arity` or a process term such as `touch(d2)`): its reduction
%   rules, control-skill, goal, target and time-limit declarations and
%   adjustment marks, each after a `% File:Line` comment, or that it is a
%   built-in primitive.
%
%   @error existence_error(skill, Spec) (with "did you mean") if nothing
%   is declared for Spec

skill_listing(Spec) :-
    must_be(nonvar, Spec),
    spec_head(Spec, Head),
    findall(decl(File, Line, Term), skill_decl(Head, File, Line, Term), Decls0),
    sort(Decls0, Decls),
    (   Head = any(Name)
    ->  true
    ;   functor(Head, Name, _)
    ),
    (   crs:primitive(Name, Quantity, Target)
    ->  format("% ~w: a built-in primitive (~w to ~w)~n", [Name, Quantity, Target])
    ;   Decls == []
    ->  unknown_skill(Spec, skill_listing/1)
    ;   true
    ),
    forall(member(decl(File, Line, Term), Decls),
           print_decl(File, Line, Term)).

%!  spec_head(+Spec, -Head) is det.
%
%   The most general head matching Spec: `Name` (any arity: a variable
%   head with that name is checked per declaration), `Name/Arity` or a
%   process term (itself).

spec_head(Name/Arity, Head) :-
    !,
    must_be(atom, Name),
    must_be(nonneg, Arity),
    functor(Head, Name, Arity).
spec_head(Spec, any(Spec)) :-
    atom(Spec),
    !.
spec_head(Spec, Spec) :-
    must_be(callable, Spec).

%!  skill_decl(+Head, -File, -Line, -Term) is nondet.
%
%   Term is a stored declaration of the skill language whose head
%   matches Head (`any(Name)`: any head named Name), from File at Line.

skill_decl(Head, File, Line, (H :=> B)) :-
    skill_lang:rule_decl(H, B, File, Line),
    head_matches(Head, H).
skill_decl(Head, File, Line, control_skill(H, M, I, S, F)) :-
    skill_lang:cs_decl(H, M, I, S, F, File, Line),
    head_matches(Head, H).
skill_decl(Head, File, Line, skill_goal(H, G)) :-
    skill_lang:goal_decl(H, G, File, Line),
    head_matches(Head, H).
skill_decl(Head, File, Line, skill_target(H, D, L, F)) :-
    skill_lang:target_decl(H, D, L, F, File, Line),
    head_matches(Head, H).
skill_decl(Head, File, Line, time_limit(H, T)) :-
    skill_lang:limit_decl(H, T, File, Line),
    head_matches(Head, H).
skill_decl(Head, File, Line, adjustment_skill(H)) :-
    skill_lang:adjust_decl(H, File, Line),
    head_matches(Head, H).

%!  head_matches(+Spec, +Head) is semidet.
%
%   Head of a declaration matches the spec of spec_head/2.

head_matches(any(Name), H) :-
    !,
    callable(H),
    functor(H, Name, _).
head_matches(Spec, H) :-
    \+ Spec \= H.

%!  print_decl(+File, +Line, +Term) is det.
%
%   Print one declaration after its `% File:Line` comment, variables
%   named A, B...

print_decl(File, Line, Term) :-
    short_file(File, Short),
    copy_term(Term, Copy),
    numbervars(Copy, 0, _),
    Options = [quoted(true), numbervars(true), module(crs), spacing(next_argument)],
    format("% ~w:~w~n", [Short, Line]),
    (   Copy = (Head :=> Body)
    ->  format("~W :=>~n    ~W.~n", [Head, Options, Body, Options])
    ;   format("~W.~n", [Copy, Options])
    ).

%!  short_file(+File, -Short) is det.
%
%   File relative to the working directory when it is below it.

short_file(File, Short) :-
    working_directory(Dir, Dir),
    (   atom_concat(Dir, Rel, File)
    ->  Short = Rel
    ;   Short = File
    ).

%!  print_reduction(+TaskOrTree) is det.
%
%   Print the reduction tree of a task (or a tree from reduce/2) one node
%   a line, indented by depth, each with its kind and the `File:Line` of
%   the rule used, as `crs reduce` prints it.
%
%   @error existence_error(skill, S) (with "did you mean") for an unknown
%   skill

print_reduction(Spec) :-
    must_be(nonvar, Spec),
    (   Spec = node(_, _, _, _)
    ->  Tree = Spec
    ;   catch(reduce(Spec, Tree), error(existence_error(skill, S), _),
              unknown_skill(S, print_reduction/1))
    ),
    print_node(Tree, "", "").

%!  print_node(+Tree, +Lead, +Pad) is det.
%
%   Print Tree's root after Lead, and its children below it, each line
%   of a child after Pad and its branch mark.

print_node(node(P, Kind, Where, Children), Lead, Pad) :-
    (   Where = File:Line
    ->  short_file(File, Short),
        format(string(At), "  ~w:~w", [Short, Line])
    ;   At = ""
    ),
    format("~s~W  [~w]~s~n", [Lead, P, [quoted(true), module(crs), spacing(next_argument)],
                               Kind, At]),
    print_children(Children, Pad).

%!  print_children(+Children, +Pad) is det.
%
%   Print each child tree with a branch mark (the last with an elbow).

print_children([], _).
print_children([C], Pad) :-
    !,
    string_concat(Pad, "└─ ", Lead),
    string_concat(Pad, "   ", Pad1),
    print_node(C, Lead, Pad1).
print_children([C|Cs], Pad) :-
    string_concat(Pad, "├─ ", Lead),
    string_concat(Pad, "│  ", Pad1),
    print_node(C, Lead, Pad1),
    print_children(Cs, Pad).

                 /*******************************
                 *           TOPLEVEL           *
                 *******************************/

%!  save_history is det.
%
%   Write the toplevel's query history to its per-directory file, as
%   swipl does when it halts: leaving with Ctrl-D returns to Python
%   without halting, so the at_halt/1 hook of library(prolog_history)
%   would not run. Does nothing without line editing.

save_history :-
    (   current_prolog_flag(save_history, true),
        current_predicate(prolog_history:dir_history_file/2),
        stream_property(In, file_no(0)),
        catch(prolog_history:dir_history_file('.', File), _, fail),
        catch(prolog:history(In, save(File)), _, fail)
    ->  true
    ;   true
    ).

:- multifile user:expand_query/4.
:- dynamic user:expand_query/4.

%!  user:expand_query(+Query, -Expanded, +Bindings, -ExpandedBindings) is semidet.
%
%   Toplevel hook: `listing(Name)` of a skill lists its skill-language
%   declarations too (and never enters the tracer for a name that has no
%   predicate); `help(Name)` of a name without an arity shows every
%   documented predicate of that name in the REPL's modules, or the
%   skill's declarations.

user:expand_query(Query, Expanded, Bindings, Bindings) :-
    nonvar(Query),
    crs_repl:repl_query(Query, Expanded),
    Expanded \== Query.

%!  repl_query(+Query, -Expanded) is det.
%
%   Query with listing/1 and help/1 calls replaced (see
%   user:expand_query/4), through the control constructs.

repl_query(Q, Q) :-
    var(Q),
    !.
repl_query((A, B), (EA, EB)) :-
    !,
    repl_query(A, EA),
    repl_query(B, EB).
repl_query((A ; B), (EA ; EB)) :-
    !,
    repl_query(A, EA),
    repl_query(B, EB).
repl_query((A -> B), (EA -> EB)) :-
    !,
    repl_query(A, EA),
    repl_query(B, EB).
repl_query(listing(Spec), crs_repl:repl_listing(Spec)) :-
    nonvar(Spec),
    !.
repl_query(help(Name), crs_repl:repl_help(Name)) :-
    atom(Name),
    !.
repl_query(Q, Q).

%!  repl_listing(+Spec) is det.
%
%   listing/1 for the REPL: the skill-language declarations of Spec (if
%   any), then its Prolog clauses (if any); a name that is neither gets
%   a warning, not the tracer.

repl_listing(Spec) :-
    (   catch(spec_head(Spec, Head), _, fail),
        skill_decl(Head, _, _, _)
    ->  skill_listing(Spec),
        Skill = true
    ;   Skill = false
    ),
    catch(listing(Spec), error(existence_error(procedure, _), _), NoPred = true),
    (   NoPred == true,
        Skill == false
    ->  print_message(warning, format("~q is neither a predicate nor a skill", [Spec]))
    ;   true
    ).

%!  repl_help(+Name) is det.
%
%   help/1 for the REPL: with a bare name, the documentation of every
%   predicate of that name in the REPL's modules (`help(reduce)` shows
%   reduce/2), a skill's declarations, else SWI-Prolog's help/1.

repl_help(Name) :-
    findall(Name/A, ( member(M, [crs_repl, crs, skill_lang]),
                      current_predicate(M:Name/A),
                      functor(H, Name, A),
                      predicate_property(M:H, exported) ), PIs0),
    sort(PIs0, PIs),
    (   PIs \== []
    ->  forall(member(PI, PIs), help(PI))
    ;   skill_decl(any(Name), _, _, _)
    ->  skill_listing(Name)
    ;   help(Name)
    ).

%!  full_answers is det.
%
%   Print toplevel answers whole: no `|...` cut of long lists and deep
%   terms (run/2 results), keeping the other answer options.

full_answers :-
    (   current_prolog_flag(answer_write_options, Options0)
    ->  true
    ;   Options0 = [quoted(true), portray(true), spacing(next_argument)]
    ),
    exclude(is_max_depth, Options0, Options1),
    set_prolog_flag(answer_write_options, [max_depth(0)|Options1]).

%!  is_max_depth(+Option) is semidet.

is_max_depth(max_depth(_)).

:- initialization(full_answers).
