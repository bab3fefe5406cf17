% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a global flag.
:- set_prolog_flag(unknown, fail).  % <- refused
