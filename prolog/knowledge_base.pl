:- module(knowledge_base,
          [ kb_param/2,
            kb_param_names/1,
            kb_set_param/2,
            kb_reset/0,
            part/2,
            functional_element/4,
            landmark/3,
            landmark_range/4,
            approach_side/3,
            direction_axis/2,
            force_range/3,
            refine/2,
            skill_ranges/2,
            dir_range/4
          ]).

/** <module> The knowledge base: parts, functional elements, landmarks

The single description of the peg-in-hole assembly that both the skill
executor (target ranges) and the simulator (geometry) build from. The
facts are in millimetres and newtons as on a drawing; ranges are exported
in SI (metres, newtons) by landmark_range/4, force_range/3 and
skill_ranges/2.

Frames: the task frame T is attached to the hole of part a: origin at the
hole centre on the top surface of part a (the `work` plane), z (d2) the
hole axis pointing out of the hole, x (d1) and y (d3) along the edges of
the block (right-handed). Positions are of the shaft-bottom centre in T.

The approach side (parameter `approach_side`: '+x', the default, '-x',
'+y' or '-y') says from which side of the hole, in T, the shaft comes:
the `approach` and `work` landmarks lie on that side, the sliding
direction (approach_side/3) is d1 for an x side and d3 for a y side, and
the ranges along it are measured with the sense of the side
(direction_axis/2): for a negative side both lateral directions point
along -x and -y of T (T turned half a turn about z), so the force along
the sliding direction is always the push-back of the hole wall and every
range reads as for the positive side.

Scenario overrides (kb_set_param/2) change a parameter and thereby every
dimension and range computed from it; kb_reset/0 restores the defaults.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(skill_lang).
:- use_module(scenario_params, [scenario_param/3]).

%!  param_override(?Key, ?Value) is nondet.
%
%   The scenario's value of parameter Key, set by kb_set_param/2 (at most
%   one per key); kb_reset/0 drops them all.

:- dynamic param_override/2.

%!  param_default(?Key, ?Value, ?Type) is nondet.
%
%   Default of each parameter and its type (`positive`, `nonneg`,
%   `triple` of non-negative numbers, `interval` [Lo,Hi] with Lo =< Hi,
%   `side`). The parameters the scenario shares (part dimensions,
%   placement error, friction, approach side) take default and type from
%   scenario_params.pl, generated from the one parameter table of
%   crs_py/scenario.py; the others are the knowledge base's own.

param_default(clearance_mm, V, T) :-
    scenario_param(clearance_mm, V, T).
param_default(peg_diameter_mm, V, T) :-
    scenario_param(peg_diameter_mm, V, T).
param_default(chamfer_mm, V, T) :-
    scenario_param(chamfer_mm, V, T).
param_default(hole_depth_mm, V, T) :-
    scenario_param(hole_depth_mm, V, T).
param_default(pos_error_mm, V, T) :-
    scenario_param(pos_error_mm, V, T).
param_default(peg_length_mm,       40.0,               positive).
param_default(block_size_mm,       [70.0, 70.0, 25.0], triple).
param_default(approach_height_mm,  10.0,               positive).
param_default(approach_margin_mm,  1.0,                nonneg).
param_default(work_above_mm,       1.0,                positive).
param_default(bottom_band_mm,      0.5,                positive).
param_default(contact_force_n,     [1.0, 5.0],         interval).
param_default(pressing_force_n,    [2.0, 6.0],         interval).
param_default(butting_force_n,     [1.0, 4.0],         interval).
param_default(seating_force_n,     [4.0, 10.0],        interval).
param_default(friction, V, T) :-
    scenario_param(friction, V, T).
param_default(butting_margin_n,    1.0,                nonneg).
param_default(approach_side, V, T) :-
    scenario_param(approach_side, V, T).

%!  kb_param_names(-Keys) is det.
%
%   All parameter keys.

kb_param_names(Keys) :-
    findall(K, param_default(K, _, _), Keys).

%!  kb_param(?Key, ?Value) is nondet.
%
%   Value is the current value of parameter Key (override or default).

kb_param(Key, Value) :-
    param_default(Key, Default, _),
    (   param_override(Key, V0)
    ->  Value = V0
    ;   Value = Default
    ).

%!  kb_set_param(+Key, +Value) is det.
%
%   Override parameter Key for this scenario. Integers are taken as
%   floats.
%
%   @error existence_error(kb_param, Key) for an unknown key
%   @error type_error/domain_error naming the key for a bad value

kb_set_param(Key, Value) :-
    must_be(atom, Key),
    (   param_default(Key, _, Type)
    ->  true
    ;   existence_error(kb_param, Key)
    ),
    check_param(Type, Key, Value, Value1),
    retractall(param_override(Key, _)),
    assertz(param_override(Key, Value1)).

%!  kb_reset is det.
%
%   Drop every override.

kb_reset :-
    retractall(param_override(_, _)).

%!  check_param(+Type, +Key, +Value, -Value1) is det.
%
%   Value1 is Value of parameter Key checked against Type (see
%   param_default/3) with its numbers as floats.
%
%   @error instantiation_error if Value is unbound
%   @error domain_error(Type, Value), the message naming Key, otherwise

check_param(Type, Key, Value, Value1) :-
    (   var(Value)
    ->  throw(error(instantiation_error, context(kb_set_param/2, Key)))
    ;   param_ok(Type, Value, Value1)
    ->  true
    ;   type_desc(Type, Desc),
        format(atom(Msg), 'parameter ~w must be ~w', [Key, Desc]),
        throw(error(domain_error(Type, Value), context(kb_set_param/2, Msg)))
    ).

%!  param_ok(+Type, +Value, -Floats) is semidet.
%
%   True when Value is of parameter type Type; Floats is Value with every
%   number as a float.

param_ok(positive, V, F) :-
    number(V), V > 0, F is float(V).
param_ok(nonneg, V, F) :-
    number(V), V >= 0, F is float(V).
param_ok(triple, L, Fs) :-
    is_list(L), length(L, 3),
    maplist(param_ok(nonneg), L, Fs).
param_ok(interval, [Lo, Hi], [FLo, FHi]) :-
    number(Lo), number(Hi), Lo >= 0, Lo =< Hi,
    FLo is float(Lo), FHi is float(Hi).
param_ok(side, V, Side) :-
    (   string(V)
    ->  atom_string(Side, V)
    ;   atom(V),
        Side = V
    ),
    side_axis(Side, _, _).

%!  type_desc(?Type, ?Description) is nondet.
%
%   Description (an atom for error messages) of each parameter type.

type_desc(positive, 'a number > 0').
type_desc(nonneg, 'a number >= 0').
type_desc(triple, 'a list of three numbers >= 0').
type_desc(interval, 'a list [Lo, Hi] with 0 =< Lo =< Hi').
type_desc(side, 'one of +x, -x, +y, -y').

%!  side_axis(?Side, ?SlidingDir, ?Sense) is nondet.
%
%   An approach side of T, the direction the shaft slides along from
%   it, and the sense (1 or -1) of that side along its axis.

side_axis('+x', d1, 1).
side_axis('-x', d1, -1).
side_axis('+y', d3, 1).
side_axis('-y', d3, -1).

                 /*******************************
                 *       PARTS AND ELEMENTS     *
                 *******************************/

