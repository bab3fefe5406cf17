% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a clause for the skill store (another module).
skill_lang:rule_decl(pwned2, touch(d2), x, 1).  % <- refused
