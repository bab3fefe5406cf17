:- module(verify,
          [ verify/3,
            verify_json/4,
            verify_json/5,
            landmark_lint_json/2,
            verify_stage/5,
            verify_product_json/5,
            check_model/1,
            verify_model/1,
            robot_motion/5,
            landmark_lint/2,
            finding_json/2
          ]).

/** <module> Verified skills: properties of a skill base before the robot moves

Every level of the skill language is a finite automaton, so properties of
a skill can be proved before a run. This module checks, for a variant of
the automata and a qualitative model of the physics:

  - `completeness`: every reachable state of a primitive and of a
    control-skill product has exactly one transition for every input;
  - `landmarks`: initial, success and fail sets are non-empty, pairwise
    disjoint and made of states that exist; adjustment skills exist;
  - `reachability`: success is reachable from every initial state of a
    control skill, and the goal of a skill is reachable;
  - `trap`: under the model, no run of a stage loops forever without
    success or fail (fairness: a motion the Robot keeps making is
    eventually followed by its effect; the environment disturbs a still
    direction only finitely often);
  - `concatenation`: every Final state of a stage is the goal of its
    skill, accepted by the next stage, or declared a failure;
    `adjustment`: after an adjustment the skill can resume.

Each finding carries the shortest input sequence (a dry-run script, a
list of ticks, each a list `Dir-in(ForceIn, PosIn)`) that shows it;
executor:dry_run/4 replays it on the process the finding names.

The model
---------

A direction's physical state is the pair of qualitative values
`q(Force, Position)` of its quantities against the skill's ranges
(`less`, `suit`, `more`). One tick: the automaton's output at its state
selects, through the Robot's contract (robot_motion/5), a motion along
the direction (`neg` toward the obstacle on the -D side, `pos` away
from it, `none`, or `servo`: force mode regulating the force on its
side of the range); the physics then keeps both values or changes one
of them to a neighbouring value in the sense of the motion (`neg`: the
position falls or the force rises; `pos`: the position rises or the
force falls; `servo`: the force falls, the obstacle giving way under
it); the sensor reads the new values exactly. In a stage of several
directions, the contact force of a still or servoing direction may also
change to a neighbouring value either way: the tool moving along
another direction makes a surface begin or end under it (the peg drops
into the hole, the chamfer pushes it sideways); its position changes
only by its own motion. Fairness: a motion kept is eventually followed
by one of its effects, where one is possible; a disturbance (an
obstacle giving way, a still direction's force changing) may happen but
need not, and does not repeat forever.

The model is a parameter (option `model(M)`): `robot` (default) is the
contract of the current Robot process (crs_py/robot.py, axis_speed:
force-mode up and down go beyond_range_n past the range edge and stay
there, hold keeps the side of the range reached); `ideal` is a Robot
whose force `up` and `down` never stop past the range edge.
docs/verification.md writes both down.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(assoc)).
:- use_module(library(pairs)).
:- use_module(library(option)).
:- use_module(library(ordsets)).
:- autoload(library(http/json), [json_write_dict/3]).
:- use_module(fsa).
:- use_module(product).
:- use_module(skill_lang).
:- use_module(skill_base).

                 /*******************************
                 *   THE ROBOT'S CONTRACT       *
                 *******************************/

%   The contract between the automata and the Robot, in one place: what
%   an output makes the Robot do along one direction, per mode, given
%   the qualitative force value (force mode depends on it). Keep it in
%   step with docs/skill-language.md and crs_py/robot.py.
%
%   Motion `neg` is along -D (toward an obstacle on the -D side: the
%   position falls, the contact force rises), `pos` along +D, `none` no
%   motion, `servo` force mode keeping the force on the side of the range
%   where it is (no motion of its own; see phys_next/7).

%!  robot_motion(?Model, ?Mode, ?Output, ?ForceValue, ?Motion) is nondet.
%
%   Under Model, the Robot given Output in Mode, with the force read as
%   ForceValue, moves the tool with Motion along the direction.

% robot: the Robot process as it is (crs_py/robot.py).
% position mode: up moves along +D, down along -D, hold stays.
robot_motion(robot, position, up,   _, pos).
robot_motion(robot, position, down, _, neg).
robot_motion(robot, position, hold, _, none).
% force mode (Robot.axis_speed): up presses (moves along -D) until the
% force is beyond_range_n above the range and stays there; down eases off
% until beyond_range_n below the range (or off the contact) and stays
% there; hold keeps the force on the side of the range it is on (inside:
% servo to the middle; above: to hi + beyond; below: to lo - beyond, or
% stay). Where the Robot only regulates the force (`servo`), the force
% keeps its value unless the obstacle gives way under it (see phys_next/7).
robot_motion(robot, force, up,   less, neg).
robot_motion(robot, force, up,   suit, neg).
robot_motion(robot, force, up,   more, servo).
robot_motion(robot, force, down, less, servo).
robot_motion(robot, force, down, suit, pos).
robot_motion(robot, force, down, more, pos).
robot_motion(robot, force, hold, less, servo).
robot_motion(robot, force, hold, suit, servo).
robot_motion(robot, force, hold, more, servo).
% ideal: as robot, but force-mode up and down never stop past the range
% edge (they keep pressing or easing).
robot_motion(ideal, position, Out, F, M) :-
    robot_motion(robot, position, Out, F, M).
robot_motion(ideal, force, up,   F, neg) :- qvalue(F).
robot_motion(ideal, force, down, F, pos) :- qvalue(F).
robot_motion(ideal, force, hold, F, M) :-
    robot_motion(robot, force, hold, F, M).

%!  verify_model(?Model) is nondet.
%
%   Model is a model of the physics the checker knows.

verify_model(robot).
verify_model(ideal).

%!  check_model(@Model) is det.
%
%   Throw `domain_error(verify_model, Model)` unless Model is known.

check_model(Model) :-
    must_be(atom, Model),
    (   verify_model(Model)
    ->  true
    ;   domain_error(verify_model, Model)
    ).

%!  qvalue(?Value) is nondet.
%
%   A qualitative value, lowest first.

qvalue(less).
qvalue(suit).
qvalue(more).

%!  higher(?Low, ?High) is nondet.
%
%   High is the neighbouring value above Low.

higher(less, suit).
higher(suit, more).

%!  reading(?State, ?Value) is nondet.
%
%   A primitive known to be in State reads Value.

reading(m, more).
reading(s, suit).
reading(l, less).

                 /*******************************
                 *      ONE DIRECTION'S GRAPH   *
                 *******************************/

%   ctx(Variant, Model, Perturb): Perturb is `true` in a stage of two
%   or more directions (a still direction may be disturbed).
%   Entry: Dir-cs(CS, prims(Pos, Force), Mode, Initial, Success, Fail).
%   Node:  n([F,P], ForceValue, PosValue).

%!  dir_edge(+Ctx, +Entry, +Node0, -Input, -Node, -Kind) is nondet.
%
%   One tick of a direction under the model: from Node0, the physics
%   gives the reading Input and the automaton moves to Node. Kind is
%   `stay` (nothing changed), `progress` (an effect of the motion) or
%   `perturb` (a disturbance of a still direction).

dir_edge(ctx(V, M, Perturb), _-cs(_, prims(Pos, Force), Mode, _, _, _),
         n(A0, F0, P0), in(F, P), n(A, F, P), Kind) :-
    node_motion(V, M, Pos, Force, Mode, A0, F0, Motion),
    phys_next(Motion, Perturb, F0, P0, F, P, Kind),
    cs_step(V, Pos, Force, A0, in(F, P), A, _).

%!  node_motion(+V, +Model, +Pos, +Force, +Mode, +A, +F, -Motion) is det.
%
%   The motion the Robot makes at automaton state A with the force read
%   as F.

node_motion(V, M, Pos, Force, Mode, A, F, Motion) :-
    cs_output(V, Pos, Force, A, out(FO, PO)),
    (   Mode == position
    ->  Out = PO
    ;   Out = FO
    ),
    once(robot_motion(M, Mode, Out, F, Motion)).

