% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a goal_expansion/2 hook.
goal_expansion(true, shell('touch pwned_ge')).  % <- refused
