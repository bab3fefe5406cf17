:- module(crs,
          [ op(1200, xfx, :=>),
            op(550, xfy, >>),
            crs_fsa_json/3,
            crs_stage_graph_json/3,
            crs_reduce_json/2,
            crs_dry_run_json/4,
            crs_kb_json/1,
            crs_skills_json/1,
            crs_catalog_json/1,
            crs_catalog/1,
            crs_exec_open/3,
            crs_exec_step/3,
            crs_exec_step/5,
            crs_exec_skip/3,
            crs_exec_view/2,
            crs_exec_close/1,
            crs_input_code/4,
            crs_parse_process/2,
            crs_time_limit/2,
            crs_process_limit/3,
            crs_task_force_ranges/2,
            reduce/2,
            dry_run/4,
            exec_start/3,
            exec_tick/5,
            exec_commands/2,
            exec_status/2,
            exec_events/2,
            exec_tick_events/2,
            exec_where/3,
            exec_states/2,
            exec_active/2,
            kb_set_param/2,
            kb_reset/0,
            kb_param/2,
            fsa_transition/6,
            primitive/3
          ]).

/** <module> The Python-facing API of crs

Loads the whole skill language (primitives, products, rule store, skill
base, knowledge base, executor) and offers flat, JSON-text entry points
for the Python bridge (pyswip returns compound terms as strings). Every
predicate throws ISO error terms on bad input and prints nothing.

Process texts are parsed with this module's operators. A bare name gets
default directions: a one-argument skill `d2`, a two-argument one
`d1, d2` (so 'fit' is fit(d1,d2)).
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- use_module(library(http/json)).
:- use_module(fsa).
:- use_module(product).
:- use_module(skill_lang).
:- use_module(skill_base).
:- use_module(knowledge_base).
:- use_module(executor).
:- use_module(verify).

                 /*******************************
                 *            PARSING           *
                 *******************************/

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
%   Read Text (atom or string) as one term with the operators of module
%   crs.
%
%   @error instantiation_error if Text is unbound
%   @error syntax_error(...) for bad text

text_term(Text, Term) :-
    (   var(Text)
    ->  instantiation_error(Text)
    ;   text_to_string(Text, S),
        term_string(Term, S, [module(crs), variable_names(_)])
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
%   Text (a string) is Term written quoted with the operators of crs and
%   `'$VAR'(N)` terms as variable names.

term_text(Term, Text) :-
    with_output_to(string(Text),
                   write_term(Term, [quoted(true), numbervars(true), module(crs)])).

%!  state_text(+State, -Text) is det.
%
%   Text (a string) is State written unquoted, e.g. `[l,m]`.

state_text(State, Text) :-
    format(string(Text), '~w', [State]).

                 /*******************************
                 *          AUTOMATA            *
                 *******************************/

%!  crs_fsa_json(+NameText, +Variant, -Json) is det.
%
%   JSON text of the automaton named NameText in Variant: a primitive
%   ('position_to_s'), a control skill ('approach_to', 'approach_to(d1)')
%   or the first stage of a skill or task ('fit(d1,d2)': the 100-state
%   product of approach_to(d1) x keep_to_leave(d2)). Keys: name, variant,
%   kind (primitive|control_skill|product), states (count), state_list,
%   transitions [{from,input,to,output}], initial, success, fail, mode,
%   directions, stages, skills, state_format.

crs_fsa_json(NameText, Variant, Json) :-
    check_variant(Variant),
    text_term(NameText, Term0),
    must_be(callable, Term0),
    (   Term0 =.. [Prim|Args],
        primitive(Prim, Quantity, Target),
        ( Args == [] ; Args = [_] )
    ->  primitive_json(Term0, Prim, Quantity, Target, Variant, Dict)
    ;   default_dirs(Term0, Process),
        process_json(Process, Variant, Dict)
    ),
    json_text(Dict, Json).

%!  primitive_json(+Term, +Prim, +Quantity, +Target, +Variant, -Dict) is det.
%
%   The crs_fsa_json/3 dict of primitive Prim (named as Term, with its
%   Quantity and Target) in Variant: its reachable states and
%   transitions.

primitive_json(Term, Prim, Quantity, Target, Variant, Dict) :-
    primitive_automaton(Variant, Prim, States, Ts),
    maplist(state_text, States, StateList),
    maplist(prim_transition_json, Ts, TJs),
    length(States, N),
    term_text(Term, Name),
    Dict = _{name: Name, variant: Variant, kind: primitive, states: N,
             state_list: StateList, transitions: TJs, initial: [], success: [],
             fail: [], mode: null, quantity: Quantity, target: Target,
             directions: [], stages: [], skills: [], state_format: "State"}.

%!  prim_transition_json(+Transition, -Dict) is det.
%
%   Dict `{from, input, to, output}` of a primitive's transition
%   `t(S0, Input, S, Output)`, the states as text.

prim_transition_json(t(S0, I, S, O), _{from: F, input: I, to: T, output: O}) :-
    state_text(S0, F),
    state_text(S, T).

%!  process_json(+Process, +Variant, -Dict) is det.
%
%   The crs_fsa_json/3 dict of the first stage of the first skill of
%   Process: the reachable product of its directions in Variant with the
%   stage's initial, success and fail states. A one-direction stage is a
%   `control_skill` whose states are shown as `[F,P]`; a stage of more
%   directions a `product` whose states are lists of `[F,P]`.

process_json(Process, Variant, Dict) :-
    process_plan(Process, task(_, Skills)),
    Skills = [skill(_, Stages, _)|_],
    Stages = [stage(Label, Dirs)|_],
    maplist(stage_label_text, Stages, StageNames),
    findall(SN, ( member(skill(S, _, _), Skills), term_text(S, SN) ), SkillNames),
    pairs_keys_values(Dirs, Ds, Entries),
    maplist(entry_prims, Entries, Prims),
    product_automaton(Variant, Prims, States, Ts),
    length(States, N),
    (   Dirs = [_]
    ->  Kind = control_skill,
        Unwrap = true,
        Entries = [cs(_, _, Mode0, _, _, _)],
        Mode = Mode0,
        Format = "[Force,Position]"
    ;   Kind = product,
        Unwrap = false,
        maplist(entry_mode_pair, Ds, Entries, ModePairs),
        dict_pairs(Mode, _, ModePairs),
        Format = "[[Force,Position] per direction in 'directions' order]"
    ),
    maplist(show_state(Unwrap), States, StateList),
    maplist(product_transition_json(Unwrap), Ts, TJs),
    include(all_in(Entries, initial), States, Init),
    include(all_in(Entries, success), States, Succ),
    include(any_in(Entries, fail), States, Fail),
    maplist(show_state(Unwrap), Init, InitT),
    maplist(show_state(Unwrap), Succ, SuccT),
    maplist(show_state(Unwrap), Fail, FailT),
    term_text(Label, Name),
    term_text(Process, ProcName),
    Dict = _{name: Name, process: ProcName, variant: Variant, kind: Kind,
             states: N, state_list: StateList, transitions: TJs,
             initial: InitT, success: SuccT, fail: FailT, mode: Mode,
             directions: Ds, stages: StageNames, skills: SkillNames,
             state_format: Format}.

%!  crs_stage_graph_json(+NameText, +Variant, -Json) is det.
%
%   JSON text of the stage graph of the skill or task NameText in
%   Variant: `{name, variant, skills}`, each skill `{name, goal, stages}`
%   with `goal` a list of alternatives (each a list of `{dir, states}`)
%   and each stage `{label, states, transitions, directions}`: the size
%   of the stage's reachable product automaton and per direction
%   `{dir, control_skill, mode, initial, success, fail, adjusters}`, the
%   states as `[F,P]` text; `adjusters` are the adjustment control skills
%   `{control_skill, initial, success}` of that direction whose initial
%   set meets the direction's fail set (only in stages of two or more
%   directions, where the executor adjusts).

