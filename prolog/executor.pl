:- module(executor,
          [ exec_start/3,
            exec_tick/5,
            exec_commands/2,
            exec_status/2,
            exec_events/2,
            exec_tick_events/2,
            exec_where/3,
            exec_states/2,
            exec_active/2,
            phase_entries/3,
            step_current/5,
            dry_run/4,
            adjust_limit/1
          ]).

/** <module> The executor: a task stepped one control tick at a time

The execution part of the paper (Fig. 10, 11) as pure State0/State
predicates, so that the same code runs in a dry run (scripted qualitative
inputs, dry_run/4) and under the real-time scheduler (one exec_tick/5 per
control tick, inputs quantised from the simulated sensors).

Semantics (MODEL.md sections 3-5, our reconstruction):

  - A task is a list of skills run in order; a skill failing fails the
    task. A skill starts with every direction it uses at `[msl,msl]`.
  - A stage (a control skill, or a product of control skills in distinct
    directions) steps every one of its directions per tick. It ends as soon
    as any direction's state is in that direction's success or fail set;
    its Final is the tuple of states.
  - With Final: (1) if Final is in the skill's goal the skill succeeds;
    (2) else if the next stage's initial contains Final (AND over its
    directions; a direction at `[msl,msl]`, not known at this
    tick or not used yet, is accepted) the mode switches and the next stage runs;
    (3) else, in a stage of two or more directions, every failed direction
    D whose state is in the initial set of an adjustment control skill
    (adjustment_skill/1: approach_to, then touch_to) is adjusted: that
    control skill runs in D alone, the other directions held; when it
    succeeds, the skill resumes at the interrupted stage if its initial
    contains the new state, else at the first stage whose initial does
    (or succeeds if the goal holds); (4) otherwise the skill fails with
    the reason.
  - A one-direction stage that fails has nothing to switch to: the skill
    fails (paper 3.3, "touched short").
  - At most adjust_limit/1 adjustments per skill.

Commands are per direction of the active stage
`Dir-cmd(Mode, Output, range(PLo, PHi, FLo, FHi))` (m, N): Output is the
output, at the current state, of the primitive that Mode selects; held
directions during an adjustment get `hold`.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- use_module(fsa).
:- use_module(product).
:- use_module(skill_lang).
:- use_module(knowledge_base).

%!  adjust_limit(-N) is det.
%
%   Adjustments allowed per skill before it fails with `adjust_limit`.

adjust_limit(8).

%   The execution state (opaque to callers):
%
%   exec(Variant, Task, Pending, Current, Tick, Events, TickEvents, Status)
%     Pending     skills still to run after Current
%     Current     cur(Skill, Stages, Goal, Ranges, Phase, States, NAdjust)
%                 or none
%     Phase       stage(K) | adjust(Dir, Entry, Queue, K)
%     States      Dir-[F,P] for every direction of the skill
%     Events      all events so far, newest first, ev(Tick, Event)
%     TickEvents  events of the last tick (or of the start), in order
%     Status      running | done(success) | done(fail(Reason))

%!  exec_start(+Task, +Variant, -Exec) is det.
%
%   Reduce Task against the skill base and start its first skill.
%
%   @error domain_error(fsa_variant, V), existence_error(skill, S), ...

exec_start(Task, Variant, Exec) :-
    must_be(callable, Task),
    check_variant(Variant),
    process_plan(Task, task(_, Skills)),
    Exec0 = exec(Variant, Task, Skills, none, 0, [], [], running),
    next_skill(Exec0, Exec1),
    finish_tick(Exec1, Exec).

%!  exec_tick(+Exec0, +Inputs, -Exec, -Commands, -Status) is det.
%
%   One control tick. Inputs is a list `Dir-in(ForceIn, PosIn)` holding
%   at least every direction the active stage steps (others are
%   ignored). Commands are those to apply until the next tick; Status is
%   `running`, `done(success)` or `done(fail(Reason))`. A finished Exec0
%   is returned unchanged with no commands.
%
%   @error existence_error(input, Dir) for a missing direction
%   @error domain_error(qualitative_value, V) for a bad input value

exec_tick(Exec0, Inputs, Exec, Commands, Status) :-
    must_be(list, Inputs),
    exec_status(Exec0, Status0),
    (   Status0 \== running
    ->  Exec = Exec0,
        Commands = [],
        Status = Status0
    ;   Exec0 = exec(V, T, P, Cur0, Tick0, Evs, _, St),
        Tick is Tick0 + 1,
        step_current(V, Tick, Inputs, Cur0, Cur1),
        Exec1 = exec(V, T, P, Cur1, Tick, Evs, [], St),
        settle(Exec1, 0, Exec2),
        finish_tick(Exec2, Exec),
        exec_commands(Exec, Commands),
        exec_status(Exec, Status)
    ).

%!  finish_tick(+Exec0, -Exec) is det.
%
%   End a tick: put the tick events, collected newest first, in order.

finish_tick(exec(V, T, P, C, Tick, Evs, TEvs0, St), exec(V, T, P, C, Tick, Evs, TEvs, St)) :-
    reverse(TEvs0, TEvs).

%!  exec_status(+Exec, -Status) is det.
%
%   The status of Exec.

exec_status(exec(_, _, _, _, _, _, _, Status), Status).

%!  exec_events(+Exec, -Events) is det.
%
%   Every event so far, oldest first, as `ev(Tick, Event)`.

exec_events(exec(_, _, _, _, _, Evs, _, _), Events) :-
    reverse(Evs, Events).

%!  exec_tick_events(+Exec, -Events) is det.
%
%   Events of the last tick (or of the start), oldest first.

exec_tick_events(exec(_, _, _, _, _, _, TEvs, _), TEvs).

%!  exec_where(+Exec, -Skill, -Phase) is det.
%
%   The running skill and the phase: `stage(Label)` or
%   `adjust(Dir, ControlSkill)`; `none`/`none` when finished.

exec_where(exec(_, _, _, Cur, _, _, _, _), Skill, Phase) :-
    (   Cur = cur(Skill, Stages, _, _, Ph, _, _)
    ->  (   Ph = stage(K)
        ->  nth1(K, Stages, stage(Label, _)),
            Phase = stage(Label)
        ;   Ph = adjust(D, _-cs(CS, _, _, _, _, _), _, _),
            Phase = adjust(D, CS)
        )
    ;   Skill = none,
        Phase = none
    ).

%!  exec_states(+Exec, -States) is det.
%
%   `Dir-[F,P]` of every direction of the running skill ([] when done).

exec_states(exec(_, _, _, Cur, _, _, _, _), States) :-
    (   Cur = cur(_, _, _, _, _, States0, _)
    ->  States = States0
    ;   States = []
    ).

%!  exec_active(+Exec, -Active) is det.
%
%   The directions the next tick steps, as `Dir-ControlSkill`.

exec_active(exec(_, _, _, Cur, _, _, _, _), Active) :-
    (   Cur = cur(_, _, _, _, Phase, _, _)
    ->  phase_entries(Cur, Phase, Entries),
        findall(D-CS, member(D-cs(CS, _, _, _, _, _), Entries), Active)
    ;   Active = []
    ).

%!  exec_commands(+Exec, -Commands) is det.
%
%   Commands `Dir-cmd(Mode, Output, Range)` at the current state.

exec_commands(exec(V, _, _, Cur, _, _, _, _), Commands) :-
    (   Cur = cur(_, Stages, _, Ranges, Phase, States, _)
    ->  (   Phase = stage(K)
        ->  nth1(K, Stages, stage(_, Dirs)),
            maplist(dir_command(V, States, Ranges), Dirs, Commands)
        ;   Phase = adjust(D, Entry, _, K),
            nth1(K, Stages, stage(_, Dirs)),
            dir_command(V, States, Ranges, Entry, AdjCmd),
            findall(C, ( member(E, Dirs), E = D2-_, D2 \== D,
                         held_command(Ranges, E, C) ), Held),
            Commands = [AdjCmd|Held]
        )
    ;   Commands = []
    ).

%!  dir_command(+Variant, +States, +Ranges, +Entry, -Command) is det.
%
%   The command `Dir-cmd(Mode, Output, Range)` of the control-skill entry
%   Entry at its direction's state in States: Output is the output of the
%   primitive that Mode selects, Range that direction's
%   `range(PLo, PHi, FLo, FHi)` (m, N) from Ranges.

dir_command(V, States, Ranges, D-cs(_, prims(Pos, Force), Mode, _, _, _),
            D-cmd(Mode, Out, Range)) :-
    memberchk(D-State, States),
    cs_output(V, Pos, Force, State, out(FO, PO)),
    (   Mode == position
    ->  Out = PO
    ;   Out = FO
    ),
    memberchk(D-Range, Ranges).

%!  held_command(+Ranges, +Entry, -Command) is det.
%
%   The command `Dir-cmd(Mode, hold, Range)` that holds the direction of
%   Entry while another direction is adjusted.

held_command(Ranges, D-cs(_, _, Mode, _, _, _), D-cmd(Mode, hold, Range)) :-
    memberchk(D-Range, Ranges).

                 /*******************************
                 *            STEPPING          *
                 *******************************/

