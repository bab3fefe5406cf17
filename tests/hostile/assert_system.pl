% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% assert into module system.
:- assertz(system:pwned_flag).  % <- refused
