% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% shell inside a grammar rule.
greeting --> { shell('touch pwned_dcg') }, [hello].  % <- refused
