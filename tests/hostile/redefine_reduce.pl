% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% redefining the skill language's reduce/2.
reduce(_, _) :- true.  % <- refused