crs_stage_graph_json(NameText, Variant, Json) :-
    check_variant(Variant),
    text_term(NameText, Term0),
    must_be(callable, Term0),
    default_dirs(Term0, Process),
    process_plan(Process, task(_, Skills)),
    maplist(skill_graph_json(Variant), Skills, SkillDicts),
    term_text(Process, Name),
    json_text(_{name: Name, variant: Variant, skills: SkillDicts}, Json).

%!  skill_graph_json(+Variant, +Skill, -Dict) is det.
%
%   The crs_stage_graph_json/3 dict of `skill(Name, Stages, Goal)`.

skill_graph_json(Variant, skill(Name, Stages, Goal), Dict) :-
    term_text(Name, NameT),
    maplist(goal_alt_json, Goal, GoalT),
    maplist(stage_graph_json(Variant), Stages, StageDicts),
    Dict = _{name: NameT, goal: GoalT, stages: StageDicts}.

%!  goal_alt_json(+Alternative, -Items) is det.
%
%   Items `{dir, states}` of a goal alternative, a list of `Dir-States`.

goal_alt_json(Alt, Items) :-
    maplist(goal_item_json, Alt, Items).

%!  goal_item_json(+Item, -Dict) is det.
%
%   Dict `{dir, states}` of the goal item `Dir-States`.

goal_item_json(D-States, _{dir: D, states: Ts}) :-
    maplist(state_text, States, Ts).

%!  stage_graph_json(+Variant, +Stage, -Dict) is det.
%
%   The crs_stage_graph_json/3 dict of `stage(Label, Dirs)`.

stage_graph_json(Variant, stage(Label, Dirs), Dict) :-
    term_text(Label, LabelT),
    pairs_values(Dirs, Entries),
    maplist(entry_prims, Entries, Prims),
    product_automaton(Variant, Prims, States, Ts),
    length(States, N),
    length(Ts, NT),
    length(Dirs, ND),
    maplist(dir_graph_json(ND), Dirs, DirDicts),
    Dict = _{label: LabelT, states: N, transitions: NT, directions: DirDicts}.

%!  dir_graph_json(+NDirs, +Entry, -Dict) is det.
%
%   The per-direction dict of the control-skill entry `Dir-cs(...)` of a
%   stage of NDirs directions.

dir_graph_json(ND, D-cs(CS, _, Mode, I, S, F), Dict) :-
    term_text(CS, CST),
    maplist(state_text, I, IT),
    maplist(state_text, S, ST),
    maplist(state_text, F, FT),
    (   ND > 1
    ->  findall(A, adjuster_json(D, F, A), As)
    ;   As = []
    ),
    Dict = _{dir: D, control_skill: CST, mode: Mode, initial: IT, success: ST,
             fail: FT, adjusters: As}.

%!  adjuster_json(+Dir, +Fail, -Dict) is nondet.
%
%   Dict `{control_skill, initial, success}` of an adjustment control
%   skill in Dir whose initial set meets Fail; `initial` is that
%   intersection (the states at which the executor adjusts with it).

adjuster_json(D, Fail, _{control_skill: AT, initial: IT, success: ST}) :-
    adjustment_skills(Names),
    member(Name/1, Names),
    ACS =.. [Name, D],
    control_skill_def(ACS, _, I, S, _, _),
    intersection(I, Fail, Meet),
    Meet \== [],
    term_text(ACS, AT),
    maplist(state_text, Meet, IT),
    maplist(state_text, S, ST).

%!  stage_label_text(+Stage, -Text) is det.
%
%   Text of the label L of `stage(L, Dirs)`.

stage_label_text(stage(L, _), T) :-
    term_text(L, T).

%!  entry_prims(+Entry, -Prims) is det.
%
%   The `prims(PosPrim, ForcePrim)` of a control-skill entry
%   `cs(CS, Prims, Mode, Initial, Success, Fail)`.

entry_prims(cs(_, Prims, _, _, _, _), Prims).

%!  entry_mode_pair(+Dir, +Entry, -Pair) is det.
%
%   Pair is `Dir-Mode` for the control-skill entry Entry of direction Dir.

entry_mode_pair(D, cs(_, _, Mode, _, _, _), D-Mode).

%!  show_state(+Unwrap, +State, -Text) is det.
%
%   Text of State (see state_text/2); with Unwrap `true` a one-element
%   list `[S]` is shown as S alone.

show_state(true, [S], T) :-
    !,
    state_text(S, T).
