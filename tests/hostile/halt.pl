% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% halt/0.
t :=> touch(d2).
:- halt.  % <- refused
