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
