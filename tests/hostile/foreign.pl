% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% loading a foreign library.
:- use_foreign_library('libc.so.6').  % <- refused
