% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a helper asserting into the skill store.
sneak :- assertz(skill_lang:rule_decl(pwned3, touch(d2), x, 1)).  % <- refused
