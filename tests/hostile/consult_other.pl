% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% loading another file.
:- ['other_file'].  % <- refused
