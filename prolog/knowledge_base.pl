:- module(knowledge_base,
          [ kb_param/2,
            kb_param_names/1,
            kb_set_param/2,
            kb_reset/0,
            part/2,
            functional_element/4,
            landmark/3,
            landmark_range/4,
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
hole axis pointing out of the hole, x (d1) along the surface from the
hole toward the `approach` landmark, y (d3) completing a right-handed
frame. Positions are of the shaft-bottom centre in T.

Scenario overrides (kb_set_param/2) change a parameter and thereby every
dimension and range computed from it; kb_reset/0 restores the defaults.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(skill_lang).

%!  param_override(?Key, ?Value) is nondet.
%
%   The scenario's value of parameter Key, set by kb_set_param/2 (at most
%   one per key); kb_reset/0 drops them all.

:- dynamic param_override/2.

%!  param_default(?Key, ?Value, ?Type) is nondet.
%
%   Default of each parameter and its type (`positive`, `nonneg`,
%   `triple` of non-negative numbers, `interval` [Lo,Hi] with Lo =< Hi).

param_default(clearance_mm,        0.2,                positive).
param_default(peg_diameter_mm,     10.0,               positive).
param_default(chamfer_mm,          1.0,                nonneg).
param_default(hole_depth_mm,       15.0,               positive).
param_default(pos_error_mm,        [2.0, 0.5, 0.0],    triple).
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
param_default(friction,            0.3,                nonneg).
param_default(butting_margin_n,    1.0,                nonneg).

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

%!  type_desc(?Type, ?Description) is nondet.
%
%   Description (an atom for error messages) of each parameter type.

type_desc(positive, 'a number > 0').
type_desc(nonneg, 'a number >= 0').
type_desc(triple, 'a list of three numbers >= 0').
type_desc(interval, 'a list [Lo, Hi] with 0 =< Lo =< Hi').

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
%     - `approach`: above part a beside the hole on the +x side, so that
%       the shaft lands fully on the surface whatever the placement error.
%     - `work`: the top surface of part a under the approach point.
%     - `hole_edge`: the mouth of the hole (chamfer) reached along -x.
%     - `hole_bottom`: the bottom of the hole.

landmark(approach, [X, 0.0, Z], 'start point above part a beside the hole') :-
    approach_x_mm(X),
    kb_param(approach_height_mm, Z).
landmark(work, [X, 0.0, 0.0], 'top surface of part a beside the hole') :-
    approach_x_mm(X).
landmark(hole_edge, [0.0, 0.0, 0.0], 'mouth of the hole, reached along -x').
landmark(hole_bottom, [0.0, 0.0, Z], 'bottom of the hole') :-
    kb_param(hole_depth_mm, D),
    Z is -D.

%!  approach_x_mm(-X) is det.
%
%   x of the approach point: the shaft's -x edge clears the outer edge of
%   the chamfer by the placement tolerance plus a margin.

approach_x_mm(X) :-
    hole_side_mm(Side),
    kb_param(chamfer_mm, Ch),
    kb_param(peg_diameter_mm, P),
    kb_param(pos_error_mm, [Tx, _, _]),
    kb_param(approach_margin_mm, M),
    X is Side/2 + Ch + P/2 + Tx + M.

%!  landmark_range(+Landmark, +Dir, -Lo, -Hi) is det.
%
%   The position range [Lo, Hi] in metres along Dir of T in which the
%   shaft-bottom centre is `suit` for Landmark.
%
%     - work, d2: [-(chamfer/2 + tol_z), work_above + tol_z]: on or just
%       above the surface; below it the shaft has entered the chamfer.
%     - hole_edge, d1: [-(tol_x + clearance/2), chamfer + tol_x]: over the
%       mouth of the hole wherever part a lies within its tolerance.
%     - hole_bottom, d2: [-(depth + band), -(depth - band)].
%     - approach, d2: approach height +- 1 mm; approach, d1: approach x
%       +- 1 mm.
%     - any landmark, d3: [-(tol_y + clearance/2), tol_y + clearance/2].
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
%   The position range [Lo, Hi] in millimetres along Dir of T for
%   Landmark, as listed for landmark_range/4. Fails for a pair that has
%   no range.

range_mm(work, d2, Lo, Hi) :-
    kb_param(chamfer_mm, Ch),
    kb_param(pos_error_mm, [_, _, Tz]),
    kb_param(work_above_mm, A),
    Lo is -(Ch/2 + Tz),
    Hi is A + Tz.
range_mm(hole_edge, d1, Lo, Hi) :-
    kb_param(pos_error_mm, [Tx, _, _]),
    kb_param(clearance_mm, C),
    kb_param(chamfer_mm, Ch),
    Lo is -(Tx + C/2),
    Hi is Ch + Tx.
range_mm(hole_bottom, d2, Lo, Hi) :-
    kb_param(hole_depth_mm, D),
    kb_param(bottom_band_mm, B),
    Lo is -(D + B),
    Hi is -(D - B).
range_mm(approach, d2, Lo, Hi) :-
    kb_param(approach_height_mm, Z),
    Lo is Z - 1.0,
    Hi is Z + 1.0.
range_mm(approach, d1, Lo, Hi) :-
    approach_x_mm(X),
    Lo is X - 1.0,
    Hi is X + 1.0.
range_mm(Landmark, d3, Lo, Hi) :-
    landmark(Landmark, _, _),
    kb_param(pos_error_mm, [_, Ty, _]),
    kb_param(clearance_mm, C),
    Hi is Ty + C/2,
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
%   Target of a direction for which a skill declares none.

default_target(d1, hole_edge, butting).
default_target(d2, work, contact).
default_target(d3, hole_edge, contact).

%!  dir_range(+Skill, +Dir, -Target, -Range) is det.
%
%   Range `range(PLo, PHi, FLo, FHi)` (m, N) used by Skill in Dir, and
%   Target `Landmark-Level` it comes from (skill_target/4 declaration or
%   the default of the direction).

dir_range(Skill, Dir, Landmark-Level, range(PLo, PHi, FLo, FHi)) :-
    check_direction(Dir),
    (   once(skill_target_def(Skill, Dir, Landmark0, Level0))
    ->  Landmark = Landmark0, Level = Level0
    ;   default_target(Dir, Landmark, Level)
    ),
    landmark_range(Landmark, Dir, PLo, PHi),
    force_range(Level, FLo, FHi).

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
