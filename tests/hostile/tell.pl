% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% tell/1 redirecting output to a file.
:- tell(pwned_tell), write(x), told.  % <- refused