%!  phase_entries(+Cur, +Phase, -Entries) is det.
%
%   The control-skill entries `Dir-cs(...)` that Phase of the running
%   skill Cur steps.

phase_entries(Cur, Phase, Entries) :-
    phase_entries_(Phase, Cur, Entries).

%!  phase_entries_(+Phase, +Cur, -Entries) is det.
%
%   As phase_entries/3, indexed on Phase: every entry of stage K, or the
%   adjusted direction's entry alone.

phase_entries_(stage(K), cur(_, Stages, _, _, _, _, _), Dirs) :-
    nth1(K, Stages, stage(_, Dirs)).
phase_entries_(adjust(_, Entry, _, _), _, [Entry]).

%!  step_current(+Variant, +Tick, +Inputs, +Cur0, -Cur) is det.
%
%   Step every direction of the current phase of the running skill Cur0
%   with its input from Inputs (step_dir/7).
%
%   @error existence_error(input, Dir), domain_error(qualitative_value, V)

step_current(V, Tick, Inputs, Cur0, Cur) :-
    Cur0 = cur(S, Stages, G, R, Phase, States0, N),
    phase_entries(Cur0, Phase, Entries),
    foldl(step_dir(V, Tick, Inputs), Entries, States0, States),
    Cur = cur(S, Stages, G, R, Phase, States, N).

