% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% use_module of a library with foreign code.
:- use_module(library(process)).  % <- refused