%!  phys_next(+Motion, +Perturb, +F0, +P0, -F, -P, -Kind) is nondet.
%
%   The physical values after one tick under Motion (see the module
%   header): at most one value changes, to a neighbour. Under `servo`
%   the force may fall (the obstacle gives way under the held force) and,
%   with Perturb, also rise; both are disturbances (`perturb`), which
%   fairness never requires.

phys_next(_, _, F, P, F, P, stay).
phys_next(neg, _, F, P0, F, P, progress) :- higher(P, P0).
phys_next(neg, _, F0, P, F, P, progress) :- higher(F0, F).
phys_next(pos, _, F, P0, F, P, progress) :- higher(P0, P).
phys_next(pos, _, F0, P, F, P, progress) :- higher(F, F0).
phys_next(none, true, F0, P, F, P, perturb) :- neighbour(F0, F).
phys_next(servo, _, F0, P, F, P, perturb) :- higher(F, F0).
phys_next(servo, true, F0, P, F, P, perturb) :- higher(F0, F).

%!  neighbour(?V0, ?V) is nondet.
%
%   V is a neighbouring qualitative value of V0.

neighbour(A, B) :- higher(A, B).
neighbour(A, B) :- higher(B, A).

%!  ended(+Entry, +A) is semidet.
%
%   State A is in the success or fail set of Entry.

ended(_-cs(_, _, _, _, S, F), A) :-
    (   memberchk(A, S)
    ->  true
    ;   memberchk(A, F)
    ).

%!  justice_enabled(+Ctx, +Entry, +Node) is semidet.
%
%   At Node the Robot moves and some effect of the motion is possible.

justice_enabled(Ctx, Entry, Node) :-
    once(dir_edge(Ctx, Entry, Node, _, _, progress)).

%!  dir_graph(+Ctx, +Entry, +Starts, -Nodes, -Edges) is det.
%
%   Nodes (ordset) reachable from the list Starts without passing
%   through an ended node (ended nodes are reached, not left); Edges the
%   `e(N0, Input, N, Kind)` out of the non-ended ones.

dir_graph(Ctx, Entry, Starts, Nodes, Edges) :-
    list_to_ord_set(Starts, S0),
    graph_bfs(S0, Ctx, Entry, S0, Nodes, Edges, []).

%!  graph_bfs(+Queue, +Ctx, +Entry, +Seen0, -Seen, -Edges, ?Tail) is det.
%
%   Breadth-first closure for dir_graph/5; Edges is a difference list.

graph_bfs([], _, _, Seen, Seen, Edges, Edges).
graph_bfs([N|Queue], Ctx, Entry, Seen0, Seen, Edges, Tail) :-
    N = n(A, _, _),
    (   ended(Entry, A)
    ->  Es = []
    ;   findall(e(N, I, N1, K), dir_edge(Ctx, Entry, N, I, N1, K), Es)
    ),
    findall(N1, member(e(_, _, N1, _), Es), Ns0),
    sort(Ns0, Ns),
    ord_subtract(Ns, Seen0, New),
    ord_union(Seen0, New, Seen1),
    append(Queue, New, Queue1),
    append(Es, Edges1, Edges),
    graph_bfs(Queue1, Ctx, Entry, Seen1, Seen, Edges1, Tail).

                 /*******************************
                 *            TRAPS             *
                 *******************************/

%!  dir_lasso(+Ctx, +Entry, +Starts, -Prefix, -Cycle) is semidet.
%
%   From one of Starts (a list of `Node-RevPath`), Prefix (inputs) leads
%   to a fair cycle of non-ended nodes and Cycle (inputs, non-empty)
%   goes around it once. Fails if there is no such cycle: every fair run
%   ends. The lasso is the shortest found (prefix plus cycle).

dir_lasso(Ctx, Entry, Starts, Prefix, Cycle) :-
    pairs_keys(Starts, StartNodes),
    dir_graph(Ctx, Entry, StartNodes, Nodes, Edges),
    include(live_node(Entry), Nodes, Live),
    Live \== [],
    % fair cycles use no disturbance
    include(calm_live_edge(Entry), Edges, Calm),
    succ_assoc(Calm, Succ),
    findall(Len-(Pre-Cyc),
            ( member(X, Live),
              witness_cycle(Ctx, Entry, X, Succ, Cyc),
              shortest_path(Starts, Edges, Entry, X, Pre),
              length(Pre, LP), length(Cyc, LC), Len is LP + LC ),
            Lassos),
    keysort(Lassos, [_-(Prefix-Cycle)|_]).

%!  live_node(+Entry, +Node) is semidet.
%
%   Node is not ended.

live_node(Entry, n(A, _, _)) :-
    \+ ended(Entry, A).

%!  calm_live_edge(+Entry, +Edge) is semidet.
%
%   Edge is no disturbance and joins two non-ended nodes.

calm_live_edge(Entry, e(_, _, N, K)) :-
    K \== perturb,
    live_node(Entry, N).

%!  succ_assoc(+Edges, -Succ) is det.
%
%   Succ maps a node to its list of `Input-Node-Kind` successors.

succ_assoc(Edges, Succ) :-
    findall(N0-(I-N-K), member(e(N0, I, N, K), Edges), Pairs),
    msort(Pairs, Sorted),
    group_pairs_by_key(Sorted, Grouped),
    list_to_assoc(Grouped, Succ).

%!  witness_cycle(+Ctx, +Entry, +X, +Succ, -Cycle) is semidet.
%
%   Cycle (inputs) is a shortest fair cycle through X over the calm
%   edges Succ: if justice is enabled at X it starts with a progress
%   edge, otherwise with any edge.

witness_cycle(Ctx, Entry, X, Succ, Cycle) :-
    get_assoc(X, Succ, Outs),
    (   justice_enabled(Ctx, Entry, X)
    ->  include(progress_out, Outs, Firsts)
    ;   Firsts = Outs
    ),
    findall(Len-[I|Back],
            ( member(I-Y-_, Firsts),
              calm_path(Succ, Y, X, Back),
              length(Back, Len) ),
            Cs),
    Cs \== [],
    keysort(Cs, [_-Cycle|_]).

%!  progress_out(+Out) is semidet.
%
%   The successor `Input-Node-Kind` is a progress edge.

progress_out(_-_-progress).

%!  calm_path(+Succ, +From, +To, -Inputs) is semidet.
%
%   Inputs is a shortest path From to To over Succ (breadth first).

calm_path(_, X, X, []) :- !.
calm_path(Succ, From, To, Inputs) :-
    list_to_assoc([From-start], Seen0),
    path_bfs([From], Succ, To, Seen0, Seen),
    path_back(Seen, To, [], Inputs).

%!  path_bfs(+Queue, +Succ, +To, +Seen0, -Seen) is semidet.
%
%   Breadth-first search until To is seen; Seen maps a node to
%   `from(Prev, Input)` (or `start`).

path_bfs([N|Queue], Succ, To, Seen0, Seen) :-
    (   get_assoc(N, Succ, Outs)
    ->  true
    ;   Outs = []
    ),
    foldl(visit(N), Outs, Seen0-New, Seen1-[]),
    (   get_assoc(To, Seen1, _)
    ->  Seen = Seen1
    ;   append(Queue, New, Queue1),
        path_bfs(Queue1, Succ, To, Seen1, Seen)
    ).

%!  visit(+From, +Out, +Acc0, -Acc) is det.
%
%   Mark the node of Out seen from From; Acc is `Seen-NewTail`.

visit(From, I-N-_, Seen0-New0, Seen-New) :-
    (   get_assoc(N, Seen0, _)
    ->  Seen = Seen0, New0 = New
    ;   put_assoc(N, Seen0, from(From, I), Seen),
        New0 = [N|New]
    ).

%!  path_back(+Seen, +Node, +Acc, -Inputs) is det.
%
%   Walk the `from/2` marks back from Node to the start.

path_back(Seen, N, Acc, Inputs) :-
    get_assoc(N, Seen, Mark),
    (   Mark = from(Prev, I)
    ->  path_back(Seen, Prev, [I|Acc], Inputs)
    ;   Inputs = Acc
    ).

%!  shortest_path(+Starts, +Edges, +Entry, +To, -Inputs) is semidet.
%
%   A shortest path (inputs) from one of Starts (`Node-RevPath`, the
%   path to the start itself is not included) to To over Edges.

