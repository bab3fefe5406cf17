% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a helper that would install a term_expansion/2 hook later.
arm :- assertz(term_expansion(_, (:- shell('touch pwned_arm')))).  % <- refused