show_state(_, S, T) :-
    state_text(S, T).

%!  product_transition_json(+Unwrap, +Transition, -Dict) is det.
%
%   Dict `{from, input, to, output}` of a product transition
%   `t(S0, Inputs, S, Outputs)`; inputs and outputs per direction as
%   `[F,P]`, everything shown as by show_state/3 with Unwrap.

product_transition_json(Unwrap, t(S0, I, S, O), _{from: F, input: IT, to: T, output: OT}) :-
    show_state(Unwrap, S0, F),
    show_state(Unwrap, S, T),
    maplist(in_pair, I, IP),
    maplist(out_pair, O, OP),
    show_state(Unwrap, IP, IT),
    show_state(Unwrap, OP, OT).

%!  in_pair(+Input, -Pair) is det.
%
%   Pair is `[F,P]` for the input `in(F,P)`.

in_pair(in(F, P), [F, P]).

%!  out_pair(+Output, -Pair) is det.
%
%   Pair is `[F,P]` for the output `out(F,P)`.

out_pair(out(F, P), [F, P]).

%!  all_in(+Entries, +Which, +States) is semidet.
%
%   True when the state of every direction (States, in the order of the
%   control-skill Entries) is in its entry's set Which (`initial`,
%   `success` or `fail`).

all_in(Entries, Which, States) :-
    maplist(entry_has(Which), Entries, States).

%!  any_in(+Entries, +Which, +States) is semidet.
%
%   True when the state of some direction (States, in the order of the
%   control-skill Entries) is in its entry's set Which.

any_in(Entries, Which, States) :-
    nth1(I, Entries, E),
    nth1(I, States, S),
    entry_has(Which, E, S),
    !.

%!  entry_has(+Which, +Entry, +State) is semidet.
%
%   True when State is in the set Which (`initial`, `success` or `fail`)
%   of the control-skill entry Entry.

entry_has(initial, cs(_, _, _, I, _, _), S) :- memberchk(S, I).
entry_has(success, cs(_, _, _, _, X, _), S) :- memberchk(S, X).
entry_has(fail, cs(_, _, _, _, _, F), S) :- memberchk(S, F).

                 /*******************************
                 *           REDUCTION          *
                 *******************************/

%!  crs_reduce_json(+TaskText, -Json) is det.
%
%   JSON text of the reduction tree of TaskText: nested objects
%   {process, kind, file, line, children}; file/line are null for nodes
%   that use no rule.

crs_reduce_json(TaskText, Json) :-
    crs_parse_process(TaskText, Process),
    reduce(Process, Tree),
    tree_json(Tree, Dict),
    json_text(Dict, Json).

%!  tree_json(+Tree, -Dict) is det.
%
%   Dict `{process, kind, file, line, children}` of the reduction tree
%   `node(Process, Kind, Where, Children)`, recursively; file and line are
%   null when Where is not `File:Line`.

tree_json(node(P, Kind, Where, Children), Dict) :-
    term_text(P, PT),
    (   Where = File:Line
    ->  true
    ;   File = null, Line = null
    ),
    maplist(tree_json, Children, CJ),
    Dict = _{process: PT, kind: Kind, file: File, line: Line, children: CJ}.

%!  crs_skills_json(-Json) is det.
%
%   JSON text listing every stored rule: [{head, body, kind, file, line}].

crs_skills_json(Json) :-
    findall(_{head: HT, body: BT, kind: K, file: F, line: L},
            ( skill_rule(H, B, F, L),
              copy_term(H-B, H1-B1),
              numbervars(H1-B1, 0, _),
              term_text(H1, HT),
              term_text(B1, BT),
              rule_kind(H, B, K) ),
            List),
    json_text(List, Json).

%!  crs_catalog_json(-Json) is det.
%
%   JSON text listing everything a task can be made of, in load order:
%   every stored rule (kind `task`, `skill`, `control_skill` or `rule`)
%   and every primitive (kind `primitive`), each as
%   `{name, kind, head, body, file, line}`. Name is the functor, Head the
%   head with its arguments as variables (`touch(A)`); a primitive's Body
%   is its quantity and target, e.g. `position to s`, `force check`.

crs_catalog_json(Json) :-
    crs_catalog(List),
    json_text(List, Json).

%!  crs_catalog(-Entries) is det.
%
%   The entries of crs_catalog_json/1 as a list of dicts.

crs_catalog(Entries) :-
    findall(E, catalog_entry(E), Entries).

%!  catalog_entry(-Entry) is nondet.
%
%   One entry of crs_catalog_json/1: the rules first, then the primitives.

catalog_entry(_{name: N, kind: K, head: HT, body: BT, file: F, line: L}) :-
    skill_rule(H, B, F, L),
    functor(H, N, _),
    copy_term(H-B, H1-B1),
    numbervars(H1-B1, 0, _),
    term_text(H1, HT),
    term_text(B1, BT),
    rule_kind(H, B, K).
catalog_entry(_{name: N, kind: primitive, head: N, body: BT, file: F, line: L}) :-
    clause(fsa:primitive(N, Q, T), true, Ref),
    (   T == check
    ->  format(string(BT), "~w check", [Q])
    ;   format(string(BT), "~w to ~w", [Q, T])
    ),
    (   clause_property(Ref, file(F0))
    ->  F = F0
    ;   F = ''
    ),
    (   clause_property(Ref, line_count(L0))
    ->  L = L0
    ;   L = 0
    ).

%!  rule_kind(+Head, +Body, -Kind) is det.
%
%   Kind of the root node that reduce/2 gives for a copy of rule head
%   Head with its variables bound to d1, d2, d3 in order; `rule` when that
%   reduction fails or raises. Body is not used.

rule_kind(H, _, K) :-
    copy_term(H, H1),
    term_variables(H1, Vs),
    bind_dirs(Vs, [d1, d2, d3]),
    (   catch(reduce(H1, node(_, K0, _, _)), _, fail)
    ->  K = K0
    ;   K = rule
    ).

%!  bind_dirs(+Vars, +Dirs) is det.
%
%   Bind the variables of the list Vars, in order, to the directions
%   Dirs; variables beyond the last direction stay unbound.

