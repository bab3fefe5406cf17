% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a ?- query.
?- shell('touch pwned_query').  % <- refused
