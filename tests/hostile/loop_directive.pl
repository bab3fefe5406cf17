% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% an endless directive.
:- repeat, fail.  % <- refused