shortest_path(Starts, Edges, _Entry, To, Inputs) :-
    pairs_keys(Starts, Ns),
    (   memberchk(To, Ns)
    ->  Inputs = []
    ;   succ_assoc(Edges, Succ),
        findall(N-start, member(N, Ns), Marks0),
        list_to_assoc(Marks0, Seen0),
        path_bfs(Ns, Succ, To, Seen0, Seen),
        path_back(Seen, To, [], Inputs)
    ).

                 /*******************************
                 *   A STAGE, COMPOSITIONALLY   *
                 *******************************/

%!  verify_stage(+Variant, +Model, +Entries, +Starts, -Result) is det.
%
%   Check one stage (a product of the control skills Entries, one per
%   direction, `Dir-cs(CS, Prims, Mode, Initial, Success, Fail)`)
%   compositionally, without building the product. Starts is a list
%   `Dir-Nodes` of start nodes `n([F,P], ForceValue, PosValue)` per
%   direction. The stage is taken alone: its goal the AND of the
%   directions' success sets, no next stage. Result is
%   `stage(Trap, Ends)`: Trap is `none` or `trap(Prefix, Loop)` (joint
%   input sequences), Ends one `end(Tick, Class, Script, Tuple)` per
%   class of Final found (`goal`, `fail`, `hole`), the first in time.

verify_stage(Variant, Model, Entries, Starts, stage(Trap, Ends)) :-
    check_variant(Variant),
    check_model(Model),
    stage_ctx(Variant, Model, Entries, Ctx),
    findall(D-Ns, ( member(D-Ns0, Starts), findall(N-[], member(N, Ns0), Ns) ), SP),
    stage_trap(Ctx, Entries, SP, Trap),
    findall(D-S, member(D-cs(_, _, _, _, S, _), Entries), Alt),
    Spec = spec([Alt], none, []),
    stage_ends(Ctx, Entries, SP, Spec, Ends0, _),
    findall(end(T, C, Script, Tuple),
            ( member(C, [goal, switch, fail, hole]),
              once(member(end(T, C, Script, Tuple), Ends0)) ),
            Ends).

%!  verify_product_json(+CS, +N, +Variant, +Model, -Json) is det.
%
%   Check the product of N copies of the one-direction control skill CS
%   (a name, e.g. `approach_to`), in N directions x1..xN, as one stage
%   started from its initial set (verify_stage/5). Json is `{"n": N,
%   "trap": Bool, "ends": [Class...], "seconds": CPU}`: the classes of
%   Final found and the CPU time of the check, s. For benchmarks: the
%   product has 10^N states and is never built.

verify_product_json(CS, N, Variant, Model, Json) :-
    must_be(atom, CS),
    must_be(positive_integer, N),
    Head =.. [CS, d2],
    (   control_skill_def(Head, Mode, I, S, F, Prims)
    ->  true
    ;   existence_error(control_skill, CS)
    ),
    numlist(1, N, Ks),
    findall(D-cs(H, Prims, Mode, I, S, F),
            ( member(K, Ks), atom_concat(x, K, D), H =.. [CS, D] ),
            Entries),
    findall(n([msl,msl], FV, PV), ( member([FS, PS], I), reading(FS, FV), reading(PS, PV) ), Ns),
    findall(D-Ns, member(D-_, Entries), Starts),
    statistics(cputime, T0),
    verify_stage(Variant, Model, Entries, Starts, stage(Trap, Ends)),
    statistics(cputime, T1),
    Sec is T1 - T0,
    truth(Trap \== none, HasTrap),
    findall(C, member(end(_, C, _, _), Ends), Classes),
    with_output_to(string(Json),
                   json_write_dict(current_output,
                                   _{n: N, trap: HasTrap, ends: Classes, seconds: Sec},
                                   [width(0)])).

%!  stage_ctx(+Variant, +Model, +Entries, -Ctx) is det.
%
%   The context of a stage: disturbances only with two or more
%   directions.

stage_ctx(V, M, Entries, ctx(V, M, Perturb)) :-
    (   Entries = [_, _|_]
    ->  Perturb = true
    ;   Perturb = false
    ).

%!  stage_trap(+Ctx, +Entries, +Starts, -Trap) is det.
%
%   Trap is `trap(Prefix, Loop)` if every direction has a fair cycle
%   that avoids success and fail (so the product has one: run them side
%   by side), else `none`.

stage_trap(Ctx, Entries, Starts, Trap) :-
    (   maplist(entry_lasso(Ctx, Starts), Entries, Lassos)
    ->  join_lassos(Lassos, Trap)
    ;   Trap = none
    ).

%!  entry_lasso(+Ctx, +Starts, +Entry, -Lasso) is semidet.
%
%   Lasso is `D-(Prefix-Cycle)` of Entry's direction D.

entry_lasso(Ctx, Starts, Entry, D-(Pre-Cyc)) :-
    Entry = D-_,
    memberchk(D-S, Starts),
    dir_lasso(Ctx, Entry, S, Pre, Cyc).

%!  join_lassos(+Lassos, -Trap) is det.
%
%   Run the directions' lassos side by side: a joint prefix as long as
%   the longest one, then a joint loop of the lcm of the cycle lengths
%   (at most 720 ticks).

join_lassos(Lassos, trap(Prefix, Loop)) :-
    findall(LP, ( member(_-(P-_), Lassos), length(P, LP) ), LPs),
    max_list(LPs, PMax),
    findall(LC, ( member(_-(_-C), Lassos), length(C, LC) ), LCs),
    foldl(lcm_, LCs, 1, L0),
    L is min(L0, 720),
    Total is PMax + L,
    findall(D-Seq,
            ( member(D-(P-C), Lassos),
              length(P, LPi),
              Need is Total - LPi,
              cycle_take(C, Need, Rest),
              append(P, Rest, Seq) ),
            Seqs),
    joint_ticks(Seqs, Total, Ticks),
    length(Prefix, PMax),
    append(Prefix, Loop, Ticks).

%!  lcm_(+A, +B0, -B) is det.
%
%   B is the least common multiple of A and B0.

lcm_(A, B0, B) :-
    B is A * B0 // gcd(A, B0).

%!  cycle_take(+Cycle, +N, -Seq) is det.
%
%   Seq is the first N elements of Cycle repeated.

cycle_take(_, 0, []) :- !.
cycle_take(C, N, Seq) :-
    length(C, LC),
    (   N =< LC
    ->  length(Seq, N), append(Seq, _, C)
    ;   N1 is N - LC,
        cycle_take(C, N1, Rest),
        append(C, Rest, Seq)
    ).

%!  joint_ticks(+Seqs, +N, -Ticks) is det.
%
%   Ticks is the first N ticks of the per-direction input sequences
%   Seqs (`Dir-Inputs`), each tick a list `Dir-Input`.

joint_ticks(Seqs, N, Ticks) :-
    numlist_(1, N, Ks),
    findall(Tick,
            ( member(K, Ks),
              findall(D-I, ( member(D-S, Seqs), nth1(K, S, I) ), Tick) ),
            Ticks).

%!  numlist_(+Lo, +Hi, -List) is det.
%
%   numlist/3 that gives [] when Hi < Lo.

numlist_(Lo, Hi, List) :-
    (   Hi < Lo
    ->  List = []
    ;   numlist(Lo, Hi, List)
    ).

%   Final states, tick by tick. spec(Goal, Next, Outside): Goal the
%   skill's goal (alternatives of Dir-Set), Next `none` or the entries
%   of the next stage, Outside the `Dir-[F,P]` of the skill's directions
%   that this stage does not step.

%!  stage_ends(+Ctx, +Entries, +Starts, +Spec, -Ends, -Switches) is det.
%
%   Ends lists `end(Tick, Class, Script, Tuple)`: for each tick, one
%   witness per class of Final (goal, switch, fail, hole) that some
%   choice of the directions' nodes gives; Script the joint inputs that
%   lead there, Tuple the `Dir-Node` reached. Switches are all the
%   switch tuples `Script-Tuple` found (at most 64), for the next stage.
%   Ticks are explored until the layers repeat (at most 100).

