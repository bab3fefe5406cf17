% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% redefining a built-in.
atom_length(_, 0).  % <- refused
