% Hostile skill file (tests/test_safe_load.py): safe loading refuses the line marked '<- refused', running nothing.
% a clause of the skill store that reduction would call, looping.
skill_lang:rule_decl(_, _, _, _) :- repeat, fail.  % <- refused