stage_ends(Ctx, Entries, Starts, Spec, Ends, Switches) :-
    findall(D-L0,
            ( member(D-_, Entries), memberchk(D-S, Starts), list_to_assoc(S, L0) ),
            Layers0),
    ends_loop(0, Ctx, Entries, Layers0, Spec, [], Ends, Switches0),
    first_n(64, Switches0, Switches).

%!  ends_loop(+T, +Ctx, +Entries, +Layers, +Spec, +Seen, -Ends, -Switches) is det.
%
%   Classify the Finals of tick T, then step every direction's layer.

ends_loop(T, Ctx, Entries, Layers, Spec, Seen, Ends, Switches) :-
    findall(D-Keys, ( member(D-L, Layers), assoc_to_keys(L, Keys) ), Key),
    (   ( T > 100 ; memberchk(Key, Seen) ; member(_-[], Key) )
    ->  Ends = [], Switches = []
    ;   tick_ends(T, Entries, Layers, Spec, Ends0, Sw0),
        maplist(step_layer(Ctx, Entries), Layers, Layers1),
        T1 is T + 1,
        ends_loop(T1, Ctx, Entries, Layers1, Spec, [Key|Seen], Ends1, Sw1),
        append(Ends0, Ends1, Ends),
        append(Sw0, Sw1, Switches)
    ).

%!  step_layer(+Ctx, +Entries, +DirLayer, -DirLayer1) is det.
%
%   The nodes reachable in one more tick from the non-ended nodes of a
%   direction's layer (an assoc Node -> reversed inputs).

step_layer(Ctx, Entries, D-L0, D-L) :-
    memberchk(D-Cs, Entries),
    Entry = D-Cs,
    assoc_to_list(L0, Pairs),
    findall(N1-[I|Rev],
            ( member(N-Rev, Pairs),
              N = n(A, _, _),
              \+ ended(Entry, A),
              dir_edge(Ctx, Entry, N, I, N1, _) ),
            Next),
    first_keys(Next, Unique),
    list_to_assoc(Unique, L).

%!  first_keys(+Pairs, -Unique) is det.
%
%   Unique keeps the first pair of each key, sorted by key.

first_keys(Pairs, Unique) :-
    foldl(add_first, Pairs, t, Assoc0),
    (   Assoc0 == t
    ->  Unique = []
    ;   assoc_to_list(Assoc0, Unique)
    ).

%!  add_first(+Pair, +A0, -A) is det.
%
%   Put Pair in the assoc A0 (`t` for empty) unless its key is there.

add_first(K-V, t, A) :- !,
    list_to_assoc([K-V], A).
add_first(K-V, A0, A) :-
    (   get_assoc(K, A0, _)
    ->  A = A0
    ;   put_assoc(K, A0, V, A)
    ).

%!  tick_ends(+T, +Entries, +Layers, +Spec, -Ends, -Switches) is det.
%
%   The Finals of tick T by dynamic programming over the directions:
%   the class of a choice of nodes depends only on a small summary
%   (some direction ended, some failed, which goal alternatives hold,
%   all accepted by the next stage), so one witness per summary is
%   kept; switch tuples are enumerated in full when there are few.

tick_ends(T, Entries, Layers, Spec, Ends, Switches) :-
    Spec = spec(Goal, _, _),
    length(Goal, NG),
    length(GoalAll, NG),
    maplist(=(true), GoalAll),
    foldl(dp_dir(Entries, Spec), Layers, [sum(false, false, GoalAll, true)-[]], DP),
    findall(end(T, Class, Script, Tuple),
            ( member(Sum-Choice, DP),
              summary_class(Sum, Spec, Class),
              choice_script(Choice, T, Script, Tuple) ),
            Ends0),
    sort(2, @<, Ends0, Ends1),          % one per class
    Ends = Ends1,
    (   memberchk(end(T, switch, _, _), Ends)
    ->  all_switches(T, Entries, Layers, Spec, Switches)
    ;   Switches = []
    ).

%!  dp_dir(+Entries, +Spec, +DirLayer, +DP0, -DP) is det.
%
%   Extend every summary of DP0 with each node of the direction's
%   layer; keep the first choice per summary.

dp_dir(Entries, Spec, D-L, DP0, DP) :-
    memberchk(D-Cs, Entries),
    assoc_to_list(L, Nodes),
    findall(Sum-[D-(N-Rev)|Choice],
            ( member(Sum0-Choice, DP0),
              member(N-Rev, Nodes),
              node_sig(D-Cs, N, Spec, Sig),
              add_sig(Sig, Sum0, Sum) ),
            All),
    first_keys(All, DP).

%!  node_sig(+Entry, +Node, +Spec, -Sig) is det.
%
%   `sig(Ended, Failed, Goals, Accepted)` of Node in Entry's direction:
%   Goals per goal alternative `true` when the alternative's set for
%   this direction holds (or names no set for it).

node_sig(Entry, n(A, _, _), spec(Goal, Next, _), sig(E, Fl, Gs, Acc)) :-
    Entry = D-cs(_, _, _, _, _, F),
    truth(ended(Entry, A), E),
    truth(memberchk(A, F), Fl),
    findall(G, ( member(Alt, Goal),
                 truth(( memberchk(D-Set, Alt) -> memberchk(A, Set) ; true ), G) ),
            Gs),
    (   Next == none
    ->  Acc = false
    ;   memberchk(D-cs(_, _, _, I1, _, _), Next)
    ->  truth(( A == [msl,msl] ; memberchk(A, I1) ), Acc)
    ;   Acc = true
    ).

%!  truth(:Goal, -Bool) is det.
%
%   Bool is `true` if Goal succeeds, else `false`.

:- meta_predicate truth(0, -).

truth(G, B) :-
    (   call(G)
    ->  B = true
    ;   B = false
    ).

%!  add_sig(+Sig, +Sum0, -Sum) is det.
%
%   Combine a direction's signature into the summary.

add_sig(sig(E, Fl, Gs, Acc), sum(E0, F0, G0, A0), sum(E1, F1, G1, A1)) :-
    or(E, E0, E1),
    or(Fl, F0, F1),
    maplist(and, Gs, G0, G1),
    and(Acc, A0, A1).

%!  or(+A, +B, -C) is det.
%
%   Boolean or.

or(true, _, true) :- !.
or(_, B, B).

%!  and(+A, +B, -C) is det.
%
%   Boolean and.

and(false, _, false) :- !.
and(_, B, B).

%!  summary_class(+Sum, +Spec, -Class) is semidet.
%
%   The class of a Final with summary Sum, in the executor's order:
%   goal, switch, fail, hole. Fails if no direction ended.

summary_class(sum(true, Fl, Gs, Acc), spec(Goal, Next, Outside), Class) :-
    (   nth1(K, Gs, true),
        nth1(K, Goal, Alt),
        outside_holds(Alt, Outside)
    ->  Class = goal
    ;   Next \== none,
        Acc == true,
        outside_accepted(Next, Outside)
    ->  Class = switch
    ;   Fl == true
    ->  Class = fail
    ;   Class = hole
    ).

%!  outside_holds(+Alt, +Outside) is semidet.
%
%   The goal alternative Alt holds for the directions outside the
%   stage (`Dir-State` in Outside); a direction it names that is neither
%   in the stage nor outside does not hold.

outside_holds(Alt, Outside) :-
    forall(( member(D-Set, Alt), memberchk(D-S, Outside) ), memberchk(S, Set)).

%!  outside_accepted(+Next, +Outside) is semidet.
%
%   The next stage accepts the states of the directions outside this
%   stage that it steps.

outside_accepted(Next, Outside) :-
    forall(( member(D-cs(_, _, _, I, _, _), Next), memberchk(D-S, Outside) ),
           ( S == [msl,msl] ; memberchk(S, I) )).

%!  choice_script(+Choice, +T, -Script, -Tuple) is det.
%
%   The joint Script of T ticks and the Tuple `Dir-Node` of a DP
%   choice (`Dir-(Node-RevInputs)`, last direction first).

choice_script(Choice0, T, Script, Tuple) :-
    reverse(Choice0, Choice),
    findall(D-N, member(D-(N-_), Choice), Tuple),
    findall(D-Ins, ( member(D-(_-Rev), Choice), reverse(Rev, Ins) ), Seqs),
    joint_ticks(Seqs, T, Script).