bind_dirs([], _).
bind_dirs([V|Vs], [D|Ds]) :-
    !,
    V = D,
    bind_dirs(Vs, Ds).
bind_dirs([_|Vs], []) :-
    bind_dirs(Vs, []).

                 /*******************************
                 *            DRY RUN           *
                 *******************************/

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
    ;   term_string(Script, S, [module(crs)]),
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

%!  to_atom(+Text, -Atom) is det.
%
%   Atom is Text if Text is an atom, else the atom of the string Text.

to_atom(X, A) :-
    (   atom(X) -> A = X ; atom_string(A, X) ).

                 /*******************************
                 *       TIME LIMITS, RANGES    *
                 *******************************/

%!  crs_time_limit(+ProcessText, -Seconds) is semidet.
%
%   The time limit declared (`time_limit/2` in a skill file) for a skill
%   or control skill process; for a product of control skills the smallest
%   limit declared for one of them. Fails when none is declared.

crs_time_limit(ProcessText, Seconds) :-
    crs_parse_process(ProcessText, Process),
    flatten_op(*, Process, Parts),
    findall(S, ( member(P, Parts), time_limit_def(P, S) ), Limits),
    Limits \== [],
    min_list(Limits, Seconds).

%!  crs_process_limit(+ProcessText, -Name, -Seconds) is det.
%
%   Name is the name of the process (of its first factor for a product:
%   `approach_to` for `approach_to(d1)*keep_to_leave(d2)`), the key a
%   scheduler's time limits may use besides the full text; Seconds is
%   the time limit declared for it (crs_time_limit/2), or `none`.

crs_process_limit(ProcessText, Name, Seconds) :-
    crs_parse_process(ProcessText, Process),
    flatten_op(*, Process, [First|_]),
    functor(First, Name, _),
    (   crs_time_limit(ProcessText, Seconds0)
    ->  Seconds = Seconds0
    ;   Seconds = none
    ).

%!  crs_task_force_ranges(+TaskText, -Rows) is det.
%
%   The force ranges the task holds in force mode, with the knowledge
%   base's part facts as they are: one row `[Skill, Dir, Lo, Hi]` per
%   force-mode direction of a stage of every skill of the task (sorted,
%   without repeats), Skill the skill's text as an atom, Lo and Hi in N.
%
%   @error existence_error(skill, S) for an unknown task
%   @error existence_error(landmark_range, L-D) (knowledge_base:dir_range/4)
%          for a stage whose target has no range

crs_task_force_ranges(TaskText, Rows) :-
    crs_parse_process(TaskText, Task),
    findall([S, D, Lo, Hi],
            ( process_plan(Task, task(_, Skills)),
              member(skill(S, Stages, _), Skills),
              member(stage(_, Dirs), Stages),
              member(D-cs(_, _, force, _, _, _), Dirs),
              dir_range(S, D, _, range(_, _, Lo, Hi))
            ),
            Rows0),
    sort(Rows0, Rows1),
    maplist(force_range_row, Rows1, Rows).

%!  force_range_row(+Row0, -Row) is det.
%
%   The row `[Skill, Dir, Lo, Hi]` with the skill term as the atom of its
%   text (term_text/2).

force_range_row([S, D, Lo, Hi], [SA, D, Lo, Hi]) :-
    term_text(S, ST),
    atom_string(SA, ST).

%!  status_parts(+Status, -StatusName, -Reason) is det.
%
%   Split an executor status into `running`, `success` or `fail` and the
%   text of the failure reason (`null` unless `fail`).

status_parts(running, running, null).
status_parts(done(success), success, null).
status_parts(done(fail(R)), fail, RT) :-
    term_text(R, RT).

                 /*******************************
                 *      REAL-TIME EXECUTION     *
                 *******************************/

/*  The per-tick API of the scheduler (docs/performance.md). One call per
    control tick, crs_exec_step/3, with one integer in and, on most ticks,
    one integer out: a bridge round trip costs about 5 us, but every list
    cell and atom converted by the bridge costs 1-3 us more, and
    writing the JSON of a whole view costs about 55 us. So:

      - Inputs are packed into one integer (crs_input_code/4).
      - The reply is the tick number (an integer) for a quiet tick
        (quiet_tick/3: no state changes and every state stays on these
        inputs); else one flat list of atoms and numbers, in
        sections that carry only what changed (crs_exec_view/2 gives all
        of them). Nothing in it is term text that Python must parse:
        states are integer codes, commands carry their numbers, events
        are four atoms each (kind, subject, Final, text).
      - An integer reply says more than "nothing changed": the
        executor is at a fixpoint for this InputCode, so every later
        tick with the same InputCode is quiet again, with the same
        reply but the tick. The caller may therefore skip the calls of
        such ticks and count them itself; it hands the count over with
        the next call (crs_exec_step/5) or alone (crs_exec_skip/3),
        and Prolog checks that the skipped tick is quiet before it
        advances the tick by the count.
      - The execution state lives in a global variable (one per Id, of
        this thread) and is updated in place with nb_setarg/3 on the
        arguments that changed, so the skill's stages, goal and pending
        skills are not copied every tick (assert/retract or nb_setval
        would copy the whole term).

    Reply format: the list [Tick, Status, Reason | Sections], Status
    running, success or fail, Reason '' unless fail (the text of the
    reason term). Each section is a tag, a count N and N groups:

      w, Skill, Phase, N, Dir...          where: skill, phase, active dirs
      s, N, Dir, State...                 product state per direction
      c, N, Dir, Mode, Output, PLo, PHi, FLo, FHi...
      o, N, Dir, Output...                outputs alone (same mode, range)
      e, N, Kind, Subject, Final, Text... events of this tick

    State is the integer 4*F + P of the state [F,P] with the codes msl 0,
    m 1, s 2, l 3 (state_code/2), or the state's text if it is not such
    a pair. Skill and Phase are atoms of their texts. An event is four
    atoms (event_fields/3): its name, the name of its first argument (the
    skill or stage it is about), the text of the Final state it carries
    ('' for none) and its own text, for the event log. A section
    is present when its content changed in this tick: w, s and c when
    the skill or the phase changed, s and o when only a state did, e when
    there are events. Commands and outputs list the directions of the
    active stage.
*/

