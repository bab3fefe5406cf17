% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% portray/1, called when terms are printed, looping.
portray(_) :- repeat, fail.  % <- refused
