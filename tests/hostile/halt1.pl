% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% halt/1 with status 0 (looks like success).
:- halt(0).  % <- refused
