:- module(crs_fsa_view,
          [ crs_fsa_json/3,
            crs_stage_graph_json/3
          ]).

/** <module> JSON views of automata and stage graphs for the Python bridge

The automaton of a primitive, control skill or stage (crs_fsa_json/3) and
the stage graph of a skill or task (crs_stage_graph_json/3), as JSON text
for `crs fsa stats|show` (crs_py/fsa_render.py draws them). Names are read
with crs_text:text_term/2, a bare skill name getting default directions.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- use_module(fsa, [primitive/3, check_variant/1]).
:- use_module(product, [primitive_automaton/4, product_automaton/4]).
:- use_module(skill_lang, [process_plan/2, control_skill_def/6, adjustment_skills/1]).
:- use_module(crs_text).

%!  crs_fsa_json(+NameText, +Variant, -Json) is det.
%
%   JSON text of the automaton named NameText in Variant: a primitive
%   ('position_to_s'), a control skill ('approach_to', 'approach_to(d1)')
%   or the first stage of a skill or task ('fit(d1,d2)': the 100-state
%   product of approach_to(d1) x keep_to_leave(d2)). Keys: name, variant,
%   kind (primitive|control_skill|product), states (count), state_list,
%   transitions [{from,input,to,output}], initial, success, fail, mode,
%   directions, stages, skills, state_format. States, inputs and outputs
%   are structured (state_json/2): `"msl"`, `["l","m"]` for `[F,P]`,
%   `[["l","m"],["s","s"]]` for a product state; names are term text.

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
    maplist(state_json, States, StateList),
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
%   `t(S0, Input, S, Output)`, the states as by state_json/2.

prim_transition_json(t(S0, I, S, O), _{from: F, input: I, to: T, output: O}) :-
    state_json(S0, F),
    state_json(S, T).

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
%   states `[F,P]` as lists `["l","m"]` (state_json/2); `adjusters` are the adjustment control skills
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
    maplist(state_json, States, Ts).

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
    maplist(state_json, I, IT),
    maplist(state_json, S, ST),
    maplist(state_json, F, FT),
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
    maplist(state_json, Meet, IT),
    maplist(state_json, S, ST).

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

%!  show_state(+Unwrap, +State, -Json) is det.
%
%   Json of State (see state_json/2); with Unwrap `true` a one-element
%   list `[S]` is shown as S alone.

show_state(true, [S], J) :-
    !,
    state_json(S, J).
show_state(_, S, J) :-
    state_json(S, J).

%!  state_json(+State, -Json) is det.
%
%   Json of a state, input or output as structured data: an atom as a
%   string (`"msl"`), a list as a list of the same (`[l,m]` as
%   `["l","m"]`, a product state `[[l,m],[s,s]]` as a list of pairs), so
%   that no reader has to parse term text.

state_json(S, J) :-
    (   is_list(S)
    ->  maplist(state_json, S, J)
    ;   atom(S)
    ->  atom_string(S, J)
    ;   J = S
    ).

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
