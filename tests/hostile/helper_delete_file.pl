% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% delete_file/1 in a helper.
wipe :- delete_file('victim.txt').  % <- refused