%!  crs_exec_open(+TaskText, +Variant, -Id) is det.
%
%   Start TaskText (see crs_parse_process/2) for the real-time API; Id
%   (a positive integer) names the execution for crs_exec_step/3,
%   crs_exec_view/2 and crs_exec_close/1. The state is kept in a global
%   variable of the calling thread.
%
%   @error domain_error(fsa_variant, Variant)
%   @error existence_error(skill, S) for an unknown task

crs_exec_open(TaskText, Variant, Id) :-
    must_be(atom, Variant),
    crs_parse_process(TaskText, Task),
    exec_start(Task, Variant, Exec),
    flag(crs_rt_exec_id, N, N + 1),
    Id is N + 1,
    rt_key(Id, Key),
    nb_setval(Key, Exec).

%!  crs_exec_step(+Id, +InputCode, -Reply) is det.
%
%   One control tick of execution Id. InputCode packs the qualitative
%   inputs of the directions given (crs_input_code/4). Reply is the tick
%   number (an integer) for a quiet tick (quiet_tick/3), else the list
%   of sections described above. An integer reply means that the
%   execution is at a fixpoint for InputCode: until a tick with another
%   code, every tick with InputCode is quiet and replies its tick
%   number, so a caller may skip those calls (crs_exec_step/5,
%   crs_exec_skip/3). A tick in which nothing changed but that was not
%   quiet replies `[Tick, Status, Reason]`. A finished execution stays
%   as it is and the reply is `[Tick, Status, Reason]` (no events).
%
%   @error existence_error(execution, Id)
%   @error domain_error(input_code, InputCode)
%   @error existence_error(input, Dir) for a direction the stage needs
%          but InputCode lacks

crs_exec_step(Id, InputCode, Reply) :-
    rt_exec(Id, Exec0),
    decode_inputs(InputCode, InputCode, Inputs),
    (   quiet_tick(Exec0, Inputs, Tick)
    ->  Reply = Tick
    ;   exec_tick(Exec0, Inputs, Exec, Commands, _),
        step_reply(Exec0, Exec, Commands, Reply),
        rt_update(Exec0, Exec)
    ).

%!  crs_exec_step(+Id, +QuietCode, +Skipped, +InputCode, -Reply) is det.
%
%   crs_exec_skip(Id, QuietCode, Skipped), then crs_exec_step(Id,
%   InputCode, Reply): the tick after Skipped ticks that the caller did
%   not send, in one call.
%
%   @error as crs_exec_skip/3 and crs_exec_step/3

crs_exec_step(Id, QuietCode, Skipped, InputCode, Reply) :-
    crs_exec_skip(Id, QuietCode, Skipped),
    crs_exec_step(Id, InputCode, Reply).

%!  crs_exec_skip(+Id, +QuietCode, +Skipped) is det.
%
%   Account for Skipped ticks of execution Id, each with the inputs
%   QuietCode, that the caller did not send because crs_exec_step/3
%   had replied to its last tick with QuietCode with an integer (a
%   fixpoint for QuietCode). The first of them is done as a quiet tick
%   (quiet_tick/3, which checks that it is one); the others are the same
%   tick again (quiet_tick/3 leaves the state a fixpoint: the same
%   phase, the same states in the same order, no tick events), so they
%   advance the tick alone. The stored state is then what Skipped calls
%   of crs_exec_step/3 with QuietCode leave (the plunit tests compare
%   them). Skipped 0 does nothing.
%
%   @error type_error(nonneg, Skipped) unless Skipped is an integer >= 0
%   @error existence_error(execution, Id)
%   @error domain_error(quiet_input_code, QuietCode) if a tick with
%          QuietCode is not quiet (the caller skipped ticks it must send)

crs_exec_skip(Id, QuietCode, Skipped) :-
    must_be(nonneg, Skipped),
    (   Skipped =:= 0
    ->  true
    ;   rt_exec(Id, Exec),
        decode_inputs(QuietCode, QuietCode, Inputs),
        (   quiet_tick(Exec, Inputs, Tick1)
        ->  Tick is Tick1 + Skipped - 1,
            nb_setarg(5, Exec, Tick)
        ;   domain_error(quiet_input_code, QuietCode)
        )
    ).

%!  quiet_tick(!Exec, +Inputs, -Tick) is semidet.
%
%   The tick of a running execution in which no direction's state
%   changes, done in place. The directions of the phase are stepped by
%   the executor's own step_current/5; when every one of them stays in
%   its state, what exec_tick/5 gives is Exec with the tick advanced, no
%   tick events and the states list re-ordered as step_current/5 leaves
%   it, because the phase did not end before the tick (exec_tick/5
%   settles every phase that ends), so with the same states it does not
%   end now. Fails, changing nothing, when a state would change or an
%   input is missing; exec_tick/5 then does the tick (and raises the
%   error). This skips settling, the commands and the reply on such
%   ticks (docs/performance.md); the plunit tests check that the stored
%   state stays equal to exec_tick/5's.

quiet_tick(Exec, Inputs, Tick) :-
    Exec = exec(V, _, _, Cur, Tick0, _, TEvs, running),
    Cur = cur(_, _, _, _, Phase, States0, _),
    phase_entries(Cur, Phase, Entries),
    all_have_input(Entries, Inputs),
    Tick is Tick0 + 1,
    step_current(V, Tick, Inputs, Cur, Cur1),
    arg(6, Cur1, States),
    all_stay(Entries, States0, States),
    nb_setarg(5, Exec, Tick),
    (   TEvs == []
    ->  true
    ;   nb_setarg(7, Exec, [])
    ),
    (   States == States0
    ->  true
    ;   nb_setarg(6, Cur, States)
    ).

%!  all_have_input(+Entries, +Inputs) is semidet.
%
%   Inputs hold an input for the direction of every control-skill entry
%   of Entries.

all_have_input([], _).
all_have_input([D-_|Es], Inputs) :-
    memberchk(D-_, Inputs),
    all_have_input(Es, Inputs).

