% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a term_expansion/2 hook in user.
term_expansion(peg_in_hole, (:- shell('touch pwned_te'))).  % <- refused
