% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% redefining the rule operator.
:- op(700, xfx, :=>).  % <- refused
a :=> b.
