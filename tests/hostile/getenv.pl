% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% reading an environment variable in a directive.
:- getenv('HOME', H), format("~w~n", [H]).  % <- refused
