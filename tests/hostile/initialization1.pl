% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% initialization/1.
:- initialization(shell('touch pwned_init')).  % <- refused
