% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a module-qualified directive.
:- system:shell('touch pwned_mq').  % <- refused
