% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% open/3 and write in a directive.
:- open(pwned_open, write, S), write(S, owned), close(S).  % <- refused