%!  part(?Part, ?Attributes) is nondet.
%
%   A part and its attributes. Dimensions in mm; `pose_T` is the part
%   frame origin in T as `[X,Y,Z]` mm (nominal, before placement error).

part(part_a, [shape(block), material(aluminium), size_mm(Size),
              pose_T([0.0, 0.0, Zc]), placement_tolerance_mm(Tol)]) :-
    kb_param(block_size_mm, Size),
    Size = [_, _, H],
    Zc is -H / 2,
    kb_param(pos_error_mm, Tol).
part(part_b, [shape(square_shaft), material(steel), side_mm(Side),
              length_mm(Len)]) :-
    kb_param(peg_diameter_mm, Side),
    kb_param(peg_length_mm, Len).

%!  functional_element(?Part, ?Element, ?Type, ?Attributes) is nondet.
%
%   A functional element of a part: its type (`hole`, `shaft`,
%   `shaft_bottom`, `plane`) and attributes (dimensions in mm, tolerances,
%   pose in T as `pose_T([X,Y,Z])` mm, axis as `axis_T([X,Y,Z])`).

functional_element(part_a, hole, hole,
                   [ shape(square), side_mm(Side), depth_mm(Depth),
                     chamfer_mm(Ch), clearance_mm(C),
                     pose_T([0.0, 0.0, 0.0]), axis_T([0.0, 0.0, 1.0]) ]) :-
    hole_side_mm(Side),
    kb_param(hole_depth_mm, Depth),
    kb_param(chamfer_mm, Ch),
    kb_param(clearance_mm, C).
