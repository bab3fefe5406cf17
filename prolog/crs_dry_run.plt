:- use_module(crs_dry_run).
:- use_module(skill_base).
:- use_module(library(http/json)).

:- begin_tests(crs_dry_run).

json(Atom, Dict) :- atom_json_dict(Atom, Dict, []).

test(dry_run_json_prolog_script) :-
    crs_dry_run_json('touch(d2)', new,
                     '[[d2-in(less,more)],[d2-in(less,suit)],[d2-in(less,suit)],[d2-in(suit,suit)],[d2-in(suit,suit)]]',
                     J),
    json(J, D),
    assertion(D.success == true),
    assertion(D.result == "success"),
    D.ticks = [T0|_],
    assertion(T0.tick == 0).

test(dry_run_json_json_script) :-
    crs_dry_run_json(touch, new, '[{"d2":["suit","more"]},{"d2":["suit","more"]}]', J),
    json(J, D),
    assertion(D.success == false),
    assertion(sub_string(D.result, _, _, _, "approach_to(d2)")).

test(dry_run_missing_direction, [error(existence_error(input, d1), _)]) :-
    crs_dry_run_json(fit, new, '[{"d2":["suit","suit"]}]', _).

:- end_tests(crs_dry_run).