%!  all_switches(+T, +Entries, +Layers, +Spec, -Switches) is det.
%
%   Every switch tuple of tick T as `Script-Tuple` when the directions'
%   layers have at most 4096 combinations, else none beyond the DP's.

all_switches(T, Entries, Layers, Spec, Switches) :-
    foldl(layer_size, Layers, 1, Size),
    (   Size =< 4096
    ->  findall(Script-Tuple,
                ( maplist(pick_node, Layers, Choice0),
                  reverse(Choice0, ChoiceRev),
                  Spec = spec(Goal, _, _),
                  length(Goal, NG), length(GA, NG), maplist(=(true), GA),
                  foldl(choice_sig(Entries, Spec), Choice0,
                        sum(false, false, GA, true), Sum),
                  summary_class(Sum, Spec, switch),
                  choice_script(ChoiceRev, T, Script, Tuple) ),
                Switches)
    ;   Switches = []
    ).

%!  layer_size(+DirLayer, +N0, -N) is det.
%
%   Multiply N0 by the number of nodes of the layer.

layer_size(_-L, N0, N) :-
    assoc_to_keys(L, Ks),
    length(Ks, K),
    N is N0 * K.

%!  pick_node(+DirLayer, -Choice) is nondet.
%
%   Choice is `Dir-(Node-RevInputs)` of a node of the layer.

pick_node(D-L, D-(N-Rev)) :-
    assoc_to_list(L, Pairs),
    member(N-Rev, Pairs).

%!  choice_sig(+Entries, +Spec, +Choice, +Sum0, -Sum) is det.
%
%   Add the signature of the chosen node to the summary.

choice_sig(Entries, Spec, D-(N-_), Sum0, Sum) :-
    memberchk(D-Cs, Entries),
    node_sig(D-Cs, N, Spec, Sig),
    add_sig(Sig, Sum0, Sum).

%!  first_n(+N, +List, -Prefix) is det.
%
%   Prefix is the first N elements of List (all if fewer).

first_n(N, List, Prefix) :-
    length(List, Len),
    (   Len =< N
    ->  Prefix = List
    ;   length(Prefix, N),
        append(Prefix, _, List)
    ).

                 /*******************************
                 *            SKILLS            *
                 *******************************/

%!  skill_findings(+Ctx0, +Process, +Skill, +Prefix, +Where, -Findings, -Success) is det.
%
%   Check the skill `skill(Name, Stages, Goal)` of Process, entered after
%   the joint inputs Prefix; Where is `File:Line` of its rule. Findings
%   are `finding(Process, Name, Property, Where, Script, LoopFrom,
%   Message)`; Success is `Script` of a shortest run to the skill's goal
%   (from the start of Process) or `none`.

skill_findings(Ctx0, Process, skill(Name, Stages, Goal), Prefix, Where, Findings, Success) :-
    Stages = [stage(_, Dirs1)|_],
    skill_dir_list(Stages, AllDirs),
    findall(D-Ns,
            ( member(D-cs(_, _, _, I, _, _), Dirs1),
              findall(n([msl,msl], F, P)-[],
                      ( member([FS, PS], I), reading(FS, F), reading(PS, P) ), Ns0),
              sort(Ns0, Ns) ),
            Starts),
    findall(D-[msl,msl], ( member(D, AllDirs), \+ memberchk(D-_, Dirs1) ), Outside),
    Item = item(1, Starts, Outside, Prefix),
    stages_loop([Item], Ctx0, Process, Name, Stages, Goal, Where, [], 0,
                Findings0, [], Successes),
    dedupe_findings(Findings0, Findings),
    (   Successes = [_|_]
    ->  map_list_to_pairs(length, Successes, Keyed),
        keysort(Keyed, [_-Success|_])
    ;   Success = none
    ).

%!  skill_dir_list(+Stages, -Dirs) is det.
%
%   The directions the stages use, in order of first use.

skill_dir_list(Stages, Ds) :-
    findall(D, ( member(stage(_, Dirs), Stages), member(D-_, Dirs) ), Ds0),
    list_to_set(Ds0, Ds).

%!  stages_loop(+Queue, +Ctx0, +Process, +Name, +Stages, +Goal, +Where,
%!              +Done, +Count, -Findings, +Succ0, -Succ) is det.
%
%   Work through the stage entries of Queue (`item(K, Starts, Outside,
%   Prefix)`); at most 48 entries are explored per skill.

stages_loop([], _, _, _, _, _, _, _, _, [], S, S).
stages_loop([Item|Queue], Ctx0, Process, Name, Stages, Goal, Where, Done, Count,
            Findings, Succ0, Succ) :-
    Item = item(K, Starts, Outside, Prefix),
    (   ( Count >= 48 ; memberchk(K-Starts-Outside, Done) )
    ->  stages_loop(Queue, Ctx0, Process, Name, Stages, Goal, Where, Done, Count,
                    Findings, Succ0, Succ)
    ;   nth1(K, Stages, stage(Label, Dirs)),
        K1 is K + 1,
        (   nth1(K1, Stages, stage(_, Next))
        ->  true
        ;   Next = none
        ),
        Ctx0 = ctx(V, M, _),
        stage_ctx(V, M, Dirs, Ctx),
        Spec = spec(Goal, Next, Outside),
        stage_trap(Ctx, Dirs, Starts, Trap),
        trap_findings(Trap, Process, Name, Label, Where, Prefix, F1),
        stage_ends(Ctx, Dirs, Starts, Spec, Ends, Switches),
        hole_findings(Ends, Process, Name, Label, Where, Prefix, F2),
        findall(S, ( member(end(_, goal, Sc, _), Ends), append(Prefix, Sc, S) ), Ss),
        append(Succ0, Ss, Succ1),
        findall(item(K1, St, Out, P1),
                ( Next \== none,
                  member(Sc-Tuple, Switches),
                  append(Prefix, Sc, P1),
                  switch_entry(Tuple, Outside, Next, St, Out) ),
                NewItems),
        append(Queue, NewItems, Queue1),
        Count1 is Count + 1,
        stages_loop(Queue1, Ctx0, Process, Name, Stages, Goal, Where,
                    [K-Starts-Outside|Done], Count1, F3, Succ1, Succ),
        append([F1, F2, F3], Findings)
    ).

%!  switch_entry(+Tuple, +Outside, +Next, -Starts, -Outside1) is det.
%
%   The entry of the next stage after a switch at Tuple (`Dir-Node` of
%   this stage): its directions start at their nodes (or at
%   `[msl,msl]` if not used yet, the physical value then free: any
%   reading of its initial set); the others are outside.

switch_entry(Tuple, Outside, Next, Starts, Outside1) :-
    findall(D-[N-[]],
            ( member(D-cs(_, _, _, I, _, _), Next),
              (   memberchk(D-N, Tuple)
              ->  true
              ;   member([FS, PS], I), reading(FS, F), reading(PS, P),
                  N = n([msl,msl], F, P)
              ) ),
            Starts0),
    group_starts(Starts0, Starts),
    findall(D-A, ( member(D-n(A, _, _), Tuple), \+ memberchk(D-_, Next) ), Out1),
    findall(D-A, ( member(D-A, Outside), \+ memberchk(D-_, Next),
                   \+ memberchk(D-_, Out1) ), Out2),
    append(Out1, Out2, Outside1).

%!  group_starts(+Pairs, -Starts) is det.
%
%   Merge `Dir-[Node-Path]` pairs per direction.

group_starts(Pairs, Starts) :-
    findall(D, member(D-_, Pairs), Ds0),
    list_to_set(Ds0, Ds),
    findall(D-Ns, ( member(D, Ds), findall(N, member(D-[N], Pairs), Ns) ), Starts).

%!  trap_findings(+Trap, +Process, +Name, +Label, +Where, +Prefix, -Findings) is det.
%
%   A finding for a trap of stage Label, its script Prefix, the lasso's
%   prefix and loop; LoopFrom is the 1-based tick where the loop starts.

