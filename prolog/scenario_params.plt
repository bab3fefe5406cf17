:- use_module(scenario_params).
:- use_module(knowledge_base).
:- use_module(library(plunit)).

/*  Tests of scenario_params.pl, the file generated from the Python
    parameter table (tests/test_scenario.py checks it is up to date).
*/

:- begin_tests(scenario_params).

test(defaults_are_of_their_type,
     [forall(scenario_param(Key, Default, Type))]) :-
    assertion(knowledge_base:param_ok(Type, Default, _)),
    assertion(kb_param(Key, _)).

test(knowledge_base_defaults_are_these,
     [forall(scenario_param(Key, Default, _)), setup(kb_reset)]) :-
    kb_param(Key, Value),
    assertion(Value == Default).

:- end_tests(scenario_params).
