% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% initialization/2 (main).
t :=> touch(d2).
:- initialization(shell('touch pwned_init_main'), main).  % <- refused