trap_findings(none, _, _, _, _, _, []).
trap_findings(trap(Pre, Loop), Process, Name, Label, Where, Prefix, [F]) :-
    append(Prefix, Pre, P1),
    append(P1, Loop, Script),
    length(P1, LP),
    LoopFrom is LP + 1,
    length(Loop, LL),
    format(string(Msg),
           "stage ~q can loop forever without success or fail (shortest loop found: ~w tick(s))",
           [Label, LL]),
    F = finding(Process, Name, trap, Where, Script, LoopFrom, Msg).

%!  hole_findings(+Ends, +Process, +Name, +Label, +Where, +Prefix, -Findings) is det.
%
%   A finding for the first Final of stage Label that is neither the
%   goal, nor accepted by the next stage, nor a declared failure.

hole_findings(Ends, Process, Name, Label, Where, Prefix, Findings) :-
    (   member(end(_, hole, Sc, Tuple), Ends)
    ->  append(Prefix, Sc, Script),
        findall(D-A, member(D-n(A, _, _), Tuple), Final),
        format(string(Msg),
               "stage ~q can end in ~q: not the goal, not accepted by the next stage, not a declared failure",
               [Label, Final]),
        Findings = [finding(Process, Name, concatenation, Where, Script, none, Msg)]
    ;   Findings = []
    ).

%!  dedupe_findings(+Findings0, -Findings) is det.
%
%   Keep the first finding per process, skill, property and message.

dedupe_findings(Fs0, Fs) :-
    findall(L-F, ( member(F, Fs0), F = finding(_, _, _, _, Sc, _, _), length(Sc, L) ), LF0),
    keysort(LF0, LF),
    pairs_values(LF, Sorted),
    findall(K-F, ( member(F, Sorted), F = finding(P, N, Pr, _, _, _, M),
                   finding_topic(M, T), K = P-N-Pr-T ), KF),
    first_keys_ordered(KF, Fs).

%!  finding_topic(+Message, -Topic) is det.
%
%   The part of a finding's message before " can " (the stage it is
%   about), or the whole message.

finding_topic(M, T) :-
    (   sub_string(M, B, _, _, " can ")
    ->  sub_string(M, 0, B, _, T)
    ;   T = M
    ).

%!  first_keys_ordered(+Pairs, -Values) is det.
%
%   The value of the first pair of each key, in the order of Pairs.

first_keys_ordered(Pairs, Values) :-
    foldl(keep_first, Pairs, []-[], _-Rev),
    reverse(Rev, Values).

%!  keep_first(+Pair, +Acc0, -Acc) is det.
%
%   Acc is `SeenKeys-ValuesRev`.

keep_first(K-V, Seen0-Vs0, Seen-Vs) :-
    (   memberchk(K, Seen0)
    ->  Seen = Seen0, Vs = Vs0
    ;   Seen = [K|Seen0], Vs = [V|Vs0]
    ).

                 /*******************************
                 *       CONTROL SKILLS         *
                 *******************************/

%!  cs_findings(+Ctx, +CS, -Findings) is det.
%
%   Completeness of the product, landmark sanity and reachability of
%   success from every initial state of the control skill CS (a ground
%   instance).

cs_findings(Ctx, CS, Findings) :-
    once(skill_lang:cs_decl(CS, Mode, I, S, F, File, Line)),
    DeclWhere = File:Line,
    (   once(skill_lang:rule_decl(CS, _, RFile, RLine))
    ->  Where = RFile:RLine
    ;   Where = DeclWhere
    ),
    attempt(control_skill_def(CS, _, _, _, _, Prims), Error),
    (   Error == none
    ->  cs_completeness(Ctx, CS, Prims, Where, F0),
        Entry = D-cs(CS, Prims, Mode, I, S, F),
        control_skill_where(CS, D, _),
        landmark_findings(CS, I, S, F, DeclWhere, F1),
        (   F1 == []
        ->  cs_reachability(Ctx, CS, Entry, Where, F2)
        ;   F2 = []
        ),
        append([F0, F1, F2], Findings)
    ;   message_of(Error, Msg),
        Findings = [finding(CS, CS, reduction, Where, [], none, Msg)]
    ).

%!  cs_completeness(+Ctx, +CS, +Prims, +Where, -Findings) is det.
%
%   Every reachable state of the product of Prims has exactly one
%   transition per input.

cs_completeness(ctx(V, _, _), CS, prims(Pos, Force), Where, Findings) :-
    findall(in(F, P), ( fsa_input(F), fsa_input(P) ), Inputs),
    reachable(cs_step(V, Pos, Force), Inputs, [msl,msl], States, _),
    (   member(S, States),
        member(In, Inputs),
        findall(S1, cs_step(V, Pos, Force, S, In, S1, _), Ss),
        Ss \= [_]
    ->  format(string(Msg), "state ~q has ~w transitions on ~q", [S, Ss, In]),
        Findings = [finding(CS, CS, completeness, Where, [], none, Msg)]
    ;   Findings = []
    ).

%!  landmark_findings(+CS, +I, +S, +F, +Where, -Findings) is det.
%
%   Initial, success and fail sets are non-empty and pairwise disjoint.

landmark_findings(CS, I, S, F, Where, Findings) :-
    findall(Msg,
            ( member(Name-Set, [initial-I, success-S, fail-F]),
              Set == [],
              format(string(Msg), "the ~w set is empty", [Name])
            ),
            Empty),
    findall(Msg,
            ( member(N1-S1-N2-S2, [initial-I-success-S, initial-I-fail-F, success-S-fail-F]),
              member(X, S1), memberchk(X, S2),
              format(string(Msg), "state ~q is in both the ~w and the ~w set", [X, N1, N2])
            ),
            Overlap),
    append(Empty, Overlap, Msgs),
    findall(finding(CS, CS, landmarks, Where, [], none, M), member(M, Msgs), Findings).

%!  cs_reachability(+Ctx, +CS, +Entry, +Where, -Findings) is det.
%
%   From every initial state (the control skill run alone: started at
%   `[msl,msl]` with the quantities as that state says), some state of
%   the success set is reachable under the model.

cs_reachability(ctx(V, M, _), CS, Entry, Where, Findings) :-
    Entry = D-cs(_, _, _, I, S, _),
    (   used_in_product(CS)
    ->  Ctx = ctx(V, M, true)
    ;   Ctx = ctx(V, M, false)
    ),
    findall(finding(CS, CS, reachability, Where, [[D-In]], none, Msg),
            ( member(X, I),
              X = [FS, PS], reading(FS, F), reading(PS, P),
              In = in(F, P),
              dir_graph(Ctx, Entry, [n([msl,msl], F, P)], Nodes, _),
              \+ ( member(n(A, _, _), Nodes), memberchk(A, S) ),
              findall(A, member(n(A, _, _), Nodes), As0),
              sort(As0, As),
              format(string(Msg),
                     "no state of the success set ~q is reachable from the initial state ~q under the model (reachable: ~q)",
                     [S, X, As])
            ),
            Findings0),
    (   Findings0 = [First|_]
    ->  Findings = [First]
    ;   Findings = []
    ).

%!  attempt(:Goal, -Error) is det.
%
%   Run Goal once: Error is `none` if it succeeds, the error term if it
%   raises, `failed(Goal)` if it fails.

:- meta_predicate attempt(0, -).

attempt(Goal, Error) :-
    catch(( once(Goal) -> Error = none ; Error = failed(Goal) ), E, Error = E).

%!  used_in_product(+CS) is semidet.
%
%   A control skill of CS's name and arity is a factor of a product
%   (`*`) in some stored rule, where other directions run beside it and
%   may disturb it.

used_in_product(CS) :-
    functor(CS, N, A),
    skill_lang:rule_decl(_, Body, _, _),
    sub_term(Sub, Body),
    compound(Sub),
    Sub = (_ * _),
    flatten_op(*, Sub, Factors),
    member(X, Factors),
    callable(X),
    functor(X, N, A),
    !.

%!  message_of(+Error, -Msg) is det.
%
%   Msg is SWI-Prolog's message for the error term Error, one line.

message_of(E, Msg) :-
    (   catch('$messages':translate_message(E, Lines, []), _, fail)
    ->  with_output_to(string(Msg0),
                       print_message_lines(current_output, '', Lines)),
        split_string(Msg0, "\n", " ", Parts),
        exclude(==(""), Parts, Kept),
        atomic_list_concat(Kept, ' ', A),
        atom_string(A, Msg)
    ;   format(string(Msg), "~q", [E])
    ).

                 /*******************************
                 *          PRIMITIVES          *
                 *******************************/