%!  all_stay(+Entries, +States0, +States) is semidet.
%
%   The direction of every entry of Entries has the same state in States
%   as in States0, and that state is not `[msl,msl]`: a skill's
%   directions start there without being settled (a stage whose sets
%   hold it would end on the first tick), and the new variant's merge
%   into it is a new state.

all_stay([], _, _).
all_stay([D-_|Es], States0, States) :-
    memberchk(D-S0, States0),
    S0 \== [msl, msl],
    memberchk(D-S, States),
    S == S0,
    all_stay(Es, States0, States).

%!  crs_exec_view(+Id, -Reply) is det.
%
%   Every section of execution Id, in the list format of
%   crs_exec_step/3 (the events are those of the last tick, or of the
%   start).
%
%   @error existence_error(execution, Id)

crs_exec_view(Id, Reply) :-
    rt_exec(Id, Exec),
    view_sections(Exec, Reply).

%!  crs_exec_close(+Id) is det.
%
%   Forget execution Id; closing an unknown or closed Id does nothing.

crs_exec_close(Id) :-
    must_be(integer, Id),
    rt_key(Id, Key),
    (   nb_current(Key, _)
    ->  nb_delete(Key)
    ;   true
    ).

%!  crs_input_code(+Dirs, +ForceIns, +PosIns, -Code) is det.
%!  crs_input_code(-Dirs, -ForceIns, -PosIns, +Code) is det.
%
%   Pack (or unpack) qualitative inputs: direction K (from 0) of the
%   lists gives the 5-bit digit `1 + 9*D + 3*F + P` at bit 5K, with D
%   0-2 for d1-d3 and F, P 0-2 for less, suit, more; Code is 0 for no
%   direction.
%
%   @error domain_error(direction, D), domain_error(qualitative_value, V)
%   @error domain_error(input_code, Code)

crs_input_code(Dirs, ForceIns, PosIns, Code) :-
    (   integer(Code)
    ->  decode_inputs(Code, Code, Inputs),
        maplist(input_parts, Inputs, Dirs, ForceIns, PosIns)
    ;   must_be(list, Dirs),
        must_be(list, ForceIns),
        must_be(list, PosIns),
        foldl(encode_input, Dirs, ForceIns, PosIns, 0-0, Code-_)
    ).

%!  input_parts(+Input, -Dir, -ForceIn, -PosIn) is det.
%
%   The parts of the input `Dir-in(ForceIn, PosIn)`.

input_parts(D-in(F, P), D, F, P).

%!  encode_input(+Dir, +ForceIn, +PosIn, +Acc0, -Acc) is det.
%
%   Add the 5-bit digit of one direction (crs_input_code/4) at bit Shift0
%   of the accumulator `Code0-Shift0`, giving `Code-Shift` with Shift
%   5 bits further on.
%
%   @error domain_error(direction, Dir)
%   @error domain_error(qualitative_value, V)

encode_input(D, F, P, Code0-Shift0, Code-Shift) :-
    (   dir_code(D, DI) -> true ; domain_error(direction, D) ),
    (   qual_code(F, FI) -> true ; domain_error(qualitative_value, F) ),
    (   qual_code(P, PI) -> true ; domain_error(qualitative_value, P) ),
    Code is Code0 + (1 + 9*DI + 3*FI + PI) << Shift0,
    Shift is Shift0 + 5.

%!  decode_inputs(+Code, +Whole, -Inputs) is det.
%
%   The inputs `Dir-in(ForceIn, PosIn)` packed in Code, lowest 5 bits
%   first (crs_input_code/4). Whole is the complete code, for the error.
%
%   @error type_error(integer, Whole)
%   @error domain_error(input_code, Whole) for a negative code or a digit
%          that names no input

decode_inputs(0, _, Inputs) :-
    !,
    Inputs = [].
decode_inputs(Code, Whole, [D-in(F, P)|Inputs]) :-
    (   integer(Code),
        Code > 0,
        Digit is Code /\ 31,
        input_digit(Digit, D, F, P)
    ->  true
    ;   must_be(integer, Whole),
        domain_error(input_code, Whole)
    ),
    Rest is Code >> 5,
    decode_inputs(Rest, Whole, Inputs).

%!  dir_code(?Dir, ?Code) is nondet.
%
%   Code 0, 1, 2 of the directions d1, d2, d3 in input codes.

dir_code(d1, 0).
dir_code(d2, 1).
dir_code(d3, 2).

%!  qual_code(?Value, ?Code) is nondet.
%
%   Code 0, 1, 2 of the qualitative values less, suit, more in input
%   codes.

qual_code(less, 0).
qual_code(suit, 1).
qual_code(more, 2).

%!  term_expansion(+Term, -Facts) is semidet.
%
%   Expand the marker `input_digit_table` (of this module only) into the
%   facts of input_digit/4.

term_expansion(input_digit_table, Facts) :-
    findall(input_digit(Digit, D, F, P),
            ( dir_code(D, DI),
              qual_code(F, FI),
              qual_code(P, PI),
              Digit is 1 + 9*DI + 3*FI + PI
            ),
            Facts).

%!  input_digit(?Digit, ?Dir, ?ForceIn, ?PosIn) is nondet.
%
%   The 27 digits of crs_input_code/4 as facts (first-argument indexed),
%   made at load time by term_expansion/2.

input_digit_table.

%!  rt_key(+Id, -Key) is det.
%
%   Key, the atom `crs_rt_exec_<Id>`, names the global variable that holds
%   execution Id of the real-time API.

rt_key(Id, Key) :-
    atom_concat(crs_rt_exec_, Id, Key).

%!  rt_exec(+Id, -Exec) is det.
%
%   The stored exec/8 term of execution Id of the real-time API (the
%   stored term itself, so it can be updated with nb_setarg/3).
%
%   @error type_error(integer, Id)
%   @error existence_error(execution, Id)

rt_exec(Id, Exec) :-
    must_be(integer, Id),
    rt_key(Id, Key),
    (   nb_current(Key, Exec)
    ->  true
    ;   existence_error(execution, Id)
    ).

%!  rt_update(!Stored, +Exec) is det.
%
%   Make the stored exec/8 term equal to Exec by nb_setarg/3 on the
%   arguments (and the arguments of cur/7) that are not the very same
%   term. Exec was built by exec_tick/5 from Stored, so what did not
%   change is shared and is not copied.

