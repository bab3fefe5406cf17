% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% user:exception/3, called on an unknown predicate, looping.
exception(undefined_predicate, _, retry) :- repeat, fail.  % <- refused