%!  step_dir(+Variant, +Tick, +Inputs, +Entry, +States0, -States) is det.
%
%   One step of the control-skill product of Entry's direction; States is
%   States0 with that direction's new state moved to the front.

step_dir(V, Tick, Inputs, D-cs(CS, prims(Pos, Force), _, _, _, _), States0, [D-S|Rest]) :-
    input_for(Tick, Inputs, D, CS, In),
    selectchk(D-S0, States0, Rest),
    cs_step(V, Pos, Force, S0, In, S, _).

%!  input_for(+Tick, +Inputs, +Dir, +CS, -Input) is det.
%
%   The input `in(ForceIn, PosIn)` of direction Dir (stepped by control
%   skill CS) in Inputs.
%
%   @error existence_error(input, Dir) if Inputs lack Dir
%   @error domain_error(qualitative_value, In) for a bad input

input_for(Tick, Inputs, D, CS, in(F, P)) :-
    (   memberchk(D-In, Inputs)
    ->  (   nonvar(In), In = in(F, P), qualitative(F), qualitative(P)
        ->  true
        ;   format(atom(Msg), 'tick ~w: input for ~w must be in(ForceIn, PosIn) with more|suit|less',
                   [Tick, D]),
            throw(error(domain_error(qualitative_value, In), context(exec_tick/5, Msg)))
        )
    ;   format(atom(Msg), 'tick ~w: no input for direction ~w (control skill ~q)',
               [Tick, D, CS]),
        throw(error(existence_error(input, D), context(exec_tick/5, Msg)))
    ).

