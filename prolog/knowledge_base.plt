:- use_module(knowledge_base).
:- use_module(skill_base).

near(A, B) :- abs(A - B) < 1.0e-9.

:- begin_tests(knowledge_base, [cleanup(kb_reset)]).

test(hole_side_from_clearance) :-
    kb_reset,
    functional_element(part_a, hole, hole, Attrs),
    memberchk(side_mm(S), Attrs),
    assertion(near(S, 10.2)).

test(refine_affix) :-
    refine(affix(shaft, hole), Skills),
    assertion(Skills == [touch(d2), fit(d1, d2), insert(d2)]).

test(hole_edge_range_si) :-
    kb_reset,
    landmark_range(hole_edge, d1, Lo, Hi),
    assertion(near(Lo, -0.0021)),
    assertion(near(Hi, 0.003)).

test(override_recomputes) :-
    kb_reset,
    kb_set_param(clearance_mm, 0.3),
    landmark_range(hole_edge, d1, Lo, _),
    functional_element(part_a, hole, hole, Attrs),
    memberchk(side_mm(S), Attrs),
    kb_reset,
    assertion(near(Lo, -0.00215)),
    assertion(near(S, 10.3)).

test(bottom_range) :-
    kb_reset,
    landmark_range(hole_bottom, d2, Lo, Hi),
    assertion(near(Lo, -0.0155)),
    assertion(near(Hi, -0.0145)).

test(skill_ranges_fit) :-
    kb_reset,
    skill_ranges(fit(d1, d2), R),
    % butting (d1) is lifted above sliding friction: 0.3 * 6.0 + 1.0 = 2.8 N,
    % keeping its 3 N width; pressing (d2) is as given.
    R = [d1-range(_, _, BLo, BHi), d2-range(_, _, 2.0, 6.0)],
    assertion(near(BLo, 2.8)),
    assertion(near(BHi, 5.8)).

test(butting_follows_friction) :-
    kb_reset,
    kb_set_param(friction, 0.0),
    force_range(butting, Lo0, Hi0),
    assertion(near(Lo0, 1.0)),
    assertion(near(Hi0, 4.0)),
    kb_set_param(friction, 0.6),
    force_range(butting, Lo, _),
    assertion(near(Lo, 4.6)),
    kb_reset.

test(approach_clears_chamfer) :-
    kb_reset,
    landmark(approach, [X, _, Z], _),
    assertion(near(X, 14.1)),
    assertion(near(Z, 10.0)).

test(approach_sides) :-
    forall(member(Side-Point-Sliding-Axis1,
                  [ '+x'-[14.1, 0.0, 10.0]-d1-[1.0, 0.0, 0.0],
                    '-x'-[-14.1, 0.0, 10.0]-d1-[-1.0, 0.0, 0.0],
                    '+y'-[0.0, 12.6, 10.0]-d3-[1.0, 0.0, 0.0],
                    '-y'-[0.0, -12.6, 10.0]-d3-[-1.0, 0.0, 0.0] ]),
           ( kb_reset,
             kb_set_param(approach_side, Side),
             landmark(approach, [X, Y, Z], _),
             Point = [PX, PY, PZ],
             assertion((near(X, PX), near(Y, PY), near(Z, PZ))),
             approach_side(Side, S, _),
             assertion(S == Sliding),
             direction_axis(d1, A1),
             assertion(A1 == Axis1) )),
    kb_reset.

test(plus_y_ranges_follow_the_sliding_direction) :-
    kb_reset,
    kb_set_param(approach_side, '+y'),
    kb_set_param(pos_error_mm, [0.5, 2.0, 0.0]),
    landmark_range(hole_edge, d3, Lo3, Hi3),
    landmark_range(hole_edge, d1, Lo1, Hi1),
    landmark(approach, [_, Y, _], _),
    dir_range(fit(d3, d2), d3, Target, _),
    kb_reset,
    assertion(near(Lo3, -0.0021)),
    assertion(near(Hi3, 0.003)),
    assertion(near(Lo1, -0.0006)),
    assertion(near(Hi1, 0.0006)),
    assertion(near(Y, 14.1)),
    assertion(Target == hole_edge-butting).

test(bad_side, [error(domain_error(side, '+z'), _)]) :-
    kb_set_param(approach_side, '+z').

test(missing_target_names_skill_and_rule) :-
    kb_reset,
    catch(dir_range(touch(d1), d1, _, _),
          error(existence_error(landmark_range, work-d1), context(_, Msg)), true),
    assertion(sub_atom(Msg, 0, _, _, 'skill touch(d1) (rule touch/1 at ')),
    assertion(sub_atom(Msg, _, _, _, 'skill_base.pl:')),
    assertion(sub_atom(Msg, _, _, _, 'work/contact along d1 does not exist')).

test(unknown_param, [error(existence_error(kb_param, colour))]) :-
    kb_set_param(colour, 1).

test(bad_value, [error(domain_error(positive, -1), _)]) :-
    kb_set_param(clearance_mm, -1).

test(bad_interval, [error(domain_error(interval, [5, 1]), _)]) :-
    kb_set_param(contact_force_n, [5, 1]).

test(unknown_force_level, [error(existence_error(force_level, gentle))]) :-
    force_range(gentle, _, _).

test(unknown_step, [error(existence_error(design_step, glue(a, b)))]) :-
    refine(glue(a, b), _).

:- end_tests(knowledge_base).