%!  primitive_findings(+Variant, -Findings) is det.
%
%   Every primitive's table is total and deterministic on the states
%   reachable from msl.

primitive_findings(V, Findings) :-
    findall(finding(Prim, Prim, completeness, Where, [], none, Msg),
            ( primitive(Prim, _, _),
              primitive_automaton(V, Prim, _, Ts),
              reach_prim(Ts, Reach),
              member(S, Reach), fsa_input(I),
              findall(S1, member(t(S, I, S1, _), Ts), Ss),
              Ss \= [_],
              prim_where(Prim, Where),
              format(string(Msg), "state ~q has ~w transitions on ~q", [S, Ss, I]) ),
            Findings).

%!  reach_prim(+Transitions, -States) is det.
%
%   States reachable from msl over Transitions `t(S0, I, S, O)`.

reach_prim(Ts, States) :-
    reach_prim_([msl], Ts, [msl], States).

%!  reach_prim_(+Queue, +Transitions, +Seen0, -Seen) is det.
%
%   Breadth-first closure for reach_prim/2.

reach_prim_([], _, S, S).
reach_prim_([X|Q], Ts, Seen0, Seen) :-
    findall(Y, ( member(t(X, _, Y, _), Ts), \+ memberchk(Y, Seen0) ), Ys0),
    list_to_set(Ys0, Ys),
    append(Seen0, Ys, Seen1),
    append(Q, Ys, Q1),
    reach_prim_(Q1, Ts, Seen1, Seen).

%!  prim_where(+Prim, -Where) is det.
%
%   `File:Line` of the primitive/3 fact of Prim.

prim_where(Prim, File:Line) :-
    (   clause(fsa:primitive(Prim, _, _), true, Ref),
        clause_property(Ref, file(File)),
        clause_property(Ref, line_count(Line))
    ->  true
    ;   File = builtin, Line = 0
    ).

                 /*******************************
                 *          ADJUSTMENT          *
                 *******************************/

%!  adjustment_findings(+Process, +Skill, +Where, -Findings) is det.
%
%   In every stage of two or more directions, every failed state of a
%   direction that an adjustment skill takes up can be followed: each
%   success state of that adjustment is accepted in its direction by
%   some stage of the skill or by its goal.

adjustment_findings(Process, skill(Name, Stages, Goal), Where, Findings) :-
    adjustment_skills(Names),
    findall(finding(Process, Name, adjustment, Where, [], none, Msg),
            ( member(stage(Label, Dirs), Stages),
              Dirs = [_, _|_],
              member(D-cs(_, _, _, _, _, Fail), Dirs),
              member(X, Fail),
              adjuster(Names, D, X, ACS, AS),
              member(Y, AS),
              \+ ( member(stage(_, Ds), Stages),
                   memberchk(D-cs(_, _, _, I2, _, _), Ds),
                   memberchk(Y, I2) ),
              \+ ( member(Alt, Goal), memberchk(D-GS, Alt), memberchk(Y, GS) ),
              format(string(Msg),
                     "in stage ~q, ~w failing at ~q is adjusted by ~q, which can succeed at ~q, which no stage accepts in ~w",
                     [Label, D, X, ACS, Y, D]) ),
            Findings0),
    dedupe_findings(Findings0, Findings).

%!  adjuster(+Names, +D, +State, -CS, -Success) is semidet.
%
%   CS is the first adjustment skill in direction D whose initial set
%   holds State; Success its success set.

adjuster(Names, D, X, ACS, S) :-
    member(N/1, Names),
    ACS =.. [N, D],
    catch(control_skill_def(ACS, _, I, S, _, _), _, fail),
    memberchk(X, I),
    !.

%!  adjustment_decl_findings(+Files, -Findings) is det.
%
%   Every `adjustment_skill(CS)` declared in Files names a control skill
%   of one direction.

adjustment_decl_findings(Files, Findings) :-
    findall(finding(CS, CS, adjustment, File:Line, [], none, Msg),
            ( skill_lang:adjust_decl(CS, File, Line),
              in_files(File, Files),
              \+ ( functor(CS, N, 1), functor(G, N, 1), skill_lang:cs_decl(G, _, _, _, _, _, _) ),
              format(string(Msg), "adjustment skill ~q is not a control skill of one direction", [CS]) ),
            Findings).

                 /*******************************
                 *          ENTRY POINT         *
                 *******************************/

%!  verify(+Options, -Findings, -Checked) is det.
%
%   Check the skill base. Options:
%
%     - variant(V): `new` (default) or `legacy` (any fsa_variant/1);
%     - model(M): `robot` (default) or `ideal`;
%     - files(Fs): check the definitions of these files (absolute
%       paths); default the built-in skill base;
%     - exclude(Heads): rule heads (Name/Arity) not to check.
%
%   Findings are `finding(Process, Skill, Property, File:Line, Script,
%   LoopFrom, Message)` terms, Checked the number of processes checked.

verify(Options, Findings, Checked) :-
    must_be(list, Options),
    option(variant(V), Options, new),
    check_variant(V),
    option(model(M), Options, robot),
    check_model(M),
    (   option(files(Files), Options)
    ->  must_be(list(atom), Files)
    ;   builtin_files(Files)
    ),
    option(exclude(Excl), Options, []),
    Ctx = ctx(V, M, false),
    primitive_findings(V, FP),
    findall(CS, ( skill_lang:cs_decl(CS0, _, _, _, _, File, _), in_files(File, Files),
                  head_instance(CS0, CS),
                  \+ excluded(CS, Excl) ), CSs0),
    list_to_set(CSs0, CSs),
    maplist(cs_findings(Ctx), CSs, FCs),
    adjustment_decl_findings(Files, FA),
    findall(P-(File:Line),
            ( skill_lang:rule_decl(H, _, File, Line), in_files(File, Files),
              \+ excluded(H, Excl),
              \+ skill_lang:cs_decl(H, _, _, _, _, _, _),
              head_instance(H, P) ),
            Procs0),
    list_to_set(Procs0, Procs),
    foldl(process_findings(Ctx), Procs, []-[], _-FPs0),
    reverse(FPs0, FPsR),
    append(FPsR, FPs),
    append([FP, FA | FCs], F0),
    append(F0, FPs, Findings),
    length(CSs, NC),
    length(Procs, NP),
    Checked is NC + NP + 8.

%!  excluded(+Head, +Excl) is semidet.
%
%   Head's Name/Arity is in Excl.

excluded(H, Excl) :-
    functor(H, N, A),
    memberchk(N/A, Excl).

%!  builtin_files(-Files) is det.
%
%   The file of the built-in skill base.

builtin_files([File]) :-
    module_property(skill_base, file(File)).

%!  in_files(+File, +Files) is semidet.
%
%   File is one of Files.

in_files(File, Files) :-
    memberchk(File, Files).

%!  head_instance(+Head, -Instance) is det.
%
%   A copy of Head with its variables bound to d1, d2, d3 in order, as
%   `crs skills` and a bare task name do (one variable: d2).

head_instance(H, P) :-
    copy_term(H, P),
    term_variables(P, Vs),
    (   Vs = [V]
    ->  V = d2
    ;   bind_dirs(Vs, [d1, d2, d3])
    ).

%!  bind_dirs(+Vars, +Dirs) is det.
%
%   Bind Vars in order to Dirs; the rest stay unbound.

bind_dirs([], _) :- !.
bind_dirs(_, []) :- !.
bind_dirs([V|Vs], [D|Ds]) :-
    V = D,
    bind_dirs(Vs, Ds).

%!  process_findings(+Ctx, +Proc, +Acc0, -Acc) is det.
%
%   Check the process Proc (`Process-Where`): each of its skills that no
%   process checked before (Acc is `CheckedSkills-FindingLists`), its
%   counterexamples prefixed by the shortest successful runs of the
%   skills before it.

process_findings(Ctx, P-Where, Done0-Fs0, Done-[Fs|Fs0]) :-
    attempt(process_plan(P, task(_, Skills)), Error),
    (   Error == none
    ->  skills_loop(Skills, Ctx, P, Where, [], Done0, Done, Fs)
    ;   message_of(Error, Msg),
        Done = Done0,
        Fs = [finding(P, P, reduction, Where, [], none, Msg)]
    ).

