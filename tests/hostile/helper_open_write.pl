% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% open/3 in a helper clause.
t :=> touch(d2).
dump :- open(pwned_helper_open, write, S), close(S).  % <- refused