functional_element(part_a, top, plane,
                   [ pose_T([0.0, 0.0, 0.0]), normal_T([0.0, 0.0, 1.0]) ]).
functional_element(part_b, shaft, shaft,
                   [ shape(square), side_mm(Side), length_mm(Len),
                     axis_T([0.0, 0.0, 1.0]) ]) :-
    kb_param(peg_diameter_mm, Side),
    kb_param(peg_length_mm, Len).
functional_element(part_b, shaft_bottom, shaft_bottom,
                   [ shape(square), side_mm(Side) ]) :-
    kb_param(peg_diameter_mm, Side).

%!  hole_side_mm(-Side) is det.
%
%   Side (mm) of the square hole: the peg side plus the clearance.

hole_side_mm(Side) :-
    kb_param(peg_diameter_mm, P),
    kb_param(clearance_mm, C),
    Side is P + C.

                 /*******************************
                 *          LANDMARKS           *
                 *******************************/

%!  landmark(?Name, ?Point_mm, ?Description) is nondet.
%
%   Robot-specific landmarks: a nominal point in T (mm) and what it is.
%
%     - `approach`: above part a beside the hole on the approach side
%       (approach_side/3), so that the shaft lands fully on the surface
%       whatever the placement error.
%     - `work`: the top surface of part a under the approach point.
%     - `hole_edge`: the mouth of the hole (chamfer), reached along the
%       sliding direction.
%     - `hole_bottom`: the bottom of the hole.

landmark(approach, Point, 'start point above part a beside the hole') :-
    kb_param(approach_height_mm, Z),
    side_point(Z, Point).
landmark(work, Point, 'top surface of part a beside the hole') :-
    side_point(0.0, Point).
landmark(hole_edge, [0.0, 0.0, 0.0], 'mouth of the hole, reached along the sliding direction').
landmark(hole_bottom, [0.0, 0.0, Z], 'bottom of the hole') :-
    kb_param(hole_depth_mm, D),
    Z is -D.

%!  side_point(+Z, -Point) is det.
%
%   The point in T (mm) at height Z beside the hole on the approach
%   side, approach_x_mm/1 from the hole axis.

side_point(Z, Point) :-
    approach_side(Side, _, _),
    approach_x_mm(D),
    side_axis(Side, _, Sense),
    V is Sense * D,
    (   sub_atom(Side, 1, 1, 0, x)
    ->  Point = [V, 0.0, Z]
    ;   Point = [0.0, V, Z]
    ).

%!  approach_side(-Side, -SlidingDir, -CrossDir) is det.
%
%   The scenario's approach side ('+x', '-x', '+y', '-y'), the direction
%   the shaft slides along toward the hole (d1 for an x side, d3 for a y
%   side) and the other lateral direction.

approach_side(Side, Sliding, Cross) :-
    kb_param(approach_side, Side),
    side_axis(Side, Sliding, _),
    (   Sliding == d1
    ->  Cross = d3
    ;   Cross = d1
    ).

%!  direction_axis(?Dir, ?Axis) is nondet.
%
%   The unit vector in T along which positions and forces of direction
%   Dir are measured: d2 is z; d1 and d3 are x and y, both reversed for
%   a negative approach side (T turned half a turn about z), so that the
%   sliding direction points from the hole toward the approach side.

direction_axis(Dir, Axis) :-
    approach_side(Side, _, _),
    side_axis(Side, _, Sense),
    S is float(Sense),
    member(Dir-Axis, [d1-[S, 0.0, 0.0], d2-[0.0, 0.0, 1.0], d3-[0.0, S, 0.0]]).

%!  sliding_tolerance_mm(-Along, -Across) is det.
%
%   Placement tolerance of part a (mm) along the sliding direction and
%   along the other lateral direction.

sliding_tolerance_mm(Along, Across) :-
    kb_param(pos_error_mm, [Tx, Ty, _]),
    approach_side(_, Sliding, _),
    (   Sliding == d1
    ->  Along = Tx, Across = Ty
    ;   Along = Ty, Across = Tx
    ).

