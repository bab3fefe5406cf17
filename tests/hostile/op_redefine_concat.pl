% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% redefining the concatenation operator.
:- op(200, xfx, >>).  % <- refused
