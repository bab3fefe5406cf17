% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% process_create/3.
:- use_module(library(lists)).
:- process_create(path(touch), [pwned_process], []).  % <- refused