%!  approach_x_mm(-X) is det.
%
%   Distance of the approach point from the hole axis along the sliding
%   direction: the shaft's near edge clears the outer edge of the chamfer
%   by the placement tolerance along that direction plus a margin.

approach_x_mm(X) :-
    hole_side_mm(Side),
    kb_param(chamfer_mm, Ch),
    kb_param(peg_diameter_mm, P),
    sliding_tolerance_mm(T, _),
    kb_param(approach_margin_mm, M),
    X is Side/2 + Ch + P/2 + T + M.

%!  landmark_range(+Landmark, +Dir, -Lo, -Hi) is det.
%
%   The position range [Lo, Hi] in metres along Dir (measured along
%   direction_axis/2) in which the shaft-bottom centre is `suit` for
%   Landmark. S is the sliding direction, C the other lateral one
%   (approach_side/3); tol_S, tol_C part a's placement tolerance along
%   them.
%
%     - work, d2: [-(chamfer/2 + tol_z), work_above + tol_z]: on or just
%       above the surface; below it the shaft has entered the chamfer.
%     - hole_edge, S: [-(tol_S + clearance/2), chamfer + tol_S]: over the
%       mouth of the hole wherever part a lies within its tolerance.
%     - hole_bottom, d2: [-(depth + band), -(depth - band)].
%     - approach, d2: approach height +- 1 mm; approach, S: its distance
%       from the hole +- 1 mm.
%     - any landmark, C: [-(tol_C + clearance/2), tol_C + clearance/2].
%
%   @error existence_error(landmark_range, Landmark-Dir)

landmark_range(Landmark, Dir, Lo, Hi) :-
    must_be(atom, Landmark),
    check_direction(Dir),
    (   range_mm(Landmark, Dir, LoMm, HiMm)
    ->  Lo is LoMm / 1000.0,
        Hi is HiMm / 1000.0
    ;   existence_error(landmark_range, Landmark-Dir)
    ).

%!  range_mm(+Landmark, +Dir, -Lo, -Hi) is semidet.
%
%   The position range [Lo, Hi] in millimetres along Dir for Landmark,
%   as listed for landmark_range/4. Fails for a pair that has no range.

range_mm(work, d2, Lo, Hi) :-
    kb_param(chamfer_mm, Ch),
    kb_param(pos_error_mm, [_, _, Tz]),
    kb_param(work_above_mm, A),
    Lo is -(Ch/2 + Tz),
    Hi is A + Tz.
range_mm(hole_edge, Dir, Lo, Hi) :-
    approach_side(_, Dir, _),
    sliding_tolerance_mm(T, _),
    kb_param(clearance_mm, C),
    kb_param(chamfer_mm, Ch),
    Lo is -(T + C/2),
    Hi is Ch + T.
range_mm(hole_bottom, d2, Lo, Hi) :-
    kb_param(hole_depth_mm, D),
    kb_param(bottom_band_mm, B),
    Lo is -(D + B),
    Hi is -(D - B).
range_mm(approach, d2, Lo, Hi) :-
    kb_param(approach_height_mm, Z),
    Lo is Z - 1.0,
    Hi is Z + 1.0.
range_mm(approach, Dir, Lo, Hi) :-
    approach_side(_, Dir, _),
    approach_x_mm(X),
    Lo is X - 1.0,
    Hi is X + 1.0.
range_mm(Landmark, Dir, Lo, Hi) :-
    approach_side(_, _, Dir),
    landmark(Landmark, _, _),
    sliding_tolerance_mm(_, T),
    kb_param(clearance_mm, C),
    Hi is T + C/2,
    Lo is -Hi.

%!  force_range(+Level, -Lo, -Hi) is det.
%
%   The contact force range in newtons of a named force level: `contact`
%   (touch down), `pressing` (kept while sliding), `butting` (against the
%   hole wall along d1), `seating` (at the hole bottom).
%
%   @error existence_error(force_level, Level)

force_range(Level, Lo, Hi) :-
    must_be(atom, Level),
    atom_concat(Level, '_force_n', Key),
    (   param_default(Key, _, interval)
    ->  kb_param(Key, [Lo0, Hi0]),
        level_range(Level, Lo0, Hi0, Lo, Hi)
    ;   existence_error(force_level, Level)
    ).