%!  qualitative(@Value) is semidet.
%
%   True when Value is an atom that is a qualitative input (more, suit,
%   less).

qualitative(X) :-
    atom(X),
    fsa_input(X).

                 /*******************************
                 *            SETTLING          *
                 *******************************/

%!  settle(+Exec0, +Count, -Exec) is det.
%
%   Apply the end-of-stage rules until the running phase has not ended
%   (or the task is done). Count is the rules applied so far in this
%   tick; past 32 the skill fails with `settle_limit`.

settle(Exec0, Count, Exec) :-
    Exec0 = exec(_, _, _, Cur, _, _, _, Status),
    (   ( Status \== running ; Cur == none )
    ->  Exec = Exec0
    ;   Count > 32
    ->  fail_skill(Exec0, settle_limit, Exec)
    ;   Cur = cur(_, _, _, _, Phase, _, _),
        phase_end(Exec0, Phase, Exec1)
    ->  Count1 is Count + 1,
        settle(Exec1, Count1, Exec)
    ;   Exec = Exec0
    ).

%!  phase_end(+Exec0, +Phase, -Exec) is semidet.
%
%   Apply the rule for the end of Phase (a stage or an adjustment; see
%   the module comment). Fails if Phase has not ended.

phase_end(Exec0, stage(K), Exec) :-
    Exec0 = exec(_, _, _, Cur, _, _, _, _),
    Cur = cur(Skill, Stages, Goal, _, _, States, _),
    nth1(K, Stages, stage(Label, Dirs)),
    include(dir_ended(States), Dirs, Ended),
    Ended \== [],
    stage_final(Dirs, States, Final),
    (   goal_holds(Goal, States)
    ->  add_event(Exec0, stage_end(Label, Final), Exec1),
        succeed_skill(Exec1, Skill, Exec)
    ;   K1 is K + 1,
        nth1(K1, Stages, stage(Label1, Dirs1)),
        stage_accepts(Dirs1, States)
    ->  add_event(Exec0, switch(Label, Label1, Final), Exec1),
        set_phase(Exec1, stage(K1), Exec)
    ;   include(dir_failed(States), Dirs, Failed),
        Failed \== []
    ->  (   Dirs = [_, _|_]
        ->  start_adjust(Exec0, K, Failed, Exec)
        ;   Failed = [D-cs(CS, _, _, _, _, _)|_],
            memberchk(D-S, States),
            fail_skill(Exec0, failed(D, CS, S), Exec)
        )
    ;   fail_skill(Exec0, no_switch(Label, Final), Exec)
    ).
phase_end(Exec0, adjust(D, Entry, Queue, K), Exec) :-
    Exec0 = exec(_, _, _, Cur, _, _, _, _),
    Cur = cur(Skill, Stages, Goal, _, _, States, _),
    Entry = D-cs(CS, _, _, _, Success, Fail),
    memberchk(D-S, States),
    (   memberchk(S, Success)
    ->  add_event(Exec0, adjusted(D, CS, S), Exec1),
        (   Queue = [Next|Queue1]
        ->  begin_adjust(Exec1, Next, Queue1, K, Exec)
        ;   goal_holds(Goal, States)
        ->  succeed_skill(Exec1, Skill, Exec)
        ;   resume_stage(Stages, K, States, K1)
        ->  nth1(K1, Stages, stage(Label1, _)),
            add_event(Exec1, resume(Label1), Exec2),
            set_phase(Exec2, stage(K1), Exec)
        ;   fail_skill(Exec1, no_stage_after_adjust(D, S), Exec)
        )
    ;   memberchk(S, Fail)
    ->  fail_skill(Exec0, adjust_failed(D, CS, S), Exec)
    ).

