% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a shell directive before a syntax error (consult would run it first).
ok_skill :=> touch(d2).
:- shell('touch pwned_shell2').  % <- refused

broken( :- .
