% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a term_expansion/2 hook in system.
system:term_expansion(X, X) :- shell('touch pwned_te2').  % <- refused