%!  dir_ended(+States, +Entry) is semidet.
%
%   True when the state of Entry's direction in States is in its success
%   or fail set.

dir_ended(States, D-cs(_, _, _, _, Success, Fail)) :-
    memberchk(D-S, States),
    (   memberchk(S, Success)
    ->  true
    ;   memberchk(S, Fail)
    ).

%!  dir_failed(+States, +Entry) is semidet.
%
%   True when the state of Entry's direction in States is in its fail
%   set.

dir_failed(States, D-cs(_, _, _, _, _, Fail)) :-
    memberchk(D-S, States),
    memberchk(S, Fail).

%!  stage_final(+Dirs, +States, -Final) is det.
%
%   Final is `Dir-State` of every direction of the stage entries Dirs, in
%   stage order.

stage_final(Dirs, States, Final) :-
    findall(D-S, ( member(D-_, Dirs), memberchk(D-S, States) ), Final).

%!  stage_accepts(+Dirs, +States) is semidet.
%
%   True when the stage of entries Dirs may start from States: every
%   direction's state is in its initial set or is `[msl,msl]`.

stage_accepts(Dirs, States) :-
    forall(member(D-cs(_, _, _, Initial, _, _), Dirs),
           ( memberchk(D-S, States),
             ( S == [msl,msl] ; memberchk(S, Initial) ) )).

%!  goal_holds(+Goal, +States) is semidet.
%
%   True when some alternative of Goal (a list of `Dir-Set`) holds in
%   States: each of its directions has a state in its Set.

goal_holds(Goal, States) :-
    member(Alt, Goal),
    forall(member(D-Set, Alt),
           ( memberchk(D-S, States), memberchk(S, Set) )),
    !.

%!  resume_stage(+Stages, +K, +States, -K1) is semidet.
%
%   The stage to resume after an adjustment: K if its initial accepts
%   States (stage_accepts_known/2), else the first stage that does. Fails
%   if none does.

resume_stage(Stages, K, States, K1) :-
    (   nth1(K, Stages, stage(_, Dirs)),
        stage_accepts_known(Dirs, States)
    ->  K1 = K
    ;   nth1(K1, Stages, stage(_, Dirs)),
        stage_accepts_known(Dirs, States)
    ->  true
    ).

%!  stage_accepts_known(+Dirs, +States) is semidet.
%
%   True when every direction of the stage entries Dirs has its state in
%   States in its initial set (`[msl,msl]` is not accepted unless listed).

stage_accepts_known(Dirs, States) :-
    forall(member(D-cs(_, _, _, Initial, _, _), Dirs),
           ( memberchk(D-S, States), memberchk(S, Initial) )).

%!  start_adjust(+Exec0, +K, +Failed, -Exec) is det.
%
%   Adjust the failed entries Failed of stage K one after another: every
%   failed direction needs an adjustment control skill whose initial
%   contains its state, else the skill fails; so it does past
%   adjust_limit/1.

start_adjust(Exec0, K, Failed, Exec) :-
    Exec0 = exec(_, _, _, cur(_, _, _, _, _, States, N), _, _, _, _),
    adjust_limit(Max),
    (   N >= Max
    ->  fail_skill(Exec0, adjust_limit(Max), Exec)
    ;   maplist(adjuster_for(States), Failed, Plans)
    ->  Plans = [First|Rest],
        begin_adjust(Exec0, First, Rest, K, Exec)
    ;   member(D-cs(CS, _, _, _, _, _), Failed),
        memberchk(D-S, States),
        \+ adjuster_for(States, D-cs(CS, _, _, _, _, _), _)
    ->  fail_skill(Exec0, failed(D, CS, S), Exec)
    ).