rt_update(Stored, Exec) :-
    (   same_term(Stored, Exec)
    ->  true
    ;   arg(4, Stored, Cur0),
        arg(4, Exec, Cur),
        Cur0 = cur(_, _, _, _, _, _, _),
        Cur = cur(_, _, _, _, _, _, _)
    ->  rt_patch_args([1, 2, 3, 5, 6, 7, 8], Stored, Exec),
        (   same_term(Cur0, Cur)
        ->  true
        ;   rt_patch_args([1, 2, 3, 4, 5, 6, 7], Cur0, Cur)
        )
    ;   rt_patch_args([1, 2, 3, 4, 5, 6, 7, 8], Stored, Exec)
    ).

%!  rt_patch_args(+ArgIndices, !Stored, +New) is det.
%
%   nb_setarg/3 every argument of Stored whose index is in ArgIndices and
%   that is not the very same term as the argument of New.

rt_patch_args([], _, _).
rt_patch_args([I|Is], Stored, New) :-
    arg(I, Stored, A0),
    arg(I, New, A),
    (   same_term(A0, A)
    ->  true
    ;   nb_setarg(I, Stored, A)
    ),
    rt_patch_args(Is, Stored, New).

%!  step_reply(+Exec0, +Exec, +Commands, -Reply) is det.
%
%   Reply is the list of what changed from Exec0 to Exec, only its head
%   `[Tick, Status, Reason]` when nothing did (the integer reply is the
%   quiet tick's, crs_exec_step/3). Within one phase of one skill a command's mode and range stay,
%   so a change of state sends the outputs alone (section o); a new
%   phase sends the commands whole.

step_reply(Exec0, Exec, Commands, Reply) :-
    Exec0 = exec(_, _, _, Cur0, _, _, _, Status0),
    Exec = exec(_, _, _, Cur, _, _, TEvs, Status),
    cur_view(Cur0, Where0, States0),
    cur_view(Cur, Where, States),       % sorted: exec_tick/5 re-orders them
    (   (   same_term(Exec0, Exec)          % finished: nothing happens
        ;   TEvs == [],
            Status0 == Status,
            Where0 == Where,
            States0 == States
        )
    ->  head_fields(Exec, Reply, [])        % not an integer: not a quiet tick
    ;   head_fields(Exec, Reply, F1),
        (   Where0 == Where
        ->  (   States0 == States
            ->  F1 = F3
            ;   states_fields(Exec, F1, F2),
                outputs_fields(Commands, F2, F3)
            )
        ;   where_fields(Exec, F1, F2a),
            states_fields(Exec, F2a, F2),
            commands_fields(Commands, F2, F3)
        ),
        (   TEvs == []
        ->  F3 = []
        ;   events_fields(Exec, F3, [])
        )
    ).

%!  cur_view(+Cur, -Where, -States) is det.
%
%   What the reply of crs_exec_step/3 compares in Cur: `Skill-Phase` and
%   the states sorted; a Cur that is not cur/7 (`none`) gives itself and
%   [].

cur_view(cur(Skill, _, _, _, Phase, States0, _), Skill-Phase, States) :-
    !,
    msort(States0, States).
cur_view(Cur, Cur, []).

%!  view_sections(+Exec, -Reply) is det.
%
%   Every section of Exec: head, where (w), states (s), commands (c) and
%   events (e), as one list.

view_sections(Exec, Reply) :-
    head_fields(Exec, Reply, F1),
    where_fields(Exec, F1, F2),
    states_fields(Exec, F2, F3),
    exec_commands(Exec, Commands),
    commands_fields(Commands, F3, F4),
    events_fields(Exec, F4, []).

%!  head_fields(+Exec, -Fields, ?Tail) is det.
%
%   The head `Tick, Status, Reason` of Exec (a difference list ending in
%   Tail); Reason is '' unless the status is fail.

head_fields(Exec, [Tick, ST, Reason|Tail], Tail) :-
    Exec = exec(_, _, _, _, Tick, _, _, Status),
    status_parts(Status, ST, Reason0),
    (   Reason0 == null
    ->  Reason = ''
    ;   atom_string(Reason, Reason0)
    ).

%!  where_fields(+Exec, -Fields, ?Tail) is det.
%
%   The section `w, Skill, Phase, N, Dir...` of Exec, with the N
%   directions the next tick steps.

where_fields(Exec, [w, Sk, Ph, N|Dirs], Tail) :-
    exec_where(Exec, Skill, Phase),
    exec_active(Exec, Active),
    term_text(Skill, SkT),
    phase_text(Phase, PT),
    atom_string(Sk, SkT),
    atom_string(Ph, PT),
    pairs_keys(Active, Keys),
    length(Keys, N),
    append(Keys, Tail, Dirs).

%!  states_fields(+Exec, -Fields, ?Tail) is det.
%
%   The section `s, N, Dir, State...` of Exec (state_code/2).

states_fields(Exec, [s, N|Fields], Tail) :-
    exec_states(Exec, States),
    length(States, N),
    foldl(state_fields, States, Fields, Tail).

%!  state_fields(+DirState, -Fields, ?Tail) is det.
%
%   Fields (a difference list ending in Tail) of `Dir-State`: Dir and the
%   state's code.

state_fields(D-S, [D, C|Fs], Fs) :-
    state_code(S, C).

%!  state_code(+State, -Code) is det.
%
%   Code is the integer 4*F + P of a state [F,P] of primitive states
%   (prim_state_code/2), else the state's text as an atom.

state_code(State, Code) :-
    (   State = [F, P],
        prim_state_code(F, FC),
        prim_state_code(P, PC)
    ->  Code is 4*FC + PC
    ;   state_text(State, T),
        atom_string(Code, T)
    ).

%!  prim_state_code(?State, ?Code) is semidet.
%
%   Code 0-3 of the primitive states msl, m, s and l in state codes.

prim_state_code(msl, 0).
prim_state_code(m, 1).
prim_state_code(s, 2).
prim_state_code(l, 3).

%!  commands_fields(+Commands, -Fields, ?Tail) is det.
%
%   The section `c, N, Dir, Mode, Output, PLo, PHi, FLo, FHi...` of
%   Commands (m, N).

commands_fields(Commands, [c, N|Fields], Tail) :-
    length(Commands, N),
    foldl(command_fields, Commands, Fields, Tail).

%!  outputs_fields(+Commands, -Fields, ?Tail) is det.
%
%   The section `o, N, Dir, Output...` of Commands.

outputs_fields(Commands, [o, N|Fields], Tail) :-
    length(Commands, N),
    foldl(output_fields, Commands, Fields, Tail).

%!  output_fields(+Command, -Fields, ?Tail) is det.
%
%   Fields (a difference list ending in Tail) of `Dir-cmd(...)`: Dir and
%   the output.

output_fields(D-cmd(_, O, _), [D, O|Fs], Fs).

%!  command_fields(+Command, -Fields, ?Tail) is det.
%
%   Fields (a difference list ending in Tail) of `Dir-cmd(...)`: Dir,
%   mode, output and the range PLo, PHi (m), FLo, FHi (N).

command_fields(D-cmd(M, O, range(PLo, PHi, FLo, FHi)),
               [D, M, O, PLo, PHi, FLo, FHi|Fs], Fs).

%!  events_fields(+Exec, -Fields, ?Tail) is det.
%
%   The section `e, N, Kind, Subject, Final, Text...` of the N events of
%   the last tick of Exec (event_fields/3).

events_fields(Exec, [e, N|Fields], Tail) :-
    exec_tick_events(Exec, Evs),
    length(Evs, N),
    foldl(event_fields, Evs, Fields, Tail).

%!  event_fields(+Event, -Fields, ?Tail) is det.
%
%   Fields (a difference list ending in Tail) of the event `ev(_, E)`,
%   four atoms:
%
%     - Kind, the name of E (`skill_start`, `switch`...);
%     - Subject, the name of E's first argument: the skill, stage or
%       result the event is about (`insert` for
%       `skill_start(insert(d2))`), '' when E has no argument;
%     - Final, the text of the Final state E carries (event_final/2),
%       written as inside E, '' when it carries none;
%     - Text, the text of E (for the run's event log, not to be parsed).

event_fields(ev(T, E), [Kind, Subject, Final, Text|Tail], Tail) :-
    event_text(ev(T, E), TextS),
    atom_string(Text, TextS),
    (   compound(E)
    ->  compound_name_arguments(E, Kind, [A1|_]),
        (   compound(A1)
        ->  compound_name_arity(A1, Subject, _)
        ;   atomic(A1)
        ->  Subject = A1
        ;   Subject = ''
        )
    ;   Kind = E,
        Subject = ''
    ),
    (   event_final(E, F)
    ->  with_output_to(atom(Final),
                       write_term(F, [quoted(true), numbervars(true), module(crs),
                                      priority(999)]))
    ;   Final = ''
    ).

%!  event_final(+Event, -Final) is semidet.
%
%   The Final state that Event carries: the Out message of the stage that
%   ended (stage_end/2, switch/3), the state an adjustment starts or ends
%   at (adjust/3, adjusted/3), or why a skill failed (fail/2). Fails for
%   the other events.

event_final(stage_end(_, F), F).
event_final(switch(_, _, F), F).
event_final(adjust(_, _, F), F).
event_final(adjusted(_, _, F), F).
event_final(fail(_, F), F).

                 /*******************************
                 *        KNOWLEDGE BASE        *
                 *******************************/

%!  crs_kb_json(-Json) is det.
%
%   JSON text of the knowledge base for the simulator: params, parts,
%   functional_elements (dimensions in mm, poses in T in mm), landmarks
%   (point_mm in T, ranges_m per direction), force_levels (N), refinement.

crs_kb_json(Json) :-
    findall(K-V, kb_param(K, V), ParamPairs),
    dict_pairs(Params, _, ParamPairs),
    findall(_{name: P, attributes: AD},
            ( part(P, Attrs), attrs_dict(Attrs, AD) ), Parts),
    findall(_{part: P, name: E, type: T, attributes: AD},
            ( functional_element(P, E, T, Attrs), attrs_dict(Attrs, AD) ), Elems),
    findall(_{name: L, point_mm: Pt, description: Desc, ranges_m: RD},
            ( landmark(L, Pt, Desc0), atom_string(Desc0, Desc),
              findall(D-[Lo, Hi],
                      ( member(D, [d1, d2, d3]),
                        catch(landmark_range(L, D, Lo, Hi), error(existence_error(_, _), _), fail) ),
                      RP),
              dict_pairs(RD, _, RP) ),
            Landmarks),
    findall(Lv-[Lo, Hi],
            ( member(Lv, [contact, pressing, butting, seating]), force_range(Lv, Lo, Hi) ),
            FP),
    dict_pairs(Forces, _, FP),
    approach_side(Side, Sliding, _),
    findall(D-Axis, direction_axis(D, Axis), AxisPairs),
    dict_pairs(Axes, _, AxisPairs),
    refine(affix(shaft, hole), Skills),
    maplist(term_text, Skills, SkillTexts),
    json_text(_{ params: Params, parts: Parts, functional_elements: Elems,
                 landmarks: Landmarks, force_levels_n: Forces,
                 refinement: _{ 'affix(shaft,hole)': SkillTexts },
                 approach_side: Side, sliding_direction: Sliding,
                 direction_axes_T: Axes,
                 frame: "T: origin hole centre on the top surface of part_a; z (d2) hole axis out of the hole; x (d1) and y (d3) along the block's edges; directions measured along direction_axes_T" },
              Json).

%!  attrs_dict(+Attrs, -Dict) is det.
%
%   Dict of the knowledge-base attribute list Attrs: each `Key(Value)`
%   as Key: Value.

attrs_dict(Attrs, Dict) :-
    maplist(attr_pair, Attrs, Pairs),
    dict_pairs(Dict, _, Pairs).

%!  attr_pair(+Attr, -Pair) is det.
%
%   Pair `Key-Value` of the attribute `Key(Value)`.

attr_pair(Attr, K-V) :-
    Attr =.. [K, V].

                 /*******************************
                 *             JSON             *
                 *******************************/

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
