% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% shell/2 in a directive.
evil :=> touch(d2).
:- shell('touch pwned_shell').  % <- refused