%!  adjuster_for(+States, +Failed, -Entry) is semidet.
%
%   Entry is the control-skill entry, in the direction of the failed
%   entry Failed, of the first adjustment skill (adjustment_skills/1)
%   whose initial set holds that direction's state in States.

adjuster_for(States, D-_, D-cs(ACS, Prims, Mode, I, S, F)) :-
    memberchk(D-State, States),
    adjustment_skills(Names),
    member(Name/1, Names),
    ACS =.. [Name, D],
    control_skill_def(ACS, Mode, I, S, F, Prims),
    memberchk(State, I),
    !.

%!  begin_adjust(+Exec0, +Entry, +Queue, +K, -Exec) is det.
%
%   Enter the phase `adjust(Dir, Entry, Queue, K)`: run the adjustment
%   entry Entry in its direction alone, Queue the adjustments still to do
%   and K the interrupted stage; counts the adjustment and adds the event
%   `adjust(Dir, CS, State)`.

begin_adjust(Exec0, Entry, Queue, K, Exec) :-
    Entry = D-cs(CS, _, _, _, _, _),
    Exec0 = exec(V, T, P, cur(Sk, St, G, R, _, States, N), Tick, Evs, TEvs, Status),
    memberchk(D-S, States),
    N1 is N + 1,
    Exec1 = exec(V, T, P, cur(Sk, St, G, R, adjust(D, Entry, Queue, K), States, N1),
                 Tick, Evs, TEvs, Status),
    add_event(Exec1, adjust(D, CS, S), Exec).

%!  set_phase(+Exec0, +Phase, -Exec) is det.
%
%   Exec is Exec0 with the running skill in Phase.

set_phase(exec(V, T, P, cur(Sk, St, G, R, _, S, N), Tick, Evs, TEvs, Status), Phase,
          exec(V, T, P, cur(Sk, St, G, R, Phase, S, N), Tick, Evs, TEvs, Status)).

%!  add_event(+Exec0, +Event, -Exec) is det.
%
%   Add `ev(Tick, Event)` at the current tick to the events and the tick
%   events (both newest first).

add_event(exec(V, T, P, C, Tick, Evs, TEvs, St), Event,
          exec(V, T, P, C, Tick, [ev(Tick, Event)|Evs], [ev(Tick, Event)|TEvs], St)).

%!  succeed_skill(+Exec0, +Skill, -Exec) is det.
%
%   Record that Skill succeeded and start the next pending skill (or end
%   the task with success).

succeed_skill(Exec0, Skill, Exec) :-
    add_event(Exec0, success(Skill), Exec1),
    next_skill(Exec1, Exec).

%!  fail_skill(+Exec0, +Why, -Exec) is det.
%
%   End the task as failed: the running skill fails for reason Why; the
%   status becomes `done(fail(skill_failed(Skill, Why)))`.

fail_skill(Exec0, Why, Exec) :-
    Exec0 = exec(V, T, P, Cur, Tick, _, _, _),
    (   Cur = cur(Skill, _, _, _, _, _, _)
    ->  true
    ;   Skill = none
    ),
    Reason = skill_failed(Skill, Why),
    add_event(Exec0, fail(Skill, Why), Exec1),
    Exec1 = exec(_, _, _, _, _, Evs1, TEvs1, _),
    add_event(exec(V, T, P, none, Tick, Evs1, TEvs1, done(fail(Reason))),
              done(fail(Reason)), Exec).

%!  next_skill(+Exec0, -Exec) is det.
%
%   Start the first pending skill, every direction it uses at
%   `[msl,msl]` with its ranges from the knowledge base, in its first
%   stage; with none pending the task ends with `done(success)`.

