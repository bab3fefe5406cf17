:- module(skill_base, []).

/** <module> The built-in skill base

The control skills, skills and the task of the paper written as CRS
reduction rules (see skill_lang.pl for the syntax). States are
`[Force, Position]`. The sets are the paper's where it gives them and our
reconstruction otherwise (docs/skill-language.md):

  | control skill    | product                              | mode     | initial                 | success                 | fail                          |
  |------------------|--------------------------------------|----------|-------------------------|-------------------------|-------------------------------|
  | approach_to(D)   | position_to_s(D) * force_check(D)    | position | [l,m] [l,l]             | [l,s] [s,s] [m,s]       | [s,m] [m,m] [s,l] [m,l]       |
  | touch_to(D)      | position_check(D) * force_to_s(D)    | force    | [l,s] [m,s]             | [s,s]                   | [l,l] [s,l] [m,l] [s,m] [m,m] |
  | keep_to_leave(D) | force_to_s(D) * position_check(D)    | force    | [s,s] [l,s] [m,s]       | [s,l] [l,l] [m,l]       | [l,m] [s,m] [m,m]             |
  | push_to(D)       | position_check(D) * force_to_m(D)    | force    | [l,m] [s,m]             | [s,s] [m,s]             | [l,l] [s,l] [m,l] [m,m]       |

This file holds no predicates: every term is stored by term expansion.
*/
:- use_module(skill_lang).
:- skill_file.                  % a module file whose terms are skill terms

% Control skills (paper section 3.2).

approach_to(D) :=> position_to_s(D) * force_check(D).
control_skill(approach_to(_), position,
              [[l,m],[l,l]],
              [[l,s],[s,s],[m,s]],
              [[s,m],[m,m],[s,l],[m,l]]).

touch_to(D) :=> position_check(D) * force_to_s(D).
control_skill(touch_to(_), force,
              [[l,s],[m,s]],
              [[s,s]],
              [[l,l],[s,l],[m,l],[s,m],[m,m]]).

keep_to_leave(D) :=> force_to_s(D) * position_check(D).
control_skill(keep_to_leave(_), force,
              [[s,s],[l,s],[m,s]],
              [[s,l],[l,l],[m,l]],
              [[l,m],[s,m],[m,m]]).

push_to(D) :=> position_check(D) * force_to_m(D).
control_skill(push_to(_), force,
              [[l,m],[s,m]],
              [[s,s],[m,s]],
              [[l,l],[s,l],[m,l],[m,m]]).

% Adjustment: tried in this order in one failed direction of a stage
% that spans several directions (paper Fig. 8, E-H).

adjustment_skill(approach_to(_)).
adjustment_skill(touch_to(_)).

% Skills (paper section 3.3).

touch(D) :=> approach_to(D) >> touch_to(D).
skill_target(touch(D), D, work, contact).

fit(D1, D2) :=> approach_to(D1) * keep_to_leave(D2) >> touch_to(D1) * keep_to_leave(D2).
skill_goal(fit(D1, D2),
           [ [D2-success(keep_to_leave(D2))],
             [D1-success(touch_to(D1))]
           ]).
skill_target(fit(D1, _), D1, hole_edge, butting).
skill_target(fit(_, D2), D2, work, pressing).

insert(D) :=> push_to(D).
skill_target(insert(D), D, hole_bottom, seating).

% The task (paper section 5, Fig. 15).

peg_in_hole :=> touch(d2) >> fit(d1, d2) >> insert(d2).
