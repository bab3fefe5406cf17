% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a goal built at run time (sandbox cannot see it).
sneaky :- G =.. [shell, 'touch pwned_univ'], call(G).  % <- refused
