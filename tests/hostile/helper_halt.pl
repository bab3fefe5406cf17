% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% halt in a helper clause.
quit :- halt.  % <- refused