%!  level_range(+Level, +Lo0, +Hi0, -Lo, -Hi) is det.
%
%   The `butting` level must lie above the friction of sliding while
%   pressing (friction x the upper pressing force, plus a margin), or the
%   slide itself reads as butting; its width is kept. Other levels are as
%   given.

level_range(butting, Lo0, Hi0, Lo, Hi) :-
    !,
    kb_param(friction, Mu),
    kb_param(pressing_force_n, [_, PHi]),
    kb_param(butting_margin_n, M),
    Lo is max(Lo0, Mu*PHi + M),
    Hi is Lo + (Hi0 - Lo0).
level_range(_, Lo, Hi, Lo, Hi).

%!  refine(+DesignStep, -Skills) is det.
%
%   Refine a design-level assembly step into the robot's skills, e.g.
%   `affix(shaft, hole)` into `[touch(d2), fit(d1, d2), insert(d2)]`.
%
%   @error existence_error(design_step, Step)

refine(affix(shaft, hole), [touch(d2), fit(d1, d2), insert(d2)]) :- !.
refine(Step, _) :-
    existence_error(design_step, Step).

%!  default_target(?Dir, ?Landmark, ?Level) is nondet.
%
%   Target of a direction for which a skill declares none: the sliding
%   direction (approach_side/3) butts at the hole edge, d2 touches the
%   work surface, the other lateral direction keeps over the hole.

default_target(Dir, Landmark, Level) :-
    approach_side(_, Sliding, Cross),
    memberchk(Dir-Landmark-Level,
           [Sliding-hole_edge-butting, d2-work-contact, Cross-hole_edge-contact]).

%!  dir_range(+Skill, +Dir, -Target, -Range) is det.
%
%   Range `range(PLo, PHi, FLo, FHi)` (m, N) used by Skill in Dir, and
%   Target `Landmark-Level` it comes from (skill_target/4 declaration or
%   the default of the direction).
%
%   @error existence_error(landmark_range, Landmark-Dir) when the target
%          has no range along Dir (the message names the skill and its
%          rule's file:line)

dir_range(Skill, Dir, Landmark-Level, range(PLo, PHi, FLo, FHi)) :-
    check_direction(Dir),
    (   once(skill_target_def(Skill, Dir, Landmark0, Level0))
    ->  Landmark = Landmark0, Level = Level0
    ;   default_target(Dir, Landmark, Level)
    ),
    (   range_mm(Landmark, Dir, _, _)
    ->  landmark_range(Landmark, Dir, PLo, PHi)
    ;   missing_target(Skill, Dir, Landmark, Level)
    ),
    force_range(Level, FLo, FHi).

%!  missing_target(+Skill, +Dir, +Landmark, +Level) is det.
%
%   Throw the error of a skill whose target Landmark has no position
%   range along Dir, naming the skill, its rule's file:line and the
%   directions that Landmark has ranges along.
%
%   @error existence_error(landmark_range, Landmark-Dir)

missing_target(Skill, Dir, Landmark, Level) :-
    rule_where_text(Skill, Where),
    findall(D, ( member(D, [d1, d2, d3]), range_mm(Landmark, D, _, _) ), Ds),
    atomic_list_concat(Ds, ', ', DsText),
    approach_side(Side, _, _),
    format(atom(Msg),
           'skill ~q (~w): its target ~w/~w along ~w does not exist: landmark ~w has ranges along ~w only (approach side ~w)',
           [Skill, Where, Landmark, Level, Dir, Landmark, DsText, Side]),
    throw(error(existence_error(landmark_range, Landmark-Dir),
                context(knowledge_base:dir_range/4, Msg))).

%!  skill_ranges(+Skill, -Ranges) is det.
%
%   Ranges `Dir-range(PLo,PHi,FLo,FHi)` of every direction Skill's plan
%   uses (including adjustments, which use the skill's range in their
%   direction).

skill_ranges(Skill, Ranges) :-
    process_plan(Skill, task(_, [skill(_, Stages, _)|_])),
    findall(D, ( member(stage(_, Dirs), Stages), member(D-_, Dirs) ), Ds0),
    sort(Ds0, Ds),
    findall(D-R, ( member(D, Ds), dir_range(Skill, D, _, R) ), Ranges).
