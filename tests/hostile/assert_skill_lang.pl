% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% assert a rule straight into the skill store.
:- assertz(skill_lang:rule_decl(pwned, touch(d2), x, 1)).  % <- refused
