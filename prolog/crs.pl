:- module(crs,
          [ op(1200, xfx, :=>),
            op(550, xfy, >>),
            crs_fsa_json/3,
            crs_stage_graph_json/3,
            crs_reduce_json/2,
            crs_dry_run_json/4,
            crs_kb_json/1,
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
            crs_outcome_fields/2,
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

The API is split by job: crs_text (process text in, term and JSON text
out; a bare name gets default directions, so 'fit' is fit(d1,d2)),
crs_fsa_view (automata and stage graphs), crs_skill_view (reduction tree,
catalog), crs_dry_run (the dry run); this module loads them, re-exports
their entry points and holds the execution API and the knowledge-base
view.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- use_module(fsa).
:- use_module(product).
:- use_module(skill_lang).
:- use_module(skill_base).
:- use_module(knowledge_base).
:- use_module(executor).
:- use_module(verify).
:- use_module(crs_text).
:- use_module(crs_fsa_view).
:- use_module(crs_skill_view).
:- use_module(crs_dry_run).
:- use_module(crs_outcome).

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
    outcome_text(R, [quoted(true), module(crs_text)], RT).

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

      w, Skill, Phase, Kind, ADir, ACS, N, Dir...
                                          where: skill, phase, its kind,
                                          the adjustment, active dirs
      s, N, Dir, State...                 product state per direction
      c, N, Dir, Mode, Output, PLo, PHi, FLo, FHi...
      o, N, Dir, Output...                outputs alone (same mode, range)
      e, N, Kind, Subject, Final, Text... events of this tick

    State is the integer 4*F + P of the state [F,P] with the codes msl 0,
    m 1, s 2, l 3 (state_code/2), or the state's text if it is not such
    a pair. Skill and Phase are atoms of their texts; Kind is the
    phase's kind, stage, adjust or none (phase_parts/4), and ADir, ACS
    the direction and the text of the control skill an adjust phase
    adjusts ('' '' for the other kinds). An event is four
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
%   The section `w, Skill, Phase, Kind, ADir, ACS, N, Dir...` of Exec
%   (phase_parts/4), with the N directions the next tick steps.

where_fields(Exec, [w, Sk, Ph, Kind, ADir, ACS, N|Dirs], Tail) :-
    exec_where(Exec, Skill, Phase),
    exec_active(Exec, Active),
    term_text(Skill, SkT),
    phase_text(Phase, PT),
    atom_string(Sk, SkT),
    atom_string(Ph, PT),
    phase_parts(Phase, Kind, ADir, ACS),
    pairs_keys(Active, Keys),
    length(Keys, N),
    append(Keys, Tail, Dirs).

%!  phase_parts(+Phase, -Kind, -Dir, -ControlSkill) is det.
%
%   The kind of a phase of exec_where/3 (`stage`, `adjust` or `none`)
%   and, for `adjust(Dir, CS)`, Dir and the text of CS as an atom ('' ''
%   for the other kinds).

phase_parts(stage(_), stage, '', '').
phase_parts(adjust(D, CS), adjust, D, CSA) :-
    term_text(CS, CST),
    atom_string(CSA, CST).
phase_parts(none, none, '', '').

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
    ->  outcome_text(F, [quoted(true), module(crs), priority(999)], Final)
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