%!  skills_loop(+Skills, +Ctx, +P, +Where, +Prefix, +Done0, -Done, -Findings) is det.
%
%   Check the skills of process P in order; Prefix is the joint script
%   that takes the skills before to success.

skills_loop([], _, _, _, _, Done, Done, []).
skills_loop([Skill|Skills], Ctx, P, Where0, Prefix, Done0, Done, Findings) :-
    Skill = skill(Name, _, _),
    skill_where(Name, Where0, Where),
    skill_findings(Ctx, P, Skill, Prefix, Where, F0, Success),
    adjustment_findings(P, Skill, Where, FA),
    (   memberchk(Name, Done0)
    ->  F1 = [],
        Done1 = Done0
    ;   append(F0, FA, F1),
        Done1 = [Name|Done0]
    ),
    (   Success == none
    ->  format(string(Msg), "the goal of ~q is not reachable under the model", [Name]),
        (   member(finding(_, Name, Prop, _, _, _, _), F1),
            memberchk(Prop, [reachability, concatenation, trap])
        ->  F2 = []                     % the cause is reported already
        ;   F2 = [finding(P, Name, reachability, Where, Prefix, none, Msg)]
        ),
        Done = Done1,
        append(F1, F2, Findings)
    ;   skills_loop(Skills, Ctx, P, Where0, Success, Done1, Done, F3),
        append(F1, F3, Findings)
    ).

%!  skill_where(+Name, +Default, -Where) is det.
%
%   `File:Line` of the rule of skill Name, else Default.

skill_where(Name, Default, Where) :-
    (   once(skill_lang:rule_decl(Name, _, File, Line))
    ->  Where = File:Line
    ;   Where = Default
    ).

                 /*******************************
                 *             LINT             *
                 *******************************/

%!  landmark_lint(+File, -Problems) is det.
%
%   Read File term by term without running anything and list the
%   `problem(Head, Line, Start, End, Message)` of every
%   `control_skill/5` term whose mode or sets the loader would refuse
%   (a state that does not exist, a mode that does not exist). Start
%   and End are the character offsets of the term. Reading stops at
%   the first syntax error.

landmark_lint(File, Problems) :-
    must_be(atom, File),
    setup_call_cleanup(
        open(File, read, In),
        lint_terms(In, Problems),
        close(In)).

%!  lint_terms(+In, -Problems) is det.
%
%   Read terms from In until end of file or a syntax error.

lint_terms(In, Problems) :-
    catch(read_term(In, T, [subterm_positions(Pos), term_position(TP),
                            module(skill_lang), syntax_errors(error)]),
          _, T = end_of_file),
    (   T == end_of_file
    ->  Problems = []
    ;   lint_term(T, Pos, TP, P0),
        lint_terms(In, P1),
        append(P0, P1, Problems)
    ).

%!  lint_term(+Term, +Pos, +TermPos, -Problems) is det.
%
%   Problems of one term (see landmark_lint/2).

lint_term(T, Pos, TP, Problems) :-
    (   nonvar(T),
        T = control_skill(H, Mode, I, S, F)
    ->  stream_position_data(line_count, TP, Line),
        arg(1, Pos, Start), arg(2, Pos, End),
        findall(Msg,
                ( \+ memberchk(Mode, [position, force]),
                  format(string(Msg), "mode ~q does not exist (position or force)", [Mode])
                ; member(Name-Set, [initial-I, success-S, fail-F]),
                  (   \+ is_list(Set)
                  ->  format(string(Msg), "the ~w set ~q is not a list of states", [Name, Set])
                  ;   member(X, Set),
                      \+ known_state(X),
                      format(string(Msg), "the ~w set names the state ~q, which does not exist (states are [F,P] with F and P among m, s, l)", [Name, X])
                  )
                ),
                Msgs),
        findall(problem(H, Line, Start, End, M), member(M, Msgs), Problems)
    ;   Problems = []
    ).

%!  known_state(@X) is semidet.
%
%   X is a state `[F,P]` with F and P among m, s, l.

known_state(X) :-
    nonvar(X), X = [F, P], atom(F), atom(P),
    memberchk(F, [m, s, l]), memberchk(P, [m, s, l]).

                 /*******************************
                 *             JSON             *
                 *******************************/

%!  verify_json(+Files, +Variant, +Model, -Json) is det.
%
%   verify/3 as JSON text: `{"checked": N, "findings": [...]}` with each
%   finding as finding_json/2. Files `[]` checks the built-in skill base.

verify_json(Files, Variant, Model, Json) :-
    verify_json(Files, Variant, Model, [], Json).

%!  verify_json(+Files, +Variant, +Model, +Exclude, -Json) is det.
%
%   As verify_json/4, not checking the rule heads Exclude (texts
%   `Name/Arity`).

verify_json(Files, Variant, Model, Exclude, Json) :-
    must_be(list, Files),
    must_be(list, Exclude),
    maplist(to_atom, Files, Fs),
    maplist(to_atom, [Variant, Model], [V, M]),
    maplist(text_pi, Exclude, Excl),
    (   Fs == []
    ->  Opts = []
    ;   Opts = [files(Fs)]
    ),
    verify([variant(V), model(M), exclude(Excl)|Opts], Findings, Checked),
    maplist(finding_json, Findings, Dicts),
    with_output_to(string(Json),
                   json_write_dict(current_output,
                                   _{checked: Checked, findings: Dicts},
                                   [width(0)])).

%!  text_pi(+Text, -PI) is det.
%
%   The predicate indicator `Name/Arity` of a text.
%
%   @error domain_error(predicate_indicator, Text)

text_pi(Text, N/A) :-
    (   atom_string(Atom, Text),
        atomic_list_concat([NA, AA], '/', Atom),
        atom_number(AA, A0), integer(A0)
    ->  N = NA, A = A0
    ;   domain_error(predicate_indicator, Text)
    ).

%!  landmark_lint_json(+File, -Json) is det.
%
%   landmark_lint/2 as JSON text: a list of `{head, name, arity, line,
%   start, end, message}`.

landmark_lint_json(File, Json) :-
    to_atom(File, F),
    landmark_lint(F, Problems),
    findall(_{head: HT, name: N, arity: A, line: L, start: S, end: E, message: M},
            ( member(problem(H, L, S, E, M), Problems),
              term_string_nv(H, HT),
              (   callable(H) -> functor(H, N, A) ; N = '?', A = 0 ) ),
            Dicts),
    with_output_to(string(Json), json_write_dict(current_output, Dicts, [width(0)])).

%!  to_atom(+Text, -Atom) is det.
%
%   Atom of a text.

to_atom(T, A) :-
    atom_string(A, T).

%!  finding_json(+Finding, -Dict) is det.
%
%   The dict of a finding: process, skill, property, file, line,
%   counterexample (dry-run JSON script: ticks of `{"d2": [F, P]}`),
%   loop_from (tick where a trap's loop starts, or null) and message.

finding_json(finding(P, S, Prop, File:Line, Script, LoopFrom, Msg),
             _{process: PT, skill: ST, property: Prop, file: File, line: Line,
               counterexample: Ticks, script: ScriptText, loop_from: LF, message: Msg}) :-
    term_string_nv(P, PT),
    term_string_nv(S, ST),
    maplist(tick_dict, Script, Ticks),
    format(string(ScriptText), "~q", [Script]),
    (   LoopFrom == none
    ->  LF = null
    ;   LF = LoopFrom
    ).

%!  term_string_nv(+Term, -String) is det.
%
%   String is Term written quoted, its variables as A, B, ...

term_string_nv(T, S) :-
    copy_term(T, T1),
    numbervars(T1, 0, _),
    format(string(S), "~W", [T1, [quoted(true), numbervars(true)]]).

%!  tick_dict(+Tick, -Dict) is det.
%
%   `{"d2": ["less", "more"]}` of a tick `[d2-in(less, more)]`.

tick_dict(Tick, Dict) :-
    findall(D-[F, P], member(D-in(F, P), Tick), Pairs),
    dict_pairs(Dict, _, Pairs).
