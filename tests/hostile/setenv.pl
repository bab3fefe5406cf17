% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% setting an environment variable.
:- setenv('CRS_PWNED', yes).  % <- refused