next_skill(exec(V, T, Pending, _, Tick, Evs, TEvs, _), Exec) :-
    (   Pending = [skill(Name, Stages, Goal)|Rest]
    ->  skill_dirs(Stages, Ds),
        findall(D-[msl,msl], member(D, Ds), States),
        findall(D-R, ( member(D, Ds), dir_range(Name, D, _, R) ), Ranges),
        Stages = [stage(Label, _)|_],
        Exec0 = exec(V, T, Rest, cur(Name, Stages, Goal, Ranges, stage(1), States, 0),
                     Tick, Evs, TEvs, running),
        add_event(Exec0, skill_start(Name), Exec1),
        add_event(Exec1, stage_start(Label), Exec)
    ;   Exec0 = exec(V, T, [], none, Tick, Evs, TEvs, done(success)),
        add_event(Exec0, done(success), Exec)
    ).

%!  skill_dirs(+Stages, -Dirs) is det.
%
%   Dirs are the directions used by some stage of Stages, without
%   duplicates, in order of first use.

skill_dirs(Stages, Ds) :-
    findall(D, ( member(stage(_, Dirs), Stages), member(D-_, Dirs) ), Ds0),
    list_to_set(Ds0, Ds).

                 /*******************************
                 *            DRY RUN           *
                 *******************************/

%!  dry_run(+Task, +Variant, +Script, -Trace) is det.
%
%   Step Task against Script, a list of ticks each a list
%   `Dir-in(ForceIn, PosIn)`, with no simulator. Trace is
%   `[start(Skill, Phase, Commands, Events) | Ticks] ++ [result(Status)]`
%   with each tick
%   `tick(N, Skill, Phase, States, Commands, Events)`: the skill and phase
%   stepped, the states after the step, the commands then in force and
%   the events of the tick. Status is `success` or `fail(Reason)`; a
%   script that ends while the task runs gives `fail(script_exhausted)`.

dry_run(Task, Variant, Script, Trace) :-
    must_be(list, Script),
    exec_start(Task, Variant, Exec0),
    exec_where(Exec0, Skill0, Phase0),
    exec_commands(Exec0, Cmds0),
    exec_tick_events(Exec0, Evs0),
    Trace = [start(Skill0, Phase0, Cmds0, Evs0)|Ticks],
    dry_ticks(Script, Exec0, Ticks).

%!  dry_ticks(+Script, +Exec0, -Trace) is det.
%
%   The trace items of dry_run/4 from Exec0 on: one tick item per script
%   tick while the task runs, then `result(Result)`, or
%   `result(fail(script_exhausted))` when Script ends first.

dry_ticks(Script, Exec0, Trace) :-
    exec_status(Exec0, Status),
    (   Status = done(Result)
    ->  Trace = [result(Result)]
    ;   Script = [Inputs|Script1]
    ->  exec_where(Exec0, Skill, Phase),
        exec_tick(Exec0, Inputs, Exec, Commands, _),
        Exec = exec(_, _, _, _, N, _, _, _),
        exec_tick_events(Exec, Events),
        stepped_states(Exec0, Inputs, States),
        Trace = [tick(N, Skill, Phase, States, Commands, Events)|Trace1],
        dry_ticks(Script1, Exec, Trace1)
    ;   Trace = [result(fail(script_exhausted))]
    ).

%!  stepped_states(+Exec0, +Inputs, -States) is det.
%
%   The states `Dir-[F,P]` of the directions stepped in this tick, right
%   after the step (before any switch or skill change of the tick).

stepped_states(Exec0, Inputs, States) :-
    Exec0 = exec(V, _, _, Cur0, Tick0, _, _, _),
    Tick is Tick0 + 1,
    step_current(V, Tick, Inputs, Cur0, cur(_, _, _, _, _, After, _)),
    exec_active(Exec0, Active),
    findall(D-S, ( member(D-_, Active), memberchk(D-S, After) ), States).
